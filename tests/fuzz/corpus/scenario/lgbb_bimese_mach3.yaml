# The second paper's Mach 3 stage separation of the LGBB bimese two-stage-to-orbit vehicle
# (NASA, "End-to-end simulation of launch vehicle trajectories including stage separation
# dynamics", POST2 with the Constraint Force Equation method): the isolated case compared with ConSep/ADAMS (Tables 6 and 7, Figures 16–17).
#
#   build/release/cli/sepsim run problems/lgbb_bimese_mach3.yaml -o out/lgbb
#
# From the paper:
# * Table 6: orbiter 2,909,000 lbm, thrust 4,879,000 lbf, x_cg 130.0 ft, Ixx 20.9e6,
#   Iyy = Izz 245e6 slug ft²; booster 300,000 lbm, no thrust, x_cg 197.6 ft, Ixx 3.36e6,
#   Iyy = Izz 39.4e6 slug ft².
# * Table 7: Mach 3.0, 85,000 ft, relative velocity 2,921.6 ft/s, relative flight-path angle
#   53.0 deg, α = 0 (so pitch = 53 deg), q = 287.8 psf (the US 1976 atmosphere at 85,000 ft
#   gives Mach 3.0 and q ≈ 288 psf at this velocity; checked on the run).
# * L_ref = 260.1 ft (the vehicle length); booster rolled 180 deg relative to the orbiter;
#   joint fixed → revolute at staging → free at 1.0 deg relative pitch; proximity
#   aerodynamics to 2.1 vehicle lengths; PD elevon control of both (Table 5):
#   δ = K_α (α_cmd − α) + K_q q, booster K_α = −15, K_q = 38, α_cmd = 5 deg; orbiter K_α =
#   −15, K_q = 28, α_cmd = 0; elevon range −30 … 20 deg; no feed-forward bias.
# * Table 7 is the staging condition: the fixed joint becomes revolute at the start (t = 0).
# Read from the paper (units it does not print):
# * Table 5's gains are per radian: δ [deg] = K_α (α_cmd − α) [rad] + K_q q [rad/s]
#   (K_α = −15 deg/rad, K_q = 38 and 28 deg·s/rad). Read as deg/deg, K_α × 5 deg = −75 deg
#   saturates the booster's elevon at −30 deg from the start; per radian the elevons move a
#   few degrees (within ±4 deg here), gains of the usual size for a PD pitch loop. (With our
#   substitute aerodynamics the orbiter's α still drifts to 7 deg by 6 s: problems/CASES.md.)
# Assumed (ours, the paper is silent or its data are not available to us):
# * Aerodynamics: the LGBB database is not public; NASA's HL-20 model (DAVE-ML) for both,
#   scaled to 260.1 ft: S = 286.45 ft² × (260.1/28.24)² = 24,300 ft², b = 13.89 × 9.210 =
#   127.9 ft, c̄ = 260.1 ft; the moment point at each vehicle's CG, so that each has the
#   HL-20's static margin (the HL-20 data are about its design CG; at 54 % of the length
#   the booster, whose CG is at 76 %, is violently unstable and tumbles into the orbiter);
#   the elevons are the HL-20's two wing flaps (inputs DWFL, DWFR, trailing edge down +).
# * Proximity aerodynamics: the booster feels the ILLUSTRATIVE increments of
#   data/aero/interference_lgbb_illustrative.yaml (not the LGBB database; a slender-body
#   estimate for these outlines, sim/aero/TABLES.md), read in the pair's frame (so for the
#   booster below the orbiter they act as for an auxiliary above a core), fading out between
#   1.9 and 2.1 L_ref. Channels booster.proximity.dx_over_l, .dz_over_l: the paper's
#   Δx/L_ref, Δz/L_ref (Figures 14 and 16).
# * Geometry: capsules of 12 ft radius over the 260.1 ft length, 1 ft apart; vertical CGs on
#   the reference line; the rear attachment at station 248 ft (the aft dome centre), on the
#   facing skins; the orbiter's thrust along its x axis through the CG line at station 258 ft.
# * The orbiter's thrust along its axis, through its CG (staging at the start, the pair is
#   released within half a second, so the mated stack's CG does not matter).
# * The run lasts 6 s (the paper's Figure 16 shows 6 s after separation).
# Results, and one run per alternative choice (the increment's sign, the gains' units,
# staging at 0.5 s, the thrust-line offset): problems/CASES.md.

name: lgbb_bimese_mach3
description: second paper, LGBB bimese Mach 3 staging — fixed → revolute at staging (Table 7) → free at 1 deg, PD elevons
stop_time: 6 s

earth: {shape: flat}
gravity: {model: constant}
atmosphere: {model: us1976}

bodies:
  orbiter:
    mass: 2909000 lbm                                  # Table 6
    inertia: {xx: 20900000 slug*ft^2, yy: 245000000 slug*ft^2, zz: 245000000 slug*ft^2}  # Table 6
    cg: [130.0 ft, 0 ft, 0 ft]                         # Table 6 (x_cg); ours: on the reference line
    aero:                                              # ours: HL-20 scaled to 260.1 ft (header)
      model: table                                    # NASA's HL-20 as our tables (scripts/export_hl20_tables.sh)
      file: ../data/aero/hl20_basic.yaml
      increments: [../data/aero/hl20_wing_flaps.yaml]
      daveml_source: ../../shared/data/hl20/HL20_aero.dml   # flown instead with aero_source: daveml
      reference: {area: 24300 ft^2, span: 127.9 ft, chord: 260.1 ft,
                  moment_point: [130.0 ft, 0 ft, 0 ft]}      # ours: at the CG (header)
      controls: [elevon]
      inputs: {DWFL+DWFR: control.elevon}
    engines:
      - {position: [258 ft, 0 ft, 0 ft], direction: [1, 0, 0], vacuum_thrust: 4879000 lbf}  # Table 6 (total); ours: through the orbiter's CG
    geometry:
      coordinates: reference
      outline:
        - capsule: {from: [12 ft, 0 ft, 0 ft], to: [248.1 ft, 0 ft, 0 ft], radius: 12 ft}
      plumes:
        - {name: main, exit: [260.1 ft, 0 ft, 0 ft], direction: [1, 0, 0], exit_radius: 8 ft,
           half_angle: 15 deg, length: 800 ft}         # ours
    initial:
      altitude: 85000 ft                               # Table 7
      velocity_ned: [1758.3 ft/s, 0 ft/s, -2333.3 ft/s]   # Table 7: 2,921.6 ft/s at γ = 53.0 deg
      euler: {pitch: 53 deg}                           # Table 7: α = 0
  booster:
    mass: 300000 lbm                                   # Table 6
    inertia: {xx: 3360000 slug*ft^2, yy: 39400000 slug*ft^2, zz: 39400000 slug*ft^2}    # Table 6
    cg: [197.6 ft, 0 ft, 0 ft]                         # Table 6
    aero:
      model: table                                    # NASA's HL-20 as our tables (scripts/export_hl20_tables.sh)
      file: ../data/aero/hl20_basic.yaml
      increments: [../data/aero/hl20_wing_flaps.yaml]
      daveml_source: ../../shared/data/hl20/HL20_aero.dml   # flown instead with aero_source: daveml
      reference: {area: 24300 ft^2, span: 127.9 ft, chord: 260.1 ft,
                  moment_point: [197.6 ft, 0 ft, 0 ft]}      # ours: at the CG (header)
      controls: [elevon]
      inputs: {DWFL+DWFR: control.elevon}
      interference:
        proximity:                                     # ILLUSTRATIVE (header)
          relative_to: orbiter
          table: ../data/aero/interference_lgbb_illustrative.yaml
          reference_length: 260.1 ft                   # L_ref
          blend: {inner: 1.9, outer: 2.1}              # the paper: database to 2.1 L_ref
          mate: {dx_over_l: -0.2599}                   # noses level: (130.0 − 197.6)/260.1
    geometry:
      coordinates: reference
      outline:
        - capsule: {from: [12 ft, 0 ft, 0 ft], to: [248.1 ft, 0 ft, 0 ft], radius: 12 ft}
      clearance_points:
        - {name: tail, position: [260.1 ft, 0 ft, -12 ft]}   # the corner that swings towards the orbiter

clearance:
  recontact: {event: true, stop: false}

joints:
  - name: attach
    parent: orbiter
    child: booster
    roll: 180 deg                                # the paper: booster rolled 180 deg (6 o'clock)
    parent_point: [248.1 ft, 0 ft, -12.5 ft]     # ours: rear attachment, orbiter's facing skin
    child_point: [248.1 ft, 0 ft, -12.5 ft]      # ours: booster's facing skin
    phases:
      - {type: fixed, until: [{time: 0 s}]}      # the paper: staging at the Table 7 state
      - {type: revolute, until: [{angle: 1 deg}]}   # the paper: free at 1.0 deg relative pitch
      - {type: free}

control:
  booster_elevon:                                # Table 5
    body: booster
    law: pd_elevon
    effector: surfaces
    surface: elevon
    k_alpha: -15 deg/rad                         # per radian (header)
    k_q: 38 deg*s/rad
    alpha_cmd: 5 deg
    min: -30 deg                                 # the paper: elevon data −30 … 20 deg
    max: 20 deg
  orbiter_elevon:                                # Table 5
    body: orbiter
    law: pd_elevon
    effector: surfaces
    surface: elevon
    k_alpha: -15 deg/rad
    k_q: 28 deg*s/rad
    alpha_cmd: 0 deg
    min: -30 deg
    max: 20 deg

integrator: {method: dopri5, rtol: 1e-9, atol: 1e-9}
output: {interval: 0.02 s, units: us}
