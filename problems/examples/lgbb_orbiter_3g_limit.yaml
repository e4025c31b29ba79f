# The second paper's LGBB orbiter from staging on its own engine, throttled so that its
# sensed acceleration stays at the paper's 3 g limit (control law acceleration_limit), in
# vacuum without gravity: a check of the limit on the paper's numbers, not the mission.
#
# Sources (second paper):
#   Table 4, item 4: acceleration limit of 3 g;
#   Table 2 "at staging", orbiter column: total weight 2,896,596 lbm, dry weight 576,602 lbm,
#     propellant 2,319,994 lbm, xcg 114.2 ft, Ixx 20,800,000, Iyy = Izz 244,000,000 slug ft²;
#   Table 1: Isp (vacuum) 453.5 s, A_exit 400.8 ft², thrust 3,598,296 lbf at sea level (SLS).
# Ours:
#   * vacuum thrust = SLS thrust + p_SL · A_exit = 3,598,296 lbf + 2,116.22 psf · 400.8 ft²
#     = 4,446,469 lbf (as problems/examples/lgbb_booster_vacuum_burn.yaml);
#   * the dry inertia: not in the paper; the staging values scaled by dry / total weight
#     (0.19906): Ixx 4,140,000, Iyy = Izz 48,570,000 slug ft²; the dry CG equal to the full one;
#   * the engine station 260 ft on the axis (no moment), the start at rest in the
#     simulation frame.
# Expected (tests/acceleration_limit_test.cc checks the law against its closed form):
#   full thrust, ṁ = 4,446,469 / 453.5 = 9,804.9 lbm/s, until T/m = 3 g at m = 1,482,156 lbm,
#   t = 144.3 s (event limit.engaged); then 3 g (1 + 1.3e-4: the follower's lag τ_f·3/Isp)
#   with m = 1,482,156 · exp(−3 (t − 144.3 s) / 453.5 s) lbm to the burnout at ≈ 287 s;
#   Δv = Isp g0 ln(2,896,596 / 576,602) = 23,551 ft/s whatever the throttle did.
name: lgbb_orbiter_3g_limit
stop_time: 300 s
atmosphere: {model: none}
gravity: {g0: 0}
bodies:
  orbiter:
    mass: 2896596 lbm                     # Table 2, every tank full
    cg: [114.2 ft, 0 ft, 0 ft]
    inertia: {xx: 20800000 slug*ft^2, yy: 244000000 slug*ft^2, zz: 244000000 slug*ft^2}
    tanks:
      - {name: orbiter_main, capacity: 2319994 lbm}
    empty:
      cg: [114.2 ft, 0 ft, 0 ft]
      inertia: {xx: 4140000 slug*ft^2, yy: 48570000 slug*ft^2, zz: 48570000 slug*ft^2}
    engines:
      - position: [260 ft, 0 ft, 0 ft]
        direction: [1, 0, 0]
        vacuum_thrust: 4446469 lbf
        exit_area: 400.8 ft^2
        isp: 453.5 s
        tank: orbiter_main
control:
  three_g:
    body: orbiter
    law: acceleration_limit
    a_max: 3 g0                           # Table 4
output:
  interval: 1 s
  units: us
