#include "io/scenario_propulsion.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "io/scenario_mass_model.h"
#include "sim/core/name_table.h"

namespace sepsim::io {

namespace {

using sim::AxisGainsProblem;
using sim::BodyProblem;
using sim::ControllerProblem;
using sim::EngineProblem;
using sim::Problem;
using sim::SpringProblem;
using sim::TableProblem;
using sim::ThrottleScheduleProblem;
using sim::ThrusterProblem;
using sim::TankProblem;

const std::vector<std::pair<std::string, EngineProblem::Cutoff>> kCutoffs = {
    {"none", EngineProblem::Cutoff::kNone},
    {"exponential", EngineProblem::Cutoff::kExponential},
    {"linear", EngineProblem::Cutoff::kLinear}};
const std::vector<std::pair<std::string, ControllerProblem::Law>> kLaws = {
    {"three_axis", ControllerProblem::Law::kThreeAxis},
    {"pd_elevon", ControllerProblem::Law::kPdElevon},
    {"acceleration_limit", ControllerProblem::Law::kAccelerationLimit}};
const std::vector<std::pair<std::string, ControllerProblem::Effector>> kEffectors = {
    {"gimbal", ControllerProblem::Effector::kGimbal},
    {"surfaces", ControllerProblem::Effector::kSurfaces},
    {"throttle", ControllerProblem::Effector::kThrottle}};
const char* kAxes[3] = {"roll", "pitch", "yaw"};

std::string Format(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

bool IsIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::string Indexed(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

// A list of quantities of any length ≥ 1 at `key` (nullopt when absent or invalid).
std::optional<std::vector<double>> ReadQuantityList(MapReader& m, const std::string& key,
                                                    const Dimension& d) {
  if (!m.Has(key)) return std::nullopt;
  const YAML::Node node = m.Node(key);
  const std::string path = ChildPath(m.path(), key);
  if (!node.IsSequence() || node.size() == 0) {
    m.Error(key, path + ": expected a list of at least one " + DimensionName(d));
    return std::nullopt;
  }
  std::vector<double> out;
  bool ok = true;
  for (size_t i = 0; i < node.size(); ++i) {
    std::optional<double> v = ReadQuantity(m.context(), node[i], Indexed(path, i), d);
    if (v) out.push_back(*v);
    else ok = false;
  }
  if (!ok) return std::nullopt;
  return out;
}

// A piecewise-linear table {<x_key>: [...], values: [...]}: breakpoints strictly increasing,
// as many values as breakpoints.
void ReadTable(MapReader m, const std::string& x_key, const Dimension& x_dim,
               const Dimension& y_dim, TableProblem* t) {
  if (!m.present()) {
    m.context()->Error(m.mark(), m.path(),
                       m.path() + ": expected a table {" + x_key + ": [...], values: [...]}");
    return;
  }
  std::optional<std::vector<double>> x = ReadQuantityList(m, x_key, x_dim);
  std::optional<std::vector<double>> y = ReadQuantityList(m, "values", y_dim);
  if (!m.Has(x_key)) m.MissingKey(x_key);
  if (!m.Has("values")) m.MissingKey("values");
  m.CheckUnknownKeys();
  if (!x || !y) return;
  for (size_t i = 1; i < x->size(); ++i) {
    if (!((*x)[i] > (*x)[i - 1])) {
      m.context()->Error(m.Node(x_key)[i].Mark(), Indexed(ChildPath(m.path(), x_key), i),
                         Indexed(ChildPath(m.path(), x_key), i) +
                             ": breakpoints must be strictly increasing (" +
                             Format((*x)[i - 1]) + " then " + Format((*x)[i]) + ")");
      return;
    }
  }
  if (x->size() != y->size()) {
    m.Error("values", ChildPath(m.path(), "values") + ": " + std::to_string(y->size()) +
                          " values for " + std::to_string(x->size()) + " breakpoints");
    return;
  }
  t->breakpoints = *x;
  t->values = *y;
}

// A non-zero 3-vector (direction) at `key`.
std::array<double, 3> ReadDirection(MapReader& m, const std::string& key,
                                    const std::array<double, 3>& def) {
  const std::array<double, 3> d = m.Vector<3>(key, dim::kDimensionless, def);
  if (std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) <= 0.0)
    m.Error(key, ChildPath(m.path(), key) + ": a direction must not be zero");
  return d;
}

void Positive(MapReader& m, const std::string& key, double v) {
  if (!(v > 0.0)) m.Error(key, ChildPath(m.path(), key) + ": must be positive, got " + Format(v));
}
void NonNegative(MapReader& m, const std::string& key, double v) {
  if (v < 0.0) m.Error(key, ChildPath(m.path(), key) + ": must not be negative, got " + Format(v));
}

// A list section (engines, thrusters): calls read(MapReader, index) per element.
template <typename F>
void ReadList(MapReader& parent, const std::string& key, const std::string& what, F&& read) {
  if (!parent.Has(key)) return;
  const YAML::Node node = parent.Node(key);
  const std::string path = ChildPath(parent.path(), key);
  if (!node.IsSequence()) {
    parent.Error(key, path + ": expected a list of " + what);
    return;
  }
  for (size_t i = 0; i < node.size(); ++i) {
    MapReader m(parent.context(), node[i], Indexed(path, i));
    if (!m.present()) {
      parent.context()->Error(node[i].Mark(), Indexed(path, i),
                              Indexed(path, i) + ": expected the " + what + " section");
      continue;
    }
    read(m, i);
  }
}

EngineProblem ReadEngine(MapReader m) {
  EngineProblem e;
  e.position_reference = m.Vector<3>("position", dim::kLength, e.position_reference);
  // A DAVE-ML propulsion model gives the thrust (and its direction) and the mass flow.
  const bool from_model = m.Has("model");
  if (from_model) {
    for (const char* key : {"vacuum_thrust", "direction", "isp"})
      if (m.Has(key))
        m.Error(key, ChildPath(m.path(), key) + ": given by the engine's model (model.file); "
                                                "remove it");
    ReadEngineModel(m.Map("model"), &e);
  } else {
    e.direction_B = ReadDirection(m, "direction", e.direction_B);
  }
  std::optional<std::string> start = m.String("start_event");
  if (start) e.start_event = *start;
  std::optional<double> thrust =
      from_model ? std::nullopt : m.RequiredQuantity("vacuum_thrust", dim::kForce);
  if (thrust) {
    e.vacuum_thrust = *thrust;
    NonNegative(m, "vacuum_thrust", *thrust);
  }
  e.exit_area = m.Quantity("exit_area", dim::kArea, e.exit_area);
  NonNegative(m, "exit_area", e.exit_area);
  e.count = static_cast<int>(m.Integer("count", e.count, 1, 1000));
  e.throttled = m.Bool("throttled", e.throttled);
  e.gimbal = m.Vector<2>("gimbal", dim::kAngle, e.gimbal);
  e.gimbal_gain = m.Vector<2>("gimbal_gain", dim::kDimensionless, e.gimbal_gain);
  // Propellant: a vacuum Isp and the tanks it draws from (a name or a list, in order).
  std::optional<double> isp = m.Quantity("isp", dim::kTime);
  if (isp) {
    e.isp = *isp;
    Positive(m, "isp", *isp);
  }
  if (m.Has("tank")) {
    const YAML::Node t = m.Node("tank");
    const std::string path = ChildPath(m.path(), "tank");
    if (t.IsScalar() && !t.Scalar().empty()) {
      e.tanks.push_back(t.Scalar());
    } else if (t.IsSequence() && t.size() > 0) {
      for (size_t i = 0; i < t.size(); ++i) {
        if (t[i].IsScalar() && !t[i].Scalar().empty()) e.tanks.push_back(t[i].Scalar());
        else m.context()->Error(t[i].Mark(), Indexed(path, i), Indexed(path, i) + ": expected a tank name");
      }
    } else {
      m.Error("tank", path + ": expected a tank name or a list of tank names");
    }
  }
  if (isp && !m.Has("tank"))
    m.Error("isp", ChildPath(m.path(), "isp") + ": an engine with an isp needs a tank to draw from");
  if (m.Has("tank") && !isp && !from_model)
    m.Error("tank", ChildPath(m.path(), "tank") + ": an engine that draws from a tank needs its "
                    "vacuum isp (e.g. isp: 450 s)");
  MapReader c = m.Map("cutoff");
  if (c.present()) {
    e.cutoff = c.Enum("type", kCutoffs, EngineProblem::Cutoff::kExponential);
    std::optional<double> time = c.Quantity("time", dim::kTime);
    std::optional<std::string> event = c.String("event");
    e.cutoff_time_constant = c.Quantity("time_constant", dim::kTime, e.cutoff_time_constant);
    if (time && event) c.Error("event", c.path() + ": give either time or event, not both");
    if (!time && !event && e.cutoff != EngineProblem::Cutoff::kNone)
      c.Error("time", c.path() + ": a cutoff needs a time or an event");
    if (time) e.cutoff_time = *time;
    if (event) e.cutoff_event = *event;
    if (e.cutoff != EngineProblem::Cutoff::kNone) Positive(c, "time_constant", e.cutoff_time_constant);
    c.CheckUnknownKeys();
  }
  m.CheckUnknownKeys();
  return e;
}

void ReadThrottle(MapReader m, ThrottleScheduleProblem* t) {
  if (!m.present()) return;
  t->enabled = true;
  t->initial_level = m.Quantity("initial_level", dim::kDimensionless, t->initial_level);
  std::optional<double> start = m.Quantity("start_time", dim::kTime);
  std::optional<std::string> event = m.String("start_event");
  if (start && event) m.Error("start_event", m.path() + ": give either start_time or start_event, not both");
  if (start) t->start_time = *start;
  if (event) t->start_event = *event;
  if (m.Has("command")) ReadTable(m.Map("command"), "times", dim::kTime, dim::kDimensionless, &t->command);
  t->rate_limit = m.Quantity("rate_limit", dim::kInverseTime, t->rate_limit);
  t->time_constant = m.Quantity("time_constant", dim::kTime, t->time_constant);
  t->min_level = m.Quantity("min_level", dim::kDimensionless, t->min_level);
  t->max_level = m.Quantity("max_level", dim::kDimensionless, t->max_level);
  m.CheckUnknownKeys();
  Positive(m, "rate_limit", t->rate_limit);
  Positive(m, "time_constant", t->time_constant);
  if (!(0.0 <= t->min_level && t->min_level <= t->initial_level &&
        t->initial_level <= t->max_level)) {
    m.Error("initial_level", m.path() + ": levels must satisfy 0 <= min_level (" +
                                 Format(t->min_level) + ") <= initial_level (" +
                                 Format(t->initial_level) + ") <= max_level (" +
                                 Format(t->max_level) + ")");
  }
}

ThrusterProblem ReadThruster(MapReader m) {
  ThrusterProblem j;
  j.position_reference = m.Vector<3>("position", dim::kLength, j.position_reference);
  j.direction_B = ReadDirection(m, "direction", j.direction_B);
  if (!m.Has("thrust")) m.MissingKey("thrust");
  else ReadTable(m.Map("thrust"), "times", dim::kTime, dim::kForce, &j.thrust);
  std::optional<double> time = m.Quantity("fire_time", dim::kTime);
  std::optional<std::string> event = m.String("fire_event");
  if (time && event) m.Error("fire_event", m.path() + ": give either fire_time or fire_event, not both");
  if (!time && !event) m.Error("fire_time", m.path() + ": a thruster needs fire_time or fire_event");
  if (time) j.fire_time = *time;
  if (event) j.fire_event = *event;
  m.CheckUnknownKeys();
  for (double v : j.thrust.values)
    if (v < 0.0) {
      m.Error("thrust", ChildPath(m.path(), "thrust") + ": thrust values must not be negative");
      break;
    }
  return j;
}

// The body `name` or an error at `key` with a did-you-mean.
bool CheckBody(MapReader& m, const std::string& key, const std::string& name,
               const Problem& problem) {
  std::vector<std::string> names;
  for (const BodyProblem& b : problem.bodies) {
    if (b.name == name) return true;
    names.push_back(b.name);
  }
  std::string message = ChildPath(m.path(), key) + ": no body '" + name + "'";
  const std::string guess = ClosestMatch(name, names);
  if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
  m.Error(key, message);
  return false;
}

const BodyProblem* FindBody(const Problem& problem, const std::string& name) {
  for (const BodyProblem& b : problem.bodies)
    if (b.name == name) return &b;
  return nullptr;
}

SpringProblem ReadSpring(MapReader m, const std::string& name, const Problem& problem) {
  SpringProblem s;
  s.name = name;
  std::optional<std::string> a = m.RequiredString("body_a");
  std::optional<std::string> b = m.RequiredString("body_b");
  if (a && CheckBody(m, "body_a", *a, problem)) s.body_a = *a;
  if (b && CheckBody(m, "body_b", *b, problem)) s.body_b = *b;
  if (a && b && *a == *b) m.Error("body_b", m.path() + ": a spring needs two different bodies");
  s.point_a_reference = m.Vector<3>("point_a", dim::kLength, s.point_a_reference);
  s.point_b_reference = m.Vector<3>("point_b", dim::kLength, s.point_b_reference);
  std::optional<double> l0 = m.RequiredQuantity("free_length", dim::kLength);
  if (l0) {
    s.free_length = *l0;
    Positive(m, "free_length", *l0);
  }
  std::optional<double> stroke = m.RequiredQuantity("stroke", dim::kLength);
  if (stroke) {
    s.stroke = *stroke;
    NonNegative(m, "stroke", *stroke);
  }
  const bool table = m.Has("force");
  if (table) {
    s.law = SpringProblem::Law::kTable;
    ReadTable(m.Map("force"), "compression", dim::kLength, dim::kForce, &s.force);
    if (m.Has("stiffness") || m.Has("preload"))
      m.Error("force", m.path() + ": give either a force table or stiffness/preload, not both");
  } else {
    s.law = SpringProblem::Law::kLinear;
    std::optional<double> k = m.RequiredQuantity("stiffness", dim::kForce / dim::kLength);
    if (k) {
      s.stiffness = *k;
      NonNegative(m, "stiffness", *k);
    }
    s.preload = m.Quantity("preload", dim::kForce, 0.0);
    NonNegative(m, "preload", s.preload);
  }
  m.CheckUnknownKeys();
  return s;
}

void ReadAxis(MapReader m, AxisGainsProblem* a) {
  a->kd = m.Quantity("kd", dim::kDimensionless, a->kd);
  a->kr = m.Quantity("kr", dim::kTime, a->kr);
  a->ki = m.Quantity("ki", dim::kInverseTime, a->ki);
  a->servo_gain = m.Quantity("servo_gain", dim::kInverseTime, a->servo_gain);
  a->rate_limit = m.Quantity("rate_limit", dim::kAngularRate, a->rate_limit);
  a->min_deflection = m.Quantity("min", dim::kAngle, a->min_deflection);
  a->max_deflection = m.Quantity("max", dim::kAngle, a->max_deflection);
  a->initial_deflection = m.Quantity("initial", dim::kAngle, a->initial_deflection);
  m.CheckUnknownKeys();
  Positive(m, "servo_gain", a->servo_gain);
  Positive(m, "rate_limit", a->rate_limit);
  if (!(a->min_deflection <= a->initial_deflection && a->initial_deflection <= a->max_deflection))
    m.Error("initial", m.path() + ": need min <= initial <= max deflection");
}

ControllerProblem ReadController(MapReader m, const std::string& name, const Problem& problem) {
  ControllerProblem c;
  c.name = name;
  std::optional<std::string> body = m.RequiredString("body");
  const BodyProblem* b = nullptr;
  if (body && CheckBody(m, "body", *body, problem)) {
    c.body = *body;
    b = FindBody(problem, *body);
  }
  c.law = m.Enum("law", kLaws, c.law);
  const bool limit = c.law == ControllerProblem::Law::kAccelerationLimit;
  c.effector = m.Enum("effector", kEffectors,
                      limit ? ControllerProblem::Effector::kThrottle : c.effector);
  if (limit != (c.effector == ControllerProblem::Effector::kThrottle))
    m.Error("effector", ChildPath(m.path(), "effector") +
                            (limit ? ": an acceleration_limit drives the body's throttle "
                                     "(effector: throttle, the default)"
                                   : ": only an acceleration_limit drives the throttle"));
  auto check_surface = [&](MapReader& r, const std::string& key, const std::string& s) {
    if (!b) return;
    if (std::find(b->aero.controls.begin(), b->aero.controls.end(), s) != b->aero.controls.end())
      return;
    std::string message = ChildPath(r.path(), key) + ": body '" + b->name +
                          "' has no aero control '" + s + "'";
    const std::string guess = ClosestMatch(s, b->aero.controls);
    if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
    else message += b->aero.controls.empty() ? " (its aero model names no controls)" : "";
    r.Error(key, message);
  };
  if (c.law == ControllerProblem::Law::kThreeAxis) {
    for (int i = 0; i < 3; ++i) ReadAxis(m.Map(kAxes[i]), &c.axes[i]);
    if (c.effector == ControllerProblem::Effector::kSurfaces) {
      MapReader s = m.Map("surfaces");
      c.surfaces.assign(3, "");
      for (int i = 0; i < 3; ++i) {
        std::optional<std::string> n = s.String(kAxes[i]);
        if (n) {
          check_surface(s, kAxes[i], *n);
          c.surfaces[i] = *n;
        }
      }
      s.CheckUnknownKeys();
    }
    std::optional<std::array<double, 3>> ref = m.OptionalVector<3>("reference", dim::kAngle);
    if (ref) {
      c.reference_from_initial = false;
      c.reference_euler = *ref;
    }
  } else if (limit) {
    const std::optional<double> a = m.RequiredQuantity("a_max", dim::kAcceleration);
    if (a) {
      c.acceleration_limit = *a;
      Positive(m, "a_max", *a);
    }
    if (b) {
      const bool throttled = std::any_of(b->engines.begin(), b->engines.end(),
                                         [](const EngineProblem& e) { return e.throttled; });
      if (!throttled)
        m.Error("body", ChildPath(m.path(), "body") + ": body '" + b->name +
                            "' has no throttled engine for the acceleration limit to throttle "
                            "(engines with throttled: true)");
      for (const ControllerProblem& o : problem.controllers)
        if (o.law == ControllerProblem::Law::kAccelerationLimit && o.body == b->name)
          m.Error("body", ChildPath(m.path(), "body") + ": body '" + b->name +
                              "' already has an acceleration limit ('" + o.name + "')");
    }
  } else {
    c.k_alpha = m.Quantity("k_alpha", dim::kDimensionless, c.k_alpha);
    c.k_q = m.Quantity("k_q", dim::kTime, c.k_q);
    c.alpha_cmd = m.Quantity("alpha_cmd", dim::kAngle, c.alpha_cmd);
    c.bias = m.Quantity("bias", dim::kAngle, c.bias);
    c.min_deflection = m.Quantity("min", dim::kAngle, c.min_deflection);
    c.max_deflection = m.Quantity("max", dim::kAngle, c.max_deflection);
    c.held_deflection = m.Quantity("held", dim::kAngle, c.held_deflection);
    MapReader act = m.Map("actuator");
    c.actuator_time_constant = act.Quantity("time_constant", dim::kTime, c.actuator_time_constant);
    c.actuator_rate_limit = act.Quantity("rate_limit", dim::kAngularRate, c.actuator_rate_limit);
    act.CheckUnknownKeys();
    NonNegative(act, "time_constant", c.actuator_time_constant);
    Positive(act, "rate_limit", c.actuator_rate_limit);
    if (!(c.min_deflection <= c.held_deflection && c.held_deflection <= c.max_deflection))
      m.Error("held", m.path() + ": need min <= held <= max deflection");
    if (c.effector == ControllerProblem::Effector::kSurfaces) {
      std::optional<std::string> s = m.RequiredString("surface");
      if (s) {
        check_surface(m, "surface", *s);
        c.surfaces = {*s};
      }
    }
  }
  if (c.effector == ControllerProblem::Effector::kGimbal && b && b->engines.empty())
    m.Error("effector", ChildPath(m.path(), "effector") + ": body '" + b->name +
                            "' has no engines to gimbal");
  std::optional<std::string> event = m.String("enable_event");
  if (event) c.enable_event = *event;
  c.enable_delay = m.Quantity("enable_delay", dim::kTime, 0.0);
  NonNegative(m, "enable_delay", c.enable_delay);
  if (c.enable_delay > 0.0 && !event)
    m.Error("enable_delay", ChildPath(m.path(), "enable_delay") + ": needs an enable_event");
  m.CheckUnknownKeys();
  return c;
}

// Names of a map section (springs:, control:): identifiers, unique, not a body's name.
template <typename F>
void ReadNamedMap(MapReader m, const std::string& what, const Problem& problem,
                  std::set<std::string>* used, F&& read) {
  if (!m.present()) return;
  ReadContext* c = m.context();
  for (const MapReader::Entry& e : m.Entries()) {
    const std::string path = ChildPath(m.path(), e.key);
    if (!IsIdentifier(e.key)) {
      c->Error(e.key_mark, path, what + " name '" + e.key +
                                     "' must be letters, digits and '_' (not first a digit)");
    }
    if (FindBody(problem, e.key)) {
      c->Error(e.key_mark, path, what + " name '" + e.key + "' is a body's name (channels "
                                 "are named <name>.<quantity>: choose another)");
    } else if (!used->insert(e.key).second) {
      c->Error(e.key_mark, path, "duplicate name '" + e.key + "' (springs and controllers "
                                 "share one name space)");
      continue;
    }
    MapReader entry(c, e.value, path);
    if (!entry.present()) {
      c->Error(e.key_mark, path, path + ": expected the " + what + "'s section");
      continue;
    }
    read(entry, e.key);
  }
}

TankProblem ReadTank(MapReader m) {
  TankProblem t;
  std::optional<std::string> name = m.RequiredString("name");
  if (name) {
    t.name = *name;
    if (!IsIdentifier(*name))
      m.Error("name", ChildPath(m.path(), "name") + ": tank name '" + *name +
                          "' must be letters, digits and '_' (not first a digit)");
  }
  std::optional<double> capacity = m.RequiredQuantity("capacity", dim::kMass);
  if (capacity) {
    t.capacity = *capacity;
    Positive(m, "capacity", *capacity);
  }
  t.propellant = m.Quantity("propellant", dim::kMass, t.capacity);
  NonNegative(m, "propellant", t.propellant);
  if (capacity && t.propellant > t.capacity)
    m.Error("propellant", ChildPath(m.path(), "propellant") + ": " + Format(t.propellant) +
                              " kg is more than the capacity (" + Format(t.capacity) + " kg)");
  m.CheckUnknownKeys();
  return t;
}

// bodies.<b>.empty: cg and inertia with the tanks empty (defaults: the full values).
void ReadEmpty(MapReader m, BodyProblem* b) {
  sim::EmptyMassProblem& e = b->empty;
  e.cg_reference = b->cg_reference;
  e.Ixx = b->Ixx, e.Iyy = b->Iyy, e.Izz = b->Izz, e.Ixy = b->Ixy, e.Ixz = b->Ixz, e.Iyz = b->Iyz;
  if (!m.present()) return;
  e.cg_reference = m.Vector<3>("cg", dim::kLength, e.cg_reference);
  MapReader in = m.Map("inertia");
  if (in.present()) {
    e.Ixx = in.Quantity("xx", dim::kInertia, e.Ixx);
    e.Iyy = in.Quantity("yy", dim::kInertia, e.Iyy);
    e.Izz = in.Quantity("zz", dim::kInertia, e.Izz);
    e.Ixy = in.Quantity("xy", dim::kInertia, e.Ixy);
    e.Ixz = in.Quantity("xz", dim::kInertia, e.Ixz);
    e.Iyz = in.Quantity("yz", dim::kInertia, e.Iyz);
    in.CheckUnknownKeys();
    // Positive definite, as the full inertia (io/scenario.cc); the interpolated inertia is
    // then positive definite too (a convex combination).
    Eigen::Matrix3d I;
    I << e.Ixx, -e.Ixy, -e.Ixz, -e.Ixy, e.Iyy, -e.Iyz, -e.Ixz, -e.Iyz, e.Izz;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(I);
    const Eigen::Vector3d principal = solver.eigenvalues();
    if (!(principal(0) > 1e-9 * std::abs(I.trace())))
      in.context()->SubtreeError(in.mark(), in.path(),
                                 in.path() + ": inertia is not positive definite (principal "
                                             "moments " + Format(principal(0)) + ", " +
                                     Format(principal(1)) + ", " + Format(principal(2)) +
                                     " kg*m^2)");
  }
  m.CheckUnknownKeys();
}

}  // namespace

void ReadBodyPropulsion(MapReader& m, BodyProblem* b) {
  // Tanks first: the empty mass properties default to the full ones.
  ReadList(m, "tanks", "tanks", [&](MapReader t, size_t) { b->tanks.push_back(ReadTank(t)); });
  if (m.Has("empty") && b->tanks.empty())
    m.Error("empty", ChildPath(m.path(), "empty") + ": empty mass properties need tanks");
  if (b->mass_model.enabled && m.Has("empty"))
    m.Error("empty", ChildPath(m.path(), "empty") + ": the mass model (mass_properties) gives "
                                                    "the mass properties; remove 'empty'");
  ReadEmpty(m.Map("empty"), b);
  SetInitialMassProperties(m, b);  // a mass model's values at the start
  if (!b->tanks.empty() && !b->mass_model.enabled) {
    double capacity = 0.0;
    for (const TankProblem& t : b->tanks) capacity += t.capacity;
    if (!(capacity < b->mass))
      m.Error("tanks", ChildPath(m.path(), "tanks") + ": the tanks hold " + Format(capacity) +
                           " kg, not less than the body's mass " + Format(b->mass) +
                           " kg (mass is the mass with every tank full)");
  }
  ReadList(m, "engines", "engines", [&](MapReader e, size_t) { b->engines.push_back(ReadEngine(e)); });
  ReadThrottle(m.Map("throttle"), &b->throttle);
  ReadList(m, "thrusters", "thrusters",
           [&](MapReader t, size_t) { b->thrusters.push_back(ReadThruster(t)); });
  if (b->throttle.enabled) {
    const bool any = std::any_of(b->engines.begin(), b->engines.end(),
                                 [](const EngineProblem& e) { return e.throttled; });
    if (!any) m.Error("throttle", ChildPath(m.path(), "throttle") + ": no throttled engine on this body");
  }
}

void ReadSpringsAndControl(MapReader& top, Problem* problem) {
  std::set<std::string> used;
  ReadNamedMap(top.Map("springs"), "spring", *problem, &used, [&](MapReader m, const std::string& n) {
    problem->springs.push_back(ReadSpring(m, n, *problem));
  });
  ReadNamedMap(top.Map("control"), "controller", *problem, &used,
               [&](MapReader m, const std::string& n) {
                 problem->controllers.push_back(ReadController(m, n, *problem));
               });
  // One surface, one controller.
  std::map<std::string, std::string> driver;  // "<body>.<surface>" → controller
  MapReader control = top.Map("control");
  for (const ControllerProblem& c : problem->controllers) {
    if (c.effector != ControllerProblem::Effector::kSurfaces) continue;
    for (const std::string& s : c.surfaces) {
      if (s.empty()) continue;
      const auto [it, inserted] = driver.emplace(c.body + "." + s, c.name);
      if (!inserted && it->second != c.name)
        control.Error(c.name, "control." + c.name + ": surface '" + s + "' of body '" + c.body +
                                  "' is already driven by controller '" + it->second + "'");
    }
  }
}

std::vector<std::string> PropulsionChannelPrefixes(const Problem& problem) {
  std::vector<std::string> names;
  for (const SpringProblem& s : problem.springs) names.push_back(s.name);
  for (const ControllerProblem& c : problem.controllers) names.push_back(c.name);
  for (const BodyProblem& b : problem.bodies)
    for (const TankProblem& t : b.tanks) names.push_back(t.name);
  return names;
}

void CheckTanks(const YAML::Node& root, const Problem& problem, ReadContext* context) {
  auto child = [](const YAML::Node& n, const std::string& key) {
    return n.IsDefined() && n.IsMap() ? n[key] : YAML::Node();
  };
  auto item = [](const YAML::Node& n, size_t i) {
    return n.IsDefined() && n.IsSequence() && i < n.size() ? n[i] : YAML::Node();
  };
  auto mark = [](const YAML::Node& n) { return n.IsDefined() ? n.Mark() : YAML::Mark::null_mark(); };
  const YAML::Node bodies = child(root, "bodies");
  // Names: unique, and not a body's, spring's or controller's (channels <name>.propellant).
  std::map<std::string, std::string> owner;  // tank → body
  std::vector<std::string> names;
  for (const BodyProblem& b : problem.bodies) {
    for (size_t i = 0; i < b.tanks.size(); ++i) {
      const std::string& n = b.tanks[i].name;
      if (n.empty()) continue;
      const std::string path = Indexed("bodies." + b.name + ".tanks", i) + ".name";
      const YAML::Node node = child(item(child(child(bodies, b.name), "tanks"), i), "name");
      const bool clash = FindBody(problem, n) != nullptr ||
                         std::any_of(problem.springs.begin(), problem.springs.end(),
                                     [&](const SpringProblem& s) { return s.name == n; }) ||
                         std::any_of(problem.controllers.begin(), problem.controllers.end(),
                                     [&](const ControllerProblem& c) { return c.name == n; });
      if (clash) {
        context->Error(mark(node), path, path + ": tank name '" + n + "' is already a body's, "
                                         "spring's or controller's name (channels are named "
                                         "<name>.<quantity>: choose another)");
      } else if (!owner.emplace(n, b.name).second) {
        context->Error(mark(node), path, path + ": duplicate tank name '" + n + "' (also on body '" +
                                             owner[n] + "'; tank names are unique in a scenario)");
      }
      names.push_back(n);
    }
  }
  // Engines' tanks: known, and a tank on another body needs a joint between the two.
  for (const BodyProblem& b : problem.bodies) {
    const YAML::Node en = child(child(bodies, b.name), "engines");
    for (size_t i = 0; i < b.engines.size(); ++i) {
      const std::string path = Indexed("bodies." + b.name + ".engines", i) + ".tank";
      const YAML::Node tn = child(item(en, i), "tank");
      for (size_t k = 0; k < b.engines[i].tanks.size(); ++k) {
        const std::string& n = b.engines[i].tanks[k];
        const YAML::Node node = tn.IsSequence() ? item(tn, k) : tn;
        const std::string where = tn.IsSequence() ? Indexed(path, k) : path;
        const auto it = owner.find(n);
        if (it == owner.end()) {
          std::string message = where + ": no tank '" + n + "'";
          const std::string guess = ClosestMatch(n, names);
          if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
          else if (names.empty()) message += " (no body has tanks:)";
          context->Error(mark(node), where, message);
          continue;
        }
        if (it->second == b.name) continue;
        const bool linked = std::any_of(
            problem.joints.begin(), problem.joints.end(), [&](const sim::JointProblem& j) {
              return (j.parent == b.name && j.child == it->second) ||
                     (j.parent == it->second && j.child == b.name);
            });
        if (!linked)
          context->Error(mark(node), where,
                         where + ": tank '" + n + "' is on body '" + it->second +
                             "': a cross-feed needs a joint between '" + it->second + "' and '" +
                             b.name + "' (the line is open while the joint is attached)");
      }
    }
  }
  // A moving CG is held only on bodies without joints, springs or geometry.
  for (const BodyProblem& b : problem.bodies) {
    if (b.tanks.empty() || b.empty.cg_reference == b.cg_reference) continue;
    std::string what;
    for (const sim::JointProblem& j : problem.joints)
      if (what.empty() && (j.parent == b.name || j.child == b.name)) what = "joint '" + j.name + "'";
    for (const SpringProblem& s : problem.springs)
      if (what.empty() && (s.body_a == b.name || s.body_b == b.name)) what = "spring '" + s.name + "'";
    if (what.empty() && !b.geometry.empty()) what = "geometry";
    if (what.empty()) continue;
    const std::string path = "bodies." + b.name + ".empty.cg";
    context->Error(mark(child(child(child(bodies, b.name), "empty"), "cg")), path,
                   path + ": the CG may move with the propellant only on a body without joints, "
                          "springs or geometry (this body has " + what +
                          "); give the empty CG equal to the full one");
  }
}

void CheckPropulsionEvents(const YAML::Node& root, const Problem& problem, ReadContext* context) {
  std::vector<std::string> known;
  for (const sim::EventProblem& e : problem.events) known.push_back(e.name);
  for (const BodyProblem& b : problem.bodies)
    for (const TankProblem& t : b.tanks) known.push_back(t.name + ".depleted");
  for (const ControllerProblem& c : problem.controllers)
    if (c.law == ControllerProblem::Law::kAccelerationLimit) {
      known.push_back(c.name + ".engaged");
      known.push_back(c.name + ".disengaged");
    }
  for (const sim::JointProblem& j : problem.joints) {
    known.push_back(j.name + ".released");
    for (size_t k = 1; k < j.phases.size(); ++k) known.push_back(j.name + ".phase" + std::to_string(k));
  }
  auto check = [&](const YAML::Node& node, const std::string& path, const std::string& name) {
    if (name.empty() || std::find(known.begin(), known.end(), name) != known.end()) return;
    std::string message = path + ": no event '" + name +
                          "' (model events by name, <joint>.released, <joint>.phase<k>, "
                          "<tank>.depleted)";
    const std::string guess = ClosestMatch(name, known);
    if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
    context->Error(node.IsDefined() ? node.Mark() : YAML::Mark::null_mark(), path, message);
  };
  auto child = [](const YAML::Node& n, const std::string& key) {
    return n.IsDefined() && n.IsMap() ? n[key] : YAML::Node();
  };
  const YAML::Node bodies = child(root, "bodies");
  for (const BodyProblem& b : problem.bodies) {
    const YAML::Node bn = child(bodies, b.name);
    const std::string bp = "bodies." + b.name;
    for (size_t i = 0; i < b.engines.size(); ++i) {
      const YAML::Node en = child(bn, "engines");
      const YAML::Node e = en.IsDefined() && en.IsSequence() ? en[i] : YAML::Node();
      check(child(child(e, "cutoff"), "event"), Indexed(bp + ".engines", i) + ".cutoff.event",
            b.engines[i].cutoff_event);
      check(child(e, "start_event"), Indexed(bp + ".engines", i) + ".start_event",
            b.engines[i].start_event);
    }
    for (size_t i = 0; i < b.thrusters.size(); ++i) {
      const YAML::Node tn = child(bn, "thrusters");
      const YAML::Node t = tn.IsDefined() && tn.IsSequence() ? tn[i] : YAML::Node();
      check(child(t, "fire_event"), Indexed(bp + ".thrusters", i) + ".fire_event",
            b.thrusters[i].fire_event);
    }
    check(child(child(bn, "throttle"), "start_event"), bp + ".throttle.start_event",
          b.throttle.start_event);
    for (const auto& [input, quantity] : b.mass_model.input_map) {
      const std::string suffix = ".happened";
      if (quantity.size() > suffix.size() &&
          quantity.compare(quantity.size() - suffix.size(), suffix.size(), suffix) == 0)
        check(child(child(child(bn, "mass_properties"), "inputs"), input),
              bp + ".mass_properties.inputs." + input,
              quantity.substr(0, quantity.size() - suffix.size()));
    }
  }
  const YAML::Node events = child(root, "events");
  for (size_t i = 0; i < problem.events.size(); ++i) {
    const sim::EventProblem& e = problem.events[i];
    if (e.after.empty()) continue;
    const YAML::Node en = events.IsDefined() && events.IsSequence() && i < events.size()
                              ? child(events[i], "after") : YAML::Node();
    const std::string path = "events[" + std::to_string(i) + "].after";
    if (e.after == e.name)
      context->Error(en.IsDefined() ? en.Mark() : YAML::Mark::null_mark(), path,
                     path + ": an event cannot follow itself");
    else
      check(en, path, e.after);
  }
  const YAML::Node control = child(root, "control");
  for (const ControllerProblem& c : problem.controllers)
    check(child(child(control, c.name), "enable_event"), "control." + c.name + ".enable_event",
          c.enable_event);
}

// ---------------------------------------------------------------------- resolved output

namespace {

using nlohmann::ordered_json;

ordered_json Vec(const std::array<double, 3>& v) { return ordered_json::array({v[0], v[1], v[2]}); }
ordered_json Vec2(const std::array<double, 2>& v) { return ordered_json::array({v[0], v[1]}); }
ordered_json Table(const TableProblem& t, const std::string& x_key) {
  return {{x_key, t.breakpoints}, {"values", t.values}};
}

}  // namespace

void AddBodyPropulsionJson(const BodyProblem& b, ordered_json* body) {
  if (!b.tanks.empty()) {
    ordered_json tanks = ordered_json::array();
    for (const TankProblem& t : b.tanks)
      tanks.push_back({{"name", t.name}, {"capacity", t.capacity}, {"propellant", t.propellant}});
    (*body)["tanks"] = tanks;
  }
  if (b.mass_model.enabled) {  // mass, inertia and cg above are its values at the start
    (*body)["mass_properties"] = {{"model", "daveml"},
                                  {"file", b.mass_model.file},
                                  {"inputs", b.mass_model.input_map},
                                  {"outputs", b.mass_model.output_map}};
  } else if (!b.tanks.empty()) {
    const sim::EmptyMassProblem& e = b.empty;
    (*body)["empty"] = {{"cg", Vec(e.cg_reference)},
                        {"inertia",
                         {{"xx", e.Ixx}, {"yy", e.Iyy}, {"zz", e.Izz}, {"xy", e.Ixy},
                          {"xz", e.Ixz}, {"yz", e.Iyz}}}};
  }
  if (!b.engines.empty()) {
    ordered_json engines = ordered_json::array();
    for (const EngineProblem& e : b.engines) {
      ordered_json j = {{"position", Vec(e.position_reference)},
                        {"direction", Vec(e.direction_B)},
                        {"vacuum_thrust", e.vacuum_thrust},
                        {"exit_area", e.exit_area},
                        {"count", e.count},
                        {"throttled", e.throttled},
                        {"gimbal", Vec2(e.gimbal)},
                        {"gimbal_gain", Vec2(e.gimbal_gain)}};
      if (e.cutoff != EngineProblem::Cutoff::kNone) {
        ordered_json c = {{"type", NameOf(kCutoffs, e.cutoff)}};
        if (e.cutoff_event.empty()) c["time"] = e.cutoff_time;
        else c["event"] = e.cutoff_event;
        c["time_constant"] = e.cutoff_time_constant;
        j["cutoff"] = c;
      }
      if (!e.tanks.empty()) {
        if (e.mass_flow > 0.0) j["mass_flow"] = e.mass_flow;  // from the engine's model
        else j["isp"] = e.isp;
        j["tank"] = e.tanks;
      }
      if (!e.start_event.empty()) j["start_event"] = e.start_event;
      engines.push_back(j);
    }
    (*body)["engines"] = engines;
  }
  if (b.throttle.enabled) {
    const ThrottleScheduleProblem& t = b.throttle;
    ordered_json j = {{"initial_level", t.initial_level}};
    if (t.start_event.empty()) j["start_time"] = t.start_time;
    else j["start_event"] = t.start_event;
    if (!t.command.breakpoints.empty()) j["command"] = Table(t.command, "times");
    j["rate_limit"] = t.rate_limit;
    j["time_constant"] = t.time_constant;
    j["min_level"] = t.min_level;
    j["max_level"] = t.max_level;
    (*body)["throttle"] = j;
  }
  if (!b.thrusters.empty()) {
    ordered_json thrusters = ordered_json::array();
    for (const ThrusterProblem& t : b.thrusters) {
      ordered_json j = {{"position", Vec(t.position_reference)},
                        {"direction", Vec(t.direction_B)},
                        {"thrust", Table(t.thrust, "times")}};
      if (t.fire_event.empty()) j["fire_time"] = t.fire_time;
      else j["fire_event"] = t.fire_event;
      thrusters.push_back(j);
    }
    (*body)["thrusters"] = thrusters;
  }
}

ordered_json SpringsJson(const Problem& problem) {
  ordered_json out = ordered_json::object();
  for (const SpringProblem& s : problem.springs) {
    ordered_json j = {{"body_a", s.body_a},
                      {"body_b", s.body_b},
                      {"point_a", Vec(s.point_a_reference)},
                      {"point_b", Vec(s.point_b_reference)},
                      {"free_length", s.free_length},
                      {"stroke", s.stroke}};
    if (s.law == SpringProblem::Law::kTable) {
      j["force"] = Table(s.force, "compression");
    } else {
      j["stiffness"] = s.stiffness;
      j["preload"] = s.preload;
    }
    out[s.name] = j;
  }
  return out;
}

ordered_json ControlJson(const Problem& problem) {
  ordered_json out = ordered_json::object();
  for (const ControllerProblem& c : problem.controllers) {
    ordered_json j = {{"body", c.body},
                      {"law", NameOf(kLaws, c.law)},
                      {"effector", NameOf(kEffectors, c.effector)}};
    if (c.law == ControllerProblem::Law::kThreeAxis) {
      for (int i = 0; i < 3; ++i) {
        const AxisGainsProblem& a = c.axes[i];
        j[kAxes[i]] = {{"kd", a.kd},
                       {"kr", a.kr},
                       {"ki", a.ki},
                       {"servo_gain", a.servo_gain},
                       {"rate_limit", a.rate_limit},
                       {"min", a.min_deflection},
                       {"max", a.max_deflection},
                       {"initial", a.initial_deflection}};
      }
      if (c.effector == ControllerProblem::Effector::kSurfaces) {
        ordered_json s = ordered_json::object();
        for (int i = 0; i < 3 && i < static_cast<int>(c.surfaces.size()); ++i)
          if (!c.surfaces[i].empty()) s[kAxes[i]] = c.surfaces[i];
        j["surfaces"] = s;
      }
      if (!c.reference_from_initial) j["reference"] = Vec(c.reference_euler);
    } else if (c.law == ControllerProblem::Law::kAccelerationLimit) {
      j["a_max"] = c.acceleration_limit;
    } else {
      j["k_alpha"] = c.k_alpha;
      j["k_q"] = c.k_q;
      j["alpha_cmd"] = c.alpha_cmd;
      j["bias"] = c.bias;
      j["min"] = c.min_deflection;
      j["max"] = c.max_deflection;
      j["held"] = c.held_deflection;
      j["actuator"] = {{"time_constant", c.actuator_time_constant},
                       {"rate_limit", c.actuator_rate_limit}};
      if (c.effector == ControllerProblem::Effector::kSurfaces && !c.surfaces.empty())
        j["surface"] = c.surfaces[0];
    }
    if (!c.enable_event.empty()) {
      j["enable_event"] = c.enable_event;
      j["enable_delay"] = c.enable_delay;
    }
    out[c.name] = j;
  }
  return out;
}

}  // namespace sepsim::io
