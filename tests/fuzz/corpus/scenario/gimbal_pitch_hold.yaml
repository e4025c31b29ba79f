# A body with a gimballed engine mounted 0.1 m below its axis (a constant nose-up moment
# T·dz) holds its attitude with the first paper's three-axis law on the gimbal; the engine
# is throttled from 100 % to 60 % at 35 %/s from t = 5 s, and cut off (linear tail-off)
# when the event `burnout` fires. Vacuum, no gravity: only thrust and control act.
# Steady state (tests/propulsion_control_test.cc derives it): pitch 0, gimbal atan(dz/l).
name: gimbal_pitch_hold
stop_time: 30 s
atmosphere: {model: none}
gravity: {g0: 0}
bodies:
  core:
    mass: 10000 kg
    inertia: {xx: 10000 kg*m^2, yy: 10000 kg*m^2, zz: 10000 kg*m^2}
    initial: {altitude: 0 m}
    engines:
      - position: [2 m, 0 m, -0.1 m]     # station 2 m aft of the CG, waterline 0.1 m below
        direction: [1, 0, 0]
        vacuum_thrust: 10 kN
        gimbal_gain: [-1, -1]             # aft of the CG: gimbal = −deflection
        cutoff: {type: linear, event: burnout, time_constant: 0.5 s}
    throttle:
      start_time: 5 s
      command: {times: [0 s], values: [60 %]}
      rate_limit: 35 %/s
control:
  tvc:
    body: core
    law: three_axis
    effector: gimbal
    pitch: {kd: 1, kr: 1 s, ki: 0.5 1/s, servo_gain: 5 1/s, rate_limit: 30 deg/s, min: -15, max: 15}
    yaw: {kd: 1, kr: 1 s, ki: 0.5 1/s, servo_gain: 5 1/s, rate_limit: 30 deg/s, min: -15, max: 15}
events:
  - {name: burnout, channel: time, threshold: 25 s, direction: rising, stop: false}
output:
  interval: 0.5 s
