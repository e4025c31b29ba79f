# The first paper's three-element space shuttle separation (Lanfranco & Hurley,
# "Typical study results", Figures 12–16): an orbiter (core) with
# two boosters, upper (12 o'clock) and lower (6 o'clock), each on an actuated separation
# linkage (LC = 0, the displacement control member driving L1 with L1DD(t)), released at a
# hinge angle of 20 deg; the orbiter throttled at 35 %/s to 10 %; booster trimmer at −10 deg
# until release; nose jet fired at release (the notes of Figure 14); the orbiter held by its
# engine gimbals; each booster's three-axis law on its aerodynamic surfaces, fixed while
# attached and active from its release, holding it at high lift.
#
#   build/release/cli/sepsim run problems/shuttle_three_element.yaml -o out/shuttle
#
# From the paper: release angle 20 deg (Figure 14 nominal, "20 ± 5"), throttle 35 %/s to 10 %,
# trimmer −10 deg until release, nose jet at release, staging q nominal 50 psf (minimum 40);
# linkage lengths L1 = 8 ft, L2 = 18 ft, LA = 20 ft, LC = 0 are Appendix A's check geometry
# (Figure A-1 has LC = 10; LC = 0 makes it the actuated linkage).
# Assumed (ours): mass properties and thrust of Table 3's staging columns for the orbiter and
# both (depleted, "nearly identical") boosters; the flight condition of staging_mach4.yaml
# (Mach 4 at 49.1 psf — the HL-20 model stops at Mach 4, the paper stages at ~7,000 fps,
# 170,000 ft, Figure 12); 110 ft vehicles with HL-20 aerodynamics (see staging_mach4.yaml);
# the ILLUSTRATIVE increments of staging_mach4.yaml on both boosters (in the pair's frame, so
# one table serves the upper and the lower booster); L1DD = +4 ft/s² for 1 s then −4 ft/s²
# for 1 s (L1: 8 → 12 ft, at rest after 2 s);
# pivots inside the bodies so that the linkage assembles with the 1 ft gap of the other
# cases (at θ = 0, Q1 is 3.5 ft aft of and 7.19 ft outboard of P1: 3.5² + 7.19² = 8²,
# 16.5² + 7.19² = 18²); the trimmer is the HL-20's two wing flaps (model input DWFL, DWFR,
# trailing edge down +, so −10 deg is nose-up) held at −10 deg and returned to 0 at release
# by a pd_elevon controller with zero gains (actuator 0.1 s); the nose jet: 20,000 lbf for
# 1 s at station 5 ft, pushing the booster's nose outboard.
# Controls (the paper's structure, our gains; the paper gives none):
# * The orbiter holds its attitude on its two engine gimbals (assumptions 8, 19; Figure 5's
#   law, reference the cluster's initial attitude, assumption 18): pitch and yaw, K_D = 2,
#   K_R = 0.6 s, K_I = 0.2 1/s, servo 10 1/s, 20 deg/s, ±8 deg, as in abort_mach1p63.yaml.
#   Its authority falls with the throttle (10 % by 2.6 s).
# * Each booster: Figure 5's law on its surfaces (assumption 20), fixed while attached
#   (assumption 10) and active from its release ("the auxiliary aerodynamic controls must be
#   activated shortly following disengagement (to restrict α to 60 degrees or less)"; "the
#   boosters, upon disengagement, initiate a capture maneuver ... and trim to high lift").
#   "High lift" is ours: an attitude reference 30 deg nose-up of the flight path in each
#   booster's own pitch plane (α ≈ 30 deg in level flight; upper: pitch +30 deg, lower, rolled
#   180 deg: pitch −30 deg from NED). Pitch: the HL-20's four body flaps as one split-flap
#   elevator (`elevator`: δ > 0 the lower flaps trailing edge down, nose-down; δ < 0 the upper
#   flaps trailing edge up, nose-up; each pair's tables start at 0 deg, so the other pair
#   stays at 0), K_D = −2 (δ > 0 is a nose-down moment), K_R = 0.5 s, K_I = 0, servo 5 1/s,
#   30 deg/s, ±30 deg; yaw: the rudder (`rudder`, trailing edge left +, a nose-left moment),
#   K_D = −1, K_R = 0.5 s (the case is symmetric: yaw stays 0, so this sign is the rudder's
#   convention, not exercised here). Roll is not driven: the HL-20's roll surfaces are the two wing
#   flaps differentially, which are the trimmer here, and a model input takes one control.
#   The paper's later 180 deg roll of the upper booster (to lower its apogee, once clear) is
#   outside this 4 s run and not flown.
# * Pilot stations: the orbiter's near its nose, each booster pilot's 15 ft aft of the
#   booster's nose.

name: shuttle_three_element
description: first paper, three-element shuttle — two boosters on actuated linkages, THETAR 20 deg, orbiter throttle, trimmer, nose jet
stop_time: 4 s

earth: {shape: flat}
gravity: {model: constant}
atmosphere: {model: us1976}

bodies:
  core:
    mass: 485397 lbm                                   # Table 3, staging core (= abort core)
    inertia: {xx: 429000 slug*ft^2, yy: 10020000 slug*ft^2, zz: 10000000 slug*ft^2,
              xz: 25200 slug*ft^2}                     # Table 3, staging core (= abort core)
    cg: [53.0 ft, 0 ft, -0.5 ft]                       # Table 3
    aero:                                              # ours: HL-20 scaled to 110 ft (header)
      model: table                                    # NASA's HL-20 as our tables (scripts/export_hl20_tables.sh)
      file: ../data/aero/hl20_basic.yaml
      daveml_source: ../../shared/data/hl20/HL20_aero.dml   # flown instead with aero_source: daveml
      reference: {area: 4346 ft^2, span: 54.1 ft, chord: 110 ft,
                  moment_point: [59.4 ft, 0 ft, 0 ft]}
    engines:
      - {position: [108 ft, 6 ft, 0 ft], direction: [1, 0, 0], vacuum_thrust: 400400 lbf}   # Table 3 (staging)
      - {position: [108 ft, -6 ft, 0 ft], direction: [1, 0, 0], vacuum_thrust: 400400 lbf}  # Table 3 (staging)
    geometry:                                          # ours: a 110 ft body of 8 ft radius
      coordinates: reference
      outline:
        - capsule: {from: [8 ft, 0 ft, 0 ft], to: [102 ft, 0 ft, 0 ft], radius: 8 ft}
      pilot_stations:
        - {name: pilot, position: [15 ft, 0 ft, 3 ft]}   # ours: crew station near the nose
      plumes:
        - {name: main, exit: [110 ft, 0 ft, 0 ft], direction: [1, 0, 0], exit_radius: 4 ft,
           half_angle: 15 deg, length: 400 ft}           # ours: both nozzles as one cone
    throttle:                                          # Figure 14: throttled at 35 %/s to 10 %
      initial_level: 100 %
      command: {times: [0 s], values: [10 %]}
      rate_limit: 35 %/s
    initial:
      altitude: 138964 ft                              # ours: US 1976, Mach 4 at q = 49.1 psf (header)
      velocity_ned: [4216.4 ft/s, 0 ft/s, 0 ft/s]      # ours: 4 × 1,054.1 ft/s, level
  upper:
    mass: 94860 lbm                                    # Table 3, staging auxiliary
    inertia: {xx: 190500 slug*ft^2, yy: 4920000 slug*ft^2, zz: 4910000 slug*ft^2,
              xz: 149500 slug*ft^2}                    # Table 3, staging auxiliary
    cg: [68.3 ft, 0 ft, -2.6 ft]                       # Table 3
    aero:                                              # ours: HL-20 scaled to 110 ft (header)
      model: table                                    # NASA's HL-20 as our tables (scripts/export_hl20_tables.sh)
      file: ../data/aero/hl20_basic.yaml
      increments: [../data/aero/hl20_wing_flaps.yaml, ../data/aero/hl20_body_flaps.yaml,
                   ../data/aero/hl20_rudder.yaml]
      daveml_source: ../../shared/data/hl20/HL20_aero.dml   # flown instead with aero_source: daveml
      reference: {area: 4346 ft^2, span: 54.1 ft, chord: 110 ft,
                  moment_point: [59.4 ft, 0 ft, 0 ft]}
      controls: [trim, elevator, rudder]               # ours: wing flaps as the trimmer; body flaps, rudder (header)
      inputs: {DWFL+DWFR: control.trim, DBFLL+DBFLR+DBFUL+DBFUR: control.elevator,
               DRUD: control.rudder}
      interference:
        near_core:                            # ILLUSTRATIVE slender-body increments (header)
          relative_to: core
          table: ../data/aero/interference_illustrative.yaml
          reference_length: 110 ft
          blend: {inner: 1.9, outer: 2.1}
          mate: {dx_over_l: -0.13909}          # noses level: (x_cg,core − x_cg,aux)/L = (53.0 − 68.3)/110
    thrusters:
      - {position: [5 ft, 0 ft, 0 ft], direction: [0, 0, -1],      # ours: nose jet, outboard
         thrust: {times: [0 s, 1 s], values: [20000 lbf, 20000 lbf]},
         fire_event: upper_link.released}                        # Figure 14: fired at release
    geometry:                                          # ours: a 110 ft body of 6.5 ft radius
      coordinates: reference
      outline:
        - capsule: {from: [6.5 ft, 0 ft, 0 ft], to: [103.5 ft, 0 ft, 0 ft], radius: 6.5 ft}
      clearance_points:
        - {name: tail_lower, position: [110 ft, 0 ft, -6.5 ft]}   # the corner that swings towards the core
      pilot_stations:
        - {name: pilot, position: [15 ft, 0 ft, 2 ft]}   # ours: the booster pilot, near its nose

  lower:
    mass: 94860 lbm                                    # Table 3, staging auxiliary
    inertia: {xx: 190500 slug*ft^2, yy: 4920000 slug*ft^2, zz: 4910000 slug*ft^2,
              xz: 149500 slug*ft^2}                    # Table 3, staging auxiliary
    cg: [68.3 ft, 0 ft, -2.6 ft]                       # Table 3
    aero:                                              # ours: HL-20 scaled to 110 ft (header)
      model: table                                    # NASA's HL-20 as our tables (scripts/export_hl20_tables.sh)
      file: ../data/aero/hl20_basic.yaml
      increments: [../data/aero/hl20_wing_flaps.yaml, ../data/aero/hl20_body_flaps.yaml,
                   ../data/aero/hl20_rudder.yaml]
      daveml_source: ../../shared/data/hl20/HL20_aero.dml   # flown instead with aero_source: daveml
      reference: {area: 4346 ft^2, span: 54.1 ft, chord: 110 ft,
                  moment_point: [59.4 ft, 0 ft, 0 ft]}
      controls: [trim, elevator, rudder]               # ours: wing flaps as the trimmer; body flaps, rudder (header)
      inputs: {DWFL+DWFR: control.trim, DBFLL+DBFLR+DBFUL+DBFUR: control.elevator,
               DRUD: control.rudder}
      interference:
        near_core:                            # ILLUSTRATIVE slender-body increments (header)
          relative_to: core
          table: ../data/aero/interference_illustrative.yaml
          reference_length: 110 ft
          blend: {inner: 1.9, outer: 2.1}
          mate: {dx_over_l: -0.13909}          # noses level: (x_cg,core − x_cg,aux)/L = (53.0 − 68.3)/110
    thrusters:
      - {position: [5 ft, 0 ft, 0 ft], direction: [0, 0, -1],      # ours: nose jet, outboard
         thrust: {times: [0 s, 1 s], values: [20000 lbf, 20000 lbf]},
         fire_event: lower_link.released}                        # Figure 14: fired at release
    geometry:                                          # ours: a 110 ft body of 6.5 ft radius
      coordinates: reference
      outline:
        - capsule: {from: [6.5 ft, 0 ft, 0 ft], to: [103.5 ft, 0 ft, 0 ft], radius: 6.5 ft}
      clearance_points:
        - {name: tail_lower, position: [110 ft, 0 ft, -6.5 ft]}   # the corner that swings towards the core
      pilot_stations:
        - {name: pilot, position: [15 ft, 0 ft, 2 ft]}   # ours: the booster pilot, near its nose

clearance:
  recontact: {event: true, stop: false}

joints:
  - name: upper_link
    parent: core
    child: upper
    roll: 0 deg                                 # upper (12 o'clock) / lower (6 o'clock) booster
    parent_point: [100 ft, 0 ft, 4.0 ft]           # ours: P1 inside the core (header)
    child_point: [103.5 ft, 0 ft, -4.31 ft]      # ours: Q1 inside the booster (header)
    l1: 8 ft                                     # Appendix A check geometry
    l2: 18 ft
    la: 20 ft
    lc: 0 ft                                     # actuated linkage (one core pivot)
    l1dd: {times: [0 s, 1 s, 1.001 s, 2 s, 2.001 s],
           values: [4 ft/s^2, 4 ft/s^2, -4 ft/s^2, -4 ft/s^2, 0 ft/s^2]}   # ours
    phases:
      - {type: linkage, until: [{angle: 20 deg}]}   # THETAR = 20 deg (Figure 14 nominal)
      - {type: free}
  - name: lower_link
    parent: core
    child: lower
    roll: 180 deg                                 # upper (12 o'clock) / lower (6 o'clock) booster
    parent_point: [100 ft, 0 ft, -4.0 ft]           # ours: P1 inside the core (header)
    child_point: [103.5 ft, 0 ft, -4.31 ft]      # ours: Q1 inside the booster (header)
    l1: 8 ft                                     # Appendix A check geometry
    l2: 18 ft
    la: 20 ft
    lc: 0 ft                                     # actuated linkage (one core pivot)
    l1dd: {times: [0 s, 1 s, 1.001 s, 2 s, 2.001 s],
           values: [4 ft/s^2, 4 ft/s^2, -4 ft/s^2, -4 ft/s^2, 0 ft/s^2]}   # ours
    phases:
      - {type: linkage, until: [{angle: 20 deg}]}   # THETAR = 20 deg (Figure 14 nominal)
      - {type: free}

control:
  upper_trim:                                     # Figure 14: trimmer at −10 deg until release
    body: upper
    law: pd_elevon
    effector: surfaces
    surface: trim
    k_alpha: 0
    k_q: 0 s
    held: -10 deg
    actuator: {time_constant: 0.1 s}
    enable_event: upper_link.released
  lower_trim:                                     # Figure 14: trimmer at −10 deg until release
    body: lower
    law: pd_elevon
    effector: surfaces
    surface: trim
    k_alpha: 0
    k_q: 0 s
    held: -10 deg
    actuator: {time_constant: 0.1 s}
    enable_event: lower_link.released
  core_hold:                                      # the orbiter held by its engine gimbals (header)
    body: core
    law: three_axis
    effector: gimbal
    pitch: {kd: 2, kr: 0.6 s, ki: 0.2 1/s, servo_gain: 10 1/s, rate_limit: 20 deg/s, min: -8 deg, max: 8 deg}   # ours
    yaw: {kd: 2, kr: 0.6 s, ki: 0.2 1/s, servo_gain: 10 1/s, rate_limit: 20 deg/s, min: -8 deg, max: 8 deg}     # ours
  upper_attitude:                                 # booster law after release: high lift (header)
    body: upper
    law: three_axis
    effector: surfaces
    surfaces: {pitch: elevator, yaw: rudder}
    reference: [0 deg, 30 deg, 0 deg]             # ours: 30 deg nose-up of level flight
    pitch: {kd: -2, kr: 0.5 s, ki: 0 1/s, servo_gain: 5 1/s, rate_limit: 30 deg/s, min: -30 deg, max: 30 deg}   # ours
    yaw: {kd: -1, kr: 0.5 s, ki: 0 1/s, servo_gain: 5 1/s, rate_limit: 30 deg/s, min: -30 deg, max: 30 deg}     # ours
    enable_event: upper_link.released
  lower_attitude:                                 # booster law after release: high lift (header)
    body: lower
    law: three_axis
    effector: surfaces
    surfaces: {pitch: elevator, yaw: rudder}
    reference: [180 deg, -30 deg, 0 deg]          # ours: 30 deg nose-up in its own (rolled) axes
    pitch: {kd: -2, kr: 0.5 s, ki: 0 1/s, servo_gain: 5 1/s, rate_limit: 30 deg/s, min: -30 deg, max: 30 deg}   # ours
    yaw: {kd: -1, kr: 0.5 s, ki: 0 1/s, servo_gain: 5 1/s, rate_limit: 30 deg/s, min: -30 deg, max: 30 deg}     # ours
    enable_event: lower_link.released

integrator: {method: dopri5, rtol: 1e-9, atol: 1e-9}
output: {interval: 0.02 s, units: us}
