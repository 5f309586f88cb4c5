#!/usr/bin/env bash
# Cost against size: the bench sphere (white, 0.3 mm colour shell) at 1, 2 and 4 cm, predicted
# at SPP paths per sample and channel with big steps, one after another on all cores; prints
# each run's surface samples, prediction seconds and peak memory, and the exponents of time and
# memory against the diameter (least squares on the logs; 2 = surface, 3 = volume).
# Usage: tests/bench/size_bench.sh [BUILD] [SPP]
set -euo pipefail
build=${1:-build}
spp=${2:-16}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for cm in 1 2 4; do
  UNSCATTER_BENCH_DIAMETER_CM=$cm UNSCATTER_BENCH_SPP=$spp UNSCATTER_BENCH_RUNS=fast \
    /usr/bin/time -f "peak_kb %M" -o "$out/time$cm" "$build/tests/sphere_predict_bench_test" \
    --gtest_also_run_disabled_tests --gtest_filter='*TwoCentimetreSphere' > "$out/log$cm" 2>&1
  grep -E "sphere" "$out/log$cm"
  cat "$out/time$cm"
done
python3 - "$out" <<'PY'
import math, re, sys
rows = []
for cm in (1, 2, 4):
    log = open(f"{sys.argv[1]}/log{cm}").read()
    m = re.search(r"\(big steps\): (\d+) surface samples, \d+ spp: ([0-9.]+) s", log)
    kb = int(open(f"{sys.argv[1]}/time{cm}").read().split()[1])
    rows.append((cm, int(m.group(1)), float(m.group(2)), kb / 1e6))
def slope(xs, ys):
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sum((a - mx) ** 2 for a in lx)
d = [r[0] for r in rows]
for cm, n, s, gb in rows:
    print(f"{cm} cm: {n} samples, {s:.1f} s, {gb:.2f} GB peak, {1e6 * s / n:.1f} us per sample")
print(f"exponents against diameter: samples {slope(d, [r[1] for r in rows]):.2f}, "
      f"time {slope(d, [r[2] for r in rows]):.2f}, peak memory {slope(d, [r[3] for r in rows]):.2f}")
PY
