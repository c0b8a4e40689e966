#!/usr/bin/env bash
# Builds the libFuzzer harnesses (fuzz/, Clang, ASan + UBSan) into ${FUZZ_BUILD_DIR:-build-fuzz}
# and runs each on a copy of its seed corpus in fuzz/corpus/<name> for FUZZ_SECONDS (default 30).
# Fails on the first crash, leak, UB report or timeout, leaving the reproducer in the run's
# directory (printed). Prints each harness's executions and coverage.
#   scripts/fuzz.sh                  # every harness, 30 s each
#   FUZZ_SECONDS=600 scripts/fuzz.sh config
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${FUZZ_BUILD_DIR:-build-fuzz}
seconds=${FUZZ_SECONDS:-30}
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(client_message map_reader config)
CC=clang CXX=clang++ cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTSEASL_FUZZ=ON \
  -DTSEASL_BUILD_TESTS=OFF -DTSEASL_BUILD_BENCHMARKS=OFF -DTSEASL_BUILD_ROS_ADAPTER=OFF >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=("tseasl_fuzz_$h"); done
cmake --build "$build_dir" --parallel "$(nproc)" --target "${targets[@]}"
run_root=$(mktemp -d "${TMPDIR:-/tmp}/tseasl-fuzz.XXXXXX")
status=0
for h in "${harnesses[@]}"; do
  dir="$run_root/$h"
  mkdir -p "$dir/corpus"
  cp fuzz/corpus/"$h"/* "$dir/corpus/"
  echo "== $h: ${seconds} s on $(ls "$dir/corpus" | wc -l) seeds"
  # -timeout: an input that takes over 10 s is a finding too (a client could send it).
  # TMPDIR: whatever a harness writes goes into the run folder, removed when it passes.
  mkdir -p "$dir/tmp"
  if ! (cd "$dir" && TMPDIR="$dir/tmp" ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
        "$OLDPWD/$build_dir/bin/tseasl_fuzz_$h" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=3072 \
        -max_len=65536 -print_final_stats=1 corpus >"$dir/log.txt" 2>&1); then
    echo "FAILED: $h (log and reproducer in $dir)"
    tail -40 "$dir/log.txt"
    status=1
    continue
  fi
  grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb)|DONE" "$dir/log.txt" | tr '\n' ' '
  echo
done
[ $status -eq 0 ] && rm -rf "$run_root"
exit $status
