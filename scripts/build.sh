#!/usr/bin/env bash
# Configures and builds tseasl into ${BUILD_DIR:-build} (Release with debug info, Ninja).
# Extra arguments go to cmake's configure step, e.g. -DTSEASL_SANITIZE=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${BUILD_DIR:-build}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-RelWithDebInfo}" "$@"
cmake --build "$build_dir" --parallel "$(nproc)"
