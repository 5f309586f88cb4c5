#!/usr/bin/env bash
# Direct-mode print of the Duck at 30 mm with 1 and 2 threads: wall time, peak memory, and the
# 2-thread speed-up measured in the same run. Usage: tests/bench/direct_print_bench.sh [BUILD]
set -euo pipefail
build=${1:-build}
duck=../shared/data/meshes/duck/Duck.glb
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
run() {
  /usr/bin/time -f "%e %M" -o "$out/time" "$build/bin/unscatter" print "$duck" --mode direct --size-mm "$2" \
    --profile j750 --out "$out/job" --force --quiet --threads "$1"
  read -r seconds kb < "$out/time"
  echo "$seconds $kb"
}
read -r t1 m1 < <(run 1 30)
read -r t2 m2 < <(run 2 30)
echo "duck 30 mm direct: 1 thread ${t1} s (${m1} kB), 2 threads ${t2} s (${m2} kB), speed-up $(awk "BEGIN { printf \"%.2f\", $t1 / $t2 }")"
