#!/usr/bin/env bash
# One prepared run on a machine with a real GPU (the `device` tool of some sessions): Mrays/s of
# the GPU kernels for primary and diffuse rays at 1920x1080 on the Stanford dragon (202,520
# triangles, copied into .devbin; else the bundled 48k dragon) and on a procedural sphere of
# about a million triangles, every BVH device layout (bvh2, bvh2x, cwbvh) and the other structures,
# with the CPU path of the same binary as the baseline in the same run. Results (JSON) go to
# $OUT (or bench/out).
#
# Prepare here (this machine), once per session:
#   cargo build --release -p rayscope
#   mkdir -p .devbin && cp target/release/rayscope .devbin/ && echo /.devbin/ >> .git/info/exclude
#   cp ../shared/models/dragon_202k.ply .devbin/   (not bundled: 7 MB)
#   (and the Vulkan loader debs in .gl, as the device README describes)
# Run there with carry [".devbin", ".gl"]:
#   bash bench/gpu_device.sh
set -uo pipefail
out="${OUT:-bench/out}"
mkdir -p "$out"
if ls .gl/*.deb >/dev/null 2>&1; then
    for f in .gl/*.deb; do dpkg -x "$f" /; done
    ldconfig
fi
if [ -f /usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json ]; then
    export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
fi
bin=.devbin/rayscope
[ -x "$bin" ] || bin=target/release/rayscope
nvidia-smi -L 2>&1 | tee "$out/gpu.txt"
dragon=.devbin/dragon_202k.ply
[ -f "$dragon" ] || dragon=assets/models/dragon_48k.ply
for mesh in "$dragon" sphere:1000000; do
    tag=$(basename "$mesh" .ply | tr ':' '-')
    for accel in bvh-sah/bvh2 bvh-sah/bvh2x bvh-sah/cwbvh grid kd-sah octree; do
        layout=${accel#*/}
        [ "$layout" = "$accel" ] && layout=bvh2
        name=$(echo "$accel" | tr '/' '-')
        for w in primary diffuse; do
            timeout 120 "$bin" bench "$mesh" --accel "${accel%/*}" --gpu --gpu-layout "$layout" -v --workload "$w" \
                --size 1920x1080 --runs 5 --json > "$out/gpu-$tag-$name-$w.json" 2>> "$out/log.txt" \
                || echo "failed: $mesh $accel $w" >> "$out/log.txt"
        done
    done
    timeout 120 "$bin" bench "$mesh" --accel bvh-sah --workload primary --size 1920x1080 --runs 3 --json \
        > "$out/cpu-$tag-bvh-sah.json" 2>> "$out/log.txt"
done
# Fewer, larger files come back more reliably: fold the JSON into one.
python3 - "$out" <<'PY'
import glob, json, os, sys
d = sys.argv[1]
rows = {os.path.basename(f): json.load(open(f)) for f in sorted(glob.glob(os.path.join(d, "*-*.json"))) if os.path.getsize(f)}
json.dump(rows, open(os.path.join(d, "all.json"), "w"), indent=1)
for name, r in rows.items():
    for w, v in r.get("workloads", {}).items():
        print(f"{name:45} {w:15} {v.get('mrays_per_s', 0):10.1f} Mrays/s  ({r['device'][:40]}, {r.get('timing')})")
PY
