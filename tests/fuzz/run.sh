#!/usr/bin/env bash
# Builds the fuzz targets (clang, libFuzzer, AddressSanitizer + UndefinedBehaviorSanitizer) and
# runs each for SECONDS, starting from the committed seed corpus (tests/fuzz/corpus/TARGET).
#
#   tests/fuzz/run.sh SECONDS [TARGET ...]      e.g. tests/fuzz/run.sh 600, tests/fuzz/run.sh 20 ply
#
# The corpus a run grows and any crashing input are kept in $FUZZ_BUILD (default build-fuzz):
# corpus/TARGET/ and artifacts/TARGET/. Prints one line per target: executions, coverage
# (edges, features), corpus size, and the verdict; exits non-zero if any target found a crash,
# a leak, a timeout (10 s an input) or an allocation over 2 GiB.
#
# The mutations follow FUZZ_SEED (default 1): a short run from a fresh $FUZZ_BUILD (as in CI)
# tries much the same inputs on every machine, fewer on a slower one (coverage feedback still
# differs a little from run to run). Search for
# new findings with other seeds and longer runs: FUZZ_SEED=$RANDOM tests/fuzz/run.sh 600.
set -euo pipefail
cd "$(dirname "$0")/../.."

seconds=${1:?usage: tests/fuzz/run.sh SECONDS [TARGET ...]}
shift
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  targets=(obj gltf ply 3mf vrml texture profile_json chart_json measured_patches)
fi
build=${FUZZ_BUILD:-build-fuzz}
jobs=${JOBS:-$(nproc)}
seed=${FUZZ_SEED:-1}

mkdir -p "$build"
cmake -S . -B "$build" -DUNSCATTER_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ > "$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j"$jobs" --target fuzz_targets > "$build/build.log" 2>&1 ||
  { tail -50 "$build/build.log"; exit 1; }

# Leaks are findings; UBSan stops at the first report, with a stack.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# Third-party leaks the project cannot free, each explained in the file.
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp}

failed=0
printf '%-13s %10s %8s %8s %7s  %s\n' target executions edges features corpus result
for t in "${targets[@]}"; do
  seeds=tests/fuzz/corpus/$t
  corpus=$build/corpus/$t
  artifacts=$build/artifacts/$t
  mkdir -p "$corpus" "$artifacts"
  log=$build/fuzz_$t.log
  status=0
  extra=()
  # lib3mf 1.8.1 leaks on every read (lsan.supp): checking after each input would symbolize
  # that leak every time (50 executions a second instead of hundreds). Leaks are then
  # checked once, when the run ends, with the same suppressions.
  if [ "$t" = 3mf ]; then extra+=(-detect_leaks=0); fi
  "$build/tests/fuzz/fuzz_$t" "${extra[@]}" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -malloc_limit_mb=2048 -max_len=65536 -print_final_stats=1 -seed="$seed" \
    -artifact_prefix="$artifacts/" "$corpus" "$seeds" > "$log" 2>&1 || status=$?
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1 || true)
  edges=$(echo "$last" | grep -o 'cov: [0-9]*' | grep -o '[0-9]*' || echo 0)
  features=$(echo "$last" | grep -o 'ft: [0-9]*' | grep -o '[0-9]*' || echo 0)
  files=$(find "$corpus" -type f | wc -l)
  if [ "$status" -eq 0 ]; then
    result=ok
  else
    result="FAILED (exit $status; $log, inputs in $artifacts/)"
    failed=1
  fi
  printf '%-13s %10s %8s %8s %7s  %s\n' "$t" "${execs:-0}" "${edges:-0}" "${features:-0}" "$files" "$result"
  if [ "$status" -ne 0 ]; then
    grep -E 'ERROR|SUMMARY|fuzz:|runtime error' "$log" | head -5 | sed 's/^/    /'
  fi
done
exit $failed
