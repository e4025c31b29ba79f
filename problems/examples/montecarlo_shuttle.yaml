# Monte Carlo dispersion of the three-element separation (problems/shuttle_three_element.yaml):
# the Monte Carlo benchmark study (bench/montecarlo_bench.cc, BENCHMARKS.md) and an example of
# a separation dispersion. Run: sepsim montecarlo problems/examples/montecarlo_shuttle.yaml
# --out out/mc_shuttle [--threads 2].
#
# The dispersions are ours (the first paper asks for clearance "under all probabilistic
# conditions" but gives no distributions): mass properties ±1 % (1 σ), the auxiliaries' CG
# ±1 in along the axis, thrust ±2 %, release angle 20 ± 1 deg (the paper's 20 ± 5 deg is
# the design range, not a tolerance), the link extension ±5 % per knot, the tip-off rates.
# rtol 1e-8 as in the Monte Carlo rate benchmark (BENCHMARKS.md); samples every 0.1 s (figures
# come from the samples and the event times).
scenario: ../shuttle_three_element.yaml
set:
  - "integrator.rtol=1e-8"
  - "integrator.atol=1e-8"
  - "output.interval=0.1 s"
seed: 20261216
samples: 200

dispersions:
  bodies.core.mass: {normal: {mean_delta: 0 kg, sigma: 2200 kg}}
  bodies.upper.mass: {normal: {mean_delta: 0 kg, sigma: 430 kg}}
  bodies.lower.mass: {normal: {mean_delta: 0 kg, sigma: 430 kg}}
  bodies.upper.cg[0]: {normal: {mean_delta: 0 in, sigma: 1 in}}
  bodies.lower.cg[0]: {normal: {mean_delta: 0 in, sigma: 1 in}}
  bodies.core.engines[0].vacuum_thrust: {normal: {mean_delta: 0 lbf, sigma: 8000 lbf}}
  bodies.core.engines[1].vacuum_thrust: {normal: {mean_delta: 0 lbf, sigma: 8000 lbf}}
  joints.upper_link.phases[0].until[0].threshold:
    truncated_normal: {mean: 20 deg, sigma: 1 deg, lower: 17 deg, upper: 23 deg}
  joints.lower_link.phases[0].until[0].threshold:
    truncated_normal: {mean: 20 deg, sigma: 1 deg, lower: 17 deg, upper: 23 deg}
  joints.upper_link.l1dd.values[0]: {normal: {mean_delta: 0 ft/s^2, sigma: 0.2 ft/s^2}}
  joints.lower_link.l1dd.values[0]: {normal: {mean_delta: 0 ft/s^2, sigma: 0.2 ft/s^2}}
  bodies.upper.initial.rates.q: {normal: {mean_delta: 0 deg/s, sigma: 0.2 deg/s}}
  bodies.lower.initial.rates.q: {normal: {mean_delta: 0 deg/s, sigma: 0.2 deg/s}}


# The whole-run minimum of a joined pair is its mated gap at t = 0 in every sample; the
# minimum after the pair's release is the figure of the separation.
figures:
  - min_clearance_after_release.core.upper.clearance.min_m
  - min_clearance_after_release.core.lower.clearance.min_m
  - min_clearance_after_release.upper.lower.clearance.min_m
  - min_clearance.core.upper.clearance.min_m
  - min_clearance.core.lower.clearance.min_m
  - min_clearance.upper.lower.clearance.min_m
  - min_clearance.core.main.upper.plume_clearance.min_m
  - release_times[0].time_s
  - release_times[1].time_s
  - peak_alpha_beta.upper.peak_abs_alpha.deg
  - peak_alpha_beta.lower.peak_abs_alpha.deg
  - peak_loads.upper_link.peak_abs_t1.N
  - peak_pilot_acceleration.core.pilot.g

probabilities:
  # Objective 8 of the first paper: α ≤ 60 deg. With the nominal design the auxiliaries
  # tumble past it after release (peak ≈ 95–103 deg at 4 s), so expect ≈ 1.
  upper_alpha_over_60: "peak_alpha_beta.upper.peak_abs_alpha.deg > 60"
  plume_closer_than_1m: "min_clearance.core.main.upper.plume_clearance.min_m < 1"
