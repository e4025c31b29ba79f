# sepsim aerodynamic table (format: sim/aero/TABLES.md)
format: sepsim-table 1
name: "HL20_aero"
description: "Increment of the DAVE-ML model ../shared/data/hl20/HL20_aero.dml due to DWFL+DWFR on a grid (adds to a table of the model without those inputs)"
provenance:
  source: "../shared/data/hl20/HL20_aero.dml (fileVersion Mod L, 2011-03-07)"
  method: "sepsim aero export ../shared/data/hl20/HL20_aero.dml --grid angleOfAttack=0,10 --grid DWFL+DWFR=-15,15 --increment DWFL+DWFR --damping-reference BSPAN,CBAR --output CMQ --output CL --out tests/fuzz/corpus/table/hl20_increment_damping.yaml"
interpolation: linear
out_of_range: clamp
damping_reference:  # the damping outputs are per p*span/2V, q*chord/2V, r*span/2V
  units: ft
  span: 13.89
  chord: 28.24
axes:  # values below are row-major: the last axis varies fastest
  - name: "alpha"
    units: "deg"
    breakpoints: [0, 10]
  - name: "DWFL+DWFR"
    units: "deg"
    breakpoints: [-15, 15]
outputs:
  - name: "Cmq"
    units: "nd"
    values: |
      0 0
      0 0
  - name: "CL"
    units: "nd"
    values: |
      -0.092806 -0.0038724
      -0.060376 0.0622156
