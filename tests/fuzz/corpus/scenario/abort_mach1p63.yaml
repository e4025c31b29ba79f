# The first paper's abort maneuver (Lanfranco & Hurley, Table 3 as
# reconstructed from the paper's interleaved text columns): a two-element cluster at Mach 1.63 — the core
# (orbiter) thrusting on its two abort engines and holding its attitude on their gimbals,
# the auxiliary on a simple aft hinge that releases when its angle of attack reaches 20 deg.
#
#   build/release/cli/sepsim run problems/abort_mach1p63.yaml -o out/abort
#   build/release/cli/sepsim run problems/abort_mach1p63.yaml -o out/abort_vacuum \
#       --set "atmosphere.model=none" --set "stop_time=6 s" \
#       --set "joints.aux_hinge.phases[0].until[0]={angle: 20 deg}"   # the paper's passive
#                                            # scheme: thrust alone, released on the hinge angle
#
# From the paper (Table 3, abort columns): flight condition 49,000 ft, 1,550 ft/s, q = 458 psf
# (US 1976 at 49,000 ft gives ρ = 0.000381 slug/ft³ → q = 458 psf: the table's density
# 0.012282 lb/ft³ is the same); weights 485,397 lb (core) and 382,000 lb (auxiliary); CGs
# 53.0 and 58.5 ft aft of the nose, 0.5 and 0.8 ft below the reference waterline; Ixx, Iyy,
# Izz, Ixz; thrust 294,301 lb per nozzle, two nozzles on the core, none on the auxiliary;
# release when the booster's angle of attack reaches 20 deg (the text of Figure 10: "rotate
# about the hinge until it attains an angle of attack of 20 degrees"); the core "supported
# (accelerated) and controlled rotationally by its main ascent rocket engines" (assumption 8,
# 19: the three-axis law of Figure 5 on the engine gimbals, attitude reference the cluster's
# initial attitude, assumption 18); no control on the booster ("recovers from the maneuver
# without requiring aerodynamic control"); the pilot's g is the booster pilot's.
#
# Assumed where the paper is silent (ours, not the paper's):
# * Both vehicles are 110 ft long (the CGs at 48 % and 53 % of the length); the pivots are at
#   station 103.5 ft (the centre of the auxiliary's aft dome: a pivot further forward, at 100 ft,
#   swings the aft dome 0.05 m into the core by 20°), on the core's upper skin (WL +8.5 ft)
#   and the auxiliary's lower skin (WL −7.0 ft): the auxiliary's CG is 45 ft forward of and
#   6.2 ft above the pivot, so the core's thrust (inertia) and the auxiliary's lift both turn
#   its nose outboard. The engines are at station 108 ft, ±6 ft butt line, thrusting along +x.
# * Aerodynamics: NASA's HL-20 lifting-body model (DAVE-ML, TM-107580, valid to Mach 4) for
#   both bodies, scaled to the 110 ft length: S = 286.45 ft² × (110/28.24)² = 4,346 ft²,
#   b = 13.89 ft × 3.895 = 54.1 ft, c̄ = 110 ft, moment reference at 54 % of the length
#   (station 59.4 ft, the HL-20's XRP). Flaps and rudder at the model's initial values (0).
# * Interference: the ILLUSTRATIVE increments of data/aero/interference_illustrative.yaml, a
#   slender-body estimate for these outlines (sim/aero/TABLES.md; ΔCm about ±0.001, an order
#   below the paper's Figure 8, which is not legible in the OCR text), in the pair's frame.
# * Outlines: capsules of 8 ft (core) and 6.5 ft (auxiliary) radius over the 110 ft length,
#   1 ft apart when attached; the auxiliary's lower tail corner as a clearance point; one plume
#   cone (15° half-angle) for the core's two nozzles; a pilot station near the core's nose.
# * Attached flight at α = 0 (level, pitch 0), no rates: the paper's initial attitude is not
#   given in the text we have.
# * The core's attitude law (the paper gives its structure, Figure 5, not its gains): pitch
#   and yaw on both engine gimbals (gimbal_gain −1: the engines are aft of the CG), K_D = 2,
#   K_R = 0.6 s, K_I = 0.2 1/s, servo 10 1/s, 20 deg/s, ±8 deg. With the gimbal moment
#   T·l = 2 × 294,301 lbf × 55 ft and the core's I_yy the pitch loop is ω_n ≈ 2.5 rad/s,
#   ζ ≈ 0.8 for the core alone (the attached booster adds inertia: slower). Roll has no
#   gimbal effector (one gimbal per engine, no differential): its channel drives nothing.
# * Pilot stations: the core's near its nose, and the booster pilot's near the booster's
#   nose (15 ft aft of it, 2 ft above its reference waterline).

name: abort_mach1p63
description: first paper, abort maneuver at Mach 1.63 — two-element cluster, aft hinge, THETAR 20 deg
stop_time: 3 s

earth: {shape: flat}
gravity: {model: constant}
atmosphere: {model: us1976}

bodies:
  core:
    mass: 485397 lbm                                   # Table 3, abort core
    inertia: {xx: 429000 slug*ft^2, yy: 10020000 slug*ft^2, zz: 10000000 slug*ft^2,
              xz: 25200 slug*ft^2}                     # Table 3, abort core
    cg: [53.0 ft, 0 ft, -0.5 ft]                       # Table 3
    aero:                                              # ours: HL-20 scaled to 110 ft (header)
      model: table                                    # NASA's HL-20 as our tables (scripts/export_hl20_tables.sh)
      file: ../data/aero/hl20_basic.yaml
      daveml_source: ../../shared/data/hl20/HL20_aero.dml   # flown instead with aero_source: daveml
      reference: {area: 4346 ft^2, span: 54.1 ft, chord: 110 ft,
                  moment_point: [59.4 ft, 0 ft, 0 ft]}
    engines:
      - {position: [108 ft, 6 ft, 0 ft], direction: [1, 0, 0], vacuum_thrust: 294301 lbf}   # Table 3
      - {position: [108 ft, -6 ft, 0 ft], direction: [1, 0, 0], vacuum_thrust: 294301 lbf}  # Table 3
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
      altitude: 49000 ft                               # Table 3
      velocity_ned: [1550 ft/s, 0 ft/s, 0 ft/s]        # Table 3: 1,550 fps, level
  aux:
    mass: 382000 lbm                                   # Table 3, abort auxiliary
    inertia: {xx: 280000 slug*ft^2, yy: 8030000 slug*ft^2, zz: 8000000 slug*ft^2,
              xz: 59000 slug*ft^2}                     # Table 3, abort auxiliary
    cg: [58.5 ft, 0 ft, -0.8 ft]                       # Table 3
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
          mate: {dx_over_l: -0.05}          # noses level: (53.0 − 58.5)/110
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
    child_point: [103.5 ft, 0 ft, -7.0 ft]       # ours: auxiliary lower skin under its aft dome centre, 45 ft aft of its CG
    phases:                                      # simple aft hinge, released at booster α = 20 deg (the paper)
      - {type: revolute, until: [{channel: aux.alpha, threshold: 20 deg}]}
      - {type: free}

control:
  core_hold:                                     # the core held by its engine gimbals (assumptions 8, 19)
    body: core
    law: three_axis
    effector: gimbal
    pitch: {kd: 2, kr: 0.6 s, ki: 0.2 1/s, servo_gain: 10 1/s, rate_limit: 20 deg/s, min: -8 deg, max: 8 deg}   # ours (header)
    yaw: {kd: 2, kr: 0.6 s, ki: 0.2 1/s, servo_gain: 10 1/s, rate_limit: 20 deg/s, min: -8 deg, max: 8 deg}     # ours (header)

integrator: {method: dopri5, rtol: 1e-9, atol: 1e-9}
output: {interval: 0.02 s, units: us}
