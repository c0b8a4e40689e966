#!/usr/bin/env bash
# Builds (Release with debug info) and runs the benchmark suites, writing JSON results to
# bench/results/<suite>.json. Extra arguments go to every benchmark binary (for example
# --benchmark_filter=QuerySet).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build} scripts/build.sh -DTSEASL_BUILD_BENCHMARKS=ON
mkdir -p bench/results
for suite in lattice keasl skid_steer terrain arbitration server abuse fleet; do
  bin=${BUILD_DIR:-build}/bin/tseasl_${suite}_bench
  echo "== $suite"
  "$bin" --benchmark_out="bench/results/${suite}.json" --benchmark_out_format=json "$@"
done
