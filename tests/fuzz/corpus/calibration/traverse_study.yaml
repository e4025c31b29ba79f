# Traverse calibration example: all 70 values of the ILLUSTRATIVE coarse interference
# table (dCN and dCm over dx/L, dz/L) from the SYNTHETIC traverse points in
# traverse_aux.csv (made by `sepsim synth traverse_study.yaml`, see README.md). The model
# is linear in the values: the estimate is the closed-form weighted least-squares one.
name: traverse_aux
scenarios:
  sep: ../../problems/calibration/aux_separation.yaml
unknowns:
  - path: bodies.aux.aero.interference.near_core.dCN.values[*]
    initial: 0
  - path: bodies.aux.aero.interference.near_core.dCm.values[*]
    initial: 0
data:
  - name: traverse
    type: traverse
    scenario: sep
    file: traverse_aux.csv
    placement: [dx_over_l, dz_over_l]
    body: aux
    entry: near_core
    channels: {dCN: 0.002, dCm: 0.001}
synth:
  seed: 7
  # truth: the table's own values (the scenario's)
  traverse:
    traverse:
      grid:
        dx_over_l: [-2.1, -1.75, -1.4, -1.05, -0.7, -0.35, 0, 0.35, 0.7, 1.05, 1.4, 1.75, 2.1]
        dz_over_l: [-2.1, -1.75, -1.4, -1.05, -0.7, -0.35, 0, 0.35, 0.7, 1.05, 1.4, 1.75, 2.1]
