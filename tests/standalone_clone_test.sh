#!/usr/bin/env bash
# A copy of the repository with no ../shared beside it runs the README's first command's job
# (scripts/run_example.sh: the abort case to its report, with the built binary), every paper
# case, and the example studies that fly them (shortened). The copy is made in a fresh
# temporary folder, so ../shared resolves to nothing there; as a control, the same copy
# asked for the DAVE-ML model (aero_source=daveml) must fail for want of it.
# Usage: standalone_clone_test.sh SEPSIM_BINARY SOURCE_DIR
set -euo pipefail
sepsim=$(realpath "$1")
src=$(realpath "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
clone=$tmp/clone
mkdir -p "$clone"
# The files a clone has: tracked and not ignored ones (as the working tree holds them).
(cd "$src" && git ls-files -z --cached --others --exclude-standard -- problems data scripts |
   xargs -0 cp --parents -t "$clone")
[ ! -e "$clone/../shared" ] || { echo "FAIL: $clone/../shared exists"; exit 1; }
cd "$clone"

fail() { echo "FAIL: $*"; exit 1; }

# 1. The README's first command's job (set-up and build replaced by the built binary).
SEPSIM=$sepsim bash scripts/run_example.sh >"$tmp/example.log" 2>&1 || { cat "$tmp/example.log"; fail "run_example.sh"; }
grep -q '"status": "reached_end"' out/example/summary.json || fail "the abort case did not reach its end"
grep -q '"released": true' out/example/summary.json || fail "the abort case did not release its booster"
if /usr/bin/python3 -c "import matplotlib" 2>/dev/null; then
  [ -s out/example/report/report.html ] || { cat "$tmp/example.log"; fail "no report"; }
fi
grep -q "shared" out/example/resolved.json && grep '"file"' out/example/resolved.json | grep -q shared &&
  fail "the run read a file under ../shared"

# 2. Every paper case.
for c in problems/*.yaml; do
  name=$(basename "$c" .yaml)
  "$sepsim" run "$c" --out "out/$name" >"$tmp/$name.log" 2>&1 || { cat "$tmp/$name.log"; fail "$c"; }
  grep -q '"status": "reached_end"' "out/$name/summary.json" || fail "$c did not reach its end"
done

# 3. The example studies on the paper cases, shortened (same files, fewer samples/iterations).
"$sepsim" montecarlo problems/examples/montecarlo_aero_uncertainty.yaml --samples 4 --threads 2 \
  --out out/mc_aero >"$tmp/mc.log" 2>&1 || { cat "$tmp/mc.log"; fail "montecarlo_aero_uncertainty"; }
"$sepsim" montecarlo problems/examples/montecarlo_shuttle.yaml --samples 4 --threads 2 \
  --out out/mc_shuttle >"$tmp/mc2.log" 2>&1 || { cat "$tmp/mc2.log"; fail "montecarlo_shuttle"; }

# 4. Control: the same copy asked for the DAVE-ML model cannot find it.
if "$sepsim" run problems/abort_mach1p63.yaml --set aero_source=daveml --out out/daveml >"$tmp/daveml.log" 2>&1; then
  fail "aero_source=daveml ran without ../shared: the copy is not isolated"
fi
grep -q "daveml_source" "$tmp/daveml.log" || { cat "$tmp/daveml.log"; fail "the missing model was not reported at daveml_source"; }
echo "standalone clone: run_example, $(ls problems/*.yaml | wc -l) paper cases and two Monte Carlo studies ran without ../shared"
