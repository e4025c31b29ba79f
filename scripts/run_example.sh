#!/usr/bin/env bash
# Set up (if needed), build, and run the bundled example: the first paper's abort maneuver
# (problems/abort_mach1p63.yaml: a core and an auxiliary on an aft hinge released at α = 20°,
# HL-20 aerodynamics from ../shared/data), then draw its report. Without ../shared/data the
# simple-hinge example (problems/examples/simple_hinge.yaml, vacuum) runs instead.
# Results: out/example/ (history.csv, summary.json, resolved.json, report/report.html).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh release
scenario=problems/abort_mach1p63.yaml
if [ ! -f ../shared/data/hl20/HL20_aero.dml ]; then
  echo "run_example: ../shared/data is absent; running problems/examples/simple_hinge.yaml instead"
  scenario=problems/examples/simple_hinge.yaml
fi
./build/release/cli/sepsim run "$scenario" --out out/example "$@"
./build/release/cli/sepsim report out/example || echo "run_example: the report needs /usr/bin/python3 with matplotlib (scripts/setup.sh installs it)"
echo "results: out/example/ (history.csv, summary.json, resolved.json; report: out/example/report/report.html)"
