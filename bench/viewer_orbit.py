#!/usr/bin/env python3
"""The viewer's interactivity, measured through its real window: `rayscope view MESH
--bench-orbit SECONDS` for each scene given (bundled models, built-in troublesome scenes, files),
printed as one Markdown table (the README's) and the raw JSON lines.

    python3 bench/viewer_orbit.py                       # bunny, dragon_48k and the built-in scenes
    python3 bench/viewer_orbit.py path/to/dragon_202k.ply --seconds 10 --runs 3

It needs a display: under Xvfb, `xvfb-run -s "-screen 0 1920x1080x24" python3 ...` or start
one and set DISPLAY. With --runs N each scene runs N times and the median run (by updates/s)
is shown.
"""

import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT = [
    "bunny",
    os.path.join(ROOT, "assets", "models", "dragon_48k.ply"),
    "teapot",
    "all centroids equal",
    "all boxes equal",
    "dense cluster",
    "cornell box",
]


def run(binary, scene, seconds, size):
    cmd = [binary, "view", scene, "--bench-orbit", str(seconds), "--size", size]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=seconds + 300)
    if out.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{out.stderr}")
    return json.loads(out.stdout)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenes", nargs="*", help="scenes (default: bunny, dragon_48k, teapot, built-in scenes)")
    p.add_argument("--seconds", type=float, default=10.0)
    p.add_argument("--size", default="1280x720")
    p.add_argument("--runs", type=int, default=1)
    p.add_argument("--binary", default=os.path.join(ROOT, "target", "release", "rayscope"))
    a = p.parse_args()
    if not os.environ.get("DISPLAY"):
        sys.exit("no DISPLAY: run under X11 or Xvfb (see --help)")
    rows = []
    for scene in a.scenes or DEFAULT:
        runs = sorted((run(a.binary, scene, a.seconds, a.size) for _ in range(a.runs)), key=lambda r: r["updates_per_s"])
        r = runs[len(runs) // 2]
        print(json.dumps(r), file=sys.stderr)
        rows.append((os.path.basename(scene), r, [x["still_frame_ms"] for x in runs]))
    print(f"| scene | triangles | updates/s | frame ms p50 / p95 | UI thread longest, ms | preview trace ms | still frame ms{' (runs)' if a.runs > 1 else ''} |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for name, r, stills in rows:
        still = " / ".join(f"{s:.0f}" for s in stills) if a.runs > 1 else f"{r['still_frame_ms']:.0f}"
        print(
            f"| {name} | {r['triangles']} | {r['updates_per_s']:.1f} | {r['frame_ms_p50']:.1f} / {r['frame_ms_p95']:.1f} "
            f"| {r['ui_blocked_ms_max']:.1f} | {r['trace_ms_p50']:.1f} | {still} |"
        )
    first = rows[0][1]
    print(f"\n(tracer: {first['tracer']}, window painted by {first['renderer']}, {first['threads']} threads, "
          f"full-resolution image {first['image'][0]}x{first['image'][1]})")


if __name__ == "__main__":
    main()
