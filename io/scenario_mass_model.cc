#include "io/scenario_mass_model.h"

#include <cmath>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "io/aero_table_file.h"
#include "io/daveml_reader.h"
#include "io/text.h"
#include "sim/aero/daveml_model.h"
#include "sim/dynamics/daveml_mass.h"

namespace sepsim::io {

namespace {

std::string ResolvedFile(const MapReader& m, const std::string& file) {
  std::filesystem::path p(file);
  const std::string& scenario = m.context()->file();
  const size_t slash = scenario.find_last_of('/');
  const std::string base = slash == std::string::npos ? "." : scenario.substr(0, slash);
  if (p.is_relative()) p = std::filesystem::path(base) / p;
  return std::filesystem::absolute(p).lexically_normal().string();
}

// A map of scalars (model variable → text), errors at the entries.
std::map<std::string, std::string> ScalarMap(MapReader& parent, const std::string& key) {
  std::map<std::string, std::string> out;
  MapReader m = parent.Map(key);
  if (!m.present()) return out;
  for (const MapReader::Entry& e : m.Entries()) {
    if (!e.value.IsScalar() || e.value.Scalar().empty()) {
      m.context()->Error(e.value.IsDefined() ? e.value.Mark() : e.key_mark,
                         ChildPath(m.path(), e.key),
                         ChildPath(m.path(), e.key) + ": expected a name or a number");
      continue;
    }
    out[e.key] = e.value.Scalar();
  }
  return out;
}

}  // namespace

void ReadMassModel(MapReader m, sim::BodyProblem* b) {
  if (!m.present()) return;
  sim::MassModelProblem& mm = b->mass_model;
  const std::optional<std::string> model = m.RequiredString("model");
  if (model && *model != "daveml")
    m.Error("model", ChildPath(m.path(), "model") + ": expected 'daveml', got '" + *model + "'");
  const std::optional<std::string> file = m.RequiredString("file");
  mm.input_map = ScalarMap(m, "inputs");
  mm.output_map = ScalarMap(m, "outputs");
  m.CheckUnknownKeys();
  if (!file || !model || *model != "daveml") return;
  mm.file = ResolvedFile(m, *file);
  try {
    mm.daveml = std::make_shared<const sim::DavemlModel>(ReadDavemlFile(mm.file));
  } catch (const std::exception& e) {
    m.Error("file", ChildPath(m.path(), "file") + ": " + e.what());
    return;
  }
  mm.enabled = true;
}

void SetInitialMassProperties(MapReader& m, sim::BodyProblem* b) {
  if (!b->mass_model.enabled) return;
  const std::string path = ChildPath(m.path(), "mass_properties");
  std::vector<std::string> tanks;
  for (const sim::TankProblem& t : b->tanks) tanks.push_back(t.name);
  try {
    const sim::DavemlMassModel dm = sim::BuildDavemlMass(b->mass_model, b->name, tanks);
    std::vector<double> in(dm.inputs.size(), 0.0);
    for (size_t i = 0; i < dm.inputs.size(); ++i) {
      for (const sim::TankProblem& t : b->tanks) {
        if (t.name != dm.inputs[i].name) continue;
        if (dm.inputs[i].kind == sim::DavemlMassInput::Kind::kConsumed) in[i] = t.capacity - t.propellant;
        if (dm.inputs[i].kind == sim::DavemlMassInput::Kind::kPropellant) in[i] = t.propellant;
      }
    }
    sim::DavemlWorkspace<double> ws(*dm.daveml);
    sim::DavemlMassValues<double> v;
    const sim::DavemlStatus s = sim::EvaluateDavemlMass(dm, in, &ws, &v);
    if (!s.ok) throw std::invalid_argument("at the start: " + s.message);
    b->mass = v.mass;
    b->Ixx = v.I_B(0, 0), b->Iyy = v.I_B(1, 1), b->Izz = v.I_B(2, 2);
    b->Ixy = -v.I_B(0, 1), b->Ixz = -v.I_B(0, 2), b->Iyz = -v.I_B(1, 2);
    b->cg_reference = {v.p_RefCg_Ref[0], v.p_RefCg_Ref[1], v.p_RefCg_Ref[2]};
    b->empty.cg_reference = b->cg_reference;
    b->empty.Ixx = b->Ixx, b->empty.Iyy = b->Iyy, b->empty.Izz = b->Izz;
    b->empty.Ixy = b->Ixy, b->empty.Ixz = b->Ixz, b->empty.Iyz = b->Iyz;
  } catch (const std::exception& e) {
    m.Error("mass_properties", std::string(e.what()));
  }
}

void ReadEngineModel(MapReader m, sim::EngineProblem* e) {
  if (!m.present()) return;
  const std::optional<std::string> file = m.RequiredString("file");
  std::map<std::string, std::string> inputs = ScalarMap(m, "inputs");
  const std::string fx = m.String("thrust_x", "bodyThrustForce_X");
  const std::string fy = m.String("thrust_y", "bodyThrustForce_Y");
  const std::string fz = m.String("thrust_z", "bodyThrustForce_Z");
  const std::string flow = m.String("mass_flow", "massDot");
  m.CheckUnknownKeys();
  if (!file) return;
  const std::string resolved = ResolvedFile(m, *file);
  const std::string where = ChildPath(m.path(), "file") + ": ";
  try {
    const sim::DavemlModel dm = ReadDavemlFile(resolved);
    sim::DavemlWorkspace<double> ws(dm);
    for (const auto& [name, text] : inputs) {
      const int v = dm.FindVariable(name);
      if (v < 0) throw std::invalid_argument("input '" + name + "': no such variable in " + resolved);
      char* end = nullptr;
      const double x = std::strtod(text.c_str(), &end);
      if (end == nullptr || *end != '\0')
        throw std::invalid_argument("input '" + name + "': expected a number (the engine's model "
                                    "is evaluated once, at constant inputs), got '" + text + "'");
      ws.slots[v] = x;
    }
    const sim::DavemlStatus s = dm.Evaluate(&ws);
    if (!s.ok) throw std::invalid_argument(s.message);
    auto output = [&](const std::string& name, bool force) {
      const int v = dm.FindVariableByName(name);
      if (v < 0) throw std::invalid_argument("no output '" + name + "' in " + resolved);
      const std::string& u = dm.variables[v].units;
      double f = 1.0;
      if (force) {
        if (u == "N") f = 1.0;
        else if (u == "lbf") f = 4.4482216152605;
        else throw std::invalid_argument("output '" + name + "' has units '" + u + "', not a force");
      } else {
        if (u == "kg_s" || u == "kg/s" || u == "kgps") f = 1.0;
        else if (u == "lbm_s" || u == "lbm/s") f = 0.45359237;
        else if (u == "slug_s" || u == "slug/s") f = 14.593902937206364;
        else throw std::invalid_argument("output '" + name + "' has units '" + u + "', not a mass flow");
      }
      const double value = f * ws.slots[v];
      if (!std::isfinite(value)) throw std::invalid_argument("output '" + name + "' is not finite");
      return value;
    };
    const double F[3] = {output(fx, true), output(fy, true), output(fz, true)};
    const double thrust = std::sqrt(F[0] * F[0] + F[1] * F[1] + F[2] * F[2]);
    if (!(thrust > 0.0))
      throw std::invalid_argument("the model gives no thrust at these inputs");
    e->vacuum_thrust = thrust;
    e->direction_B = {F[0] / thrust, F[1] / thrust, F[2] / thrust};
    e->mass_flow = output(flow, false);
    if (!(e->mass_flow > 0.0))
      throw std::invalid_argument("the model's mass flow '" + flow + "' is not positive");
  } catch (const std::exception& ex) {
    m.Error("file", where + ex.what());
  }
}

}  // namespace sepsim::io
