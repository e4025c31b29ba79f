#!/usr/bin/env bash
# The 3-D replay in a real browser: runs problems/five_auxiliary_cluster.yaml,
# problems/shuttle_three_element.yaml and the same shuttle case with its core throttled to
# zero (so that its plume goes out), a 3-run sweep of the shuttle's release angle and an
# 8-sample Monte Carlo study of it (problems/examples/montecarlo_shuttle.yaml, its report
# replaying sample 5 among the 8 re-simulated), renders each report with `sepsim report`, and drives
# Debian's chromium headless over the DevTools protocol on each replay.html
# (reports/replay/test/browser_test.mjs says what is checked).
# Usage: tests/replay_browser_test.sh SEPSIM [SHOTS_DIR]   (SHOTS_DIR keeps the screenshots)
# Exit status 0 passed, 1 failed, 77 skipped (the reason is printed): no node, no chromium,
# the page's script not built, no Debian matplotlib, or no ../shared/data (HL-20 model).
set -euo pipefail
cd "$(dirname "$0")/.."
sepsim=$1
shots=${2:-}
skip() { echo "SKIPPED: $*"; exit 77; }
command -v node >/dev/null || skip "no node (the replay and its test need node and npm: scripts/setup.sh installs them)"
[ -x "${SEPSIM_CHROMIUM:-/usr/bin/chromium}" ] || skip "no chromium (apt-get install chromium; scripts/setup.sh installs it)"
[ -f reports/replay/dist/replay.js ] && [ -d reports/replay/node_modules/ws ] ||
  skip "reports/replay is not set up: scripts/setup.sh runs npm ci and builds dist/replay.js there"
/usr/bin/python3 -c 'import matplotlib, numpy' 2>/dev/null || skip "Debian's /usr/bin/python3 has no matplotlib (scripts/setup.sh)"
[ -f ../shared/data/hl20/HL20_aero.dml ] || skip "../shared/data/hl20/HL20_aero.dml is absent (the cases fly on the HL-20 model)"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {  # NAME SCENARIO [--set ...]
  local name=$1 scenario=$2
  shift 2
  "$sepsim" run "$scenario" -o "$work/$name" "$@" >"$work/$name.log" 2>&1 || { cat "$work/$name.log"; exit 1; }
  "$sepsim" report "$work/$name" >>"$work/$name.log" 2>&1 || { cat "$work/$name.log"; exit 1; }
}
run five problems/five_auxiliary_cluster.yaml
run shuttle problems/shuttle_three_element.yaml
run shuttle_coast problems/shuttle_three_element.yaml --set 'bodies.core.throttle.command.values[0]=0'
"$sepsim" sweep problems/shuttle_three_element.yaml --threads 2 --out "$work/sweep" \
  --vary 'joints.upper_link.phases[0].until[0].threshold=15:25:5 deg' >"$work/sweep.log" 2>&1 &&
  "$sepsim" report "$work/sweep" --run 1 >>"$work/sweep.log" 2>&1 || { cat "$work/sweep.log"; exit 1; }
"$sepsim" montecarlo problems/examples/montecarlo_shuttle.yaml --samples 8 --threads 2 --out "$work/mc" \
  >"$work/mc.log" 2>&1 &&
  "$sepsim" report "$work/mc" --sample 5 --trails 8 >>"$work/mc.log" 2>&1 || { cat "$work/mc.log"; exit 1; }
node reports/replay/test/browser_test.mjs ${shots:+--shots "$shots"} \
  "$work/five/report:five_auxiliary_cluster:clock" "$work/shuttle/report:shuttle_three_element" \
  "$work/shuttle_coast/report:shuttle_coast:coast" "$work/sweep/report:shuttle_sweep:light,runs3" \
  "$work/mc/report:shuttle_montecarlo:light,runs8,sel5"
