# NESC atmospheric check-case 3: Tumbling brick with aerodynamic damping.
# Sources: NASA/TM-2015-218675 (NESC six-degree-of-freedom check-cases), as summarized in
# ../shared/data/nesc-checkcases/CASES.md ("CASES" below); vehicle data from the DAVE-ML
# files in ../shared/data/nesc-checkcases/All_models/; constants from TM Table 73.
# Reference time histories: ../shared/data/nesc-checkcases/Atmospheric_checkcases/Atmos_03_TumblingBrickDamping/
# Units are written out everywhere; the TM works in US customary units.

name: atmos_03_tumbling_brick_damping

earth:
  shape: wgs84
  rotating: true
  equatorial_radius: 20925646.32546 ft    # TM Table 73 (= 6378137 m)
  inverse_flattening: 298.257223563        # TM Table 73
  omega: 7.292115e-5 rad/s                 # TM Table 73
  mu: 1.407644175720511e16 ft^3/s^2        # TM Table 73 (= 3.986004418e14 m^3/s^2)

gravity:
  model: j2                                # CASES: WGS-84 rotating, J2
  j2: 0.00108262982                        # TM Table 73
  reference_radius: 20925646.32546 ft      # J2 expansion radius = equatorial radius

atmosphere:
  model: us1976                            # CASES: US 1976 standard atmosphere

wind:
  steady_ned: [0 ft/s, 0 ft/s, 0 ft/s]     # CASES: no wind

bodies:
  brick:
    # All_models/brick_inertia.dml: XMASS = 0.155404754 slug (5 lbm),
    # XIXX / XIYY / XIZZ = 0.00189422 / 0.006211019 / 0.007194665 slug*ft^2, products 0,
    # CG at the geometric centre.
    mass: 0.155404754 slug
    inertia: {xx: 0.00189422 slug*ft^2, yy: 0.006211019 slug*ft^2, zz: 0.007194665 slug*ft^2,
              xy: 0 slug*ft^2, xz: 0 slug*ft^2, yz: 0 slug*ft^2}
    cg: [0 ft, 0 ft, 0 ft]
    aero:
      model: constant
      reference:                           # All_models/brick_aero.dml
        area: 0.22222 ft^2                 # SWING (8 in x 4 in face)
        span: 0.33333 ft                   # BSPAN (4 in)
        chord: 0.66667 ft                  # CBAR (8 in)
      coefficients:
        CD: 0                              # CASES case 3: CD = 0 (the DAVE-ML file's CD = 0.01 is not used)
      damping:                             # CASES case 3; brick_aero.dml CLP/CMQ/CNR_DAMPING
        Clp: -1                            # Cl = Clp p b / 2V   (per radian)
        Cmq: -1                            # Cm = Cmq q cbar / 2V
        Cnr: -1                            # Cn = Cnr r b / 2V
      min_airspeed_for_damping: 0.5 ft/s   # brick_aero.dml VRW minValue
    initial:
      # CASES case 3: as case 2
      latitude: 0 deg
      longitude: 0 deg
      altitude: 30000 ft
      velocity_ned: [0 ft/s, 0 ft/s, 0 ft/s]   # Earth-relative, NED
      euler: {roll: 0 deg, pitch: 0 deg, yaw: 0 deg}   # 3-2-1 from geodetic NED
      rates: {p: 10 deg/s, q: 20 deg/s, r: 30 deg/s}
      rates_relative_to: inertial

events:
  - name: ground
    channel: brick.altitude
    threshold: 0 ft
    direction: falling
    stop: true

start_time: 0 s
stop_time: 30 s                            # CASES: durations are 30 s

integrator:
  method: dopri5
  # Tight tolerances: the references agree to ~1e-6 relative; 1e-10 keeps integration
  # error well below the model differences being checked.
  rtol: 1e-10
  atol: 1e-10

output:
  interval: 0.1 s                          # CASES: references sampled every 0.1 s
  units: us
