#!/usr/bin/env bash
# Installs the Debian packages sddt needs; only those not yet installed. Uses sudo when not root.
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libcgal-dev libboost-dev libgmp-dev libmpfr-dev
  libnlopt-dev libnlopt-cxx-dev coinor-libipopt-dev libopenblas0-pthread
  libopencv-dev nlohmann-json3-dev libcli11-dev
  liborocos-kdl-dev libkdl-parser-dev liburdfdom-dev libconsole-bridge-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  librsvg2-bin xvfb xdotool
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib python3-distributed
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} Debian packages present"
  exit 0
fi
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
echo "install-deps: installing ${missing[*]}"
"${sudo_cmd[@]}" apt-get update -qq
DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
