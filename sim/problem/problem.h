// Problem: the scenario as plain double data, SI units and radians, as the io layer
// parsed and validated it. BuildModel<T>(problem, parameters) is the only place where
// these numbers become T (sim/dynamics/model.h declares it); each number there has a
// dotted path equal to its key path in the scenario file (bodies.ball.mass, …).
//
// Keep it plain data: joints, tables, propulsion and control are data here too.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/integrators/integrator_method.h"
#include "sim/problem/joint_problem.h"
#include "sim/problem/propulsion_problem.h"
#include "sim/problem/interference_problem.h"
#include "sim/problem/geometry_problem.h"

namespace sepsim::sim {

/// The Earth and the simulation (inertial) frame W.
struct EarthProblem {
  /// flat: a non-rotating local frame (x north, y east, z down at the origin), for
  /// separation studies; sphere / wgs84: integration in ECI (coincident with ECEF at t=0).
  enum class Shape { kFlat, kSphere, kWgs84 } shape = Shape::kFlat;
  bool rotating = false;          ///< Earth rotates at omega about ECI z (sphere/wgs84)
  double equatorial_radius = 6378137.0;   ///< [m] a (wgs84), or the sphere's radius
  double inverse_flattening = 298.257223563;  ///< [-] 1/f (wgs84)
  double omega = 7.292115e-5;             ///< [rad/s] rotation rate
  double mu = 3.986004418e14;             ///< [m^3/s^2] gravitational parameter
  double flat_origin_altitude = 0.0;      ///< [m] altitude of the flat frame origin (z = 0)
};

struct GravityProblem {
  /// constant: g0 along +z of the flat frame (or local down);
  /// inverse_square: −μ r/|r|³; centrifugal: Appendix B (inverse square minus V²/r relief);
  /// j2, j2j3j4: zonal harmonics of WGS-84/EGM96.
  enum class Model { kConstant, kInverseSquare, kInverseSquareCentrifugal, kJ2, kJ2J3J4 }
      model = Model::kConstant;
  double g0 = 9.80665;        ///< [m/s^2] constant gravity
  double j2 = 1.08262982e-3;  ///< [-]
  double j3 = -2.5326564853e-6;
  double j4 = -1.6196215914e-6;
  double reference_radius = 6378137.0;  ///< [m] radius of the zonal expansion
};

struct AtmosphereProblem {
  /// none: vacuum; us1976; exponential (Appendix B: ρ = ρ0 exp(−(h − h0)/H), with ρ0
  /// chosen so that q matches q0 at the start when q0 is given).
  enum class Model { kNone, kUs1976, kExponential } model = Model::kUs1976;
  double scale_height = 7254.24;      ///< [m] 23,800 ft (Appendix B)
  double reference_altitude = 0.0;    ///< [m] h0
  double reference_density = 1.225;   ///< [kg/m^3] ρ0 at h0
  /// [K] isothermal temperature (speed of sound); unset: the hydrostatic g0 H / R.
  std::optional<double> temperature;
  std::optional<double> match_dynamic_pressure;  ///< [Pa] q0 at t0 of the first body
};

struct WindProblem {
  std::array<double, 3> steady_ned{0.0, 0.0, 0.0};   ///< [m/s] air velocity, NED
  std::array<double, 3> shear_ned{0.0, 0.0, 0.0};    ///< [1/s] d(air velocity)/d(altitude)
  double shear_reference_altitude = 0.0;             ///< [m] altitude where shear term is 0
};

class DavemlModel;  // sim/aero/daveml_model.h
struct TableSet;    // sim/aero/table.h

/// Aerodynamics of a body: constant coefficients and damping derivatives (the check-case
/// vehicles), or a database — one of our table files or a DAVE-ML model (sim/aero/TABLES.md).
struct AeroProblem {
  enum class Model { kNone, kConstant, kTable, kDaveml } model = Model::kNone;
  // --- aero database (model kTable / kDaveml; aerodynamics issue) ------------------------
  std::string database_file;  ///< table (.yaml) or DAVE-ML (.dml) file, resolved path
  /// Model input (DAVE-ML varID/name, or table axis) → quantity: alpha, beta, mach,
  /// airspeed, qbar, p, q, r, altitude, control.<name>, or a number (constant, model units).
  /// Unlisted inputs use the defaults of sim/aero/database_aero.h.
  std::map<std::string, std::string> input_map;
  /// Coefficient (CL, CD, CY, CYw, CX, CZ, CA, CN, Cl, Cm, Cn, Clp, Clr, Cnp, Cnr, Cmq) →
  /// model output variable; unlisted ones use the AIAA standard names (DAVE-ML) or the
  /// coefficient names themselves (tables).
  std::map<std::string, std::string> output_map;
  std::string axes = "auto";  ///< force set: auto, body, stability, wind
  std::vector<std::string> controls;  ///< names of AeroInputs::delta entries, in order
  /// Loaded by io::LoadAeroDatabase (io/aero_table_file.h) when the scenario is read.
  std::shared_ptr<const DavemlModel> daveml;
  std::shared_ptr<const TableSet> table;
  /// Model kTable: further tables whose outputs add to the main table's, each over its own
  /// axes (an exported model split by surface); resolved paths, loaded with the table.
  std::vector<std::string> increment_files;
  std::vector<std::shared_ptr<const TableSet>> increment_tables;
  /// The DAVE-ML model the tables were exported from (resolved path; empty: none), flown
  /// instead of them with the scenario's `aero_source: daveml`.
  std::string daveml_source;
  // ----------------------------------------------------------------------------------------
  double reference_area = 0.0;   ///< [m^2] S
  double reference_span = 0.0;   ///< [m] b
  double reference_chord = 0.0;  ///< [m] c̄
  /// Body-axis force coefficients, and CD / CL / CY_wind in wind axes; all default 0.
  double CA = 0.0, CY = 0.0, CN = 0.0;
  double CD = 0.0, CL = 0.0, CS = 0.0;
  double Cl = 0.0, Cm = 0.0, Cn = 0.0;
  double Clp = 0.0, Cmq = 0.0, Cnr = 0.0;  ///< [-] per (p b/2V), (q c̄/2V), (r b/2V)
  double min_airspeed_for_damping = 0.1524;  ///< [m/s] 0.5 ft/s floor in the damping terms
  /// [m] moment reference point in the body's reference coordinates (station aft, BL
  /// right, WL up; as BodyProblem::cg_reference); unset: at the nominal CG. Fixed in the
  /// structure, so a dispersed CG moves the moment arm.
  std::optional<std::array<double, 3>> moment_reference_ref;
  /// Aerodynamic uncertainty of the isolated coefficients: C ← scale·C + bias, per
  /// coefficient name (constant model: the keys of `coefficients` and `damping`; database:
  /// the coefficients it gives, CL … Cmq of sim/aero/database_aero.h). Unlisted: 1 and 0.
  /// Parameter paths bodies.<b>.aero.scale.<C>, bodies.<b>.aero.bias.<C>.
  std::map<std::string, double> coefficient_scale, coefficient_bias;
  /// Proximity increments added to the coefficients (sim/aero/interference.h).
  std::vector<InterferenceProblem> interference;
};

/// Initial state of a body. Position either geodetic (round Earth) or in W (flat).
struct InitialStateProblem {
  double latitude = 0.0;    ///< [rad] geodetic
  double longitude = 0.0;   ///< [rad]
  double altitude = 0.0;    ///< [m] above the ellipsoid / sphere / flat origin
  std::array<double, 3> position_W{0.0, 0.0, 0.0};  ///< [m] flat Earth: x north, y east, z down
  std::array<double, 3> velocity_ned{0.0, 0.0, 0.0};  ///< [m/s] Earth-relative, NED
  std::array<double, 3> euler{0.0, 0.0, 0.0};        ///< [rad] roll, pitch, yaw w.r.t. NED
  std::array<double, 3> rate_B{0.0, 0.0, 0.0};       ///< [rad/s] body rates p, q, r
  /// rate_B is relative to the Earth (true) or inertial (false).
  bool rate_relative_to_earth = false;
};

struct BodyProblem {
  std::string name;
  double mass = 1.0;                                  ///< [kg]
  /// Inertia about the CG in body axes: Ixx, Iyy, Izz, Ixy, Ixz, Iyz [kg m^2], with the
  /// sign convention I = [[Ixx, −Ixy, −Ixz], [−Ixy, Iyy, −Iyz], [−Ixz, −Iyz, Izz]]
  /// (products of inertia as tabulated, e.g. Ixz of Table 3).
  double Ixx = 1.0, Iyy = 1.0, Izz = 1.0, Ixy = 0.0, Ixz = 0.0, Iyz = 0.0;
  /// CG in the vehicle's reference coordinates: station aft of the nose, butt line
  /// (right), waterline (up) [m]. Body axes: x = −station, y = butt line, z = −waterline.
  std::array<double, 3> cg_reference{0.0, 0.0, 0.0};
  AeroProblem aero;
  InitialStateProblem initial;
  // sim/problem/propulsion_problem.h; paths bodies.<name>.engines[i]…,
  // bodies.<name>.throttle…, bodies.<name>.thrusters[i]…
  std::vector<EngineProblem> engines;
  ThrottleScheduleProblem throttle;
  std::vector<ThrusterProblem> thrusters;
  /// Propellant tanks (bodies.<name>.tanks[i]…) and, with tanks, the empty mass properties
  /// (bodies.<name>.empty…; propulsion_problem.h). Without tanks the mass is constant.
  std::vector<TankProblem> tanks;
  EmptyMassProblem empty;
  /// A DAVE-ML mass model instead of the full/empty pair (bodies.<name>.mass_properties);
  /// then mass, inertia and cg above are the model's values at the start (io fills them).
  MassModelProblem mass_model;
  GeometryProblem geometry;  ///< [geometry] bodies.<name>.geometry (geometry_problem.h)
};

/// A continuous event: a named output channel crossing a threshold.
struct EventProblem {
  std::string name;
  std::string channel;  ///< e.g. "ball.altitude" (SI value)
  double threshold = 0.0;  ///< [SI unit of the channel]
  enum class Direction { kRising, kFalling, kEither } direction = Direction::kEither;
  bool stop = true;
  /// A sequence event instead of a channel crossing: it happens `delay` after the event
  /// named `after` (e.g. staging 96.79 s after "stage1.depleted"); channel unused.
  std::string after;
  double delay = 0.0;  ///< [s] > 0: events[i].delay
};

/// The core's performance penalty (io/SCENARIO.md, "performance"): the body `core` gets
/// an undisturbed reference — a copy of it, `<core>_undisturbed`, flown in the same
/// integration from the same initial state with the same mass properties, engines,
/// throttle, thrusters, tanks, isolated aerodynamics and controllers, but without joints,
/// interference increments, springs or geometry — and the channel `<core>.delta_v_loss`,
/// ΔV_loss = (v_ref − v_core)·v_ref/|v_ref| (inertial velocities of the mass centres).
struct PerformanceProblem {
  std::string core;  ///< empty: no reference
};

struct IntegratorProblem {
  IntegratorMethod method = IntegratorMethod::kDopri5;
  double rtol = 1e-9;
  double atol = 1e-9;
  double fixed_step = 1e-3;   ///< [s]
  double max_step = 0.0;      ///< [s]
  long max_steps = 1000000;
  double event_tolerance = 1e-10;  ///< [s]
};

struct OutputProblem {
  double interval = 0.1;      ///< [s]
  enum class Units { kSi, kUs } units = Units::kSi;
};

struct Problem {
  std::string name;
  std::string source_file;
  double start_time = 0.0;   ///< [s]
  double stop_time = 30.0;   ///< [s]
  EarthProblem earth;
  GravityProblem gravity;
  AtmosphereProblem atmosphere;
  WindProblem wind;
  std::vector<BodyProblem> bodies;
  std::vector<JointProblem> joints;  ///< [mechanics] joints between bodies, in assembly order
  MechanismProblem mechanism;        ///< [mechanics] constraint solver settings
  std::vector<SpringProblem> springs;          ///< [propulsion] springs.<name>…
  std::vector<ControllerProblem> controllers;  ///< [control] control.<name>…
  std::vector<EventProblem> events;
  ClearanceProblem clearance;  ///< [geometry] clearance: monitors and recontact
  PerformanceProblem performance;  ///< the core's ΔV loss against an undisturbed reference
  IntegratorProblem integrator;
  OutputProblem output;
};

}  // namespace sepsim::sim
