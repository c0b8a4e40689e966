#!/usr/bin/env bash
# Installs, builds and runs every test (ctest), then every fuzz harness for FUZZ_SECONDS (30) each
# (scripts/fuzz.sh, Clang with ASan + UBSan, in build-fuzz). BUILD_DIR and cmake arguments as in
# build.sh; TSEASL_SANITIZE=ON builds the tests with ASan + UBSan into build-asan.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
args=(-DTSEASL_BUILD_TESTS=ON "$@")
build_dir=${BUILD_DIR:-build}
if [ "${TSEASL_SANITIZE:-OFF}" = "ON" ]; then
  build_dir=${BUILD_DIR:-build-asan}
  args+=(-DTSEASL_SANITIZE=ON -DTSEASL_BUILD_BENCHMARKS=OFF)
fi
BUILD_DIR=$build_dir scripts/build.sh "${args[@]}"
(cd "$build_dir" && ctest --output-on-failure --parallel "$(nproc)" --timeout 900)
# Then every fuzz harness for a bounded time (FUZZ_SECONDS each, 30 by default; 0 skips them).
if [ "${FUZZ_SECONDS:-30}" != "0" ]; then
  scripts/fuzz.sh
fi
