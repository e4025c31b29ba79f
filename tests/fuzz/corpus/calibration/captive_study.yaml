# Captive-trajectory calibration example: 8 unknowns (aerodynamic coefficients of both
# bodies and the auxiliary's initial pitch rate) from the SYNTHETIC time histories in
# captive_aux_separation.csv (made by `sepsim synth captive_study.yaml`, see README.md).
name: captive_aux_separation
scenarios:
  sep: ../../problems/calibration/aux_separation.yaml
unknowns:                      # initial values: the scenario's (bare numbers are SI)
  - path: bodies.aux.aero.coefficients.CA
  - path: bodies.aux.aero.coefficients.CN
  - path: bodies.aux.aero.coefficients.Cm
  - path: bodies.aux.aero.damping.Cmq
    prior: {value: -2, sigma: 5}
  - path: bodies.core.aero.coefficients.CA
  - path: bodies.core.aero.coefficients.CN
  - path: bodies.core.aero.coefficients.Cm
  - path: bodies.aux.initial.rates.q
    lower: 0 deg/s
    upper: 20 deg/s
data:
  - name: captive
    type: captive
    scenario: sep
    file: captive_aux_separation.csv
    channels: {aux.x: 0.05 m, aux.z: 0.05 m, aux.pitch: 0.05 deg,
               core.x: 0.05 m, core.z: 0.05 m, core.pitch: 0.05 deg}
solver: {max_iterations: 30}
synth:
  seed: 20261215
  truth:
    bodies.aux.aero.coefficients.CA: 0.27
    bodies.aux.aero.coefficients.CN: 0.24
    bodies.aux.aero.coefficients.Cm: -0.02
    bodies.aux.aero.damping.Cmq: -8
    bodies.core.aero.coefficients.CA: 0.32
    bodies.core.aero.coefficients.CN: 0.08
    bodies.core.aero.coefficients.Cm: 0.004
    bodies.aux.initial.rates.q: 6 deg/s
  captive:
    captive: {start: 0 s, stop: 2 s, step: 0.05 s}
