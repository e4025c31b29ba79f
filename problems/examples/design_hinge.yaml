# Design study for simple_hinge.yaml: choose the hinge release angle THETAR and the initial
# hinge rate (the separation spring) to push the auxiliary furthest from the core by
# t = 1.5 s, keeping its angle of attack within 25 deg and the hinge angle below 60 deg.
#
#   sepsim optimize problems/examples/design_hinge.yaml --out out/design_hinge
#
# Nose-out rotation turns the auxiliary's α negative (pitch up at u > 0), and the
# auxiliary moves up (−z of the core): both figures are signed accordingly.
scenario: simple_hinge.yaml

variables:
  joints.aux1_hinge.phases[0].until[0].threshold: {lower: 5 deg, upper: 30 deg, initial: 20 deg}
  joints.aux1_hinge.theta_rate: {lower: 5 deg/s, upper: 40 deg/s, initial: 20 deg/s}

objective:
  minimize: core.aux1.dz           # auxiliary CG below (+) / above (−) the core, core axes
  measure: value_at
  time: 1.5 s                      # on the 0.05 s output grid: no interpolation error

constraints:
  - name: alpha
    channel: aux1.alpha
    measure: min                   # KS-smoothed minimum over the run
    lower: -25 deg
    rho: 200                       # 1/rad: KS bound ln(N)/ρ ≈ 0.02 rad for N ≈ 45 samples
  - name: hinge_angle
    channel: aux1_hinge.theta
    measure: max
    upper: 60 deg
    rho: 200

algorithm: slsqp
options:
  max_evaluations: 60
  xtol_rel: 1e-6
