#!/usr/bin/env bash
# Set up a fresh Debian 12 machine for sepsim: install the missing Debian packages,
# configure and build. Usage: scripts/setup.sh [PRESET]   (release | sanitize | bench)
set -euo pipefail
cd "$(dirname "$0")/.."
preset="${1:-release}"

packages=(build-essential cmake libceres-dev libeigen3-dev libnlopt-cxx-dev libgoogle-glog-dev
  libgtest-dev libgmock-dev libbenchmark-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libpugixml-dev libsundials-dev openmpi-bin libopenmpi-dev
  python3-matplotlib python3-numpy python3-scipy python3-pil python3-pandas pybind11-dev python3-dev
  python3-nbclient python3-nbformat python3-ipykernel)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "sepsim setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
fi

jobs="${SEPSIM_JOBS:-$(nproc)}"
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$jobs"
