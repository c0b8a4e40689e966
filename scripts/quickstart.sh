#!/usr/bin/env bash
# The main job: install, build, start the planning server with deploy/config/default.yaml, and
# drive a simulated Warthog through a generated forest over gRPC (it sees 20 m around it and
# replans every simulated second). One line per cycle, a summary, and a picture per cycle.
#   OUT_DIR=out/quickstart SEED=3 scripts/quickstart.sh
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
build=${BUILD_DIR:-build}
BUILD_DIR=$build scripts/build.sh -DTSEASL_BUILD_TESTS=OFF -DTSEASL_BUILD_BENCHMARKS=OFF
out=${OUT_DIR:-out/quickstart}
rm -rf "$out"
mkdir -p "$out/cycles"
bin=$build/bin

"$bin/tseasl-server" --config deploy/config/default.yaml --listen 127.0.0.1:0 --metrics-listen off \
  --port-file "$out/server.port" > "$out/server.log" 2>&1 &
server=$!
trap 'kill -TERM $server 2>/dev/null || true; wait $server 2>/dev/null || true' EXIT
for _ in $(seq 300); do [ -s "$out/server.port" ] && break; sleep 0.1; done
[ -s "$out/server.port" ] || { cat "$out/server.log"; echo "quickstart: the server did not start"; exit 1; }
port=$(cat "$out/server.port")
echo "quickstart: tseasl-server (deploy/config/default.yaml) serving on 127.0.0.1:$port"

status=0
"$bin/tseasl-sim" --server "127.0.0.1:$port" --profile default --seed "${SEED:-3}" --size 100 \
  --tree-cover 0.05 --render "$out/cycles" --csv "$out/cycles.csv" || status=$?
echo "quickstart: per-cycle pictures in $out/cycles/, records in $out/cycles.csv, server log in $out/server.log"
exit $status
