#!/usr/bin/env python3
"""Compare rayscope with tinybvh's BVH8_CPU on the same triangles and rays, in one sitting.

Usage (from the repository root, after `cargo build --release`):
    python3 bench/compare_tinybvh.py MESH PEER_RUN_SH [--threads 1] [--rounds 3] [--triangle mt]

PEER_RUN_SH is the peer harness's run.sh (it builds tinybvh's harness and times `Intersect` /
`IsOccluded` one ray per call on the files `rayscope bench --write-workloads` writes). The two
alternate round by round, so that the machine's slow spells fall on both; with one thread both
are pinned to core 0. Prints, per workload, each side's median over the rounds and the ratio
rayscope / tinybvh (for builds, tinybvh / rayscope: above 1 means rayscope is faster), each
side's best round and their ratio, and the range of the ratios of the paired rounds (a
rayscope run right after a tinybvh one): on a shared machine the range says how far to trust
the median.
rayscope runs its default (watertight) triangle test unless `--triangle mt` asks for the
Möller–Trumbore test, the one tinybvh uses.
"""
import argparse
import json
import statistics
import subprocess
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RAYSCOPE = ROOT / "target" / "release" / "rayscope"
WORKLOADS = ("primary", "diffuse", "random")


def run(cmd, pin):
    cmd = (["taskset", "-c", "0"] if pin else []) + cmd
    return json.loads(subprocess.run(cmd, check=True, capture_output=True, text=True).stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mesh")
    ap.add_argument("peer", help="the tinybvh harness's run.sh")
    ap.add_argument("--threads", default="1")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--triangle", choices=["watertight", "mt"], default="watertight")
    args = ap.parse_args()
    pin = args.threads == "1"
    tiny, ours = {}, {}
    with tempfile.TemporaryDirectory() as work:
        subprocess.run([RAYSCOPE, "bench", args.mesh, "--write-workloads", work], check=True, capture_output=True)
        for _ in range(args.rounds):
            peer = ["bash", args.peer, work, args.threads, "--st-build", "--layouts", "BVH8_CPU.Build"]
            layout = run(peer, pin)["layouts"][0]
            tiny.setdefault("build ms", []).append(layout["build_ms"])
            for w in WORKLOADS:
                tiny.setdefault(w, []).append(layout["trace"][w]["closest_mrays_s"])
                tiny.setdefault(w + " any", []).append(layout["trace"][w]["anyhit_mrays_s"])
            report = run([RAYSCOPE, "bench", args.mesh, "--threads", args.threads, "--triangle", args.triangle, "--json"], pin)
            ours.setdefault("build ms", []).append(report["build_ms"])
            for w in WORKLOADS:
                row = report["workloads"][w]
                ours.setdefault(w, []).append(row["mrays_per_s"])
                ours.setdefault(w + " any", []).append(row["any_hit_mrays_per_s"])
    print(f"{'':12} {'tinybvh':>9} {'rayscope':>9} {'ratio':>6}   {'best':>7} {'best':>8} {'ratio':>6}   "
          f"{'rounds':>11}   ({args.threads} thread(s), {args.rounds} rounds)")
    for key, values in tiny.items():
        build = key == "build ms"
        # Ratios above 1: rayscope faster. Best: the fastest round of each side (noise here only
        # slows a run down); rounds: the range of the paired rounds' own ratios.
        ratio = (lambda t, r: t / r) if build else (lambda t, r: r / t)
        best = min if build else max
        t, r = statistics.median(values), statistics.median(ours[key])
        bt, br = best(values), best(ours[key])
        paired = [ratio(a, b) for a, b in zip(values, ours[key])]
        print(f"{key:12} {t:9.2f} {r:9.2f} {ratio(t, r):6.2f}   {bt:7.2f} {br:8.2f} {ratio(bt, br):6.2f}   "
              f"{min(paired):5.2f}-{max(paired):5.2f}")

if __name__ == "__main__":
    main()
