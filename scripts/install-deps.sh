#!/usr/bin/env bash
# Installs the Debian 12 packages tseasl needs to build, test and benchmark. Run as root (or with
# sudo). Safe to run again.
set -euo pipefail
if [ "$(id -u)" -ne 0 ]; then exec sudo --preserve-env=DEBIAN_FRONTEND "$0" "$@"; fi
export DEBIAN_FRONTEND=noninteractive
packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libboost-dev libyaml-cpp-dev libspdlog-dev libcli11-dev nlohmann-json3-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc prometheus-cpp-dev libssl-dev openssl
  python3-minimal python3-matplotlib
  clang libclang-rt-14-dev
  nginx-core systemd python3-yaml
  ros-core libroscpp-dev libnav-msgs-dev libgeometry-msgs-dev libtrajectory-msgs-dev libmap-msgs-dev libstd-msgs-dev libsensor-msgs-dev
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}"
  apt-get update -qq
  # The tests start nginx themselves, on their own ports: keep the package from starting the
  # system's (port 80) when it is installed.
  policy=/usr/sbin/policy-rc.d
  if [ ! -e "$policy" ]; then printf '#!/bin/sh\nexit 101\n' >"$policy" && chmod +x "$policy"; trap 'rm -f "$policy"' EXIT; fi
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all ${#packages[@]} packages present"
fi
