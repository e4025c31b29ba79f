# The second paper's LGBB booster burning all its propellant on its own engine, in vacuum
# without gravity, until the tank runs dry (event main.depleted; summary.json "burnout").
# A check of the variable-mass model on the paper's numbers, not a mission phase.
#
# Sources (second paper, Table 1 "at launch" and Table 2 "at staging", booster column):
#   GLOW 2,755,722 lbm; dry weight 435,728 lbm; propellant 2,319,994 lbm;
#   Isp (vacuum) 453.5 s; A_exit 400.8 ft²; thrust 3,598,296 lbf at sea level (SLS);
#   dry (staging) xcg 197.7 ft, Ixx 4,880,000, Iyy = Izz 57,300,000 slug ft².
# Ours:
#   * vacuum thrust = SLS thrust + p_SL · A_exit = 3,598,296 lbf + 2,116.22 psf · 400.8 ft²
#     = 4,446,469 lbf (US 1976 sea-level pressure; with the paper's 4,434,418 lbf at staging
#     this implies 30.1 psf there, close to US 1976 at the Table 3 altitude of 93,975 ft);
#   * the full inertia: not in the paper; the dry values scaled by GLOW / dry weight
#     (6.3245, propellant distributed like the structure): Ixx 30,863,000, Iyy = Izz
#     362,393,000 slug ft²; the full CG equal to the dry one (the paper gives neither).
# Expected (tests/variable_mass_test.cc checks the model on a smaller stage):
#   ṁ = T_vac / (g0 Isp) = 4,446,469 / 453.5 = 9,804.9 lbm/s; burnout at 2,319,994 / 9,804.9
#   = 236.6 s; Δv = Isp g0 ln(GLOW / dry) = 453.5 · 32.174 · ln(6.3245) = 26,912 ft/s.
name: lgbb_booster_vacuum_burn
stop_time: 260 s
atmosphere: {model: none}
gravity: {g0: 0}
bodies:
  booster:
    mass: 2755722 lbm                     # GLOW (every tank full)
    cg: [197.7 ft, 0 ft, 0 ft]
    inertia: {xx: 30863000 slug*ft^2, yy: 362393000 slug*ft^2, zz: 362393000 slug*ft^2}
    tanks:
      - {name: main, capacity: 2319994 lbm}   # full at the start
    empty:
      cg: [197.7 ft, 0 ft, 0 ft]
      inertia: {xx: 4880000 slug*ft^2, yy: 57300000 slug*ft^2, zz: 57300000 slug*ft^2}
    initial: {altitude: 0 m}
    engines:
      - position: [260 ft, 0 ft, 0 ft]    # on the axis: no moment (station ours)
        direction: [1, 0, 0]
        vacuum_thrust: 4446469 lbf
        exit_area: 400.8 ft^2
        isp: 453.5 s
        tank: main
output:
  interval: 1 s
  units: us
