#!/bin/bash
# One full-volume optimizer iteration on the 16 x 16 x 32 test bed (paper §3.1: 10 s there, on
# a cluster node): the one-sided 10 mm case, the two-sided 2.5 mm one (512 sensors, the
# largest solve) and the two-sided 0.5 mm one in CIE76, ITERATIONS iterations each at the study's
# default 1024 paths. Prints every iteration with its split into evaluation (paths and
# Jacobian) and solve (free columns, Gram matrix, Cholesky, step).
#   tests/bench/volume_optimizer_bench.sh BUILD [ITERATIONS]
set -euo pipefail
build=${1:-build}
iterations=${2:-5}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
nproc
"$build/bin/unscatter" volume-study --out "$out/study" --quiet \
  --cases one-sided-10mm,two-sided-2.5mm-rgb,two-sided-0.5mm-lab \
  --iterations "$iterations" --heuristic-iterations 0 2>&1
