#include "sim/dynamics/daveml_mass.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "sim/problem/problem.h"

namespace sepsim::sim {

const char* const kMassOutputKeys[kNumMassOutputs] = {
    "mass", "xx", "yy", "zz", "xy", "xz", "yz", "moment_reference", "cg_x", "cg_y", "cg_z"};

namespace {

// AIAA standard names of the outputs, in DavemlMassOutput order.
const char* const kStandardNames[kNumMassOutputs] = {
    "totalMass", "bodyMomentOfInertia_Roll", "bodyMomentOfInertia_Pitch",
    "bodyMomentOfInertia_Yaw", "bodyProductOfInertia_XY", "bodyProductOfInertia_ZX",
    "bodyProductOfInertia_YZ", "vrsPositionOfMrc", "bodyPositionOfCmWrtMrc_X",
    "bodyPositionOfCmWrtMrc_Y", "bodyPositionOfCmWrtMrc_Z"};

constexpr double kFoot = 0.3048;
constexpr double kPound = 0.45359237;            // [kg] per lbm
constexpr double kSlug = kPound * 9.80665 / kFoot;  // [kg] per slug

enum class Dim { kMass, kInertia, kLength };

// SI per model unit; false when the unit does not fit.
bool ToSi(Dim d, const std::string& u, double* f) {
  switch (d) {
    case Dim::kMass:
      if (u == "kg") *f = 1.0;
      else if (u == "slug") *f = kSlug;
      else if (u == "lbm" || u == "lb") *f = kPound;
      else return false;
      return true;
    case Dim::kInertia:
      if (u == "kgm2" || u == "kg_m2" || u == "kg*m^2" || u == "kgm^2") *f = 1.0;
      else if (u == "slugft2" || u == "slug_ft2" || u == "slug*ft^2") *f = kSlug * kFoot * kFoot;
      else return false;
      return true;
    case Dim::kLength:
      if (u == "m") *f = 1.0;
      else if (u == "ft" || u == "f") *f = kFoot;
      else if (u == "in") *f = kFoot / 12.0;
      else return false;
      return true;
  }
  return false;
}

Dim OutputDim(int k) {
  if (k == kMassOut) return Dim::kMass;
  if (k <= kIyzOut) return Dim::kInertia;
  return Dim::kLength;
}

bool EndsWith(const std::string& s, const std::string& suffix, std::string* head) {
  if (s.size() <= suffix.size() || s.compare(s.size() - suffix.size(), suffix.size(), suffix) != 0)
    return false;
  *head = s.substr(0, s.size() - suffix.size());
  return true;
}

}  // namespace

DavemlMassModel BuildDavemlMass(const MassModelProblem& p, const std::string& body,
                                const std::vector<std::string>& tank_names) {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument("bodies." + body + ".mass_properties: " + what);
  };
  if (!p.daveml) fail("the DAVE-ML model is not loaded");
  const DavemlModel& dm = *p.daveml;
  DavemlMassModel m;
  m.source = p.file;
  m.daveml = p.daveml;
  // A variable the model computes cannot be an input.
  std::vector<char> computed(dm.variables.size(), 0);
  for (const DavemlBlock& b : dm.blocks)
    if (b.variable >= 0) computed[b.variable] = 1;
  for (const DavemlFunction& f : dm.functions)
    if (f.output >= 0) computed[f.output] = 1;
  for (const auto& [name, quantity] : p.input_map) {
    DavemlMassInput in;
    in.model_input = name;
    in.slot = dm.FindVariable(name);
    if (in.slot < 0) fail("input '" + name + "': no such variable in " + p.file);
    const DavemlVariable& var = dm.variables[in.slot];
    if (computed[in.slot])
      fail("input '" + name + "': the model computes this variable, it cannot be an input");
    std::string head;
    char* end = nullptr;
    const double number = std::strtod(quantity.c_str(), &end);
    if (!quantity.empty() && end != nullptr && *end == '\0') {
      in.kind = DavemlMassInput::Kind::kConstant;
      in.constant = number;
    } else if (EndsWith(quantity, ".consumed", &head) || EndsWith(quantity, ".propellant", &head)) {
      in.kind = quantity.back() == 'd' ? DavemlMassInput::Kind::kConsumed
                                       : DavemlMassInput::Kind::kPropellant;
      in.name = head;
      bool known = false;
      for (const std::string& t : tank_names) known = known || t == head;
      if (!known) fail("input '" + name + "': '" + head + "' is not a tank of the scenario");
      double f = 1.0;
      if (!ToSi(Dim::kMass, var.units, &f))
        fail("input '" + name + "' has units '" + var.units + "', which are not a mass");
      in.scale = 1.0 / f;
    } else if (EndsWith(quantity, ".happened", &head)) {
      in.kind = DavemlMassInput::Kind::kEvent;
      in.name = head;
    } else {
      fail("input '" + name + "': expected <tank>.consumed, <tank>.propellant, <event>.happened "
           "or a number, got '" + quantity + "'");
    }
    m.inputs.push_back(in);
  }
  for (const auto& [key, variable] : p.output_map) {
    bool known = false;
    for (const char* k : kMassOutputKeys) known = known || key == k;
    if (!known) fail("outputs: unknown key '" + key + "'");
    (void)variable;
  }
  for (int k = 0; k < kNumMassOutputs; ++k) {
    const auto it = p.output_map.find(kMassOutputKeys[k]);
    const std::string name = it != p.output_map.end() ? it->second : kStandardNames[k];
    m.outputs[k] = dm.FindVariableByName(name);
    m.to_si[k] = 1.0;
    const bool required = k <= kIzzOut || k == kMrcOut || k == kCgXOut;
    if (m.outputs[k] < 0) {
      if (required || it != p.output_map.end())
        fail("output '" + name + "' (" + kMassOutputKeys[k] + ") is not a variable of " + p.file);
      continue;
    }
    const std::string& units = dm.variables[m.outputs[k]].units;
    if (!ToSi(OutputDim(k), units, &m.to_si[k]))
      fail("output '" + name + "' has units '" + units + "', which do not fit " +
           kMassOutputKeys[k]);
  }
  return m;
}

template <typename T>
DavemlStatus EvaluateDavemlMass(const DavemlMassModel& m, const std::vector<T>& input_si,
                                DavemlWorkspace<T>* ws, DavemlMassValues<T>* out) {
  for (size_t i = 0; i < m.inputs.size(); ++i) {
    const DavemlMassInput& in = m.inputs[i];
    ws->slots[in.slot] = in.kind == DavemlMassInput::Kind::kConstant ? T(in.constant)
                         : in.kind == DavemlMassInput::Kind::kEvent  ? input_si[i]
                                                                     : T(in.scale * input_si[i]);
  }
  DavemlStatus s = m.daveml->Evaluate(ws);
  if (!s.ok) return s;
  const auto get = [&](int k) {
    return m.outputs[k] < 0 ? T(0.0) : T(m.to_si[k] * ws->slots[m.outputs[k]]);
  };
  out->mass = get(kMassOut);
  const T Ixx = get(kIxxOut), Iyy = get(kIyyOut), Izz = get(kIzzOut);
  const T Ixy = get(kIxyOut), Ixz = get(kIxzOut), Iyz = get(kIyzOut);
  out->I_B << Ixx, -Ixy, -Ixz, -Ixy, Iyy, -Iyz, -Ixz, -Iyz, Izz;
  out->inertia_diagonal = ValueOf(Ixy) == 0.0 && ValueOf(Ixz) == 0.0 && ValueOf(Iyz) == 0.0;
  out->p_MrcCg_B = Vector3<T>(get(kCgXOut), get(kCgYOut), get(kCgZOut));
  // Reference coordinates: station aft, butt line right, waterline up.
  out->p_RefCg_Ref = Vector3<T>(get(kMrcOut) - out->p_MrcCg_B[0], out->p_MrcCg_B[1],
                                -out->p_MrcCg_B[2]);
  const double values[4] = {ValueOf(out->mass), ValueOf(Ixx), ValueOf(Iyy), ValueOf(Izz)};
  for (int k = 0; k < 4; ++k)
    if (!(std::isfinite(values[k]) && values[k] > 0.0))
      return DavemlStatus{false, m.source + ": " + kMassOutputKeys[k] + " = " +
                                     std::to_string(values[k]) + ", not positive"};
  for (int k = 0; k < kNumMassOutputs; ++k)
    if (!std::isfinite(ValueOf(get(k))))
      return DavemlStatus{false, m.source + ": " + kMassOutputKeys[k] + " is not finite"};
  return s;
}

#define SEPSIM_INSTANTIATE_DAVEML_MASS(T)                                                  \
  template DavemlStatus EvaluateDavemlMass(const DavemlMassModel&, const std::vector<T>&, \
                                           DavemlWorkspace<T>*, DavemlMassValues<T>*);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_INSTANTIATE_DAVEML_MASS)
#undef SEPSIM_INSTANTIATE_DAVEML_MASS

}  // namespace sepsim::sim
