#include "io/scenario.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "io/aero_table_file.h"
#include "io/scenario_geometry.h"
#include "io/scenario_interference.h"
#include "io/scenario_mass_model.h"
#include "io/scenario_propulsion.h"
#include "io/scenario_sections.h"
#include "io/text.h"
#include "sim/core/name_table.h"
#include "sim/aero/aero_model.h"
#include "sim/aero/database_aero.h"
#include "sim/integrators/integrator.h"

namespace sepsim::io {

namespace {

using sim::AeroProblem;
using sim::AtmosphereProblem;
using sim::BodyProblem;
using sim::EarthProblem;
using sim::EventProblem;
using sim::GravityProblem;
using sim::IntegratorProblem;
using sim::OutputProblem;
using sim::PerformanceProblem;
using sim::Problem;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// ------------------------------------------------------------------------- enum names

const std::vector<std::pair<std::string, EarthProblem::Shape>> kShapes = {
    {"flat", EarthProblem::Shape::kFlat},
    {"sphere", EarthProblem::Shape::kSphere},
    {"wgs84", EarthProblem::Shape::kWgs84}};
const std::vector<std::pair<std::string, GravityProblem::Model>> kGravityModels = {
    {"constant", GravityProblem::Model::kConstant},
    {"inverse_square", GravityProblem::Model::kInverseSquare},
    {"inverse_square_centrifugal", GravityProblem::Model::kInverseSquareCentrifugal},
    {"j2", GravityProblem::Model::kJ2},
    {"j2j3j4", GravityProblem::Model::kJ2J3J4}};
const std::vector<std::pair<std::string, AtmosphereProblem::Model>> kAtmosphereModels = {
    {"none", AtmosphereProblem::Model::kNone},
    {"us1976", AtmosphereProblem::Model::kUs1976},
    {"exponential", AtmosphereProblem::Model::kExponential}};
const std::vector<std::pair<std::string, AeroProblem::Model>> kAeroModels = {
    {"none", AeroProblem::Model::kNone},
    {"constant", AeroProblem::Model::kConstant},
    {"table", AeroProblem::Model::kTable},
    {"daveml", AeroProblem::Model::kDaveml}};
const std::vector<std::pair<std::string, std::string>> kAeroAxes = {
    {"auto", "auto"}, {"body", "body"}, {"stability", "stability"}, {"wind", "wind"}};
const std::vector<std::pair<std::string, EventProblem::Direction>> kDirections = {
    {"rising", EventProblem::Direction::kRising},
    {"falling", EventProblem::Direction::kFalling},
    {"either", EventProblem::Direction::kEither}};
const std::vector<std::pair<std::string, OutputProblem::Units>> kUnits = {
    {"si", OutputProblem::Units::kSi}, {"us", OutputProblem::Units::kUs}};
const std::vector<std::pair<std::string, bool>> kRateFrames = {{"inertial", false},
                                                               {"earth", true}};

}  // namespace

// Dimension of a channel's threshold, from the quantity name after the last '.'; nullopt
// for names this loader does not know (the threshold is then taken as SI, unchecked).
std::optional<Dimension> ChannelDimension(const std::string& channel) {
  const size_t dot = channel.rfind('.');
  const std::string q = dot == std::string::npos ? channel : channel.substr(dot + 1);
  static const std::map<std::string, Dimension> kChannels = {
      {"time", dim::kTime},          {"altitude", dim::kLength},
      {"latitude", dim::kAngle},     {"longitude", dim::kAngle},
      {"alpha", dim::kAngle},        {"beta", dim::kAngle},
      {"roll", dim::kAngle},         {"pitch", dim::kAngle},
      {"yaw", dim::kAngle},          {"mach", dim::kDimensionless},
      {"qbar", dim::kPressure},      {"dynamic_pressure", dim::kPressure},
      {"airspeed", dim::kVelocity},  {"speed", dim::kVelocity},
      {"p", dim::kAngularRate},      {"q", dim::kAngularRate},
      {"r", dim::kAngularRate},      {"clearance", dim::kLength},
      {"plume_clearance", dim::kLength}, {"pilot_nx", dim::kDimensionless},
      {"pilot_ny", dim::kDimensionless}, {"pilot_nz", dim::kDimensionless},
      {"x", dim::kLength},           {"y", dim::kLength},
      {"z", dim::kLength},           {"vx", dim::kVelocity},
      {"vy", dim::kVelocity},        {"vz", dim::kVelocity},
      {"v_north", dim::kVelocity},   {"v_east", dim::kVelocity},
      {"v_down", dim::kVelocity},    {"density", dim::kDensity},
      {"pressure", dim::kPressure},  {"temperature", dim::kTemperature},
      {"speed_of_sound", dim::kVelocity}, {"gravity_down", dim::kAcceleration},
      // body propulsion, springs, controllers (sim/control/WIRING.md)
      {"thrust", dim::kForce},       {"thruster_thrust", dim::kForce},
      {"throttle", dim::kDimensionless},
      {"mass", dim::kMass},          {"propellant", dim::kMass},
      {"mass_flow", dim::kMassFlow}, {"inertial_speed", dim::kVelocity},
      {"prop_fx", dim::kForce},      {"prop_fy", dim::kForce},      {"prop_fz", dim::kForce},
      {"prop_l", dim::kEnergy},      {"prop_m", dim::kEnergy},      {"prop_n", dim::kEnergy},
      {"aero_fx", dim::kForce},      {"aero_fy", dim::kForce},      {"aero_fz", dim::kForce},
      {"aero_l", dim::kEnergy},      {"aero_m", dim::kEnergy},      {"aero_n", dim::kEnergy},
      {"compression", dim::kLength}, {"force", dim::kForce},        {"energy", dim::kEnergy},
      {"delta", dim::kAngle},        {"delta_roll", dim::kAngle},
      {"delta_pitch", dim::kAngle},  {"delta_yaw", dim::kAngle},
      {"error", dim::kAngle},        {"error_roll", dim::kAngle},
      {"error_pitch", dim::kAngle},  {"error_yaw", dim::kAngle},
      {"integral_roll", Dimension(0, 0, 1, 0, 1)}, {"integral_pitch", Dimension(0, 0, 1, 0, 1)},
      {"integral_yaw", Dimension(0, 0, 1, 0, 1)},  {"active", dim::kDimensionless},
      {"sensed_acceleration", dim::kAcceleration}, {"throttle_command", dim::kDimensionless},
  };
  if (auto it = kChannels.find(q); it != kChannels.end()) return it->second;
  return JointChannelDimension(q);  // <joint>.theta, <a>.<b>.dx, ...
}

namespace {

bool IsIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

std::string Format(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Reports `si_value` of `key` when it is outside [lo, hi] (SI, inclusive), naming the range in
// `unit` (SI values times `scale`) and why it is that. Returns whether the value is inside.
bool CheckRange(MapReader& m, const std::string& key, double si_value, double lo, double hi,
                const char* unit, const char* why) {
  if (si_value >= lo && si_value <= hi) return true;
  m.Error(key, ChildPath(m.path(), key) + ": must be within [" + Format(lo) + ", " + Format(hi) +
                   "] " + unit + " (" + why + "), got " + Format(si_value) + " " + unit);
  return false;
}

// The largest number of output samples a run may ask for: 1e7 rows of history.csv are a
// few GB; more is a mistake in stop_time or output.interval, not a study.
constexpr double kMaxOutputSamples = 1e7;

// ----------------------------------------------------------------------- sections

void ReadEarth(MapReader m, EarthProblem* e) {
  e->shape = m.Enum("shape", kShapes, e->shape);
  e->rotating = m.Bool("rotating", e->rotating);
  e->equatorial_radius = m.Quantity("equatorial_radius", dim::kLength, e->equatorial_radius);
  e->inverse_flattening =
      m.Quantity("inverse_flattening", dim::kDimensionless, e->inverse_flattening);
  e->omega = m.Quantity("omega", dim::kAngularRate, e->omega);
  e->mu = m.Quantity("mu", dim::kGravitationalParameter, e->mu);
  e->flat_origin_altitude =
      m.Quantity("flat_origin_altitude", dim::kLength, e->flat_origin_altitude);
  m.CheckUnknownKeys();

  const std::string& p = m.path();
  if (e->shape == EarthProblem::Shape::kFlat && e->rotating) {
    m.Error("rotating", ChildPath(p, "rotating") +
                            ": a flat Earth does not rotate (use shape sphere or wgs84)");
  }
  if (e->equatorial_radius <= 0.0) {
    m.Error("equatorial_radius", ChildPath(p, "equatorial_radius") + ": must be positive");
  }
  if (e->mu <= 0.0) {
    m.Error("mu", ChildPath(p, "mu") + ": must be positive");
  } else {
    CheckRange(m, "mu", e->mu, 1e3, 1e18, "m^3/s^2", "Earth 3.986e14; the models are for a planet");
  }
  if (e->equatorial_radius > 0.0) {
    CheckRange(m, "equatorial_radius", e->equatorial_radius, 1e3, 1e9, "m",
               "Earth 6.378e6; the models are for a planet");
  }
  CheckRange(m, "omega", e->omega, -1e-2, 1e-2, "rad/s", "Earth 7.29e-5");
  if (e->inverse_flattening <= 1.0) {
    m.Error("inverse_flattening",
            ChildPath(p, "inverse_flattening") + ": must be greater than 1 (it is 1/f)");
  }
}

void ReadGravity(MapReader m, const EarthProblem& earth, GravityProblem* g) {
  const bool round = earth.shape != EarthProblem::Shape::kFlat;
  g->model = m.Enum("model", kGravityModels,
                    round ? GravityProblem::Model::kInverseSquare : GravityProblem::Model::kConstant);
  g->g0 = m.Quantity("g0", dim::kAcceleration, g->g0);
  g->j2 = m.Quantity("j2", dim::kDimensionless, g->j2);
  g->j3 = m.Quantity("j3", dim::kDimensionless, g->j3);
  g->j4 = m.Quantity("j4", dim::kDimensionless, g->j4);
  g->reference_radius = m.Quantity("reference_radius", dim::kLength, earth.equatorial_radius);
  m.CheckUnknownKeys();

  const std::string& p = m.path();
  if (!round && (g->model == GravityProblem::Model::kJ2 ||
                 g->model == GravityProblem::Model::kJ2J3J4)) {
    m.Error("model", ChildPath(p, "model") +
                         ": zonal harmonics need a round Earth (earth.shape sphere or wgs84)");
  }
  if (g->g0 < 0.0) {
    m.Error("g0", ChildPath(p, "g0") + ": must not be negative");
  } else {
    CheckRange(m, "g0", g->g0, 0.0, 1e3, "m/s^2", "Earth 9.80665");
  }
  for (const auto& [key, j] : {std::pair<const char*, double>{"j2", g->j2}, {"j3", g->j3}, {"j4", g->j4}}) {
    CheckRange(m, key, j, -0.1, 0.1, "", "Earth's J2 1.08e-3; a zonal series is for a near-sphere");
  }
  if (g->reference_radius <= 0.0) {
    m.Error("reference_radius", ChildPath(p, "reference_radius") + ": must be positive");
  } else {
    CheckRange(m, "reference_radius", g->reference_radius, 1e3, 1e9, "m", "Earth 6.378e6");
  }
}

void ReadAtmosphere(MapReader m, AtmosphereProblem* a) {
  a->model = m.Enum("model", kAtmosphereModels, a->model);
  a->scale_height = m.Quantity("scale_height", dim::kLength, a->scale_height);
  a->reference_altitude = m.Quantity("reference_altitude", dim::kLength, a->reference_altitude);
  a->reference_density = m.Quantity("reference_density", dim::kDensity, a->reference_density);
  a->temperature = m.Quantity("temperature", dim::kTemperature);
  a->match_dynamic_pressure = m.Quantity("match_dynamic_pressure", dim::kPressure);
  m.CheckUnknownKeys();

  const std::string& p = m.path();
  if (a->scale_height <= 0.0) {
    m.Error("scale_height", ChildPath(p, "scale_height") + ": must be positive");
  } else {
    CheckRange(m, "scale_height", a->scale_height, 1.0, 1e7, "m", "Earth about 7200");
  }
  if (a->reference_density <= 0.0) {
    m.Error("reference_density", ChildPath(p, "reference_density") + ": must be positive");
  } else {
    CheckRange(m, "reference_density", a->reference_density, 0.0, 1e3, "kg/m^3",
               "sea level 1.225; a gas, not a liquid");
  }
  if (a->temperature && *a->temperature <= 0.0) {
    m.Error("temperature", ChildPath(p, "temperature") + ": must be positive (absolute)");
  } else if (a->temperature) {
    CheckRange(m, "temperature", *a->temperature, 0.0, 1e4, "K", "sea level 288.15");
  }
  if (a->match_dynamic_pressure) {
    if (*a->match_dynamic_pressure <= 0.0) {
      m.Error("match_dynamic_pressure",
              ChildPath(p, "match_dynamic_pressure") + ": must be positive");
    }
    if (a->model != AtmosphereProblem::Model::kExponential) {
      m.Error("match_dynamic_pressure", ChildPath(p, "match_dynamic_pressure") +
                                            ": only for the exponential model");
    }
  }
}

void ReadWind(MapReader m, sim::WindProblem* w) {
  w->steady_ned = m.Vector<3>("steady_ned", dim::kVelocity, w->steady_ned);
  w->shear_ned = m.Vector<3>("shear_ned", dim::kInverseTime, w->shear_ned);
  w->shear_reference_altitude =
      m.Quantity("shear_reference_altitude", dim::kLength, w->shear_reference_altitude);
  m.CheckUnknownKeys();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(w->steady_ned[i]) > 1e3) {
      m.Error("steady_ned", ChildPath(m.path(), "steady_ned") + "[" + std::to_string(i) +
                                "]: must be within [-1000, 1000] m/s (the jet stream peaks near "
                                "100), got " + Format(w->steady_ned[i]) + " m/s");
    }
    if (std::abs(w->shear_ned[i]) > 10.0) {
      m.Error("shear_ned", ChildPath(m.path(), "shear_ned") + "[" + std::to_string(i) +
                               "]: must be within [-10, 10] 1/s (a severe shear is about 0.1), got " +
                               Format(w->shear_ned[i]) + " 1/s");
    }
  }
}

void ReadInertia(MapReader m, BodyProblem* b) {
  std::optional<double> xx = m.RequiredQuantity("xx", dim::kInertia);
  std::optional<double> yy = m.RequiredQuantity("yy", dim::kInertia);
  std::optional<double> zz = m.RequiredQuantity("zz", dim::kInertia);
  b->Ixy = m.Quantity("xy", dim::kInertia, 0.0);
  b->Ixz = m.Quantity("xz", dim::kInertia, 0.0);
  b->Iyz = m.Quantity("yz", dim::kInertia, 0.0);
  m.CheckUnknownKeys();
  if (!xx || !yy || !zz) return;
  b->Ixx = *xx;
  b->Iyy = *yy;
  b->Izz = *zz;

  ReadContext* c = m.context();
  const std::string& p = m.path();
  for (const auto& [key, value] : {std::pair<const char*, double>{"xx", b->Ixx},
                                   {"yy", b->Iyy}, {"zz", b->Izz}}) {
    if (value <= 0.0) {
      m.Error(key, ChildPath(p, key) + ": a moment of inertia must be positive, got " +
                       Format(value) + " kg*m^2");
      return;
    }
  }
  // Limits that keep the tensor's arithmetic (eigenvalues, inverse, I·ω) well inside double
  // range: a Saturn V is about 1e9 kg*m^2, a 1 g test mass about 1e-8.
  bool in_range = true;
  for (const auto& [key, value] : {std::pair<const char*, double>{"xx", b->Ixx}, {"yy", b->Iyy},
                                   {"zz", b->Izz}}) {
    in_range = CheckRange(m, key, value, 1e-12, 1e15, "kg*m^2", "a body, from a gram to a launcher") &&
               in_range;
  }
  for (const auto& [key, value] : {std::pair<const char*, double>{"xy", b->Ixy}, {"xz", b->Ixz},
                                   {"yz", b->Iyz}}) {
    in_range = CheckRange(m, key, value, -1e15, 1e15, "kg*m^2", "a body, from a gram to a launcher") &&
               in_range;
  }
  if (!in_range) return;
  // I = [[Ixx, −Ixy, −Ixz], [−Ixy, Iyy, −Iyz], [−Ixz, −Iyz, Izz]] (problem.h convention).
  Eigen::Matrix3d inertia;
  inertia << b->Ixx, -b->Ixy, -b->Ixz, -b->Ixy, b->Iyy, -b->Iyz, -b->Ixz, -b->Iyz, b->Izz;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(inertia);
  const Eigen::Vector3d principal = solver.eigenvalues();  // ascending
  // Relative tolerance: a thin plate or rod sits exactly on the bounds; 1e-9 of the trace
  // accepts tabulated values rounded to ~10 digits and rejects any real violation.
  const double tol = 1e-9 * inertia.trace();
  if (principal(0) <= tol) {
    c->SubtreeError(m.mark(), p,
                    p + ": inertia is not positive definite (principal moments " +
                        Format(principal(0)) + ", " + Format(principal(1)) + ", " +
                        Format(principal(2)) + " kg*m^2)");
    return;
  }
  // Triangle inequality of the principal moments (I1 + I2 >= I3): the mass distribution's
  // second moments tr(I)/2 − I must be non-negative.
  if (principal(0) + principal(1) < principal(2) - tol) {
    std::string message = p + ": inertia violates the triangle inequality: principal moments " +
                          Format(principal(0)) + " + " + Format(principal(1)) + " < " +
                          Format(principal(2)) + " kg*m^2";
    if (b->Ixy == 0.0 && b->Ixz == 0.0 && b->Iyz == 0.0) {
      message = p + ": inertia violates the triangle inequality (need Ixx + Iyy >= Izz, "
                    "Iyy + Izz >= Ixx, Izz + Ixx >= Iyy; got " +
                Format(b->Ixx) + ", " + Format(b->Iyy) + ", " + Format(b->Izz) + " kg*m^2)";
    }
    c->SubtreeError(m.mark(), p, message);
  }
}

// A map of names to names (e.g. aero inputs: model input → quantity).
std::map<std::string, std::string> ReadNameMap(MapReader m) {
  std::map<std::string, std::string> out;
  for (const MapReader::Entry& e : m.Entries()) {
    const std::string path = ChildPath(m.path(), e.key);
    if (!e.value.IsScalar()) {
      m.context()->Error(e.key_mark, path, path + ": expected a name or a number");
      continue;
    }
    out[e.key] = e.value.Scalar();
  }
  return out;
}

// The database keys of an aero section (model table / daveml): file, inputs, outputs, axes,
// controls. The file is loaded here (relative to the scenario's folder), so a bad database
// is reported at its `file` key with the database's own file:line.
void ReadAeroDatabase(MapReader& m, AeroProblem* a) {
  const bool database =
      a->model == AeroProblem::Model::kTable || a->model == AeroProblem::Model::kDaveml;
  const std::string& p = m.path();
  std::optional<std::string> file = m.String("file");
  const std::optional<std::string> daveml_source = m.String("daveml_source");
  std::vector<std::pair<std::string, YAML::Mark>> increments;
  const YAML::Node inc = m.Node("increments");
  if (inc.IsDefined() && !inc.IsNull()) {
    if (!inc.IsSequence()) {
      m.Error("increments", ChildPath(p, "increments") + ": expected a list of table files");
    } else {
      for (size_t i = 0; i < inc.size(); ++i) {
        if (!inc[i].IsScalar() || inc[i].Scalar().empty()) {
          m.context()->Error(inc[i].Mark(), ChildPath(p, "increments") + "[" + std::to_string(i) + "]",
                             ChildPath(p, "increments") + "[" + std::to_string(i) + "]: expected a table file");
        } else {
          increments.emplace_back(inc[i].Scalar(), inc[i].Mark());
        }
      }
    }
  }
  for (const char* key : {"increments", "daveml_source"}) {
    if (m.Has(key) && a->model != AeroProblem::Model::kTable) {
      m.Error(key, ChildPath(p, key) + ": '" + key + "' belongs to a table model (model: table)");
    }
  }
  const std::string& scenario_file = m.context()->file();
  const size_t scenario_slash = scenario_file.find_last_of('/');
  const std::string scenario_dir =
      scenario_slash == std::string::npos ? "." : scenario_file.substr(0, scenario_slash);
  bool switched = false;
  if (a->model == AeroProblem::Model::kTable && daveml_source) {
    std::filesystem::path source(*daveml_source);
    if (source.is_relative()) source = std::filesystem::path(scenario_dir) / source;
    a->daveml_source = std::filesystem::absolute(source).lexically_normal().string();
    if (m.context()->aero_source == "daveml") {
      // aero_source: daveml — the model the tables were exported from, with the same
      // inputs (an "A+B" axis binds A and B) and outputs.
      a->model = AeroProblem::Model::kDaveml;
      file = daveml_source;
      switched = true;
      increments.clear();
    }
  }
  a->input_map = ReadNameMap(m.Map("inputs"));
  a->output_map = ReadNameMap(m.Map("outputs"));
  a->axes = m.Enum<std::string>("axes", kAeroAxes, a->axes);
  a->controls.clear();
  const YAML::Node controls = m.Node("controls");
  if (controls.IsDefined() && !controls.IsNull()) {
    if (!controls.IsSequence()) {
      m.Error("controls", ChildPath(p, "controls") + ": expected a list of control names");
    } else {
      for (size_t i = 0; i < controls.size(); ++i) {
        const std::string name = controls[i].IsScalar() ? controls[i].Scalar() : "";
        if (!IsIdentifier(name)) {
          m.context()->Error(controls[i].Mark(), ChildPath(p, "controls") + "[" +
                                                     std::to_string(i) + "]",
                             ChildPath(p, "controls") + "[" + std::to_string(i) +
                                 "]: a control name must be letters, digits and '_'");
        } else {
          a->controls.push_back(name);
        }
      }
      if (a->controls.size() > static_cast<size_t>(sim::kMaxAeroControls)) {
        m.Error("controls", ChildPath(p, "controls") + ": at most " +
                                std::to_string(sim::kMaxAeroControls) + " controls");
      }
    }
  }
  if (!database) {
    for (const char* key : {"file", "inputs", "outputs", "axes", "controls", "increments", "daveml_source"}) {
      if (m.Has(key)) {
        m.Error(key, ChildPath(p, key) + ": '" + key +
                         "' belongs to a database model (model: table or daveml)");
      }
    }
    return;
  }
  if (!file) {
    m.MissingKey("file");
    return;
  }
  a->database_file = *file;
  a->increment_files.clear();
  try {
    LoadAeroDatabase(a, scenario_dir);
  } catch (const std::exception& e) {
    const char* key = switched ? "daveml_source" : "file";
    m.Error(key, ChildPath(p, key) + ": " + e.what());
  }
  for (size_t i = 0; i < increments.size(); ++i) {
    std::string f = increments[i].first;
    try {
      a->increment_tables.push_back(LoadAeroIncrement(&f, scenario_dir));
      a->increment_files.push_back(f);
    } catch (const std::exception& e) {
      const std::string path = ChildPath(p, "increments") + "[" + std::to_string(i) + "]";
      m.context()->Error(increments[i].second, path, path + ": " + e.what());
    }
  }
}

// aero.scale and aero.bias: a number per coefficient name the body's model has
// (sim::AdjustableAeroCoefficients); C ← scale·C + bias.
void ReadAeroUncertainty(MapReader& m, AeroProblem* a) {
  if (!m.Has("scale") && !m.Has("bias")) return;
  std::vector<std::string> names;
  bool names_known = true;
  try {
    // "bodies.NAME.aero" → NAME (the body's name in the model's messages)
    const std::string& p = m.path();
    const size_t first = p.find('.') + 1, last = p.rfind('.');
    names = sim::AdjustableAeroCoefficients(*a, p.substr(first, last - first));
  } catch (const std::exception&) {
    names_known = false;  // the database's own error is reported when the model is built
  }
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  for (const char* key : {"scale", "bias"}) {
    MapReader r = m.Map(key);
    std::map<std::string, double>& out =
        std::string(key) == "scale" ? a->coefficient_scale : a->coefficient_bias;
    for (const MapReader::Entry& e : r.Entries()) {
      const std::optional<double> v = r.Quantity(e.key, dim::kDimensionless);
      if (!v) continue;
      if (names_known && std::find(names.begin(), names.end(), e.key) == names.end()) {
        r.Error(e.key, ChildPath(r.path(), e.key) + ": '" + e.key +
                           "' is not a coefficient of this body's aerodynamics" +
                           (list.empty() ? std::string(" (it has none)") : " (" + list + ")"));
        continue;
      }
      if (!std::isfinite(*v)) {
        r.Error(e.key, ChildPath(r.path(), e.key) + ": must be finite");
        continue;
      }
      out[e.key] = *v;
    }
    r.CheckUnknownKeys();
  }
}

void ReadAero(MapReader m, AeroProblem* a) {
  a->model = m.Enum("model", kAeroModels,
                    m.present() ? AeroProblem::Model::kConstant : AeroProblem::Model::kNone);
  MapReader ref = m.Map("reference");
  a->reference_area = ref.Quantity("area", dim::kArea, 0.0);
  a->reference_span = ref.Quantity("span", dim::kLength, 0.0);
  a->reference_chord = ref.Quantity("chord", dim::kLength, 0.0);
  a->moment_reference_ref = ref.OptionalVector<3>("moment_point", dim::kLength);
  ref.CheckUnknownKeys();
  MapReader co = m.Map("coefficients");
  a->CA = co.Quantity("CA", dim::kDimensionless, 0.0);
  a->CY = co.Quantity("CY", dim::kDimensionless, 0.0);
  a->CN = co.Quantity("CN", dim::kDimensionless, 0.0);
  a->CD = co.Quantity("CD", dim::kDimensionless, 0.0);
  a->CL = co.Quantity("CL", dim::kDimensionless, 0.0);
  a->CS = co.Quantity("CS", dim::kDimensionless, 0.0);
  a->Cl = co.Quantity("Cl", dim::kDimensionless, 0.0);
  a->Cm = co.Quantity("Cm", dim::kDimensionless, 0.0);
  a->Cn = co.Quantity("Cn", dim::kDimensionless, 0.0);
  co.CheckUnknownKeys();
  MapReader da = m.Map("damping");
  a->Clp = da.Quantity("Clp", dim::kDimensionless, 0.0);
  a->Cmq = da.Quantity("Cmq", dim::kDimensionless, 0.0);
  a->Cnr = da.Quantity("Cnr", dim::kDimensionless, 0.0);
  da.CheckUnknownKeys();
  a->min_airspeed_for_damping =
      m.Quantity("min_airspeed_for_damping", dim::kVelocity, a->min_airspeed_for_damping);
  ReadAeroDatabase(m, a);
  ReadAeroUncertainty(m, a);
  ReadInterference(m.Map("interference"), a);  // io/scenario_interference.h
  m.CheckUnknownKeys();

  if (a->model == AeroProblem::Model::kNone) return;
  const std::string p = ChildPath(m.path(), "reference");
  if (!ref.Has("area")) {
    if (ref.present()) {
      ref.MissingKey("area");
    } else {
      m.MissingKey("reference");
    }
  } else if (a->reference_area <= 0.0) {
    ref.Error("area", ChildPath(p, "area") + ": the reference area must be positive when aero "
                                             "is on, got " + Format(a->reference_area) + " m^2");
  }
  // A database gives all six coefficients: it needs span and chord.
  const bool database =
      a->model == AeroProblem::Model::kTable || a->model == AeroProblem::Model::kDaveml;
  const bool needs_span =
      database || a->Cl != 0.0 || a->Cn != 0.0 || a->Clp != 0.0 || a->Cnr != 0.0;
  const bool needs_chord = database || a->Cm != 0.0 || a->Cmq != 0.0;
  if (needs_span && a->reference_span <= 0.0) {
    ref.Error("span", ChildPath(p, "span") +
                          ": a positive reference span is needed for Cl, Cn, Clp, Cnr");
  }
  if (needs_chord && a->reference_chord <= 0.0) {
    ref.Error("chord", ChildPath(p, "chord") + ": a positive reference chord is needed for Cm, Cmq");
  }
  if (a->min_airspeed_for_damping <= 0.0) {
    m.Error("min_airspeed_for_damping",
            ChildPath(m.path(), "min_airspeed_for_damping") + ": must be positive");
  }
}

// The largest initial altitude (or flat-Earth coordinate) sepsim accepts: 100,000 km, past
// geostationary orbit. Beyond it nothing in the Earth, gravity or atmosphere models is
// meant to hold, and near 1e308 the state arithmetic itself overflows.
constexpr double kMaxAltitude = 1e8;  // metres
constexpr char kAltitudeRangeMessage[] =
    ": is above 100,000 km; sepsim's Earth, gravity and atmosphere models are for flight near "
    "the Earth";

void ReadInitial(MapReader m, const EarthProblem& earth, sim::InitialStateProblem* s) {
  const bool round = earth.shape != EarthProblem::Shape::kFlat;
  const std::string& p = m.path();
  std::optional<double> lat = m.Quantity("latitude", dim::kAngle);
  std::optional<double> lon = m.Quantity("longitude", dim::kAngle);
  std::optional<double> alt = m.Quantity("altitude", dim::kLength);
  std::optional<std::array<double, 3>> pos = m.OptionalVector<3>("position", dim::kLength);
  s->velocity_ned = m.Vector<3>("velocity_ned", dim::kVelocity, s->velocity_ned);
  MapReader euler = m.Map("euler");
  s->euler = {euler.Quantity("roll", dim::kAngle, 0.0), euler.Quantity("pitch", dim::kAngle, 0.0),
              euler.Quantity("yaw", dim::kAngle, 0.0)};
  euler.CheckUnknownKeys();
  MapReader rates = m.Map("rates");
  s->rate_B = {rates.Quantity("p", dim::kAngularRate, 0.0),
               rates.Quantity("q", dim::kAngularRate, 0.0),
               rates.Quantity("r", dim::kAngularRate, 0.0)};
  rates.CheckUnknownKeys();
  s->rate_relative_to_earth = m.Enum("rates_relative_to", kRateFrames, false);
  m.CheckUnknownKeys();
  for (int i = 0; i < 3; ++i) {
    if (std::abs(s->velocity_ned[i]) > 1e5) {
      m.Error("velocity_ned", ChildPath(p, "velocity_ned") + "[" + std::to_string(i) +
                                  "]: must be within [-1e5, 1e5] m/s (nine times the Earth's "
                                  "escape speed), got " + Format(s->velocity_ned[i]) + " m/s");
    }
  }
  for (const auto& [key, value] : {std::pair<const char*, double>{"p", s->rate_B[0]},
                                   {"q", s->rate_B[1]}, {"r", s->rate_B[2]}}) {
    CheckRange(rates, key, value, -1e4, 1e4, "rad/s", "about 1600 revolutions per second");
  }

  if (round) {
    if (m.Has("position")) {
      m.Error("position", ChildPath(p, "position") +
                              ": 'position' is for a flat Earth; on a round Earth give "
                              "latitude, longitude and altitude");
    }
    s->latitude = lat.value_or(0.0);
    s->longitude = lon.value_or(0.0);
    s->altitude = alt.value_or(0.0);
    if (std::abs(s->latitude) > 90.0 * kDeg * (1 + 1e-15)) {
      m.Error("latitude", ChildPath(p, "latitude") + ": must be within [-90, 90] deg");
    }
    if (s->altitude <= -0.5 * earth.equatorial_radius) {
      m.Error("altitude", ChildPath(p, "altitude") + ": is below half the Earth radius");
    } else if (s->altitude > kMaxAltitude) {
      m.Error("altitude", ChildPath(p, "altitude") + kAltitudeRangeMessage);
    }
  } else {
    for (const char* key : {"latitude", "longitude"}) {
      if (m.Has(key)) {
        m.Error(key, ChildPath(p, key) + ": '" + key +
                         "' needs a round Earth (earth.shape sphere or wgs84); on a flat "
                         "Earth give position or altitude");
      }
    }
    // Flat Earth: position_W (z down) and altitude (= −z above the frame origin) agree.
    if (m.Has("position") && m.Has("altitude")) {
      m.Error("altitude", p + ": give either position or altitude, not both");
    }
    if (pos) {
      s->position_W = *pos;
      s->altitude = -(*pos)[2];
      for (int i = 0; i < 3; ++i) {
        if (std::abs((*pos)[i]) > kMaxAltitude) {
          m.Error("position", ChildPath(p, "position") + "[" + std::to_string(i) +
                                  "]: is beyond 100,000 km from the frame origin; sepsim's "
                                  "Earth, gravity and atmosphere models are for flight near "
                                  "the Earth");
        }
      }
    } else {
      s->altitude = alt.value_or(0.0);
      s->position_W = {0.0, 0.0, -s->altitude};
    }
    if (!pos && std::abs(s->altitude) > kMaxAltitude) {
      m.Error("altitude", ChildPath(p, "altitude") + kAltitudeRangeMessage);
    }
  }
  if (std::abs(s->euler[1]) > 90.0 * kDeg * (1 + 1e-15)) {
    euler.Error("pitch", ChildPath(euler.path(), "pitch") +
                             ": must be within [-90, 90] deg (3-2-1 Euler angles)");
  }
}

void ReadBody(MapReader m, const EarthProblem& earth, BodyProblem* b) {
  // A DAVE-ML mass model gives mass, inertia and CG (io/scenario_mass_model.h).
  const bool mass_model = m.Has("mass_properties");
  if (mass_model) {
    for (const char* key : {"mass", "inertia", "cg"})
      if (m.Has(key))
        m.Error(key, ChildPath(m.path(), key) + ": the mass model (mass_properties) gives the "
                                                "mass properties; remove '" + key + "'");
    ReadMassModel(m.Map("mass_properties"), b);
    if (m.Has("aero") && m.Map("aero").Has("reference") &&
        m.Map("aero").Map("reference").Has("moment_point"))
      m.Error("aero", ChildPath(m.path(), "aero.reference.moment_point") +
                          ": the mass model gives the moment reference centre; remove it");
  }
  std::optional<double> mass = mass_model ? std::nullopt : m.RequiredQuantity("mass", dim::kMass);
  if (mass) {
    b->mass = *mass;
    if (*mass <= 0.0) {
      m.Error("mass", ChildPath(m.path(), "mass") + ": mass must be positive, got '" +
                          m.Node("mass").Scalar() + "'");
    } else {
      CheckRange(m, "mass", *mass, 1e-6, 1e10, "kg", "a body, from a milligram to ten Saturn Vs");
    }
  }
  if (!mass_model) {
    ReadInertia(m.RequiredMap("inertia"), b);
    b->cg_reference = m.Vector<3>("cg", dim::kLength, b->cg_reference);
  }
  ReadAero(m.Map("aero"), &b->aero);
  ReadInitial(m.Map("initial"), earth, &b->initial);
  ReadBodyPropulsion(m, b);  // engines, throttle, thrusters
  ReadBodyGeometry(m.Map("geometry"), &b->geometry, b->engines.size());
  m.CheckUnknownKeys();
}

void ReadBodies(MapReader m, const EarthProblem& earth, std::vector<BodyProblem>* bodies) {
  ReadContext* c = m.context();
  std::vector<std::string> file_names;
  for (const MapReader::Entry& e : m.Entries()) {
    if (!c->WasCreatedByOverride(ChildPath(m.path(), e.key))) file_names.push_back(e.key);
  }
  std::set<std::string> seen;
  for (const MapReader::Entry& e : m.Entries()) {
    const std::string path = ChildPath(m.path(), e.key);
    if (c->WasCreatedByOverride(path)) {
      // An override named a body the file does not have: a typo, not a new body.
      std::string message = "no body '" + e.key + "' in bodies";
      const std::string guess = ClosestMatch(e.key, file_names);
      if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
      c->Error(e.key_mark, path, message);
      continue;
    }
    if (!seen.insert(e.key).second) {
      c->Error(e.key_mark, path, "duplicate body '" + e.key + "' in bodies");
      continue;
    }
    if (!IsIdentifier(e.key)) {
      c->Error(e.key_mark, path,
               "body name '" + e.key + "' must be letters, digits and '_' (not first a digit)");
    }
    MapReader body(c, e.value, path);
    if (!body.present()) {
      if (!e.value.IsMap()) {
        c->Error(e.key_mark, path, path + ": expected the body's section (mass, inertia, ...)");
      }
      continue;
    }
    BodyProblem b;
    b.name = e.key;
    ReadBody(body, earth, &b);
    bodies->push_back(std::move(b));
  }
  if (m.present() && m.Entries().empty()) {
    c->Error(m.mark(), m.path(), "bodies: at least one body is needed");
  }
}

void ReadEvents(ReadContext* c, const YAML::Node& node, const std::vector<BodyProblem>& bodies,
                const std::vector<sim::JointProblem>& joints,
                const std::vector<std::string>& other_prefixes,
                std::vector<EventProblem>* events) {
  if (!node.IsDefined() || node.IsNull()) return;
  if (!node.IsSequence()) {
    c->Error(node.Mark(), "events", "events: expected a list of events, got a section or value");
    return;
  }
  std::vector<std::string> body_names;
  for (const BodyProblem& b : bodies) body_names.push_back(b.name);
  body_names.insert(body_names.end(), other_prefixes.begin(), other_prefixes.end());
  std::set<std::string> names;
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string path = "events[" + std::to_string(i) + "]";
    MapReader m(c, node[i], path);
    if (!m.present()) {
      if (node[i].IsNull()) c->Error(node[i].Mark(), path, path + ": empty event");
      continue;
    }
    EventProblem e;
    std::optional<std::string> name = m.RequiredString("name");
    if (m.Has("after")) {  // a sequence event: `delay` after another event
      if (name) e.name = *name;
      if (name && !names.insert(*name).second)
        m.Error("name", path + ".name: duplicate event name '" + *name + "'");
      e.after = m.String("after", "");
      if (e.after.empty()) m.Error("after", path + ".after: expected an event name");
      const std::optional<double> delay = m.RequiredQuantity("delay", dim::kTime);
      if (delay) {
        e.delay = *delay;
        if (!(*delay > 0.0)) m.Error("delay", path + ".delay: must be positive");
      }
      for (const char* key : {"channel", "threshold", "direction"})
        if (m.Has(key))
          m.Error(key, ChildPath(path, key) + ": a sequence event (after:) has no " + key);
      e.stop = m.Bool("stop", false);
      if (e.stop) m.Error("stop", path + ".stop: a sequence event cannot stop the run");
      m.CheckUnknownKeys();
      events->push_back(std::move(e));
      continue;
    }
    std::optional<std::string> channel = m.RequiredString("channel");
    e.direction = m.Enum("direction", kDirections, e.direction);
    e.stop = m.Bool("stop", e.stop);
    if (name) {
      e.name = *name;
      if (!names.insert(*name).second) {
        m.Error("name", path + ".name: duplicate event name '" + *name + "'");
      }
    }
    std::optional<Dimension> d;
    if (channel) {
      e.channel = *channel;
      d = ChannelDimension(*channel);
      const size_t dot = channel->find('.');
      if (dot != std::string::npos) {
        const std::string body = channel->substr(0, dot);
        const auto joint = std::find_if(joints.begin(), joints.end(),
                                        [&](const sim::JointProblem& j) { return j.name == body; });
        if (joint != joints.end()) {
          const std::string q = channel->substr(dot + 1);
          const std::vector<std::string>& known = JointChannelQuantities();
          if (std::find(known.begin(), known.end(), q) == known.end()) {
            std::string message = path + ".channel: joint '" + body + "' has no channel '" + q + "'";
            const std::string guess = ClosestMatch(q, known);
            if (!guess.empty()) message += " (did you mean '" + body + "." + guess + "'?)";
            m.Error("channel", message);
          }
        } else if (std::find(body_names.begin(), body_names.end(), body) == body_names.end()) {
          std::string message = path + ".channel: no body " + (joints.empty() ? "" : "or joint ") +
                                "'" + body + "' for channel '" + *channel + "'";
          std::vector<std::string> names = body_names;
          for (const sim::JointProblem& j : joints) names.push_back(j.name);
          const std::string guess = ClosestMatch(body, names);
          if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
          m.Error("channel", message);
        }
      }
    }
    if (!m.Has("threshold")) {
      m.MissingKey("threshold");
    } else if (d) {
      e.threshold = m.Quantity("threshold", *d, 0.0);
    } else {
      YAML::Node t = m.Node("threshold");
      std::string error;
      std::optional<Quantity> q;
      if (t.IsScalar()) q = ParseAnyQuantity(t.Scalar(), &error);
      if (q) {
        e.threshold = q->value;
      } else {
        c->Error(t.Mark(), path + ".threshold",
                 path + ".threshold: " + (t.IsScalar() ? error : "expected a number"));
      }
    }
    m.CheckUnknownKeys();
    events->push_back(std::move(e));
  }
}

void ReadIntegrator(MapReader m, IntegratorProblem* in) {
  in->method = m.Enum("method", sim::IntegratorMethodNames(), in->method);
  in->rtol = m.Quantity("rtol", dim::kDimensionless, in->rtol);
  in->atol = m.Quantity("atol", dim::kDimensionless, in->atol);
  in->fixed_step = m.Quantity("fixed_step", dim::kTime, in->fixed_step);
  in->max_step = m.Quantity("max_step", dim::kTime, in->max_step);
  in->max_steps = m.Integer("max_steps", in->max_steps, 1, 1000000000);
  in->event_tolerance = m.Quantity("event_tolerance", dim::kTime, in->event_tolerance);
  m.CheckUnknownKeys();
  const std::string& p = m.path();
  if (in->rtol <= 0.0) {
    m.Error("rtol", ChildPath(p, "rtol") + ": must be positive");
  } else if (in->rtol < 1e-14) {
    // Below about 50 ulp of 1 no step can meet the tolerance: the step size collapses.
    m.Error("rtol", ChildPath(p, "rtol") + ": must be within [1e-14, 1) (a double carries 16 "
                                           "digits), got " + Format(in->rtol));
  }
  if (in->rtol >= 1.0) m.Error("rtol", ChildPath(p, "rtol") + ": must be less than 1");
  if (in->atol <= 0.0) {
    m.Error("atol", ChildPath(p, "atol") + ": must be positive");
  } else {
    CheckRange(m, "atol", in->atol, 1e-300, 1e10, "", "in the units of each state component");
  }
  if (in->fixed_step <= 0.0) {
    m.Error("fixed_step", ChildPath(p, "fixed_step") + ": must be positive");
  } else {
    CheckRange(m, "fixed_step", in->fixed_step, 1e-9, 1e4, "s", "a nanosecond to about three hours");
  }
  if (in->max_step < 0.0) {
    m.Error("max_step", ChildPath(p, "max_step") + ": must not be negative (0: no limit)");
  }
  if (in->max_steps <= 0) m.Error("max_steps", ChildPath(p, "max_steps") + ": must be positive");
  if (in->event_tolerance <= 0.0) {
    m.Error("event_tolerance", ChildPath(p, "event_tolerance") + ": must be positive");
  } else {
    CheckRange(m, "event_tolerance", in->event_tolerance, 1e-12, 1.0, "s",
               "finer than a double resolves in time; coarser than an event");
  }
}

void ReadOutput(MapReader m, OutputProblem* o) {
  o->interval = m.Quantity("interval", dim::kTime, o->interval);
  o->units = m.Enum("units", kUnits, o->units);
  m.CheckUnknownKeys();
  if (o->interval <= 0.0) m.Error("interval", ChildPath(m.path(), "interval") + ": must be positive");
}

void ReadPerformance(MapReader m, const std::vector<BodyProblem>& bodies, PerformanceProblem* out) {
  std::optional<std::string> core = m.String("core");
  m.CheckUnknownKeys();
  if (!m.present()) return;
  if (!core) {
    m.MissingKey("core");
    return;
  }
  std::string names;
  bool found = false;
  for (const BodyProblem& b : bodies) {
    found = found || b.name == *core;
    names += (names.empty() ? "" : ", ") + b.name;
  }
  if (!found) {
    m.Error("core", "performance.core: no body '" + *core + "' (bodies: " + names + ")");
    return;
  }
  for (const BodyProblem& b : bodies)
    if (b.name == *core + "_undisturbed")
      m.Error("core", "performance.core: the reference body's name '" + b.name +
                          "' is taken by a body of the scenario");
  out->core = *core;
}

std::string Stem(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? path : path.substr(slash + 1);
  const size_t dot = base.find_last_of('.');
  return dot == std::string::npos || dot == 0 ? base : base.substr(0, dot);
}

}  // namespace

sim::Problem ReadScenario(const YAML::Node& root, ReadContext* context) {
  Problem problem;
  problem.source_file = context->file();
  MapReader top(context, root, "");
  if (!top.present()) {
    context->Error(root.IsDefined() ? root.Mark() : YAML::Mark(), "",
                   "the scenario must be a section of key: value pairs");
    return problem;
  }
  // Read first: it decides how every bare angle below is read.
  const std::string angle_unit =
      top.Enum<std::string>("bare_angle_unit", {{"deg", "deg"}, {"rad", "rad"}}, "deg");
  context->bare_angle_unit = angle_unit;
  // Read before the bodies: it decides which database a table body with daveml_source flies.
  context->aero_source =
      top.Enum<std::string>("aero_source", {{"tables", "tables"}, {"daveml", "daveml"}}, "tables");
  problem.name = top.String("name", Stem(context->file()));
  top.Known({"description", "source_file"});  // free text; written by the resolved output
  problem.start_time = top.Quantity("start_time", dim::kTime, problem.start_time);
  problem.stop_time = top.Quantity("stop_time", dim::kTime, problem.stop_time);
  ReadEarth(top.Map("earth"), &problem.earth);
  ReadGravity(top.Map("gravity"), problem.earth, &problem.gravity);
  ReadAtmosphere(top.Map("atmosphere"), &problem.atmosphere);
  ReadWind(top.Map("wind"), &problem.wind);
  ReadBodies(top.RequiredMap("bodies"), problem.earth, &problem.bodies);
  CheckInterference(context, problem.bodies);
  ReadJoints(top, &problem);  // mechanism, joints (io/scenario_joints.cc)
  ReadSpringsAndControl(top, &problem);  // springs:, control:
  ReadClearance(top.Map("clearance"), problem.bodies, &problem.clearance);
  ReadEvents(context, top.Node("events"), problem.bodies, problem.joints,
             PropulsionChannelPrefixes(problem), &problem.events);
  CheckPropulsionEvents(root, problem, context);  // after events, joints
  CheckTanks(root, problem, context);             // after joints, springs, control
  ReadPerformance(top.Map("performance"), problem.bodies, &problem.performance);
  ReadIntegrator(top.Map("integrator"), &problem.integrator);
  ReadOutput(top.Map("output"), &problem.output);
  top.CheckUnknownKeys();
  // A time near 1e16 s has a resolution of a second: steps would no longer advance it.
  bool times_in_range = CheckRange(top, "start_time", problem.start_time, -1e9, 1e9, "s", "about 30 years");
  times_in_range = CheckRange(top, "stop_time", problem.stop_time, -1e9, 1e9, "s", "about 30 years") &&
                   times_in_range;
  if (problem.stop_time <= problem.start_time) {
    top.Error("stop_time", "stop_time: must be later than start_time (" +
                               Format(problem.start_time) + " s)");
  } else if (times_in_range && problem.output.interval > 0.0) {
    const double duration = problem.stop_time - problem.start_time;
    if (duration / problem.output.interval > kMaxOutputSamples) {
      MapReader output = top.Map("output");
      const std::string limit = "at most " + Format(kMaxOutputSamples) +
                                " output samples: output.interval must be at least (stop_time - "
                                "start_time)/" + Format(kMaxOutputSamples) + " = " +
                                Format(duration / kMaxOutputSamples) + " s, got " +
                                Format(problem.output.interval) + " s";
      if (output.Has("interval")) {
        output.Error("interval", "output.interval: " + limit);
      } else {
        top.Error("stop_time", "stop_time: " + limit + " (the default)");
      }
    }
  }
  return problem;
}

sim::Problem LoadScenarioFromString(const std::string& text, const std::string& file_name,
                                    const std::vector<std::string>& overrides) {
  ReadContext context(file_name);
  if (std::optional<Utf8Fault> f = FindInvalidUtf8(text)) {
    throw LoadError({Diagnostic{file_name, f->line, f->column, f->Message("a scenario file")}});
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    Diagnostic d{file_name, e.mark.line + 1, e.mark.column + 1, "YAML syntax error: " + e.msg};
    if (e.mark.line < 0) d.line = d.column = 0;
    throw LoadError({d});
  }
  PrepareJointOverrides(root, overrides, &context);  // joints.<name>.…
  for (const std::string& assignment : overrides) {
    std::string error;
    std::optional<Override> o = ParseOverride(assignment, &error);
    if (!o) {
      context.OverrideError(Override{assignment, ""}, error);
      continue;
    }
    ApplyOverride(root, *o, &context);
  }
  Problem problem = ReadScenario(root, &context);
  context.ThrowIfErrors();
  return problem;
}

sim::Problem LoadScenario(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in || std::filesystem::is_directory(path)) {
    throw LoadError({Diagnostic{path, 0, 0, "cannot open the scenario file"}});
  }
  std::ostringstream text;
  text << in.rdbuf();
  return LoadScenarioFromString(text.str(), path, overrides);
}

// ---------------------------------------------------------------------- resolved output

std::string ResolvedScenarioJson(const sim::Problem& p) {
  using nlohmann::ordered_json;
  auto vec = [](const std::array<double, 3>& v) { return ordered_json::array({v[0], v[1], v[2]}); };
  ordered_json j;
  j["name"] = p.name;
  j["source_file"] = p.source_file;
  j["bare_angle_unit"] = "rad";
  j["start_time"] = p.start_time;
  j["stop_time"] = p.stop_time;
  j["earth"] = {{"shape", NameOf(kShapes, p.earth.shape)},
                {"rotating", p.earth.rotating},
                {"equatorial_radius", p.earth.equatorial_radius},
                {"inverse_flattening", p.earth.inverse_flattening},
                {"omega", p.earth.omega},
                {"mu", p.earth.mu},
                {"flat_origin_altitude", p.earth.flat_origin_altitude}};
  j["gravity"] = {{"model", NameOf(kGravityModels, p.gravity.model)},
                  {"g0", p.gravity.g0},
                  {"j2", p.gravity.j2},
                  {"j3", p.gravity.j3},
                  {"j4", p.gravity.j4},
                  {"reference_radius", p.gravity.reference_radius}};
  ordered_json atmosphere = {{"model", NameOf(kAtmosphereModels, p.atmosphere.model)},
                             {"scale_height", p.atmosphere.scale_height},
                             {"reference_altitude", p.atmosphere.reference_altitude},
                             {"reference_density", p.atmosphere.reference_density}};
  if (p.atmosphere.temperature) atmosphere["temperature"] = *p.atmosphere.temperature;
  if (p.atmosphere.match_dynamic_pressure) {
    atmosphere["match_dynamic_pressure"] = *p.atmosphere.match_dynamic_pressure;
  }
  j["atmosphere"] = atmosphere;
  j["wind"] = {{"steady_ned", vec(p.wind.steady_ned)},
               {"shear_ned", vec(p.wind.shear_ned)},
               {"shear_reference_altitude", p.wind.shear_reference_altitude}};
  ordered_json bodies = ordered_json::object();
  const bool round = p.earth.shape != EarthProblem::Shape::kFlat;
  for (const BodyProblem& b : p.bodies) {
    const AeroProblem& a = b.aero;
    const sim::InitialStateProblem& s = b.initial;
    ordered_json initial;
    if (round) {
      initial["latitude"] = s.latitude;
      initial["longitude"] = s.longitude;
      initial["altitude"] = s.altitude;
    } else {
      initial["position"] = vec(s.position_W);
    }
    initial["velocity_ned"] = vec(s.velocity_ned);
    initial["euler"] = {{"roll", s.euler[0]}, {"pitch", s.euler[1]}, {"yaw", s.euler[2]}};
    initial["rates"] = {{"p", s.rate_B[0]}, {"q", s.rate_B[1]}, {"r", s.rate_B[2]}};
    initial["rates_relative_to"] = s.rate_relative_to_earth ? "earth" : "inertial";
    ordered_json aero = {{"model", NameOf(kAeroModels, a.model)}};
    ordered_json reference = ordered_json::object();
    if (a.reference_area != 0.0 || a.model != AeroProblem::Model::kNone) {
      reference["area"] = a.reference_area;
    }
    reference["span"] = a.reference_span;
    reference["chord"] = a.reference_chord;
    if (a.moment_reference_ref) reference["moment_point"] = vec(*a.moment_reference_ref);
    aero["reference"] = reference;
    aero["coefficients"] = {{"CA", a.CA}, {"CY", a.CY}, {"CN", a.CN}, {"CD", a.CD}, {"CL", a.CL},
                            {"CS", a.CS}, {"Cl", a.Cl}, {"Cm", a.Cm}, {"Cn", a.Cn}};
    aero["damping"] = {{"Clp", a.Clp}, {"Cmq", a.Cmq}, {"Cnr", a.Cnr}};
    aero["min_airspeed_for_damping"] = a.min_airspeed_for_damping;
    if (a.model == AeroProblem::Model::kTable || a.model == AeroProblem::Model::kDaveml) {
      aero["file"] = a.database_file;
      aero["inputs"] = a.input_map;
      aero["outputs"] = a.output_map;
      aero["axes"] = a.axes;
      aero["controls"] = a.controls;
      if (!a.increment_files.empty()) aero["increments"] = a.increment_files;
      if (!a.daveml_source.empty() && a.model == AeroProblem::Model::kTable) aero["daveml_source"] = a.daveml_source;
    }
    if (!a.coefficient_scale.empty()) aero["scale"] = a.coefficient_scale;
    if (!a.coefficient_bias.empty()) aero["bias"] = a.coefficient_bias;
    if (!a.interference.empty()) aero["interference"] = InterferenceJson(a);
    bodies[b.name] = {{"mass", b.mass},
                      {"inertia",
                       {{"xx", b.Ixx}, {"yy", b.Iyy}, {"zz", b.Izz},
                        {"xy", b.Ixy}, {"xz", b.Ixz}, {"yz", b.Iyz}}},
                      {"cg", vec(b.cg_reference)},
                      {"aero", aero},
                      {"initial", initial}};
    AddBodyPropulsionJson(b, &bodies[b.name]);
    if (!b.geometry.empty()) bodies[b.name]["geometry"] = GeometryJson(b.geometry);
  }
  j["bodies"] = bodies;
  WriteJointsJson(p, &j);  // mechanism, joints
  j["springs"] = SpringsJson(p);
  j["control"] = ControlJson(p);
  j["clearance"] = ClearanceJson(p.clearance);
  ordered_json events = ordered_json::array();
  for (const EventProblem& e : p.events) {
    if (!e.after.empty()) {
      events.push_back({{"name", e.name}, {"after", e.after}, {"delay", e.delay}});
      continue;
    }
    events.push_back({{"name", e.name},
                      {"channel", e.channel},
                      {"threshold", e.threshold},
                      {"direction", NameOf(kDirections, e.direction)},
                      {"stop", e.stop}});
  }
  j["events"] = events;
  if (!p.performance.core.empty()) j["performance"] = {{"core", p.performance.core}};
  j["integrator"] = {{"method", sim::IntegratorMethodName(p.integrator.method)},
                     {"rtol", p.integrator.rtol},
                     {"atol", p.integrator.atol},
                     {"fixed_step", p.integrator.fixed_step},
                     {"max_step", p.integrator.max_step},
                     {"max_steps", p.integrator.max_steps},
                     {"event_tolerance", p.integrator.event_tolerance}};
  j["output"] = {{"interval", p.output.interval},
                 {"units", NameOf(kUnits, p.output.units)}};
  return j.dump(2);
}

void WriteResolvedScenario(const sim::Problem& problem, std::ostream& out) {
  out << ResolvedScenarioJson(problem) << "\n";
}

}  // namespace sepsim::io
