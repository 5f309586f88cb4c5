#!/usr/bin/env bash
# A full tray: COUNT Ducks at SIZE mm, direct mode, arranged by --arrange, on all cores. Prints
# the command's time and peak memory, the time per part and per G voxel of the tray's slices,
# and beside them the limits measured in the same run: deflating a constant slice of the tray's
# size (run deflater, one thread) and writing the output's bytes to the same disk.
# Usage: tests/bench/tray_bench.sh [BUILD] [COUNT] [SIZE_MM]
set -euo pipefail
build=${1:-build}
count=${2:-12}
size=${3:-100}
duck=$(realpath ../shared/data/meshes/duck/Duck.glb)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
cat > "$out/tray.json" <<JSON
{"format": "unscatter-tray/1", "arrange": true, "gap_mm": 5,
 "parts": [{"model": "$duck", "size_mm": $size, "mode": "direct", "count": $count}]}
JSON
/usr/bin/time -f "%e %M" -o "$out/time" "$build/bin/unscatter" print --job "$out/tray.json" \
  --out "$out/tray" > "$out/log" 2>&1
read -r seconds kb < "$out/time"
tray=$(grep -m1 -o '\[tray: halftone tray\] done in [0-9.]*' "$out/log" | awk '{print $6}')
read -r nx ny nz bytes < <(python3 - "$out/tray" <<'PY'
import json, os, sys
j = json.load(open(os.path.join(sys.argv[1], "job.json")))
d = os.path.join(sys.argv[1], "slices")
print(*j["voxels"], sum(os.path.getsize(os.path.join(d, n)) for n in os.listdir(d)))
PY
)
gvox=$(awk "BEGIN { print $nx * $ny * $nz / 1e9 }")
echo "$count Ducks at $size mm, arranged, direct: command $seconds s, peak ${kb} kB"
echo "tray slices: $nz of $nx x $ny voxels ($gvox G voxels), $bytes PNG bytes"
awk "BEGIN { printf \"halftone+write of the tray %.1f s: %.2f s per part, %.2f s per G voxel\n\", $tray, $tray / $count, $tray / $gvox }"
awk "BEGIN { printf \"command: %.2f s per part, %.2f s per G voxel\n\", $seconds / $count, $seconds / $gvox }"
# Limit 1: a constant (empty) slice of the tray's size, deflated by the run deflater.
UNSCATTER_BENCH_TRAY="${nx}x${ny}" "$build/tests/slice_png_bench_test" \
  --gtest_also_run_disabled_tests --gtest_filter='*EncodeSlices' 2>&1 |
  grep -m1 'empty tray slice, run' |
  awk -v nz="$nz" '{ printf "limit: constant slice of the tray, run deflate: %.1f ms per slice, %.1f s for %d slices on one thread\n", $5 / 8 * 1000, $5 / 8 * nz, nz }'
# Limit 2: writing the output's bytes to this disk (synced).
rm -rf "$out/tray"
dd if=/dev/zero of="$out/disk" bs=1M count=$(( bytes / 1048576 + 1 )) conv=fdatasync 2>&1 | tail -1 |
  awk '{ print "limit: disk write of the output bytes: " $0 }'
