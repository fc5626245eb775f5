#!/usr/bin/env python3
"""Compare rayscope with Embree 4 on the same rays, in one run.

Usage (from the repository root; the script makes its own virtual environment in .venv):
    cargo build --release && python3 bench/compare_embree.py MESH [--threads 1,2] [--runs 5] [--rounds 3] [--builds-only]

Embree is driven through the PyPI package `embreex` (Embree 4.4, build quality HIGH), whose
`run` loops over rays in Cython calling rtcIntersect1 (closest hit) or rtcOccluded1 (any hit,
`query="OCCLUDED"`) on one thread. For several threads the
script forks worker processes over a shared copy of the rays, each with its own scene (its
build is not timed). rayscope's figures come from `rayscope bench --json` on the very rays
written by `rayscope bench --write-workloads`; agreement is checked on `rayscope trace` output.
Traversal and build times alternate between Embree and rayscope round by round (`--rounds`,
`--build-rounds`), so that the machine's slow spells fall on both.
"""
import argparse
import json
import multiprocessing as mp
import os
import subprocess
import sys
import tempfile
import time
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
VENV = ROOT / ".venv"


def ensure_env():
    """Re-run inside .venv with numpy and embreex installed."""
    if Path(sys.prefix).resolve() == VENV.resolve():
        return
    py = VENV / "bin" / "python"
    if not py.exists():
        venv.create(VENV, with_pip=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", "numpy", "embreex==4.4.0.post1"], check=True)
    os.execv(str(py), [str(py), *sys.argv])


ensure_env()
import numpy as np  # noqa: E402
from embreex import rtcore_scene as rtcs  # noqa: E402
from embreex.mesh_construction import TriangleMesh  # noqa: E402

RAYS = {}  # workload -> (origins, directions), set before forking so workers share it
TRIS = None


def make_scene(tris):
    scene = rtcs.EmbreeScene()
    TriangleMesh(scene, tris)
    start = time.perf_counter()
    scene.run(np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32))  # commits the scene
    return scene, time.perf_counter() - start


def trace(scene, o, d):
    return scene.run(o, d, output=1)


def occluded(scene, o, d):
    """rtcOccluded1 per ray: 0 where occluded, -1 where not."""
    return scene.run(o, d, query="OCCLUDED")


QUERIES = {"closest": trace, "any": occluded}


def worker(args):
    name, lo, hi, query = args
    global WORKER_SCENE
    if "WORKER_SCENE" not in globals():
        WORKER_SCENE, _ = make_scene(TRIS)
    o, d = RAYS[name]
    start = time.perf_counter()
    QUERIES[query](WORKER_SCENE, o[lo:hi], d[lo:hi])
    return time.perf_counter() - start


def embree_build_ms(tris_path, threads, runs):
    """Median scene commit time with Embree limited to `threads` cores: a fresh interpreter
    pinned to that many CPUs, so that TBB sizes its pool from the affinity mask."""
    code = (
        "import os, sys, time, numpy as np\n"
        f"os.sched_setaffinity(0, set(sorted(os.sched_getaffinity(0))[:{threads}]))\n"
        "from embreex import rtcore_scene as rtcs\n"
        "from embreex.mesh_construction import TriangleMesh\n"
        f"tris = np.fromfile({str(tris_path)!r}, np.float32).reshape(-1, 3, 3)\n"
        "o, d = np.zeros((1, 3), np.float32), np.ones((1, 3), np.float32)\n"
        "ms = []\n"
        f"for _ in range({runs + 1}):\n"
        "    s = rtcs.EmbreeScene(); TriangleMesh(s, tris)\n"
        "    t = time.perf_counter(); s.run(o, d); ms.append((time.perf_counter() - t) * 1e3)\n"
        "print(sorted(ms[1:])[len(ms[1:]) // 2])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True).stdout
    return float(out.strip())


def rayscope_build_ms(exe, mesh, threads, layout, runs):
    """Median build time reported by `rayscope bench` (a token workload: only the build counts)."""
    out = subprocess.run([exe, "bench", mesh, "--json", "--threads", str(threads), "--runs", str(runs), "--layout", layout,
                          "--workload", "primary", "--size", "8"], check=True, capture_output=True, text=True).stdout
    return json.loads(out)["build_ms"]


def median(xs):
    return sorted(xs)[len(xs) // 2]


def embree_seconds(scene, pool, threads, name, runs, query="closest"):
    o, d = RAYS[name]
    n = len(o)
    if threads == 1:
        run = lambda: QUERIES[query](scene, o, d)
    else:
        chunks = [(name, k * n // threads, (k + 1) * n // threads, query) for k in range(threads)]
        pool.map(worker, chunks)  # warms every worker's scene
        run = lambda: pool.map(worker, chunks)
    run()
    samples = []
    for _ in range(runs):
        start = time.perf_counter()
        run()
        samples.append(time.perf_counter() - start)
    return median(samples)


def graze(tris, o, d, prim):
    """f64 Möller–Trumbore barycentrics: True near an edge or in the plane (ambiguous in f32)."""
    v0, v1, v2 = (tris[prim, k].astype(np.float64) for k in range(3))
    e1, e2 = v1 - v0, v2 - v0
    p = np.cross(d, e2)
    det = e1 @ p
    if abs(det) < 1e-12 * np.linalg.norm(e1) * np.linalg.norm(e2):
        return True
    s = o - v0
    u = (s @ p) / det
    v = (d @ np.cross(s, e1)) / det
    return abs(min(u, v, 1 - u - v)) < 1e-4


def cos_angle(tris, d, prim):
    """|cos| of the angle between direction `d` and the triangle's normal, in f64."""
    v0, v1, v2 = (tris[prim, k].astype(np.float64) for k in range(3))
    n = np.cross(v1 - v0, v2 - v0)
    return abs(d @ n) / (np.linalg.norm(d) * np.linalg.norm(n))


def agreement(tris, o, d, ours, theirs):
    """Counts of (agreeing, ties or grazes, real disagreements). A graze is a ray within f32
    rounding of a triangle's edge or plane (checked in f64), or one meeting the same triangle at
    so flat an angle that the tolerance, scaled by 1 / cos(angle), covers the t difference.

    Distances agree within 1e-5 relative plus 1e-6 of the mesh's diagonal: two f32 triangle
    tests differ by a few ulps of the coordinates, which is a large fraction of a tiny t (rays
    starting next to a triangle)."""
    np.seterr(invalid="ignore")  # inf - inf for rays both miss
    diag = float(np.linalg.norm(tris.reshape(-1, 3).max(0) - tris.reshape(-1, 3).min(0)))
    tol = lambda t: 1e-5 * np.abs(t) + 1e-6 * diag
    t_ours = ours[:, 0]
    p_ours = ours[:, 1].view(np.uint32)
    t_emb = np.where(theirs["geomID"] == -1, np.inf, theirs["tfar"])
    p_emb = np.where(theirs["geomID"] == -1, 0xFFFFFFFF, theirs["primID"].astype(np.int64)).astype(np.uint32)
    hit_o, hit_e = np.isfinite(t_ours), np.isfinite(t_emb)
    same = (hit_o == hit_e) & (~hit_o | ((p_ours == p_emb) & (np.abs(t_ours - t_emb) <= tol(t_emb))))
    tie = (~same) & hit_o & hit_e & (np.abs(t_ours - t_emb) <= tol(t_emb))
    rest = np.nonzero(~same & ~tie)[0]
    excused = 0
    for i in rest:
        oi, di = o[i].astype(np.float64), d[i].astype(np.float64)
        prims = [p for p in (p_ours[i], p_emb[i]) if p != 0xFFFFFFFF]
        if any(graze(tris, oi, di, p) for p in prims):
            excused += 1
        elif p_ours[i] == p_emb[i] and hit_o[i] and hit_e[i]:
            # Same triangle, met at a grazing angle: t's rounding grows as 1 / cos(angle).
            if abs(t_ours[i] - t_emb[i]) <= tol(t_emb[i]) / max(cos_angle(tris, di, p_ours[i]), 1e-6):
                excused += 1
    return int(same.sum()), int(tie.sum()) + excused, len(rest) - excused


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mesh")
    ap.add_argument("--rayscope", default=str(ROOT / "target/release/rayscope"))
    ap.add_argument("--threads", default=f"1,{os.cpu_count()}")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=3, help="alternating Embree/rayscope traversal rounds")
    ap.add_argument("--build-rounds", type=int, default=5, help="alternating Embree/rayscope build rounds")
    ap.add_argument("--builds-only", action="store_true", help="skip agreement and traversal; time the builds")
    ap.add_argument("--layouts", default="bvh2,bvh4", help="rayscope BVH layouts to time")
    ap.add_argument("--json", action="store_true", help="print the results as JSON too")
    args = ap.parse_args()
    threads = sorted({int(t) for t in args.threads.split(",")})
    exe = args.rayscope
    if not Path(exe).exists():
        sys.exit(f"{exe} not found: run `cargo build --release` first")

    global TRIS
    work = Path(tempfile.mkdtemp(prefix="rayscope-embree-"))
    subprocess.run([exe, "bench", args.mesh, "--write-workloads", str(work)], check=True)
    TRIS = np.fromfile(work / "triangles.f32", np.float32).reshape(-1, 3, 3)
    names = ["primary", "diffuse", "random"]
    for name in names:
        r = np.fromfile(work / f"{name}.rays", np.float32).reshape(-1, 6)
        RAYS[name] = (np.ascontiguousarray(r[:, :3]), np.ascontiguousarray(r[:, 3:]))

    scene, _ = make_scene(TRIS)
    pool = mp.get_context("fork").Pool(max(threads)) if max(threads) > 1 else None

    print(f"{Path(args.mesh).name}: {len(TRIS)} triangles; Embree 4 (embreex) vs rayscope bvh-sah, median of {args.runs} runs")
    results = {"mesh": Path(args.mesh).name, "triangles": len(TRIS), "rows": []}
    for name in [] if args.builds_only else names:
        o, d = RAYS[name]
        hits = work / f"{name}.hits"
        subprocess.run([exe, "trace", args.mesh, "--rays", str(work / f"{name}.rays"), "--out", str(hits)], check=True)
        ours = np.fromfile(hits, np.float32).reshape(-1, 4)
        same, ties, wrong = agreement(TRIS, o, d, ours, trace(scene, o, d))
        # Any hit: only whether something is hit can be compared (each may stop at any hit).
        any_hits = work / f"{name}.any.hits"
        subprocess.run([exe, "trace", args.mesh, "--rays", str(work / f"{name}.rays"), "--out", str(any_hits), "--any-hit"],
                       check=True)
        ours_any = np.isfinite(np.fromfile(any_hits, np.float32).reshape(-1, 4)[:, 0])
        any_differ = int((ours_any != (occluded(scene, o, d) != -1)).sum())
        print(f"  {name}: {len(o)} rays, agree {same}, ties/grazes {ties}, disagree {wrong}; "
              f"any hit: {any_differ} differ in hit or miss")
        results["rows"].append({"workload": name, "rays": len(o), "agree": same, "ties_or_grazes": ties, "disagree": wrong,
                                "any_hit_differ": any_differ})

    # Traversal alternates too: each round times Embree, then rayscope, so that the machine's
    # slow spells (single runs of Embree moved by 40% within minutes) fall on both; the ratio
    # is the median of the rounds' ratios, with their range.
    layouts = args.layouts.split(",")
    if not args.builds_only:
        print(f"  ratio = rayscope / Embree throughput, median over {args.rounds} alternating rounds (range)")
        print(f"  {'threads':>7} {'layout':<6} {'workload':<8} {'Embree':>8} {'rayscope':>9} {'ratio':>6} {'range':>10}"
              f"   any hit: {'Embree':>7} {'rayscope':>9} {'ratio':>6} {'range':>10}")
    for t in [] if args.builds_only else threads:
        samples = {}
        for _ in range(args.rounds):
            emb = {name: len(RAYS[name][0]) / embree_seconds(scene, pool, t, name, args.runs) / 1e6 for name in names}
            emb_any = {name: len(RAYS[name][0]) / embree_seconds(scene, pool, t, name, args.runs, "any") / 1e6
                       for name in names}
            for layout in layouts:
                bench = json.loads(subprocess.run([exe, "bench", args.mesh, "--json", "--threads", str(t), "--runs",
                                                   str(args.runs), "--layout", layout, "--workload", "all"],
                                                  check=True, capture_output=True, text=True).stdout)
                for name in names:
                    w = bench["workloads"][name]
                    samples.setdefault((layout, name), []).append(
                        (emb[name], w["mrays_per_s"], emb_any[name], w["any_hit_mrays_per_s"]))
        for layout in layouts:
            for name in names:
                rows = samples[(layout, name)]
                e, o, ea, oa = (median([r[k] for r in rows]) for k in range(4))
                ratios, any_ratios = [r[1] / r[0] for r in rows], [r[3] / r[2] for r in rows]
                span = lambda xs: f"{min(xs):.2f}-{max(xs):.2f}"
                print(f"  {t:>7} {layout:<6} {name:<8} {e:>8.2f} {o:>9.2f} {median(ratios):>6.2f} {span(ratios):>10}"
                      f"   {'':9}{ea:>7.2f} {oa:>9.2f} {median(any_ratios):>6.2f} {span(any_ratios):>10}")
                results["rows"].append({"threads": t, "layout": layout, "workload": name, "embree_mrays_per_s": e,
                                        "rayscope_mrays_per_s": o, "ratio": median(ratios),
                                        "ratio_min": min(ratios), "ratio_max": max(ratios),
                                        "embree_any_mrays_per_s": ea, "rayscope_any_mrays_per_s": oa,
                                        "any_ratio": median(any_ratios),
                                        "any_ratio_min": min(any_ratios), "any_ratio_max": max(any_ratios)})

    # Builds alternate between the two, round by round, so that a slow spell of the machine
    # (shared virtual CPUs drift by 15% and more) falls on both and not on one side's samples.
    print(f"  build ratio = Embree commit / rayscope build, median over {args.build_rounds} alternating rounds "
          f"(each the median of {args.runs} builds); > 1: rayscope faster")
    print(f"  {'threads':>7} {'layout':<6} {'Embree ms':>10} {'rayscope ms':>12} {'ratio':>6} {'ratio range':>12}")
    for t in threads:
        for layout in layouts:
            rounds = []
            for _ in range(args.build_rounds):
                e = embree_build_ms(work / "triangles.f32", t, args.runs)
                r = rayscope_build_ms(exe, args.mesh, t, layout, args.runs)
                rounds.append((e, r, e / r))
            e, r, ratio = (median([x[k] for x in rounds]) for k in range(3))
            lo, hi = min(x[2] for x in rounds), max(x[2] for x in rounds)
            print(f"  {t:>7} {layout:<6} {e:>10.2f} {r:>12.2f} {ratio:>6.2f} {f'{lo:.2f}-{hi:.2f}':>12}")
            results["rows"].append({"threads": t, "layout": layout, "embree_build_ms": e, "rayscope_build_ms": r,
                                    "build_ratio": ratio, "build_ratio_min": lo, "build_ratio_max": hi})
    if args.json:
        print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
