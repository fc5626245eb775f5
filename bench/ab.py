#!/usr/bin/env python3
"""Paired A/B timing of two builds of the core's `trace_files` example on the same rays.

Usage (from the repository root):
    rayscope bench MESH --write-workloads DIR
    cargo build --release -p rayscope-core --features bench --example trace_files
    cp target/release/examples/trace_files /tmp/a      # then change the code, rebuild, and
    cp target/release/examples/trace_files /tmp/b
    python3 bench/ab.py DIR /tmp/a /tmp/b [--rounds 6] [--sets primary,diffuse,random]

A binary may carry environment settings after a bar (`"/tmp/b|RAYON_NUM_THREADS=2"`). Both run
pinned to core 0, with one rayon thread unless the settings give another count. The two run back to
back for each ray set and query, in alternating order round by round, so that the slow spells
of a shared machine fall on both; this prints each side's median and best Mrays/s and the
ratios B / A. On the 2-vCPU machines here single runs move by 10-20%, so trust a ratio only
when several rounds agree.
"""
import argparse
import os
import re
import statistics
import subprocess

# Timed passes per run: enough for about a second of tracing per run on the dragon.
RUNS = {"primary": "7", "diffuse": "20", "random": "5"}


def trace(spec, workdir, ray_set, any_hit):
    path, _, settings = spec.partition("|")
    env = {**os.environ, "RAYON_NUM_THREADS": "1", **dict(kv.split("=", 1) for kv in settings.split(",") if kv)}
    cmd = ["taskset", "-c", "0", path, workdir, ray_set, "1", RUNS.get(ray_set, "5")] + (["any"] if any_hit else [])
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stderr
    return float(re.search(r"([\d.]+) Mrays/s", out).group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("workdir")
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--rounds", type=int, default=6)
    ap.add_argument("--sets", default="primary,diffuse,random")
    args = ap.parse_args()
    cases = [(s, q) for s in args.sets.split(",") for q in (False, True)]
    results = {}
    for r in range(args.rounds):
        for ray_set, any_hit in cases:
            for side in (0, 1) if r % 2 == 0 else (1, 0):
                spec = (args.a, args.b)[side]
                results.setdefault((ray_set, any_hit), ([], []))[side].append(
                    trace(spec, args.workdir, ray_set, any_hit))
    print(f"{'':20} {'A median':>9} {'B median':>9} {'ratio':>6} {'A best':>8} {'B best':>8} {'ratio':>6}")
    for (ray_set, any_hit), runs in results.items():
        a, b = runs
        name = f"{ray_set} {'any' if any_hit else 'closest'}"
        ma, mb = statistics.median(a), statistics.median(b)
        print(f"{name:20} {ma:9.2f} {mb:9.2f} {mb / ma:6.3f} {max(a):8.2f} {max(b):8.2f} {max(b) / max(a):6.3f}")


if __name__ == "__main__":
    main()
