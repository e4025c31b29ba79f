# A core and one auxiliary on an aft hinge, released when the hinge angle reaches 20 deg
# (the first paper's interlocking hinge, THETAR = 20 deg). Vacuum, no gravity, both bodies
# at 300 m/s; the auxiliary starts turning nose-out at 20 deg/s about the hinge (as a
# separation spring would leave it). Geometry at the scale of Table 3 (SI).
#
# NOTE: the `joints` section follows the schema proposed in sim/mechanics/NOTES_JOINTS.md
# (parsed by the `joints` branch). The same case is built in C++ by
# optimize/design_test.cc (HingeProblem, released at 10 deg there).
name: simple_hinge

earth: {shape: flat}
gravity: {model: constant, g0: 0 m/s^2}
atmosphere: {model: none}

bodies:
  core:
    mass: 220000 kg
    inertia: {xx: 1e6 kg*m^2, yy: 1.36e7 kg*m^2, zz: 1.36e7 kg*m^2}
    initial:
      velocity_ned: [300 m/s, 0 m/s, 0 m/s]
  aux1:
    mass: 43000 kg
    inertia: {xx: 1e6 kg*m^2, yy: 6.7e6 kg*m^2, zz: 6.7e6 kg*m^2}
    initial:
      velocity_ned: [300 m/s, 0 m/s, 0 m/s]   # ignored: assembled from the core and the hinge

joints:
  - name: aux1_hinge
    parent: core
    child: aux1
    roll: 0 deg                          # 12 o'clock
    parent_point: [18 m, 0 m, 4 m]       # core pivot: 18 m aft of, 4 m above the core CG
    child_point: [12 m, 0 m, -3.5 m]     # auxiliary pivot: 12 m aft of, 3.5 m below its CG
    theta: 0 deg
    theta_rate: 20 deg/s
    phases:
      - type: revolute
        until:
          - {angle: 20 deg}              # THETAR: joints.aux1_hinge.phases[0].until[0].threshold
      - type: free

stop_time: 2 s
integrator: {method: dopri5, rtol: 1e-10, atol: 1e-10}
output: {interval: 0.05 s}
