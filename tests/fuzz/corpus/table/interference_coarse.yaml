# ILLUSTRATIVE proximity increments on a coarse grid -- NOT measured data.
# Made by scripts/make_interference_illustrative.py (coarse()).
format: sepsim-table 1
name: "interference_coarse"
description: "ILLUSTRATIVE increments (first paper Figures 8-9 sizes) on a coarse grid, alpha = 0; truth of the calibration examples"
provenance:
  source: "ILLUSTRATIVE: the model of data/aero/interference_illustrative.yaml at alpha = 0"
  method: "scripts/make_interference_illustrative.py coarse(): dCN, dCm at the nodes"
  label: "ILLUSTRATIVE"
interpolation: linear
out_of_range: clamp
axes:  # values below are row-major: the last axis varies fastest
  - name: "dx_over_l"
    units: "nd"
    breakpoints: [-2.1, -1, 0, 1, 2.1]
  - name: "dz_over_l"
    units: "nd"
    breakpoints: [-2.1, -1, -0.4, 0, 0.4, 1, 2.1]
outputs:
  - name: "dCN"
    units: "nd"
    values: [
      0.0023483, 0.00587295, 0.00967636, 0, -0.00967636, -0.00587295, -0.0023483,
      0.0048122, 0.012035, 0.0198291, 0, -0.0198291, -0.012035, -0.0048122,
      0.00695096, 0.0173839, 0.028642, 0, -0.028642, -0.0173839, -0.00695096,
      0.0048122, 0.012035, 0.0198291, 0, -0.0198291, -0.012035, -0.0048122,
      0.0023483, 0.00587295, 0.00967636, 0, -0.00967636, -0.00587295, -0.0023483]
  - name: "dCm"
    units: "nd"
    values: [
      -0.00121373, -0.00303545, -0.00500462, -0.00698451, -0.00500462, -0.00303545, -0.00121373,
      0.0026152, 0.00654046, 0.0107834, 0.0150494, 0.0107834, 0.00654046, 0.0026152,
      -0.00377751, -0.00944733, -0.015576, -0.0217381, -0.015576, -0.00944733, -0.00377751,
      0.0026152, 0.00654046, 0.0107834, 0.0150494, 0.0107834, 0.00654046, 0.0026152,
      -0.00121373, -0.00303545, -0.00500462, -0.00698451, -0.00500462, -0.00303545, -0.00121373]
