#!/usr/bin/env bash
# Export speed: a direct-mode print of the Duck with today's export and with --reference-export
# (every voxel sampled, whole-slice diffusion, level-6 PNGs) in the same run, the halftone
# stage's time, the whole command's time and peak memory, and whether the slices' pixels agree.
# Usage: tests/bench/export_bench.sh [BUILD] [SIZE_MM]
set -euo pipefail
build=${1:-build}
size=${2:-100}
duck=../shared/data/meshes/duck/Duck.glb
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run() {
  /usr/bin/time -f "%e %M" -o "$out/time" "$build/bin/unscatter" print "$duck" --mode direct \
    --size-mm "$size" --profile j750 --out "$out/$1" --force $2 > "$out/$1.log" 2>&1
  local halftone
  halftone=$(grep -m1 -o '\[halftone\] done in [0-9.]*' "$out/$1.log" | awk '{print $4}')
  read -r seconds kb < "$out/time"
  echo "$halftone $seconds $kb"
}
read -r h_ref t_ref m_ref < <(run reference --reference-export)
read -r h_new t_new m_new < <(run fast "")
echo "duck ${size} mm direct, reference export: halftone+write ${h_ref} s, command ${t_ref} s, ${m_ref} kB"
echo "duck ${size} mm direct, fast export:      halftone+write ${h_new} s, command ${t_new} s, ${m_new} kB"
awk "BEGIN { printf \"halftone+write %.2fx faster, command %.2fx\\n\", $h_ref / $h_new, $t_ref / $t_new }"
# The pixels: decode every slice of both runs and compare (the PNG bytes differ by design).
python3 - "$out/reference/slices" "$out/fast/slices" <<'PY'
import os, struct, sys, zlib
def pixels(path):
    data, pos, idat = open(path, "rb").read(), 8, b""
    while pos < len(data):
        n, kind = struct.unpack(">I", data[pos:pos + 4])[0], data[pos + 4:pos + 8]
        if kind == b"IDAT": idat += data[pos + 8:pos + 8 + n]
        pos += 12 + n
    return zlib.decompress(idat)  # both use filter type 0 on every row
a, b = sys.argv[1:3]
names = sorted(os.listdir(a))
assert names == sorted(os.listdir(b)), "different slice files"
diff = [n for n in names if pixels(os.path.join(a, n)) != pixels(os.path.join(b, n))]
size = lambda d: sum(os.path.getsize(os.path.join(d, n)) for n in names)
print(f"{len(names)} slices, {len(diff)} with different pixels; PNG bytes {size(a)} (reference) {size(b)} (fast)")
sys.exit(1 if diff else 0)
PY
