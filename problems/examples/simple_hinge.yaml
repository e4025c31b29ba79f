# Simple hinge: a core and one auxiliary on an aft hinge (interlocking hinge), released at
# THETA = THETAR = 20 deg, in vacuum. The first paper's staging case (Lanfranco & Hurley,
# Table 3 as reconstructed from the paper's interleaved text columns) gives
# the masses, inertias, CGs and the 20 deg/s relative pitch rate; THETAR = 20 deg is the
# nominal of its three-element study ("hinge release angle 20 ± 5°"). The paper gives no
# pivot positions: the ones below are ours (a core of ~8 ft radius, an auxiliary of ~5 ft).
#
# The core's thrust (Table 3: 2 × 400,400 lb) is left out, so that this stays a pure hinge
# release (engines: problems/abort_mach1p63.yaml). The hinge is driven by the relative rate
# instead (theta_rate, Table 3's 20 deg/s). Uniform gravity acts on both bodies alike, so
# it does not change θ(t); the atmosphere is off (vacuum: no aerodynamic forces).
#
#   sepsim run problems/examples/simple_hinge.yaml -o /tmp/hinge
#   sepsim params problems/examples/simple_hinge.yaml | grep joints
#   sepsim run problems/examples/simple_hinge.yaml -o /tmp/hinge25 \
#       --set "joints.aux_hinge.release_angle=25 deg"
#
# Channels: aux_hinge.theta, .theta_rate, .phase, .force_parent_x|y|z (core axes),
# .force_child_* (auxiliary axes), .force_joint_* (hinge axes), .moment_*, .drift_*, and
# the relative placement core.aux.dx|dy|dz, .dphi|dtheta|dpsi (see io/SCENARIO.md).

name: simple_hinge
description: core + one auxiliary on an aft hinge, released at 20 deg, vacuum
stop_time: 3 s

earth:
  shape: flat                  # a separation study: a local non-rotating frame
gravity:
  model: constant              # uniform: no effect on the relative motion
atmosphere:
  model: none                  # vacuum

bodies:
  core:
    mass: 485397 lbm                                   # Table 3, staging core weight 485,397 lb
    inertia: {xx: 429000 slug*ft^2, yy: 10020000 slug*ft^2, zz: 10000000 slug*ft^2,
              xz: 25200 slug*ft^2}                     # Table 3, staging core
    cg: [53.0 ft, 0 ft, -0.5 ft]                       # Table 3: 53.0 ft aft of the nose, WL -0.5 ft
    initial:
      altitude: 163000 ft                              # Table 3, staging altitude
      velocity_ned: [6883 ft/s, 0 ft/s, 0 ft/s]        # Table 3, staging velocity, level flight north
  aux:
    mass: 94860 lbm                                    # Table 3, staging auxiliary weight 94,860 lb
    inertia: {xx: 190500 slug*ft^2, yy: 4920000 slug*ft^2, zz: 4910000 slug*ft^2,
              xz: 149500 slug*ft^2}                    # Table 3, staging auxiliary
    cg: [68.3 ft, 0 ft, -2.6 ft]                       # Table 3: 68.3 ft aft of its nose, WL -2.6 ft
    # no initial: the hinge places the auxiliary (assemble: true)

mechanism:
  drift: auto                    # the default: projection after every step (dopri5); see io/SCENARIO.md

joints:
  - name: aux_hinge
    parent: core
    child: aux
    roll: 0 deg                                  # AHINGE: the auxiliary at 12 o'clock (above the core)
    parent_point: [100 ft, 0 ft, 8.0 ft]         # ours: core skin (WL +8 ft, towards the auxiliary), 47 ft aft of the core CG
    child_point: [100 ft, 0 ft, -7.6 ft]         # ours: auxiliary skin (5 ft towards the core from its CG), 31.7 ft aft of its CG
    theta: 0 deg                                 # attached parallel to the core
    theta_rate: 20 deg/s                         # Table 3 / README: 20 deg/s relative pitch rate
    type: revolute                               # interlocking hinge: a pin joint ...
    release_angle: 20 deg                        # ... until THETA >= THETAR (three-element study nominal), then free

events:
  - name: half_way                               # a joint channel as an event (not stopping)
    channel: aux_hinge.theta
    threshold: 10 deg
    direction: rising
    stop: false

integrator:
  method: dopri5
  rtol: 1e-10
  atol: 1e-10
  event_tolerance: 1e-12 s

output:
  interval: 0.05 s
  units: us
