#!/usr/bin/env bash
# Monte Carlo transport benchmarks on slabs (see tests/bench/transport_bench_test.cpp): white-slab
# throughput on 2 threads next to a plain walk measured in the same run, and optionally the
# adding-doubling table at 10x the test suite's paths.
# Usage: tests/bench/transport_bench.sh [BUILD] [--long]
set -euo pipefail
build=${1:-build}
filter='TransportBench.DISABLED_WhiteSlabThroughput'
if [[ "${2:-}" == "--long" ]]; then filter="TransportBench.*"; fi
"$build/tests/transport_bench_test" --gtest_also_run_disabled_tests --gtest_filter="$filter"
