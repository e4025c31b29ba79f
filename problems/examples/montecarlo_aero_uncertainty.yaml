# Monte Carlo of the first paper's abort separation (problems/abort_mach1p63.yaml, Mach 1.63,
# q = 458 psf) over aerodynamic uncertainty alone, as ConSep's Mach 3 Monte Carlo dispersed
# its aerodynamic database: a scale on the lift and drag and a bias on the pitching moment of
# each body's isolated aerodynamics (bodies.B.aero.scale.C, bodies.B.aero.bias.C: C becomes
# scale·C + bias; io/SCENARIO.md, bodies.NAME.aero). Run:
#   sepsim montecarlo problems/examples/montecarlo_aero_uncertainty.yaml --out out/mc_aero
#
# The uncertainties are ours (neither paper gives one): lift ±5 %, drag ±10 %, pitching
# moment ±0.001 (1 σ each), independent per body. 100 samples at the scenario's own
# tolerances (≈ 0.5 s in all on two threads). Measured: release at 2.36 ± 0.18 s (2.08–2.87 s;
# nominal 2.34 s), every sample released and none recontacts. With σ(Cm) = 0.002 about a
# third of the samples are not released within the 3 s run and some pitch into the core: the
# auxiliary's pitching moment decides this separation.
scenario: ../abort_mach1p63.yaml
seed: 20261222
samples: 100

dispersions:
  bodies.aux.aero.scale.CL: {normal: {mean_delta: 0, sigma: 0.05}}
  bodies.aux.aero.scale.CD: {normal: {mean_delta: 0, sigma: 0.10}}
  bodies.aux.aero.bias.Cm: {normal: {mean_delta: 0, sigma: 0.001}}
  bodies.core.aero.scale.CL: {normal: {mean_delta: 0, sigma: 0.05}}
  bodies.core.aero.scale.CD: {normal: {mean_delta: 0, sigma: 0.10}}
  bodies.core.aero.bias.Cm: {normal: {mean_delta: 0, sigma: 0.001}}

figures:
  - release_times[0].time_s
  - min_clearance.core.aux.clearance.min_m
  - peak_alpha_beta.aux.peak_abs_alpha.deg
  - peak_loads.aux_hinge.peak_hinge_force.N

probabilities:
  # The release time with the nominal aerodynamics is 2.34 s (problems/CASES.md).
  released_before_2p3s: "release_times[0].time_s < 2.3 s"
