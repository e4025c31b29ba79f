#!/usr/bin/env bash
# Set up (if needed), build, and run the bundled example: NASA check-case 9, a cannonball
# fired eastward over the rotating WGS-84 Earth. Results go to out/example/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh release
./build/release/cli/sepsim run problems/nesc/atmos_09_eastward_cannonball.yaml --out out/example "$@"
