#!/usr/bin/env bash
# Checks the deploy files as far as this machine allows (run by ctest as DeployFiles):
#   deploy/nginx      `nginx -t` on the site config inside a minimal nginx.conf
#   deploy/systemd    `systemd-analyze verify` (any complaint fails) and its offline security score
#   deploy/kubernetes an offline schema check (kubectl validates only against a cluster), and the
#                     ConfigMap the README creates, through `tseasl-server --check-config`
#   deploy/container  every COPY source exists and every runtime package is in Debian's archive
# Usage: scripts/check-deploy.sh BUILD_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
build=$(realpath "${1:-build}")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "check-deploy: $*" >&2; exit 1; }

echo "== nginx"
mkdir -p "$tmp/nginx"
cat >"$tmp/nginx/nginx.conf" <<CONF
pid $tmp/nginx/nginx.pid;
error_log $tmp/nginx/error.log;
events {}
http {
  client_body_temp_path $tmp/nginx; proxy_temp_path $tmp/nginx; fastcgi_temp_path $tmp/nginx;
  uwsgi_temp_path $tmp/nginx; scgi_temp_path $tmp/nginx;
  include $PWD/deploy/nginx/tseasl.conf;
}
CONF
nginx -t -q -p "$tmp/nginx" -c "$tmp/nginx/nginx.conf" || fail "deploy/nginx/tseasl.conf does not pass nginx -t"

echo "== systemd"
unit="$tmp/tseasl-server@50051.service"
# The unit as installed, but with this build's binary (verify checks that ExecStart exists).
sed "s|/usr/local/bin/tseasl-server|$build/bin/tseasl-server|" deploy/systemd/tseasl-server@.service >"$unit"
out=$(systemd-analyze verify --man=no "$unit" 2>&1) || fail "systemd-analyze verify: $out"
[ -z "$out" ] || fail "systemd-analyze verify complains: $out"
score=$(systemd-analyze security --offline=true "$unit" 2>&1 | sed -n 's/.*Overall exposure level for [^:]*: \([0-9.]*\).*/\1/p')
echo "systemd exposure level: $score (0 = most restricted, 10 = none)"
awk -v s="$score" 'BEGIN { exit !(s != "" && s < 3.0) }' || fail "the unit's exposure level $score is not below 3"

echo "== kubernetes"
python3 scripts/check_kubernetes.py deploy/kubernetes/tseasl.yaml deploy/config/default.yaml
"$build/bin/tseasl-server" --check-config deploy/config/default.yaml --plugin-dir "$build/lib/tseasl/plugins" >/dev/null

echo "== container"
file=deploy/container/Containerfile
for src in $(awk '/^COPY / && !/--from/ {print $2}' "$file"); do
  [ -e "$src" ] || fail "$file copies '$src', which does not exist"
done
runtime=$(awk '/^FROM/ {stage++} stage == 2' "$file" | sed -n '/apt-get install/,/rm -rf/p' | tr ' \\' '\n\n' |
  grep -E '^lib[a-z0-9.+-]+$' || true)
[ -n "$runtime" ] || fail "no runtime packages found in $file"
for p in $runtime; do
  apt-cache show "$p" >/dev/null 2>&1 || fail "$file installs '$p', which Debian's archive does not have"
done
grep -q 'share/tseasl/config/default.yaml' "$file" && [ -f "$build/install_manifest.txt" ] &&
  ! grep -q 'share/tseasl/config/default.yaml' "$build/install_manifest.txt" &&
  fail "$file runs share/tseasl/config/default.yaml, which the install does not put there"
echo "check-deploy: OK"
