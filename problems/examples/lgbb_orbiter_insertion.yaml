# The second paper's insertion cutoff on the LGBB orbiter: from the staging speed, on its own
# engine under the 3 g limit, the engine is cut when the inertial speed reaches the orbital
# speed (a model event on orbiter.inertial_speed that commands the engine's cutoff). In
# vacuum without gravity: a check of the cutoff on the paper's numbers, not the ascent (the
# paper's orbiter also climbs to 50 nmi against gravity and drag, which this file leaves out).
#
# Sources (second paper):
#   "Once the specified orbital velocity was reached (25,855 ft/sec), the orbiter engine was
#     turned off" (section III; Table 4, item 8);
#   Table 3: relative velocity at staging 3,741.0 ft/s (here the initial inertial speed);
#   Table 4, item 4: acceleration limit of 3 g;
#   Table 2 "at staging", orbiter: total weight 2,896,596 lbm, dry weight 576,602 lbm,
#     propellant 2,319,994 lbm, xcg 114.2 ft, Ixx 20,800,000, Iyy = Izz 244,000,000 slug ft²;
#   Table 1: Isp (vacuum) 453.5 s, A_exit 400.8 ft², thrust 3,598,296 lbf SLS.
# Ours (as problems/examples/lgbb_orbiter_3g_limit.yaml): vacuum thrust 4,446,469 lbf
#   (SLS + p_SL A_exit), the dry inertia scaled by dry / total weight, the engine on the axis;
#   the cutoff's tail-off: linear over 0.1 s (the paper gives none).
# Expected: the limit engages at 144.26 s (13,517 ft/s); 3 g to the cutoff at ≈ 272 s
#   (speed 25,855 ft/s: Δv = 22,114 ft/s of the 23,551 ft/s the propellant holds), then the
#   tail-off adds ≈ 5 ft/s (the limit lets go in it: three_g.disengaged) and ≈ 59,500 lbm of
#   propellant are left (tests in io/scenario_propulsion_test.cc; the cutoff against the
#   closed form in tests/insertion_cutoff_test.cc).
name: lgbb_orbiter_insertion
stop_time: 300 s
atmosphere: {model: none}
gravity: {g0: 0}
bodies:
  orbiter:
    mass: 2896596 lbm
    cg: [114.2 ft, 0 ft, 0 ft]
    inertia: {xx: 20800000 slug*ft^2, yy: 244000000 slug*ft^2, zz: 244000000 slug*ft^2}
    tanks:
      - {name: orbiter_main, capacity: 2319994 lbm}
    empty:
      cg: [114.2 ft, 0 ft, 0 ft]
      inertia: {xx: 4140000 slug*ft^2, yy: 48570000 slug*ft^2, zz: 48570000 slug*ft^2}
    initial: {velocity_ned: [3741.0 ft/s, 0 ft/s, 0 ft/s]}   # along the body axis
    engines:
      - position: [260 ft, 0 ft, 0 ft]
        direction: [1, 0, 0]
        vacuum_thrust: 4446469 lbf
        exit_area: 400.8 ft^2
        isp: 453.5 s
        tank: orbiter_main
        cutoff: {type: linear, event: insertion, time_constant: 0.1 s}
control:
  three_g: {body: orbiter, law: acceleration_limit, a_max: 3 g0}
events:
  - {name: insertion, channel: orbiter.inertial_speed, threshold: 25855 ft/s,
     direction: rising, stop: false}
output:
  interval: 1 s
  units: us
