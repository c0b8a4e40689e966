#!/usr/bin/env bash
# The SDK outside the tree: install the build, build examples/straight_line_plugin against the
# installed package with find_package(tseasl), and have the installed server load and serve it
# (planned through the installed CLI). Usage: out_of_tree_plugin.sh <build dir> <source dir>
set -euo pipefail
build=$1
src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/tseasl-sdk.XXXXXX")
server_pid=
cleanup() {
  if [ -n "$server_pid" ]; then kill -KILL "$server_pid" 2>/dev/null || true; fi
  rm -rf "$work"
}
trap cleanup EXIT

cmake --install "$build" --prefix "$work/prefix" > "$work/install.log"
cmake -S "$src/examples/straight_line_plugin" -B "$work/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" > "$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/example" > "$work/build.log" || { cat "$work/build.log"; exit 1; }
test -f "$work/example/plugins/tseasl_straight_line.so"

cat > "$work/config.yaml" <<YAML
plugin_dirs: ["$work/example/plugins"]
robots: {warthog: {}}
search_spaces: {straight: {plugin: straight_line}}
arbiters: {baseline: {plugin: passthrough}}
profiles: {default: {search_space: straight, arbiter: baseline, robot: warthog}}
YAML
"$work/prefix/bin/tseasl-server" --check-config "$work/config.yaml"
"$work/prefix/bin/tseasl-server" --config "$work/config.yaml" --listen 127.0.0.1:0 --metrics-listen off \
  --port-file "$work/port" > "$work/server.log" 2>&1 &
server_pid=$!
for _ in $(seq 200); do [ -s "$work/port" ] && break; sleep 0.05; done
port=$(cat "$work/port")

"$work/prefix/bin/tseasl" gen-forest --out "$work/open.yaml" --width 30 --height 20 --tree-cover 0 \
  --brush-max-cost 0 > /dev/null
"$work/prefix/bin/tseasl" profiles --server "127.0.0.1:$port" | grep -q "straight (search_space, plugin straight_line)"
out=$("$work/prefix/bin/tseasl" plan --server "127.0.0.1:$port" --map "$work/open.yaml" --start 3,10,0 \
  --goal 27,10,0 --json)
echo "$out"
echo "$out" | grep -q '"status":"ok"'
echo "$out" | grep -q '"plugin":"straight_line"'
echo "$out" | grep -q '"collision_free":true'

kill -TERM "$server_pid"
wait "$server_pid"
server_pid=
echo "out-of-tree plugin served by the installed server"
