# Monte Carlo example: NESC atmospheric check-case 10 (a cannonball fired northward at
# 1000 ft/s up and 1000 ft/s north over a rotating WGS-84 Earth, J2 gravity, US 1976
# atmosphere) with dispersed mass, inertia, drag coefficient, muzzle velocity and initial
# pitch rate. The dispersions are illustrative (the NESC report gives none); the scenario is
# ../nesc/atmos_10_northward_cannonball.yaml unchanged except for the `set` list.
#
#   sepsim montecarlo problems/examples/montecarlo_nesc.yaml --out out/mc_nesc
#   sepsim run out/mc_nesc/study.yaml --sample 17 --out out/mc_nesc_17   # replay one sample
#
# Format: README.md "Monte Carlo"; dispersions: optimize/dispersion.h.

scenario: ../nesc/atmos_10_northward_cannonball.yaml
set:
  - "stop_time=90 s"          # the check-case stops at 30 s; let every shot land (≈ 51 s)
  - "integrator.rtol=1e-8"    # the check-case's 1e-10 is for comparing with the references
  - "integrator.atol=1e-8"
  - "output.interval=1 s"     # only the summary is kept per sample
seed: 20261215
samples: 400

dispersions:
  # Shot mass: 1 slug ± 2 % (1 σ).
  bodies.ball.mass: {normal: {mean_delta: 0 slug, sigma: 0.02 slug}}
  # A sphere: Ixx dispersed, Iyy = Izz = Ixx (derived quantities).
  bodies.ball.inertia.xx: {normal: {mean_delta: 0 slug*ft^2, sigma: 0.1 slug*ft^2}}
  bodies.ball.inertia.yy:
    derived: {terms: [{path: bodies.ball.inertia.xx}], offset: 0 slug*ft^2}
  bodies.ball.inertia.zz:
    derived: {terms: [{path: bodies.ball.inertia.xx}], offset: 0 slug*ft^2}
  # Drag coefficient 0.1 ± 0.01, truncated (by redraw) to [0.08, 0.12].
  bodies.ball.aero.coefficients.CD:
    truncated_normal: {mean: 0.1, sigma: 0.01, lower: 0.08, upper: 0.12}
  # Muzzle velocity: north component uniform ± 10 ft/s, down component normal σ 5 ft/s.
  bodies.ball.initial.velocity_ned[0]: {uniform: {lower_delta: -10 ft/s, upper_delta: 10 ft/s}}
  bodies.ball.initial.velocity_ned[2]: {normal: {mean_delta: 0 ft/s, sigma: 5 ft/s}}
  # Tip-off pitch rate: one of three values.
  bodies.ball.initial.rates.q: {discrete: {values: [0 deg/s, 5 deg/s, 10 deg/s], weights: [0.5, 0.3, 0.2]}}

# figures: default — every scalar of the run summary (final values, event times).

probabilities:
  # The nominal shot lands after 51.5 s (σ ≈ 0.7 s over the dispersions, mostly from CD).
  lands_before_50s: "events.ground.time_s < 50 s"
  lands_after_53s: "events.ground.time_s > 53 s"
  # Downrange: final latitude beyond 0.1 deg (≈ 11 km north of the gun).
  beyond_0p1_deg: "final.ball.latitude {deg} > 0.1 deg"
