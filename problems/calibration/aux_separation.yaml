# Free flight of an auxiliary leaving a core at Mach ~1.6 (15 km), with ILLUSTRATIVE
# proximity increments (data/calibration/interference_coarse.yaml). The scenario of the
# calibration examples in data/calibration/ (see its README): its aerodynamic
# coefficients are the calibration's starting guesses; the synthetic "truth" differs.
# Sizes loosely after the first paper's Table 3 cluster (SI).
name: aux_separation
earth: {shape: flat}
gravity: {model: constant}
atmosphere: {model: us1976}
stop_time: 2 s
output: {interval: 0.05 s}
integrator: {method: dopri5, rtol: 1e-10, atol: 1e-10}
bodies:
  core:
    mass: 200000 kg
    inertia: {xx: 1e6 kg*m^2, yy: 1.4e7 kg*m^2, zz: 1.4e7 kg*m^2}
    aero:
      model: constant
      reference: {area: 30 m^2, chord: 40 m}
      coefficients: {CA: 0.3, CN: 0.1, Cm: 0.0}
    initial:
      position: [0 m, 0 m, -15000 m]
      velocity_ned: [472 m/s, 0 m/s, 0 m/s]
  aux:
    mass: 40000 kg
    inertia: {xx: 2e5 kg*m^2, yy: 6e6 kg*m^2, zz: 6e6 kg*m^2}
    aero:
      model: constant
      reference: {area: 15 m^2, chord: 30 m}
      coefficients: {CA: 0.25, CN: 0.2, Cm: -0.01}
      damping: {Cmq: -2}
      interference:
        near_core:
          relative_to: core
          table: ../../data/calibration/interference_coarse.yaml   # ILLUSTRATIVE
          reference_length: 40 m
          blend: {inner: 1.9, outer: 2.1}
    initial:
      position: [-6 m, 0 m, -15010 m]
      velocity_ned: [472 m/s, 0 m/s, -3 m/s]
      euler: {pitch: 4 deg}
      rates: {q: 5 deg/s}
