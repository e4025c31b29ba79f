#!/usr/bin/env bash
# Regenerates reports/gallery/: runs every paper case of problems/ that is present (and the
# simple_hinge example), renders its report with `sepsim report`, and writes
# reports/gallery/<case>/ (report.html, PNGs, GIF). Absent case files are skipped, so the
# list can name cases not written yet. Run outputs go to a temporary folder.
#
#   scripts/make_gallery.sh                 # uses build/release/cli/sepsim
#   SEPSIM=/path/to/sepsim scripts/make_gallery.sh
set -euo pipefail
cd "$(dirname "$0")/.."
SEPSIM=${SEPSIM:-build/release/cli/sepsim}
[ -x "$SEPSIM" ] || { echo "make_gallery: $SEPSIM not built (cmake --build build/release --target sepsim)" >&2; exit 1; }
GALLERY=reports/gallery
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# Runs: gallery folder name and scenario file.
RUNS=(
  "abort_mach1p63 problems/abort_mach1p63.yaml"
  "staging_mach4 problems/staging_mach4.yaml"
  "shuttle_three_element problems/shuttle_three_element.yaml"
  "lgbb_bimese_mach3 problems/lgbb_bimese_mach3.yaml"
  "five_auxiliary_cluster problems/five_auxiliary_cluster.yaml"
  "simple_hinge problems/examples/simple_hinge.yaml"
)
# Sweeps: gallery folder name, scenario file, --vary specification (like Figure 14).
SWEEPS=(
  "simple_hinge_sweep|problems/examples/simple_hinge.yaml|joints.aux_hinge.phases[0].until[0].threshold=10:30:10 deg"
)

made=() skipped=() failed=()
for entry in "${RUNS[@]}"; do
  read -r name scenario <<<"$entry"
  if [ ! -f "$scenario" ]; then skipped+=("$name (no $scenario)"); continue; fi
  echo "== $name: $scenario"
  if "$SEPSIM" run "$scenario" -o "$WORK/$name" && \
     rm -rf "${GALLERY:?}/$name" && "$SEPSIM" report "$WORK/$name" --out "$GALLERY/$name"; then
    made+=("$name")
  else
    failed+=("$name")
  fi
done
for entry in "${SWEEPS[@]}"; do
  IFS='|' read -r name scenario vary <<<"$entry"
  if [ ! -f "$scenario" ]; then skipped+=("$name (no $scenario)"); continue; fi
  echo "== $name: sweep $scenario --vary '$vary'"
  if "$SEPSIM" sweep "$scenario" --vary "$vary" --threads 2 --out "$WORK/$name" && \
     rm -rf "${GALLERY:?}/$name" && "$SEPSIM" report "$WORK/$name" --out "$GALLERY/$name"; then
    made+=("$name")
  else
    failed+=("$name")
  fi
done
# A Monte Carlo study (the three-element dispersion, 50 samples): its report, whose replay
# overlays the trails of every sample (re-simulated by the report) with sample 0 highlighted.
# The re-simulated run folders (REPORTDIR/samples/) are not kept in the gallery.
MC_NAME=shuttle_montecarlo MC_STUDY=problems/examples/montecarlo_shuttle.yaml
if [ -f "$MC_STUDY" ]; then
  echo "== $MC_NAME: montecarlo $MC_STUDY --samples 50"
  if "$SEPSIM" montecarlo "$MC_STUDY" --samples 50 --threads 2 --out "$WORK/$MC_NAME" >/dev/null && \
     rm -rf "${GALLERY:?}/$MC_NAME" && "$SEPSIM" report "$WORK/$MC_NAME" --out "$GALLERY/$MC_NAME"; then
    made+=("$MC_NAME")
  else
    failed+=("$MC_NAME")
  fi
else
  skipped+=("$MC_NAME (no $MC_STUDY)")
fi
# The 3-D replay: screenshots (side view at the start and the end, end view, inertial view)
# taken by the browser test in Debian's chromium, with its checks; the replay pages
# themselves are not kept in the gallery (their script is built at set-up, not committed).
REPLAY_SHOTS=("five_auxiliary_cluster:clock" "shuttle_three_element:" "shuttle_montecarlo:light,runs50,sel0")
for entry in "${REPLAY_SHOTS[@]}"; do
  IFS=':' read -r name flags <<<"$entry"
  [ -f "$GALLERY/$name/replay.html" ] || continue
  if command -v node >/dev/null && [ -x /usr/bin/chromium ] && [ -d reports/replay/node_modules/ws ]; then
    echo "== $name: replay screenshots"
    node reports/replay/test/browser_test.mjs --shots "$GALLERY/$name" "$GALLERY/$name:$name:$flags" ||
      failed+=("$name (replay)")
  else
    skipped+=("$name replay screenshots (needs node, chromium and scripts/setup.sh)")
  fi
done
for d in "$GALLERY"/*/; do
  rm -f "$d/replay.html" "$d/replay.js" "$d/replay_data.js"
  rm -rf "$d/samples"
  if [ -f "$d/report.html" ]; then
    sed -i "s|<p id='replay-link'>.*</p>|<p id='replay-link'>The interactive 3-D replay (replay.html) is written by <code>sepsim report</code> beside this page; the gallery keeps only its screenshots (replay_*.png where present).</p>|" "$d/report.html"
  fi
done
echo "gallery: made ${#made[@]}: ${made[*]:-}"
[ ${#skipped[@]} -eq 0 ] || printf 'skipped: %s\n' "${skipped[@]}"
[ ${#failed[@]} -eq 0 ] || { printf 'FAILED: %s\n' "${failed[@]}"; exit 1; }
du -sh "$GALLERY"
