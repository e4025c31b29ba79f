# Captive-trajectory calibration THROUGH A HINGE RELEASE on the first paper's two scenarios:
# 5 unknowns from the SYNTHETIC time histories captive_abort_mach1p63.csv (abort at Mach 1.63,
# aft hinge released at booster α = 20 deg) and captive_staging_mach4.csv (staging at Mach 4,
# released at 10 deg), made by `sepsim synth hinge_release_study.yaml` (README.md).
# Both windows hold the release event, so every residual after it goes through the event.
# The scenarios fly NASA's HL-20 model as the project's tables (data/aero/hl20_*.yaml);
# with `aero_source: daveml` in a scenario they would fly the DAVE-ML model itself.
#
# Which unknowns, and why (the scenarios' bodies share the names core and aux, so a path
# means the same input in both unless the unknown names a `scenario`):
# * The auxiliary's aerodynamic scale and centre of pressure — its reference area and
#   moment reference station — are ONE unknown each for both scenarios: the same booster
#   shape (HL-20 scaled to 110 ft) flies in both; only its propellant load differs.
# * Mass properties differ between the full (abort) and the depleted (staging) auxiliary:
#   the abort auxiliary's pitch inertia and the staging auxiliary's CG station are
#   scenario-qualified unknowns.
# * The abort booster's angle of attack at release (the paper's 20 deg; the abort case
#   releases its hinge on aux.alpha) as released by the mechanism: qualified to the abort
#   scenario (staging's hinge releases at the hinge angle 10 deg).
# * Interference increments: both scenarios fly the ILLUSTRATIVE slender-body table
#   (data/aero/interference_illustrative.yaml, read in the pair's frame, ΔCm about ±0.001),
#   at its nominal values in the truth and in the fit: at that size the captive histories
#   say little about it.
name: hinge_release
scenarios:
  abort: ../../problems/abort_mach1p63.yaml
  staging: ../../problems/staging_mach4.yaml
unknowns:                      # initial values: the scenarios' (bare numbers are SI)
  - path: bodies.aux.aero.reference.area
  - path: bodies.aux.aero.reference.moment_point[0]
  - path: joints.aux_hinge.phases[0].until[0].threshold
    scenario: abort            # no bounds: with any bound Ceres takes projected line-search
                               # steps that evaluate the Jacobian ≈ 3 times per iteration
  - path: bodies.aux.inertia.yy
    scenario: abort
  - path: bodies.aux.cg[0]
    scenario: staging
data:
  - name: abort
    type: captive
    scenario: abort
    file: captive_abort_mach1p63.csv
    channels: {aux.x: 0.05 m, aux.z: 0.05 m, aux.pitch: 0.05 deg,
               core.x: 0.05 m, core.z: 0.05 m, core.pitch: 0.05 deg}
  - name: staging
    type: captive
    scenario: staging
    file: captive_staging_mach4.csv
    channels: {aux.x: 0.05 m, aux.z: 0.05 m, aux.pitch: 0.05 deg,
               core.x: 0.05 m, core.z: 0.05 m, core.pitch: 0.05 deg}
# The cost comes from simulations at rtol 1e-9: relative changes below ≈ 1e-7 (a χ² change
# of 1e-4 on ≈ 800) are integration noise, so a tighter function tolerance only adds
# rejected steps.
solver: {max_iterations: 30, function_tolerance: 1e-7}
synth:
  seed: 20261216
  truth:
    bodies.aux.aero.reference.area: 420 m^2              # scenario 403.757 m² (4,346 ft²)
    bodies.aux.aero.reference.moment_point[0]: 18.5 m    # scenario 18.105 m (59.4 ft)
    abort:joints.aux_hinge.phases[0].until[0].threshold: 17 deg   # release α; scenario 20 deg
    abort:bodies.aux.inertia.yy: 1.11e7 kg*m^2           # scenario 1.0887e7 (8.03e6 slug ft²); Ixx + Izz = 1.1226e7 bounds it
    staging:bodies.aux.cg[0]: 21.0 m                     # scenario 20.818 m (68.3 ft)
  captive:
    abort: {start: 0 s, stop: 3 s, step: 0.05 s}
    staging: {start: 0 s, stop: 3.5 s, step: 0.05 s}
