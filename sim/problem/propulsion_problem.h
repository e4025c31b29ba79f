// Propulsion and control of a scenario as plain double data (SI, radians), as the io layer
// parses them. BuildModel reads every number through its dotted path (given per field);
// the models are sim/propulsion/ and sim/control/, the wiring sim/control/WIRING.md.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace sepsim::sim {

/// A piecewise-linear function given as breakpoints and values (paths <prefix>.values[k];
/// breakpoints are not parameters: segment selection must not depend on a Jet).
struct TableProblem {
  std::vector<double> breakpoints;  ///< [unit of x] strictly increasing
  std::vector<double> values;       ///< [unit of y]
};

/// One engine entry of a body: bodies.<body>.engines[i].…
struct EngineProblem {
  /// [m] gimbal point in the body's reference coordinates (station aft, butt line right,
  /// waterline up; as BodyProblem::cg_reference): .position[0..2]
  std::array<double, 3> position_reference{0.0, 0.0, 0.0};
  /// [-] thrust direction at zero gimbal, body axes (normalised on load): .direction[0..2]
  std::array<double, 3> direction_B{1.0, 0.0, 0.0};
  double vacuum_thrust = 0.0;  ///< [N] per engine: .vacuum_thrust
  double exit_area = 0.0;      ///< [m^2] per engine nozzle exit area: .exit_area
  int count = 1;               ///< engines on this mount: .count (not a parameter)
  bool throttled = true;       ///< follows the body's throttle schedule (else full thrust)
  /// Cutoff transient: none, exponential (time constant), linear (tail-off duration).
  enum class Cutoff { kNone, kExponential, kLinear } cutoff = Cutoff::kNone;
  double cutoff_time = 0.0;      ///< [s] .cutoff.time (a model event may set it instead)
  std::string cutoff_event;      ///< event name that commands cutoff (empty: cutoff_time)
  double cutoff_time_constant = 0.1;  ///< [s] .cutoff.time_constant
  /// [rad/rad] gimbal (pitch, yaw) per unit controller deflection (pitch, yaw): the signed
  /// effector gains that make a positive deflection a positive moment (−1 for an engine
  /// aft of the CG): .gimbal_gain[0..1]; the controller is the body's controller.
  std::array<double, 2> gimbal_gain{-1.0, -1.0};
  std::array<double, 2> gimbal{0.0, 0.0};  ///< [rad] fixed gimbal (pitch, yaw): .gimbal[0..1]
  /// [s] vacuum specific impulse: .isp. With tanks: mass flow ṁ = n τ m_c T_vac / (g0 Isp),
  /// g0 = 9.80665 m/s² (0: an engine without propellant bookkeeping, the default).
  double isp = 0.0;
  /// [kg/s] mass flow at full thrust: .mass_flow. With tanks, instead of the Isp:
  /// ṁ = n τ m_c mass_flow (0: from the Isp). Set from a DAVE-ML propulsion model's
  /// massDot (io reads the model; sim/dynamics/daveml_mass.h for the mass side).
  double mass_flow = 0.0;
  /// The tanks it draws from, by name (TankProblem::name, any body), in order of use: the
  /// next one once a tank is dry or its cross-feed line is cut (empty: no tank).
  std::vector<std::string> tanks;
  /// Ignition: the engine is off (no thrust, no flow) until this event (empty: lit from
  /// the start), e.g. a staging event.
  std::string start_event;
};

class DavemlModel;  // sim/aero/daveml_model.h

/// Mass properties of a body from a DAVE-ML mass model (bodies.<body>.mass_properties;
/// sim/dynamics/daveml_mass.h): instead of the linear full/empty interpolation.
struct MassModelProblem {
  bool enabled = false;
  std::string file;  ///< resolved path
  std::shared_ptr<const DavemlModel> daveml;  ///< loaded by io
  /// Model variable (name or varID) → "<tank>.consumed", "<tank>.propellant",
  /// "<event>.happened" or a number (a constant in the variable's units).
  std::map<std::string, std::string> input_map;
  /// Output key (mass, xx, yy, zz, xy, xz, yz, moment_reference, cg_x, cg_y, cg_z) → model
  /// variable; unlisted keys use the AIAA standard names.
  std::map<std::string, std::string> output_map;
};

/// A propellant tank of a body: bodies.<body>.tanks[i].… Its propellant mass is a state.
struct TankProblem {
  std::string name;             ///< unique in the scenario; channel <name>.propellant
  double capacity = 0.0;        ///< [kg] propellant when full: .capacity
  double propellant = 0.0;      ///< [kg] propellant at the start: .propellant
};

/// Mass properties of a body with every tank of it empty: bodies.<body>.empty.… (the body's
/// mass, cg and inertia are those with every tank full; the empty mass is the full mass
/// less the tanks' capacities). CG and inertia are interpolated linearly in the propellant
/// fraction f = Σ propellant / Σ capacity of the body's tanks.
struct EmptyMassProblem {
  std::array<double, 3> cg_reference{0.0, 0.0, 0.0};  ///< [m] .cg[0..2], reference coords
  /// [kg m^2] .inertia.xx … (sign convention of BodyProblem)
  double Ixx = 1.0, Iyy = 1.0, Izz = 1.0, Ixy = 0.0, Ixz = 0.0, Iyz = 0.0;
};

/// The throttle schedule of a body (all its throttled engines): bodies.<body>.throttle.…
struct ThrottleScheduleProblem {
  bool enabled = false;
  double initial_level = 1.0;   ///< [-] .initial_level
  double start_time = 0.0;      ///< [s] .start_time (or the time of start_event)
  std::string start_event;      ///< event name that starts the schedule (empty: start_time)
  TableProblem command;         ///< [s from start] → [-] .command.values[k]
  double rate_limit = 0.35;     ///< [1/s] .rate_limit (first paper: 35 %/s)
  double time_constant = 0.02;  ///< [s] .time_constant
  double min_level = 0.0;       ///< [-] .min_level
  double max_level = 1.0;       ///< [-] .max_level
};

/// A time-function thruster: bodies.<body>.thrusters[i].…
struct ThrusterProblem {
  std::array<double, 3> position_reference{0.0, 0.0, 0.0};  ///< [m] .position[0..2]
  std::array<double, 3> direction_B{0.0, 0.0, 1.0};          ///< [-] .direction[0..2]
  TableProblem thrust;      ///< [s from firing] → [N], zero outside: .thrust.values[k]
  double fire_time = 0.0;   ///< [s] .fire_time (when fire_event is empty)
  std::string fire_event;   ///< e.g. "aux1_hinge.released": fired at that event's time
};

/// A spring between two bodies: springs.<name>.…
struct SpringProblem {
  std::string name;
  std::string body_a, body_b;
  std::array<double, 3> point_a_reference{0.0, 0.0, 0.0};  ///< [m] on A, A's ref. coords
  std::array<double, 3> point_b_reference{0.0, 0.0, 0.0};  ///< [m] on B, B's ref. coords
  double free_length = 0.0;  ///< [m] .free_length
  double stroke = 0.0;       ///< [m] .stroke
  enum class Law { kLinear, kTable } law = Law::kLinear;
  double stiffness = 0.0;    ///< [N/m] .stiffness
  double preload = 0.0;      ///< [N] .preload
  TableProblem force;        ///< [m compression] → [N]: .force.values[k]
};

/// One axis of the first paper's law: control.<name>.<roll|pitch|yaw>.…
struct AxisGainsProblem {
  double kd = 0.0;            ///< [rad/rad] .kd
  double kr = 0.0;            ///< [s] .kr
  double ki = 0.0;            ///< [1/s] .ki
  double servo_gain = 1.0;    ///< [1/s] .servo_gain
  double rate_limit = 0.1745;  ///< [rad/s] .rate_limit
  double min_deflection = -0.1745;  ///< [rad] .min
  double max_deflection = 0.1745;   ///< [rad] .max
  double initial_deflection = 0.0;  ///< [rad] .initial (trim, held while inactive)
};

/// A controller of one body: control.<name>.…
struct ControllerProblem {
  std::string name;
  std::string body;
  /// three_axis: the first paper's Figure 5; pd_elevon: the second paper's Table 5 law;
  /// acceleration_limit: the second paper's 3 g limit by throttling
  /// (sim/control/acceleration_limit.h).
  enum class Law { kThreeAxis, kPdElevon, kAccelerationLimit } law = Law::kThreeAxis;
  /// gimbal: the body's engines (core); surfaces: aero controls (auxiliary); throttle: the
  /// body's throttle level (acceleration_limit only, and its only effector).
  enum class Effector { kGimbal, kSurfaces, kThrottle } effector = Effector::kGimbal;
  /// Aero control names the deflections drive (AeroProblem::controls): roll, pitch, yaw
  /// for three_axis, one name for pd_elevon.
  std::vector<std::string> surfaces;
  std::array<AxisGainsProblem, 3> axes;  ///< roll, pitch, yaw (three_axis)
  /// [rad] attitude reference (roll, pitch, yaw w.r.t. NED); unset → initial attitude.
  bool reference_from_initial = true;
  std::array<double, 3> reference_euler{0.0, 0.0, 0.0};  ///< .reference[0..2]
  // pd_elevon (Table 5): .k_alpha [-], .k_q [s], .alpha_cmd [rad], .bias [rad], .min, .max
  double k_alpha = 0.0, k_q = 0.0, alpha_cmd = 0.0, bias = 0.0;
  double min_deflection = -0.5235987755982988, max_deflection = 0.3490658503988659;
  double held_deflection = 0.0;           ///< [rad] .held
  double actuator_time_constant = 0.0;    ///< [s] .actuator.time_constant (0: none)
  double actuator_rate_limit = 1.0;       ///< [rad/s] .actuator.rate_limit
  /// [m/s^2] acceleration_limit: the limit on the sensed acceleration |a − g|: .a_max
  double acceleration_limit = 0.0;
  /// Activation: active from the start, or after an event (e.g. "aux1_hinge.released")
  /// plus a delay. Inactive: frozen at the initial/held deflection.
  std::string enable_event;       ///< empty: active from the start
  double enable_delay = 0.0;      ///< [s] .enable_delay
};

}  // namespace sepsim::sim
