# NESC atmospheric check-case 17: two-stage rocket to orbit, open loop.
# Sources: the model package ../shared/data/nesc-checkcases/All_models/two-stage_package/
# (README.html, "README" below; twostage_aero.dml, twostage_prop.dml, twostage_inertia.dml,
# all read as they are), constants of NASA/TM-2015-218675 Table 73 as for cases 1-10
# (../shared/data/nesc-checkcases/CASES.md), and the one reference time history,
# Atmospheric_checkcases/Atmos_17_TwoStageRocketToOrbit/Atmos_17_sim_06.csv ("sim 06").
# Units are written out everywhere.
#
# The vehicle (README): two stacked 3 m solid boosters; stage 1 burns 180,000 kg at
# 17 MN (Isp 360 s), coasts 96.79 s after its propellant is gone, is dropped, and stage 2
# burns 80,000 kg at 5 MN (Isp 390 s) until its propellant is gone. No guidance: a gravity
# turn from a 55.22 deg pitch attitude.

name: atmos_17_two_stage_rocket_to_orbit

earth:
  shape: wgs84                             # sim 06: eiVelocity_Y(0) = omega * equatorial radius, gravity 32.1988 ft/s^2 at the equator (J2)
  rotating: true
  equatorial_radius: 20925646.32546 ft    # TM Table 73 (= 6378137 m)
  inverse_flattening: 298.257223563        # TM Table 73
  omega: 7.292115e-5 rad/s                 # TM Table 73
  mu: 1.407644175720511e16 ft^3/s^2        # TM Table 73 (= 3.986004418e14 m^3/s^2)

gravity:
  model: j2
  j2: 0.00108262982                        # TM Table 73
  reference_radius: 20925646.32546 ft

atmosphere:
  model: us1976                            # README: the full US Standard Atmosphere 1976

events:
  # README: "the vehicle is allowed to coast for 96.79 seconds before the first vehicle is
  # dropped (or staged) and the second stage is ignited".
  - name: staging
    after: stage1.depleted
    delay: 96.79 s

bodies:
  rocket:
    # Mass, CG and inertia from the DAVE-ML mass model as functions of the propellant each
    # stage has burnt and of the staging flag (its CG output is given from the moment
    # reference centre, which moves aft-to-fore at staging: 16.92 m -> 4.80 m from the nose).
    mass_properties:
      model: daveml
      file: ../../../shared/data/nesc-checkcases/All_models/two-stage_package/twostage_inertia.dml
      inputs:
        stage1fuelConsumed: stage1.consumed
        stage2fuelConsumed: stage2.consumed
        rocketHasStaged: staging.happened
    tanks:
      # twostage_inertia.dml: Liftoff_Mass − S1Burnout_Mass, S2Ignite_Mass − S2Burnout_Mass
      - {name: stage1, capacity: 180000 kg}
      - {name: stage2, capacity: 80000 kg}
    engines:
      # twostage_prop.dml evaluated with one stage's firing flag set: thrust and massDot.
      - model:
          file: ../../../shared/data/nesc-checkcases/All_models/two-stage_package/twostage_prop.dml
          inputs: {stage1firing_flag: 1, stage2firing_flag: 0}
        tank: stage1                       # burns until the stage-1 propellant is gone
        throttled: false
        position: [25 m, 0 m, 0 m]         # on the axis (the model gives no thrust moment)
      - model:
          file: ../../../shared/data/nesc-checkcases/All_models/two-stage_package/twostage_prop.dml
          inputs: {stage1firing_flag: 0, stage2firing_flag: 1}
        tank: stage2
        start_event: staging               # ignited when stage 1 is dropped
        throttled: false
        position: [10 m, 0 m, 0 m]
    aero:
      model: daveml
      file: ../../../shared/data/nesc-checkcases/All_models/two-stage_package/twostage_aero.dml
      reference:                           # twostage_aero.dml: sref, cbar, bspan
        area: 7 m^2
        chord: 3 m
        span: 3 m
    initial:
      # README: launched from sea level at the equator heading east, pitch 55.220 deg, zero
      # rates with respect to the launch site. Initial velocity: sim 06 starts at 0.1 m/s
      # straight up (feVelocity_Z(0) = -0.32808399 ft/s, down positive), where the README asks
      # for 0.1 ft/s along body x; we start as sim 06 did.
      latitude: 0 deg
      longitude: 0 deg
      altitude: 0 ft
      velocity_ned: [0 m/s, 0 m/s, -0.1 m/s]
      euler: {roll: 0 deg, pitch: 55.22 deg, yaw: 90 deg}
      rates: {p: 0 deg/s, q: 0 deg/s, r: 0 deg/s}
      rates_relative_to: earth

start_time: 0 s
stop_time: 200 s                           # sim 06 runs to 200 s (stage 2 burns out at ~195.4 s)

integrator:
  method: dopri5
  rtol: 1e-10
  atol: 1e-10

output:
  interval: 0.1 s                          # sim 06 is sampled every 0.1 s
  units: us
