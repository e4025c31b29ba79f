# Design study for simple_hinge.yaml (the core + auxiliary on an aft hinge released at
# THETAR = 20 deg): choose
# the release angle and the initial hinge rate (the separation spring) that move the
# auxiliary furthest from the core by t = 1.5 s, keeping the hinge angle below 45 deg and
# the auxiliary's angle of attack within ±25 deg over the whole run.
#
#   sepsim optimize problems/examples/design_hinge.yaml --out out/design_hinge
#
# Nose-out rotation pitches the auxiliary up and moves it up (−z of the core): dz < 0 grows
# in magnitude as it separates, so the objective is to minimise dz.
scenario: simple_hinge.yaml

variables:
  # release_angle: 20 deg in the scenario is phase 0's angle condition
  joints.aux_hinge.phases[0].until[0].threshold: {lower: 5 deg, upper: 30 deg, initial: 20 deg}
  joints.aux_hinge.theta_rate: {lower: 5 deg/s, upper: 40 deg/s, initial: 20 deg/s}

objective:
  minimize: core.aux.dz            # auxiliary CG relative to the core CG, core axes
  measure: value_at
  time: 1.5 s                      # on the 0.05 s output grid

constraints:
  - name: hinge_angle
    channel: aux_hinge.theta
    measure: max                   # KS-smoothed maximum over the run
    upper: 45 deg
    rho: 200                       # 1/rad: KS bound ln(N)/ρ ≈ 0.025 rad for N ≈ 60 samples
  - name: alpha
    channel: aux.alpha
    measure: min
    lower: -25 deg
    rho: 200

algorithm: slsqp
options:
  max_evaluations: 60
  xtol_rel: 1e-6
