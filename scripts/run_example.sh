#!/usr/bin/env bash
# Set up (if needed), build, and run the bundled example: the first paper's abort maneuver
# (problems/abort_mach1p63.yaml: a core and an auxiliary on an aft hinge released at α = 20°,
# NASA's HL-20 aerodynamics as the project's own tables in data/aero/), then draw its report.
# Results: out/example/ (history.csv, summary.json, resolved.json, report/report.html).
# SEPSIM=/path/to/sepsim runs that binary instead (no set-up, no build).
set -euo pipefail
cd "$(dirname "$0")/.."
if [ -n "${SEPSIM:-}" ]; then
  sepsim=$SEPSIM
else
  bash scripts/setup.sh release
  sepsim=./build/release/cli/sepsim
fi
"$sepsim" run problems/abort_mach1p63.yaml --out out/example "$@"
"$sepsim" report out/example || echo "run_example: the report needs /usr/bin/python3 with matplotlib (scripts/setup.sh installs it)"
echo "results: out/example/ (history.csv, summary.json, resolved.json; report: out/example/report/report.html)"
