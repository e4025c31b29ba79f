# NESC atmospheric check-case 9: Cannonball fired eastward.
# Sources: NASA/TM-2015-218675 (NESC six-degree-of-freedom check-cases), as summarized in
# ../shared/data/nesc-checkcases/CASES.md ("CASES" below); vehicle data from the DAVE-ML
# files in ../shared/data/nesc-checkcases/All_models/; constants from TM Table 73.
# Reference time histories: ../shared/data/nesc-checkcases/Atmospheric_checkcases/Atmos_09_EastwardCannonball/
# Units are written out everywhere; the TM works in US customary units.

name: atmos_09_eastward_cannonball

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
  ball:
    # All_models/cannonball_inertia.dml: XMASS = 1 slug, XIXX = XIYY = XIZZ = 3.6 slug*ft^2,
    # products XIZX = XIXY = XIYZ = 0, CG at the geometric centre (DXCG = DYCG = DZCG = 0).
    mass: 1 slug
    inertia: {xx: 3.6 slug*ft^2, yy: 3.6 slug*ft^2, zz: 3.6 slug*ft^2,
              xy: 0 slug*ft^2, xz: 0 slug*ft^2, yz: 0 slug*ft^2}
    cg: [0 ft, 0 ft, 0 ft]
    aero:
      model: constant
      reference:
        area: 0.1963495 ft^2                # cannonball_aero.dml SWING (3 in radius)
      coefficients:
        CD: 0.1                              # All_models/cannonball_aero.dml: CD = 0.1, CL = CY = Cl = Cm = Cn = 0
    initial:
      # CASES case 9: 0, 0, 0 ft; V_NED (0, 1000, -1000) ft/s; yaw 90 deg; zero rate w.r.t. the Earth
      # (inertial pitch rate -0.004178073 deg/s in the CSVs)
      latitude: 0 deg
      longitude: 0 deg
      altitude: 0 ft
      velocity_ned: [0 ft/s, 1000 ft/s, -1000 ft/s]   # Earth-relative, NED
      euler: {roll: 0 deg, pitch: 0 deg, yaw: 90 deg}   # 3-2-1 from geodetic NED
      rates: {p: 0 deg/s, q: 0 deg/s, r: 0 deg/s}
      rates_relative_to: earth

# Cases 9 and 10 start on the ground going up; the ground event stops them when
# they come back down (altitude falling through 0), if they do within 30 s.
events:
  - name: ground
    channel: ball.altitude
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
