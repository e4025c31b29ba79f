# A core with five auxiliaries at 72° spacing, each on its own simple aft hinge and released
# independently at a different hinge angle — the first paper's N-body program ("as many as
# five auxiliary (booster) elements attached around the periphery of a central core").
# Not a case of the papers' figures: a demonstration that each auxiliary has its own joint,
# its own release event and its own clearances.
#
#   build/release/cli/sepsim run problems/five_auxiliary_cluster.yaml -o out/five
#
# Numbers: every body as in staging_mach4.yaml (Table 3 staging mass properties and thrust,
# Mach 4 at q = 49.1 psf, HL-20 aerodynamics scaled to 110 ft, capsule outlines); see its
# header for the sources and assumptions. Ours: the five auxiliaries are identical copies of
# the staging auxiliary at AHINGE = 0, 72, 144, 216, 288 deg (pivots on the core's skin at
# radius 8.5 ft at that roll: [103.5 ft, 8.5 sin φ, 8.5 cos φ]); release angles 8, 10, 12,
# 14, 16 deg; each auxiliary feels the ILLUSTRATIVE increments near the core (read in the
# pair's frame, so the table of staging_mach4.yaml serves every clock position; between
# neighbouring auxiliaries none are modelled); the core's thrust (2 × 400,400 lbf) drives a
# 959,697 lb cluster instead of 580,257 lb, so the rotations are slower than in the staging case.
# The core holds its attitude on its engine gimbals with the law and gains of staging_mach4.yaml
# (ours); each booster has its pilot station there too; the boosters have no law.

name: five_auxiliary_cluster
description: core + five auxiliaries at 72 deg, independent releases at 8/10/12/14/16 deg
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
  aux1:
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

  aux2:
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

  aux3:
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

  aux4:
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

  aux5:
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
  recontact: {event: true, stop: false}

joints:
  - name: aux1_hinge
    parent: core
    child: aux1
    roll: 0 deg                                 # ours: 72° spacing
    parent_point: [103.5 ft, 0.0000 ft, 8.5000 ft]   # ours: core skin (r = 8.5 ft) at that roll
    child_point: [103.5 ft, 0 ft, -7.0 ft]       # as staging_mach4.yaml
    type: revolute
    release_angle: 8 deg                        # ours: each its own THETAR
  - name: aux2_hinge
    parent: core
    child: aux2
    roll: 72 deg                                 # ours: 72° spacing
    parent_point: [103.5 ft, 8.0840 ft, 2.6266 ft]   # ours: core skin (r = 8.5 ft) at that roll
    child_point: [103.5 ft, 0 ft, -7.0 ft]       # as staging_mach4.yaml
    type: revolute
    release_angle: 10 deg                        # ours: each its own THETAR
  - name: aux3_hinge
    parent: core
    child: aux3
    roll: 144 deg                                 # ours: 72° spacing
    parent_point: [103.5 ft, 4.9962 ft, -6.8766 ft]   # ours: core skin (r = 8.5 ft) at that roll
    child_point: [103.5 ft, 0 ft, -7.0 ft]       # as staging_mach4.yaml
    type: revolute
    release_angle: 12 deg                        # ours: each its own THETAR
  - name: aux4_hinge
    parent: core
    child: aux4
    roll: 216 deg                                 # ours: 72° spacing
    parent_point: [103.5 ft, -4.9962 ft, -6.8766 ft]   # ours: core skin (r = 8.5 ft) at that roll
    child_point: [103.5 ft, 0 ft, -7.0 ft]       # as staging_mach4.yaml
    type: revolute
    release_angle: 14 deg                        # ours: each its own THETAR
  - name: aux5_hinge
    parent: core
    child: aux5
    roll: 288 deg                                 # ours: 72° spacing
    parent_point: [103.5 ft, -8.0840 ft, 2.6266 ft]   # ours: core skin (r = 8.5 ft) at that roll
    child_point: [103.5 ft, 0 ft, -7.0 ft]       # as staging_mach4.yaml
    type: revolute
    release_angle: 16 deg                        # ours: each its own THETAR

control:
  core_hold:                                     # the core held by its engine gimbals (staging_mach4.yaml)
    body: core
    law: three_axis
    effector: gimbal
    pitch: {kd: 2, kr: 0.6 s, ki: 0.2 1/s, servo_gain: 10 1/s, rate_limit: 20 deg/s, min: -8 deg, max: 8 deg}   # ours
    yaw: {kd: 2, kr: 0.6 s, ki: 0.2 1/s, servo_gain: 10 1/s, rate_limit: 20 deg/s, min: -8 deg, max: 8 deg}     # ours

integrator: {method: dopri5, rtol: 1e-9, atol: 1e-9}
output: {interval: 0.02 s, units: us}
