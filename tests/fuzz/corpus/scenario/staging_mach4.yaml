# The first paper's normal staging maneuver (Lanfranco & Hurley;
# Table 3 staging columns as reconstructed from the paper's interleaved text columns; the paper's Figure 11
# captive trajectory at the tunnel's Mach 4): two-element cluster, simple aft hinge, release at
# THETAR = 10 deg.
#
#   build/release/cli/sepsim run problems/staging_mach4.yaml -o out/staging
#
# From the paper (Table 3, staging columns): weights 485,397 lb (core) and 94,860 lb (the
# depleted auxiliary); CGs 53.0 and 68.3 ft aft of the nose, 0.5 and 2.6 ft below the
# reference waterline; Ixx, Iyy, Izz, Ixz; thrust 400,400 lb per nozzle, two nozzles on the
# core; q = 49.1 psf; release angle 10 deg (the text: "a release angle of 10 degrees and a
# pitch rate of 20 degrees per second"); the core held by its engine gimbals (assumptions 8,
# 19: the three-axis law of Figure 5, reference the cluster's initial attitude, assumption 18).
#
# Flight condition (ours): the paper flies Mach 7 at 163,000 ft (6,883 fps) but its
# aerodynamics are the tunnel's Mach 4. We run Mach 4 at q = 49.1 psf in the US 1976
# atmosphere: p = q/(0.7 M²) = 4.384 psf, reached at 138,964 ft geometric (42.356 km), where
# a = 1,054.1 ft/s, so V = 4,216.4 ft/s (checked on the run: core.mach 4.00, core.qbar 49.1).
#
# Assumed where the paper is silent (ours, not the paper's): as in abort_mach1p63.yaml —
# 110 ft vehicles, HL-20 aerodynamics scaled to 110 ft (S = 4,346 ft², b = 54.1 ft,
# c̄ = 110 ft, moment point at station 59.4 ft), pivots at station 103.5 ft on the core's upper
# and the auxiliary's lower skin (the auxiliary's CG is 35.2 ft forward of and 4.4 ft above
# its pivot), engines at station 108 ft ±6 ft, capsule outlines, level flight at α = 0.
# The auxiliary feels the ILLUSTRATIVE interference increments of
# data/aero/interference_illustrative.yaml (not measured: a slender-body estimate for these
# outlines, sim/aero/TABLES.md; about ±0.001 in ΔCm, an order below the paper's Figures 8–9),
# fading to zero between 1.9 and 2.1 body lengths.
# The core's attitude law and the pilot stations are those of abort_mach1p63.yaml (gains
# ours: K_D = 2, K_R = 0.6 s, K_I = 0.2 1/s, servo 10 1/s, 20 deg/s, ±8 deg on both engine
# gimbals; the booster pilot 15 ft aft of the booster's nose). The booster has no law: the
# paper's Figure 11 shows its motion with no recovery in the interval.

name: staging_mach4
description: first paper, staging maneuver at the tunnel's Mach 4, q = 49.1 psf — two-element cluster, aft hinge, THETAR 10 deg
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
    initial:
      altitude: 138964 ft                              # ours: US 1976, Mach 4 at q = 49.1 psf (header)
      velocity_ned: [4216.4 ft/s, 0 ft/s, 0 ft/s]      # ours: 4 × 1,054.1 ft/s, level
  aux:
    mass: 94860 lbm                                    # Table 3, staging auxiliary
    inertia: {xx: 190500 slug*ft^2, yy: 4920000 slug*ft^2, zz: 4910000 slug*ft^2,
              xz: 149500 slug*ft^2}                    # Table 3, staging auxiliary
    cg: [68.3 ft, 0 ft, -2.6 ft]                       # Table 3
    aero:                                              # ours: HL-20 scaled to 110 ft (header)
      model: table                                    # NASA's HL-20 as our tables (scripts/export_hl20_tables.sh)
      file: ../data/aero/hl20_basic.yaml
      daveml_source: ../../shared/data/hl20/HL20_aero.dml   # flown instead with aero_source: daveml
      reference: {area: 4346 ft^2, span: 54.1 ft, chord: 110 ft,
                  moment_point: [59.4 ft, 0 ft, 0 ft]}
      interference:
        near_core:                            # ILLUSTRATIVE slender-body increments (header)
          relative_to: core
          table: ../data/aero/interference_illustrative.yaml
          reference_length: 110 ft
          blend: {inner: 1.9, outer: 2.1}
          mate: {dx_over_l: -0.13909}          # noses level: (x_cg,core − x_cg,aux)/L = (53.0 − 68.3)/110
    geometry:                                          # ours: a 110 ft body of 6.5 ft radius
      coordinates: reference
      outline:
        - capsule: {from: [6.5 ft, 0 ft, 0 ft], to: [103.5 ft, 0 ft, 0 ft], radius: 6.5 ft}
      clearance_points:
        - {name: tail_lower, position: [110 ft, 0 ft, -6.5 ft]}   # the corner that swings towards the core
      pilot_stations:
        - {name: pilot, position: [15 ft, 0 ft, 2 ft]}   # ours: the booster pilot, near its nose

clearance:
  recontact: {event: true, stop: false}          # reported in summary.json, the run goes on

joints:
  - name: aux_hinge
    parent: core
    child: aux
    roll: 0 deg                                  # the auxiliary above the core (12 o'clock)
    parent_point: [103.5 ft, 0 ft, 8.5 ft]       # ours: core upper skin, 50.5 ft aft of its CG
    child_point: [103.5 ft, 0 ft, -7.0 ft]       # ours: auxiliary lower skin under its aft dome centre, 35.2 ft aft of its CG
    type: revolute                               # simple aft hinge ...
    release_angle: 10 deg                        # ... released at THETAR = 10 deg (the paper, staging)

control:
  core_hold:                                     # the core held by its engine gimbals (assumptions 8, 19)
    body: core
    law: three_axis
    effector: gimbal
    pitch: {kd: 2, kr: 0.6 s, ki: 0.2 1/s, servo_gain: 10 1/s, rate_limit: 20 deg/s, min: -8 deg, max: 8 deg}   # ours (header)
    yaw: {kd: 2, kr: 0.6 s, ki: 0.2 1/s, servo_gain: 10 1/s, rate_limit: 20 deg/s, min: -8 deg, max: 8 deg}     # ours (header)

integrator: {method: dopri5, rtol: 1e-9, atol: 1e-9}
output: {interval: 0.02 s, units: us}
