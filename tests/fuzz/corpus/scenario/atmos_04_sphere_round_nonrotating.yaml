# NESC atmospheric check-case 4: Sphere dropped over a round, non-rotating Earth.
# Sources: NASA/TM-2015-218675 (NESC six-degree-of-freedom check-cases), as summarized in
# ../shared/data/nesc-checkcases/CASES.md ("CASES" below); vehicle data from the DAVE-ML
# files in ../shared/data/nesc-checkcases/All_models/; constants from TM Table 73.
# Reference time histories: ../shared/data/nesc-checkcases/Atmospheric_checkcases/Atmos_04_DroppedSphereRoundNonRotation/
# Units are written out everywhere; the TM works in US customary units.

name: atmos_04_sphere_round_nonrotating

earth:
  shape: sphere
  rotating: false                          # CASES: omega = 0
  equatorial_radius: 20902254.5305 ft      # CASES/TM Table 73: spherical radius (6371007.1809 m)
  omega: 7.292115e-5 rad/s                 # TM Table 73 (unused when not rotating)
  mu: 1.407644175720511e16 ft^3/s^2        # TM Table 73

gravity:
  model: inverse_square                    # CASES: inverse square on the sphere
  reference_radius: 20902254.5305 ft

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
      # CASES case 4: 0, 0, 30000 ft; at rest; level; inertial rates 10, 20, 30 deg/s
      latitude: 0 deg
      longitude: 0 deg
      altitude: 30000 ft
      velocity_ned: [0 ft/s, 0 ft/s, 0 ft/s]   # Earth-relative, NED
      euler: {roll: 0 deg, pitch: 0 deg, yaw: 0 deg}   # 3-2-1 from geodetic NED
      rates: {p: 10 deg/s, q: 20 deg/s, r: 30 deg/s}
      rates_relative_to: inertial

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
