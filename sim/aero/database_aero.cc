#include "sim/aero/database_aero.h"
#include "sim/core/default_scalars.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <utility>
#include <vector>

#include <glog/logging.h>

namespace sepsim::sim {

const char* const kAeroOutputNames[kNumAeroOutputs] = {
    "CL", "CD", "CY", "CYw", "CX", "CZ", "CA", "CN", "Cl", "Cm", "Cn", "Clp", "Clr", "Cnp", "Cnr", "Cmq"};

namespace {

// Specialised copies of DAVE-ML models, made once per (model, bindings) and shared by
// every model build (a Monte Carlo study builds one per sample; the bodies of a case with
// the same bindings share one). Keyed by the original's ownership (owner_less: a new model
// at a freed one's address is another key); entries of freed models are pruned.
struct DavemlSpecializationKey {
  std::vector<int> varying, needed;
  std::vector<std::pair<int, double>> constants;
  bool operator==(const DavemlSpecializationKey& o) const {
    return varying == o.varying && needed == o.needed && constants == o.constants;
  }
};

std::shared_ptr<const DavemlModel> SpecializedDaveml(
    const std::shared_ptr<const DavemlModel>& model, const std::vector<int>& varying,
    const std::vector<std::pair<int, double>>& constants, const std::vector<int>& needed) {
  using Entries = std::vector<std::pair<DavemlSpecializationKey, std::shared_ptr<const DavemlModel>>>;
  static std::mutex mutex;
  static std::map<std::weak_ptr<const DavemlModel>, Entries, std::owner_less<>> cache;
  const DavemlSpecializationKey key{varying, needed, constants};
  std::lock_guard<std::mutex> lock(mutex);
  for (auto it = cache.begin(); it != cache.end();)
    it = it->first.expired() ? cache.erase(it) : std::next(it);
  Entries& entries = cache[std::weak_ptr<const DavemlModel>(model)];
  for (const auto& [k, specialized] : entries)
    if (k == key) return specialized;
  auto specialized = std::make_shared<const DavemlModel>(model->Specialized(varying, constants, needed));
  const DavemlSpecialization& st = specialized->specialization;
  VLOG(1) << model->file << ": specialised for " << varying.size() << " varying inputs: "
          << st.functions_before << " -> " << st.functions_after << " function evaluations + "
          << st.banks << " banks of " << st.banked_functions << " (" << st.folded_functions
          << " folded, " << st.sliced_functions << " sliced), " << st.instructions_before
          << " -> " << st.instructions_after << " instructions";
  entries.emplace_back(key, specialized);
  return specialized;
}

constexpr double kDeg = 180.0 / M_PI;
constexpr double kFoot = 0.3048;
constexpr double kPsf = 47.880258888889;  // Pa per lbf/ft²

bool ParseQuantity(const std::string& s, const std::vector<std::string>& controls,
                   AeroInputBinding* b) {
  static const std::map<std::string, AeroQuantity> kNames = {
      {"alpha", AeroQuantity::kAlpha}, {"beta", AeroQuantity::kBeta},       {"mach", AeroQuantity::kMach},
      {"airspeed", AeroQuantity::kAirspeed}, {"qbar", AeroQuantity::kQbar}, {"p", AeroQuantity::kP},
      {"q", AeroQuantity::kQ},         {"r", AeroQuantity::kR},             {"altitude", AeroQuantity::kAltitude}};
  if (auto it = kNames.find(s); it != kNames.end()) {
    b->quantity = it->second;
    return true;
  }
  if (s.rfind("control.", 0) == 0) {
    const std::string name = s.substr(8);
    for (size_t i = 0; i < controls.size(); ++i)
      if (controls[i] == name) {
        b->quantity = AeroQuantity::kControl;
        b->control = static_cast<int>(i);
        return true;
      }
    return false;
  }
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (!s.empty() && end == s.c_str() + s.size()) {
    b->quantity = AeroQuantity::kConstant;
    b->constant = v;
    return true;
  }
  return false;
}

// Default quantity of a model input by its (AIAA standard or short) name.
const char* DefaultQuantity(const std::string& name) {
  static const std::map<std::string, const char*> kDefaults = {
      {"angleOfAttack", "alpha"}, {"alpha", "alpha"}, {"angleOfSideslip", "beta"}, {"beta", "beta"},
      {"mach", "mach"}, {"trueAirspeed", "airspeed"}, {"airspeed", "airspeed"},
      {"dynamicPressure", "qbar"}, {"qbar", "qbar"}, {"bodyAngularRate_Roll", "p"}, {"p", "p"},
      {"bodyAngularRate_Pitch", "q"}, {"q", "q"}, {"bodyAngularRate_Yaw", "r"}, {"r", "r"},
      {"altitudeMSL", "altitude"}, {"altitudeAGL", "altitude"}, {"heightOfCgWrtRwy", "altitude"},
      {"altitude", "altitude"}};
  const auto it = kDefaults.find(name);
  return it == kDefaults.end() ? nullptr : it->second;
}

const char* const kDavemlOutputDefaults[kNumAeroOutputs] = {
    "totalCoefficientOfLift", "totalCoefficientOfDrag", "aeroBodyForceCoefficient_Y", nullptr,
    "aeroBodyForceCoefficient_X", "aeroBodyForceCoefficient_Z", nullptr, nullptr,
    "aeroBodyMomentCoefficient_Roll", "aeroBodyMomentCoefficient_Pitch", "aeroBodyMomentCoefficient_Yaw",
    nullptr, nullptr, nullptr, nullptr, nullptr};

}  // namespace

bool AeroUnitScale(AeroQuantity q, const std::string& u, double* scale) {
  switch (q) {
    case AeroQuantity::kAlpha: case AeroQuantity::kBeta: case AeroQuantity::kControl:
      if (u == "deg") *scale = kDeg;
      else if (u == "rad") *scale = 1.0;
      else return false;
      return true;
    case AeroQuantity::kMach:
      if (u == "nd" || u.empty() || u == "-") *scale = 1.0; else return false;
      return true;
    case AeroQuantity::kAirspeed:
      if (u == "f_s" || u == "ft_s" || u == "ft/s") *scale = 1.0 / kFoot;
      else if (u == "m_s" || u == "m/s") *scale = 1.0;
      else if (u == "kt") *scale = 3600.0 / 1852.0;
      else return false;
      return true;
    case AeroQuantity::kQbar:
      if (u == "psf" || u == "lbf_ft2") *scale = 1.0 / kPsf;
      else if (u == "Pa" || u == "N_m2") *scale = 1.0;
      else return false;
      return true;
    case AeroQuantity::kP: case AeroQuantity::kQ: case AeroQuantity::kR:
      if (u == "rad_s" || u == "rad/s") *scale = 1.0;
      else if (u == "deg_s" || u == "deg/s") *scale = kDeg;
      else return false;
      return true;
    case AeroQuantity::kAltitude:
      if (u == "f" || u == "ft") *scale = 1.0 / kFoot;
      else if (u == "m") *scale = 1.0;
      else return false;
      return true;
    case AeroQuantity::kConstant:
      *scale = 1.0;
      return true;
  }
  return false;
}

DatabaseAeroModel BuildDatabaseAero(const AeroProblem& a, const std::string& body) {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument("bodies." + body + ".aero: " + what);
  };
  DatabaseAeroModel m;
  m.enabled = true;
  m.source = a.database_file;
  m.min_airspeed = a.min_airspeed_for_damping;
  m.outputs.fill(-1);
  if (static_cast<int>(a.controls.size()) > kMaxAeroControls)
    fail("at most " + std::to_string(kMaxAeroControls) + " controls");
  // Model inputs: (name, units, target) of every DAVE-ML input variable or table axis.
  struct Input { std::string name, alt_name, units; int target; };
  // A DAVE-ML model binds a key "A+B" (the axis of an exported table that moves several
  // model inputs together, sepsim aero export) to each of A and B.
  std::map<std::string, std::string> input_map;
  for (const auto& [key, value] : a.input_map) {
    if (a.model != AeroProblem::Model::kDaveml || key.find('+') == std::string::npos) {
      input_map[key] = value;
      continue;
    }
    size_t start = 0;
    while (start <= key.size()) {
      const size_t plus = std::min(key.find('+', start), key.size());
      input_map[key.substr(start, plus - start)] = value;
      start = plus + 1;
    }
  }
  std::vector<Input> inputs;
  std::vector<std::vector<Input>> increment_inputs;
  const auto table_inputs = [](const TableSet& t) {
    std::vector<Input> in;
    for (size_t k = 0; k < t.axes.size(); ++k)
      in.push_back({t.axes[k].name, t.axes[k].name, t.axes[k].units, static_cast<int>(k)});
    return in;
  };
  if (a.model == AeroProblem::Model::kDaveml) {
    if (!a.daveml) fail("the DAVE-ML model '" + a.database_file + "' is not loaded (io::LoadAeroDatabase)");
    m.daveml = a.daveml;
    for (size_t v = 0; v < a.daveml->variables.size(); ++v) {
      const DavemlVariable& var = a.daveml->variables[v];
      if (var.is_input) inputs.push_back({var.var_id, var.name, var.units, static_cast<int>(v)});
    }
  } else if (a.model == AeroProblem::Model::kTable) {
    if (!a.table) fail("the table '" + a.database_file + "' is not loaded (io::LoadAeroDatabase)");
    m.table = a.table;
    m.damping_span = a.table->damping_span;
    m.damping_chord = a.table->damping_chord;
    inputs = table_inputs(*a.table);
    if (a.increment_tables.size() != a.increment_files.size())
      fail("the increment tables are not loaded (io::LoadAeroDatabase)");
    for (size_t i = 0; i < a.increment_tables.size(); ++i) {
      if (!a.increment_tables[i]) fail("the table '" + a.increment_files[i] + "' is not loaded (io::LoadAeroDatabase)");
      increment_inputs.push_back(table_inputs(*a.increment_tables[i]));
    }
  } else {
    fail("not a database model");
  }
  if (!a.increment_files.empty() && a.model != AeroProblem::Model::kTable)
    fail("increments belong to a table model (model: table)");
  for (const auto& [key, value] : input_map) {
    bool found = false;
    for (const Input& in : inputs) found |= in.name == key || in.alt_name == key;
    for (const auto& list : increment_inputs)
      for (const Input& in : list) found |= in.name == key;
    if (!found) fail("input_map names '" + key + "', which is not an input of " + a.database_file +
                     (a.increment_files.empty() ? "" : " or its increments"));
  }
  std::vector<std::string> unbound;
  // Bindings of one model's inputs; `table`: the file, for a table axis left unbound.
  const auto bind = [&](const std::vector<Input>& model_inputs, const std::string* table,
                        std::vector<AeroInputBinding>* out) {
    for (const Input& in : model_inputs) {
      AeroInputBinding b;
      b.model_input = in.name;
      b.target = in.target;
      std::string quantity;
      if (auto it = input_map.find(in.name); it != input_map.end()) quantity = it->second;
      else if (auto it2 = input_map.find(in.alt_name); it2 != input_map.end()) quantity = it2->second;
      else if (const char* d = DefaultQuantity(in.alt_name)) quantity = d;
      else if (const char* d2 = DefaultQuantity(in.name)) quantity = d2;
      if (quantity.empty()) {
        if (table) fail("table axis '" + in.name + "' of " + *table + " has no binding (inputs)");
        unbound.push_back(in.name);
        continue;
      }
      if (!ParseQuantity(quantity, a.controls, &b))
        fail("input '" + in.name + "': unknown quantity '" + quantity +
             "' (alpha, beta, mach, airspeed, qbar, p, q, r, altitude, control.<name of controls>, or a number)");
      if (!AeroUnitScale(b.quantity, in.units, &b.scale))
        fail("input '" + in.name + "' has units '" + in.units + "', which do not fit '" + quantity + "'");
      out->push_back(b);
    }
  };
  bind(inputs, m.table ? &a.database_file : nullptr, &m.inputs);
  for (size_t i = 0; i < increment_inputs.size(); ++i) {
    DatabaseAeroModel::Increment inc;
    inc.source = a.increment_files[i];
    inc.table = a.increment_tables[i];
    inc.outputs.fill(-1);
    bind(increment_inputs[i], &a.increment_files[i], &inc.inputs);
    m.increments.push_back(std::move(inc));
  }
  if (!unbound.empty()) {
    // Once per body and file in a process (a Monte Carlo study builds a model per sample).
    std::string list;
    for (const std::string& u : unbound) list += (list.empty() ? "" : ", ") + u;
    static std::mutex logged_mutex;
    static std::set<std::string> logged;
    const std::string key = body + "\n" + a.database_file + "\n" + list;
    bool first = false;
    {
      std::lock_guard<std::mutex> lock(logged_mutex);
      first = logged.insert(key).second;
    }
    if (first) LOG(INFO) << "bodies." << body << ".aero: unbound inputs keep their initial values: " << list;
  }
  // Outputs.
  for (const auto& [key, value] : a.output_map) {
    bool known = false;
    for (int o = 0; o < kNumAeroOutputs; ++o) known |= key == kAeroOutputNames[o];
    if (!known) fail("output_map: unknown coefficient '" + key + "'");
  }
  for (int o = 0; o < kNumAeroOutputs; ++o) {
    const auto it = a.output_map.find(kAeroOutputNames[o]);
    const bool explicit_name = it != a.output_map.end();
    std::string name = explicit_name ? it->second : "";
    if (m.daveml) {
      if (!explicit_name && kDavemlOutputDefaults[o]) name = kDavemlOutputDefaults[o];
      if (name.empty()) continue;
      m.outputs[o] = m.daveml->FindVariableByName(name);
    } else {
      if (!explicit_name) name = kAeroOutputNames[o];
      m.outputs[o] = m.table->FindOutput(name);
    }
    if (explicit_name && m.outputs[o] < 0)
      fail("output_map: " + std::string(kAeroOutputNames[o]) + " = '" + name + "' is not in " + a.database_file);
  }
  // An increment adds to outputs the main table gives (a name it lacks would be a
  // coefficient the body otherwise does not have).
  for (DatabaseAeroModel::Increment& inc : m.increments) {
    for (int o = 0; o < kNumAeroOutputs; ++o) {
      const auto it = a.output_map.find(kAeroOutputNames[o]);
      const std::string name = it != a.output_map.end() ? it->second : kAeroOutputNames[o];
      inc.outputs[o] = inc.table->FindOutput(name);
      if (inc.outputs[o] >= 0 && m.outputs[o] < 0)
        fail("increment " + inc.source + " gives " + kAeroOutputNames[o] + " ('" + name + "'), which " +
             a.database_file + " does not");
    }
  }
  const auto has = [&](int o) { return m.outputs[o] >= 0; };
  if (a.axes == "body") m.axes = ForceAxes::kBody;
  else if (a.axes == "stability") m.axes = ForceAxes::kStability;
  else if (a.axes == "wind") m.axes = ForceAxes::kWind;
  else if (a.axes == "auto")
    m.axes = (has(kOutCX) || has(kOutCZ) || has(kOutCA) || has(kOutCN)) ? ForceAxes::kBody
             : has(kOutCYw)                                              ? ForceAxes::kWind
                                                                         : ForceAxes::kStability;
  else fail("axes '" + a.axes + "' is not auto, body, stability or wind");
  if (m.daveml) {
    // The body's own copy of the model: its unbound and constant inputs folded
    // into it, only what its outputs need (DavemlModel::Specialized). Same values.
    std::vector<int> varying, needed;
    std::vector<std::pair<int, double>> constants;
    for (const AeroInputBinding& b : m.inputs) {
      if (b.quantity == AeroQuantity::kConstant) constants.emplace_back(b.target, b.constant);
      else varying.push_back(b.target);
    }
    for (int o = 0; o < kNumAeroOutputs; ++o)
      if (m.outputs[o] >= 0) needed.push_back(m.outputs[o]);
    m.daveml = SpecializedDaveml(a.daveml, varying, constants, needed);
  }
  return m;
}

std::vector<std::string> AdjustableAeroCoefficients(const AeroProblem& a, const std::string& body) {
  if (a.model == AeroProblem::Model::kConstant)
    return {"CA", "CY", "CN", "CD", "CL", "CS", "Cl", "Cm", "Cn", "Clp", "Cmq", "Cnr"};
  if (a.model != AeroProblem::Model::kTable && a.model != AeroProblem::Model::kDaveml) return {};
  const DatabaseAeroModel m = BuildDatabaseAero(a, body);
  std::vector<std::string> names;
  for (int o = 0; o < kNumAeroOutputs; ++o)
    if (m.outputs[o] >= 0) names.push_back(kAeroOutputNames[o]);
  return names;
}

template <typename T>
AeroStatus EvaluateDatabaseAero(const DatabaseAeroModel& m, const AeroReference<T>& ref,
                                const AeroInputs<T>& in, AeroWorkspace<T>* ws,
                                AeroCoefficients<T>* c, const DatabaseAeroAdjustment<T>* adjust) {
  using std::cos;
  using std::sin;
  const auto quantity = [&](const AeroInputBinding& b) -> T {
    switch (b.quantity) {
      case AeroQuantity::kConstant: return T(b.constant);
      case AeroQuantity::kAlpha: return in.alpha * b.scale;
      case AeroQuantity::kBeta: return in.beta * b.scale;
      case AeroQuantity::kMach: return in.mach * b.scale;
      case AeroQuantity::kAirspeed: return in.airspeed * b.scale;
      case AeroQuantity::kQbar: return in.qbar * b.scale;
      case AeroQuantity::kP: return in.w_air_B[0] * b.scale;
      case AeroQuantity::kQ: return in.w_air_B[1] * b.scale;
      case AeroQuantity::kR: return in.w_air_B[2] * b.scale;
      case AeroQuantity::kAltitude: return in.altitude * b.scale;
      case AeroQuantity::kControl: return in.delta[b.control] * b.scale;
    }
    return T(0.0);
  };
  std::array<T, kNumAeroOutputs> y;
  for (T& v : y) v = T(0.0);
  if (m.daveml) {
    std::vector<T>& s = ws->daveml.slots;
    if (s.size() != static_cast<size_t>(m.daveml->num_slots)) ws->Init(m);
    // A specialised model has its constant inputs (limited) in its initial slots already;
    // writing them again would undo their minValue/maxValue (the limit was folded away).
    const bool baked = !m.daveml->initial_slots.empty();
    for (const AeroInputBinding& b : m.inputs)
      if (!(baked && b.quantity == AeroQuantity::kConstant)) s[b.target] = quantity(b);
    const DavemlStatus st = m.daveml->Evaluate(&ws->daveml);
    if (!st.ok) return {false, st.message};
    for (int o = 0; o < kNumAeroOutputs; ++o)
      if (m.outputs[o] >= 0) y[o] = s[m.outputs[o]];
  } else {
    std::array<T, kMaxTableAxes> x;
    for (const AeroInputBinding& b : m.inputs) x[b.target] = quantity(b);
    const bool set_values = adjust && !adjust->table_values.empty();
    for (int o = 0; o < kNumAeroOutputs; ++o) {
      if (m.outputs[o] < 0) continue;
      const GriddedTable& t = m.table->outputs[m.outputs[o]].table;
      const std::vector<T>* values = set_values ? &adjust->table_values[m.outputs[o]] : nullptr;
      const TableStatus ts = values && !values->empty() ? t.EvaluateValues(x.data(), values->data(), &y[o])
                                                        : t.Evaluate(x.data(), &y[o]);
      if (!ts.ok) return {false, m.source + ": " + ts.Message(t.name(), t.axes())};
    }
    for (const DatabaseAeroModel::Increment& inc : m.increments) {
      for (const AeroInputBinding& b : inc.inputs) x[b.target] = quantity(b);
      for (int o = 0; o < kNumAeroOutputs; ++o) {
        if (inc.outputs[o] < 0) continue;
        const GriddedTable& t = inc.table->outputs[inc.outputs[o]].table;
        T dy;
        const TableStatus ts = t.Evaluate(x.data(), &dy);
        if (!ts.ok) return {false, inc.source + ": " + ts.Message(t.name(), t.axes())};
        y[o] += dy;
      }
    }
  }
  if (adjust && adjust->scaled) {
    for (int o = 0; o < kNumAeroOutputs; ++o)
      if (m.outputs[o] >= 0) y[o] = adjust->scale[o] * y[o] + adjust->bias[o];
  }
  const auto has = [&](int o) { return m.outputs[o] >= 0; };
  switch (m.axes) {
    case ForceAxes::kBody:
      c->CA = has(kOutCA) ? y[kOutCA] : T(-y[kOutCX]);
      c->CN = has(kOutCN) ? y[kOutCN] : T(-y[kOutCZ]);
      c->CY = y[kOutCY];
      break;
    case ForceAxes::kStability: {
      const T ca = cos(in.alpha), sa = sin(in.alpha);
      c->CA = y[kOutCD] * ca - y[kOutCL] * sa;
      c->CN = y[kOutCL] * ca + y[kOutCD] * sa;
      c->CY = y[kOutCY];
      break;
    }
    case ForceAxes::kWind: {
      const T ca = cos(in.alpha), sa = sin(in.alpha), cb = cos(in.beta), sb = sin(in.beta);
      const Vector3<T> x_w(ca * cb, sb, sa * cb);
      const Vector3<T> z_w(-sa, T(0.0), ca);
      const Vector3<T> y_w = z_w.cross(x_w);
      const Vector3<T> f = -y[kOutCD] * x_w + y[kOutCYw] * y_w - y[kOutCL] * z_w;
      c->CA = -f[0];
      c->CY = f[1];
      c->CN = -f[2];
      break;
    }
  }
  c->Cl = y[kOutCl];
  c->Cm = y[kOutCm];
  c->Cn = y[kOutCn];
  if (has(kOutClp) || has(kOutClr) || has(kOutCnp) || has(kOutCnr) || has(kOutCmq)) {
    const T V = ValueOf(in.airspeed) < m.min_airspeed ? T(m.min_airspeed) : in.airspeed;
    const T inv2V = T(0.5) / V;
    // The database's own reference lengths when it declares them (its derivatives are per
    // its own p b/2V, q c̄/2V), else the body's.
    const T span = m.damping_span > 0.0 ? T(m.damping_span) : ref.span;
    const T chord = m.damping_chord > 0.0 ? T(m.damping_chord) : ref.chord;
    const T ph = in.w_air_B[0] * span * inv2V, qh = in.w_air_B[1] * chord * inv2V,
            rh = in.w_air_B[2] * span * inv2V;
    c->Cl += y[kOutClp] * ph + y[kOutClr] * rh;
    c->Cm += y[kOutCmq] * qh;
    c->Cn += y[kOutCnp] * ph + y[kOutCnr] * rh;
  }
  return {};
}

#define SEPSIM_DEFINE_DATABASE_AERO(T)                                                          \
  template AeroStatus EvaluateDatabaseAero(const DatabaseAeroModel&, const AeroReference<T>&, \
                                            const AeroInputs<T>&, AeroWorkspace<T>*,          \
                                            AeroCoefficients<T>*, const DatabaseAeroAdjustment<T>*);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DEFINE_DATABASE_AERO)
#undef SEPSIM_DEFINE_DATABASE_AERO

}  // namespace sepsim::sim
