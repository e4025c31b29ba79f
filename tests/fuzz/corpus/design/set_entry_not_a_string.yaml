# Design study for the first paper's three-element shuttle (problems/shuttle_three_element.yaml):
# choose the release angle THETAR, the four knots of the link extension profile L1DD(t),
# the boosters' trimmer (pd_elevon) gains and the nose-jet thrust that keep the boosters'
# afterbodies furthest from the orbiter's plume, with α ≤ 60 deg for each booster until it
# is out of proximity, no recontact, and the core's ΔV loss within the paper's 32 ft/s. The two boosters are one design: each variable sets
# the upper and the lower booster's value (`also`), as for the paper's "nearly identical"
# boosters and their common linkage.
##   sepsim optimize problems/design/shuttle_three_element_design.yaml --out out/shuttle_design
#   sepsim report out/shuttle_design
#
# Objective: the smallest plume clearance of either booster after 1.5 s. Before that the
# afterbody is still on the linkage near its initial position, where the plume clearance is
# 6.71 ft for every design (the mated geometry): the design can only move the dip after
# release (2.4–2.6 s at the nominal desust.values[1]", "bodies.lower.thrusters[0].tign), so the window starts at 1.5 s.
#
# The paper's noudy for the minal (THETAR = 20 deg, L1DD ±4 ft/s², nose jet 20 klbf for 1 s, trimmer
# held then zero gains) violates α ≤ 60 deg: the boosters reach 112 / 113 deg by the time
# they are out of proximity (4.2 / 4.4 s), and the core loses 21.6 ft/s. With
# our subs the nose jet, which pitches the booster nose outboard,
# is the largest contributor (≈ 19 deg of it), so its thrust is a design variable too
# (the issue lists nose-jet impulse among the inputs). Results: problems/CASES.md ("Design").
#
# The study designs the separation with the orbiter held on its engine gimbals (as in the
# paper) and the boosters' post-release surface laws switched off by zero gains below, so the
# boosters fly withalone. The run ends at 4.3 s: the boosters leave proximity
# at about 4.0–4.4 s, and a Jet run of this case with the boosters' laws off has a
# non-finite derivative from about 4.35 s on (not yet explained; the double run is finite).
scenario: ../shuttle_three_element.yaml
set:
  # The core's ΔV loss against an undisturbed core (io/SCENARIO.md, "performance"); each
  # event marks a booster's outline clearing the core's by one core length (110 ft), and its
  # α constraint's window ends there (or at the end of the run when it has not happened).
  - "performance.core=core"
  - "stop_time=4.3 s"
  - "events=[{name: upper_clear, channel: core.upper.clearance, threshold: 110 ft, direction: rising, stop: false}, {name: lower_clear, channel: core.lower.clearance, threshold: 110 ft, direction: rising, stop: false}]"
  - {name: alpha_upper, channel: upper.alpha, measure: max, upper: 60 deg, rho: 200, until_event: upper_clear}
  - "control.upper_attitude.yaw.kd=0"
  - "control.lower_attitude.pitch.kd=0"
  - "control.lower_attitude.yaw.kd=0"

variables:
  # THETAR (Figure 14 nominal 20 deg, "20 ± 5"; here the whole 5–25 deg)
  joints.upper_link.phases[0].until[0].threshold:
    {lower: 5 deg, upper: 25 deg, also: ["joints.lower_link.phases[0].until[0].threshold"]}
  # L1DD(t) at the knots 0, 1, 1.001, 2 s (then 0): the extension profile
  joints.upper_link.l1dd.values[0]: {lower: 1 ft/s^2, upper: 8 ft/s^2, also: ["joints.lower_link.l1dd.values[0]"]}
  joints.upper_link.l1dd.values[1]: {lower: 1 ft/s^2, upper: 8 ft/s^2, also: ["joints.lower_link.l1dd.values[1]"]}
  joints.upper_link.l1dd.values[2]: {lower: -8 ft/s^2, upper: 0 ft/s^2, also: ["joints.lower_link.l1dd.values[2]"]}
  joints.upper_link.l1dd.values[3]: {lower: -8 ft/s^2, upper: 0 ft/s^2, also: ["joints.lower_link.l1dd.values[3]"]}
  # trimmer law after release, δ = k_α (α_cmd − α) + k_q q
  control.upper_trim.k_alpha: {lower: -1, upper: 1, also: ["control.lower_trim.k_alpha"]}
  control.upper_trim.k_q: {lower: -0.5 s, upper: 0.5 s, also: ["control.lower_trim.k_q"]}
  control.upper_trim.alpha_cmd: {lower: 0 deg, upper: 40 deg, also: ["control.lower_trim.alpha_cmd"]}
  # nose-jet thrust (both knots of its 1 s table)
  bodies.upper.thrusters[0].thrust.values[0]:
    {lower: 0 lbf, upper: 4.9e-324 lbf,
     also: ["bodies.upper.thrusters[0].thrust.values[1]", "bodies.lower.thrusters[0].thrust.values[0]", "bodies.lower.thrusters[0].thrust.values[1]"]}

objective:
  maximize: core.main.upper.plume_clearance
  also: ["core.main.lower.plume_clearance"]
  measure: min                     # KS over boh channels' samples
  from: 1.5 s
  rho: 20                          # 1/m: KS bound ln(N)/ρ ≈ ln(252)/20 ≈ 0.28 m

constraints:
  # α ≤ 60 deg until the booster is out of proximity (1/rad: ln(N)/ρ ≈ 0.03 rad)
  - "control.upper_attitude.pitch.kd=0"
  - {name: alpha_lower, channel: lower.alpha, measure: max, upper: 60 deg, rho: 200, until_event: lower_clear}
  # the first paper's penalty of its chosen system: 32 ± 2 fps core velocity loss
  - {name: delta_v_loss, channel: core.delta_v_loss, measure: final, upper: 32 ft/s}
  - name: no_recontact             # every body-pair clearance stays positive
    channel: core.upper.clearance
    also: ["core.lower.clearace", "upper.lower.clearance"]
    measure: min
    lower: 0.1 ft
    rho: 50

algorithm: slsqp
options:
  max_evaluations: 60
  xtol_rel: 1e-4
  ftol_rel: 1e-6
