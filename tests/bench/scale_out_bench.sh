#!/usr/bin/env bash
# Scale-out on one machine: the 2 cm sphere chart predicted at SPP paths per sample and channel
# by one process with 2 threads, then by `mpirun -n 2` with 1 thread per rank, then by one rank
# with 1 thread (the per-sample cost of the model). Prints each run's wall time, prediction
# seconds and each rank's busy seconds, checks that the predictions are the same bytes, and
# fits the model of the time on N machines in BENCHMARKS.md ("Scale-out with MPI").
# Usage: tests/bench/scale_out_bench.sh [BUILD] [SPP]
set -euo pipefail
build=${1:-build}
spp=${2:-32}
bin=$(realpath "$build/bin/unscatter")
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
mpirun="mpirun --allow-run-as-root --oversubscribe"
"$bin" chart sphere --out "$out/sphere.glb" > /dev/null
run() {  # name, wrapper, threads
  local start end
  start=$(date +%s.%N)
  $2 "$bin" predict "$out/sphere.glb" --spp "$spp" --seed 1 --threads "$3" --quiet \
    --out "$out/$1"
  end=$(date +%s.%N)
  python3 - "$out/$1/report.json" "$1" "$start" "$end" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))["prediction"]
wall = float(sys.argv[4]) - float(sys.argv[3])
busy = p["rank_busy_seconds"]
print(f"{sys.argv[2]}: wall {wall:.1f} s, prediction {p['seconds']:.1f} s, "
      f"busy per rank {', '.join(f'{b:.1f}' for b in busy)} s, {p['samples']} samples")
print(f"RESULT {sys.argv[2]} {wall:.3f} {p['seconds']:.3f} {' '.join(map(str, busy))}")
PY
}
run threads2 "" 2 | tee "$out/a"
run mpi2 "$mpirun -n 2" 1 | tee "$out/b"
run mpi1 "$mpirun -n 1" 1 | tee "$out/c"
cmp "$out/threads2/prediction.tsv" "$out/mpi2/prediction.tsv" &&
  cmp "$out/threads2/prediction.tsv" "$out/mpi1/prediction.tsv" &&
  echo "predictions: the same bytes in all three runs"
python3 - "$out" <<'PY'
import sys
r = {}
for f in "abc":
    for line in open(f"{sys.argv[1]}/{f}"):
        if line.startswith("RESULT"):
            w = line.split()
            r[w[1]] = (float(w[2]), float(w[3]), [float(x) for x in w[4:]])
t2, m2, m1 = r["threads2"], r["mpi2"], r["mpi1"]
print(f"mpirun -n 2 x 1 thread / 1 process x 2 threads: wall {m2[0] / t2[0]:.3f}, "
      f"prediction {m2[1] / t2[1]:.3f}")
busy = m2[2]
print(f"rank busy: {busy[0]:.1f} and {busy[1]:.1f} s, imbalance {(max(busy) - min(busy)) / max(busy) * 100:.1f} %")
setup = m1[0] - m1[1]            # reading, grids, boundary: every rank does it all
work = m1[2][0]                  # one core's walking
exchange = m2[1] - max(busy)     # the sums after the walk (and waiting for the other rank)
print(f"one rank, one thread: setup {setup:.1f} s, walking {work:.1f} s; "
      f"two ranks: exchange {exchange:.2f} s")
for n in (1, 2, 4, 8, 16, 32, 64):
    t = setup + work / n + exchange
    print(f"model, N single-core ranks: N={n:3d}: {t:7.1f} s, speed-up {(setup + work) / t:5.2f}")
PY
