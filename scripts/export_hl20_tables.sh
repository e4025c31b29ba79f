#!/usr/bin/env bash
# Writes the HL-20 tables the paper cases fly (data/aero/hl20_*.yaml) from NASA's DAVE-ML
# model in ../shared/data/hl20/HL20_aero.dml with `sepsim aero export`; each file's
# provenance holds its command. The grid (sim/aero/TABLES.md, "The HL-20 tables"):
#   alpha: the model limits its alpha to [-2 deg, alpha_max(Mach)] (alpha_max 15 ... 30 deg),
#          so -180 and 180 close the axis on constant values and the interior is every 1 deg;
#   mach:  the model's own Mach breakpoints and those of its alpha limit (exact: the model is
#          linear in Mach between them), 0.01 / 0.1 apart where the alpha limit moves
#          (1.009 ... 1.1: 26 -> 15 deg; 1.6 ... 3.0: 15 -> 30 deg),
#          and 0 / 30 closing the axis on the model's clamped values;
#   beta:  -90 and 90 (every coefficient is linear in beta);
#   surfaces: the model's breakpoints (it is linear in each deflection between them) and
#          +-90 deg closing the axis on its clamped values.
# The model is a sum over its surfaces, so the surfaces are increments: tables that add to
# the basic one (a body's aero.increments), not axes of one huge grid.
set -euo pipefail
cd "$(dirname "$0")/.."
sepsim=${SEPSIM:-build/release/cli/sepsim}
dml=../shared/data/hl20/HL20_aero.dml
alpha="angleOfAttack=-180,-2,-1,0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17,18,19,20,21,22,23,24,25,26,27,28,29,30,180"
mach="mach=0,0.3,0.6,0.8,0.9,0.95,1.009,1.02,1.03,1.04,1.05,1.06,1.07,1.08,1.09,1.1,1.2,1.6,1.7,1.8,1.9,2,2.1,2.2,2.3,2.4,2.5,2.6,2.7,2.8,2.9,3,3.5,4,30"
common=(--grid "$alpha" --grid "$mach" --fix heightOfCgWrtRwy=50000)
"$sepsim" aero export "$dml" "${common[@]}" --grid "angleOfSideslip=-90,90" \
  --output CL --output CD --output CY --output CR --output CM --output CN \
  --output CLP --output CLR --output CNP --output CNR --output CMQ \
  --damping-reference BSPAN,CBAR --out data/aero/hl20_basic.yaml
"$sepsim" aero export "$dml" "${common[@]}" --grid "DWFL+DWFR=-90,-30,-15,0,15,30,90" \
  --increment DWFL+DWFR --out data/aero/hl20_wing_flaps.yaml
"$sepsim" aero export "$dml" "${common[@]}" \
  --grid "DBFLL+DBFLR+DBFUL+DBFUR=-90,-60,-45,-30,-15,0,15,30,45,60,90" \
  --increment DBFLL+DBFLR+DBFUL+DBFUR --out data/aero/hl20_body_flaps.yaml
"$sepsim" aero export "$dml" "${common[@]}" --grid "DRUD=-90,-30,-15,0,15,30,90" \
  --increment DRUD --out data/aero/hl20_rudder.yaml
