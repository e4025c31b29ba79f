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
# The report's 3-D replay and its browser test only: node and npm (to bundle three.js into
# reports/replay/dist/replay.js) and Debian's chromium (headless, for the test). A node
# that is already installed (any source) is used as it is.
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)
packages+=(chromium)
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

# three.js, esbuild and ws at the versions of reports/replay/package-lock.json; then the
# page's script, one file that `sepsim report` copies beside replay.html. Without them the
# reports are made without the replay (they say so).
if command -v npm >/dev/null; then
  if ! (cd reports/replay &&
        { [ node_modules/.package-lock.json -nt package-lock.json ] ||
          npm ci --no-audit --no-fund --loglevel=error >/dev/null; } &&
        npm run --silent build >/dev/null 2>&1); then
    echo "sepsim setup: the 3-D replay's script (reports/replay/dist/replay.js) could not be built;" \
         "reports are made without the replay" >&2
  fi
fi

jobs="${SEPSIM_JOBS:-$(nproc)}"
cmake --preset "$preset" >/dev/null
cmake --build --preset "$preset" -j "$jobs"
