#!/usr/bin/env bash
# The main job: install, build, generate a seeded forest and plan across it with the state
# lattice plugin, writing the picture. Prints where the picture is.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build} scripts/build.sh -DTSEASL_BUILD_TESTS=OFF -DTSEASL_BUILD_BENCHMARKS=OFF
out=${OUT_DIR:-out/quickstart}
mkdir -p "$out"
bin=${BUILD_DIR:-build}/bin
"$bin/tseasl" gen-forest --seed 7 --width 100 --height 100 --resolution 0.2 \
  --keep-clear 5,5,4 --keep-clear 92,90,4 --out "$out/forest.yaml"
"$bin/tseasl" plan --map "$out/forest.yaml" --start 5,5,0.0 --goal 92,90,0.0 \
  --search-space keasl --show-search --png "$out/plan.png"
echo "quickstart: the picture is $out/plan.png"
