#!/usr/bin/env bash
# The fast walk against the walk before it (`unscatter predict --walk fast|baseline`) on the
# Duck: the same print predicted by both in one run at SPP paths per sample and channel (same
# seed, 2 threads), each prediction's seconds, the ratio, and the all-sample means per channel
# with their combined standard error. Usage: tests/bench/walk_bench.sh [BUILD] [SPP] [SIZE_MM]
set -euo pipefail
build=${1:-build}
spp=${2:-256}
size=${3:-30}
duck=../shared/data/meshes/duck/Duck.glb
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for walk in fast baseline; do
  /usr/bin/time -f "%e %M" -o "$out/$walk.time" "$build/bin/unscatter" predict "$duck" \
    --size-mm "$size" --profile j750 --spp "$spp" --seed 1 --threads 2 --walk "$walk" --quiet \
    --out "$out/$walk"
done
python3 - "$out" "$size" "$spp" <<'PY'
import json, math, sys
out, size, spp = sys.argv[1:4]
runs = {}
for walk in ("fast", "baseline"):
    p = json.load(open(f"{out}/{walk}/report.json"))["prediction"]
    wall, kb = open(f"{out}/{walk}.time").read().split()
    sums, var, n = [0.0] * 3, [0.0] * 3, 0
    for line in open(f"{out}/{walk}/prediction.tsv"):
        if line.startswith(("#", "sample")):
            continue
        f = line.split("\t")
        n += 1
        for c in range(3):
            sums[c] += float(f[10 + c])
            var[c] += float(f[13 + c]) ** 2
    runs[walk] = ([s / n for s in sums], [v / (n * n) for v in var], p, float(wall), int(kb))
    print(f"duck {size} mm, {spp} spp, {walk} walk: {p['samples']} samples, prediction "
          f"{p['seconds']:.1f} s, command {wall} s, peak {int(kb) / 1024:.0f} MB, "
          f"{(p['counters']['real_collisions'] + p['counters']['null_collisions']) / p['counters']['paths']:.1f} walked collisions/path")
(mf, vf, pf, _, _), (mb, vb, pb, _, _) = runs["fast"], runs["baseline"]
print(f"fast: {pb['seconds'] / pf['seconds']:.2f}x the baseline's speed; all-sample means " +
      " ".join(f"{mf[c]:.5f} vs {mb[c]:.5f} ({(mf[c] - mb[c]) / math.sqrt(vf[c] + vb[c]):+.2f} se)"
               for c in range(3)))
PY
