#include "cli/aero_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>

#include "io/aero_table_file.h"
#include "io/daveml_reader.h"
#include "sim/aero/daveml_model.h"
#include "sim/aero/table.h"

namespace sepsim::cli {

namespace {

std::optional<sim::DavemlModel> Read(const std::string& file) {
  try {
    return io::ReadDavemlFile(file);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sepsim aero: %s\n", e.what());
    return std::nullopt;
  }
}

bool ParseNumber(const std::string& text, double* v) {
  if (text.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size() && std::isfinite(*v);
}

// "NAME=START:STOP:STEP" or "NAME=v1,v2,…" → name and values; false with a message.
bool ParseGrid(const std::string& spec, std::string* name, std::vector<double>* values,
               std::string* error) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0) {
    *error = "expected INPUT=START:STOP:STEP or INPUT=v1,v2,..., got '" + spec + "'";
    return false;
  }
  *name = spec.substr(0, eq);
  const std::string rhs = spec.substr(eq + 1);
  values->clear();
  if (rhs.find(':') != std::string::npos) {
    std::vector<double> p;
    std::stringstream ss(rhs);
    std::string item;
    while (std::getline(ss, item, ':')) {
      double v;
      if (!ParseNumber(item, &v)) {
        *error = "'" + spec + "': '" + item + "' is not a number";
        return false;
      }
      p.push_back(v);
    }
    if (p.size() != 3 || !(p[2] > 0.0) || p[1] < p[0]) {
      *error = "'" + spec + "': need START:STOP:STEP with STOP >= START and STEP > 0";
      return false;
    }
    const long n = std::lround(std::floor((p[1] - p[0]) / p[2] * (1 + 1e-12))) + 1;
    if (n > 100000) {
      *error = "'" + spec + "': more than 100000 points";
      return false;
    }
    for (long k = 0; k < n; ++k) values->push_back(p[0] + k * p[2]);
  } else {
    std::stringstream ss(rhs);
    std::string item;
    while (std::getline(ss, item, ',')) {
      double v;
      if (!ParseNumber(item, &v)) {
        *error = "'" + spec + "': '" + item + "' is not a number";
        return false;
      }
      values->push_back(v);
    }
  }
  for (size_t k = 1; k < values->size(); ++k) {
    if (!((*values)[k] > (*values)[k - 1])) {
      *error = "'" + spec + "': breakpoints must be strictly increasing";
      return false;
    }
  }
  if (values->empty()) {
    *error = "'" + spec + "': no values";
    return false;
  }
  return true;
}

// Short table names of the AIAA variables a table-model body reads by default
// (sim/aero/database_aero.h), so an exported table binds without an inputs/outputs map.
std::string TableName(const sim::DavemlVariable& v) {
  static const std::map<std::string, std::string> kShort = {
      {"angleOfAttack", "alpha"}, {"angleOfSideslip", "beta"}, {"mach", "mach"},
      {"trueAirspeed", "airspeed"}, {"dynamicPressure", "qbar"},
      {"bodyAngularRate_Roll", "p"}, {"bodyAngularRate_Pitch", "q"}, {"bodyAngularRate_Yaw", "r"},
      {"totalCoefficientOfLift", "CL"}, {"totalCoefficientOfDrag", "CD"},
      {"aeroBodyForceCoefficient_Y", "CY"}, {"aeroBodyForceCoefficient_X", "CX"},
      {"aeroBodyForceCoefficient_Z", "CZ"}, {"aeroBodyMomentCoefficient_Roll", "Cl"},
      {"aeroBodyMomentCoefficient_Pitch", "Cm"}, {"aeroBodyMomentCoefficient_Yaw", "Cn"}};
  const auto it = kShort.find(v.name);
  return it != kShort.end() ? it->second : (v.name.empty() ? v.var_id : v.name);
}

std::string Join(const std::vector<std::string>& v, const char* sep) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

}  // namespace

int AeroCheckCommand(const AeroCheckOptions& options) {
  const std::optional<sim::DavemlModel> model = Read(options.file);
  if (!model) return 2;
  if (model->check_cases.empty()) {
    std::fprintf(stderr, "sepsim aero check: %s has no check cases (<checkData>)\n",
                 options.file.c_str());
    return 2;
  }
  const auto results = sim::RunDavemlCheckCases(*model, options.tolerance);
  int passed = 0;
  for (const auto& r : results) {
    std::printf("%-4s %s\n", r.pass ? "PASS" : "FAIL", r.name.c_str());
    if (!r.error.empty()) std::printf("     %s\n", r.error.c_str());
    for (const auto& l : r.lines) {
      if (l.pass && !options.verbose) continue;
      std::printf("     %s%s: expected %.12g, got %.12g, |error| %.3g, tolerance %.3g%s\n",
                  l.signal.c_str(), l.internal ? " (internal value, informative)" : "",
                  l.expected, l.actual, std::abs(l.actual - l.expected), l.tolerance,
                  l.pass ? "" : "  <-");
    }
    passed += r.pass;
  }
  std::printf("%d of %zu check cases pass (%s)\n", passed, results.size(), options.file.c_str());
  return passed == static_cast<int>(results.size()) ? 0 : 1;
}

int AeroExportCommand(const AeroExportOptions& options) {
  auto fail = [](const std::string& message) {
    std::fprintf(stderr, "sepsim aero export: %s\n", message.c_str());
    return 2;
  };
  if (options.out.empty()) return fail("--out TABLE.yaml is required");
  if (options.grids.empty()) return fail("at least one --grid INPUT=START:STOP:STEP is required");
  sim::TableInterpolation interpolation;
  if (options.interpolation == "linear") interpolation = sim::TableInterpolation::kLinear;
  else if (options.interpolation == "cubic") interpolation = sim::TableInterpolation::kCubic;
  else return fail("--interpolation must be linear or cubic, got '" + options.interpolation + "'");
  const std::optional<sim::DavemlModel> model = Read(options.file);
  if (!model) return 2;
  auto input_slot = [&](const std::string& name, std::string* error) {
    const int k = model->FindVariable(name);
    if (k < 0) {
      *error = "no variable '" + name + "' in " + options.file;
      return -1;
    }
    if (!model->variables[k].is_input) {
      *error = "'" + name + "' is computed by the model, not an input";
      return -1;
    }
    return k;
  };

  std::vector<sim::TableAxis> axes;
  std::vector<std::vector<int>> axis_slots;  // the inputs each axis sets
  std::vector<std::string> axis_specs;       // INPUT as written
  std::vector<std::string> method = {"sepsim aero export " + options.file};
  for (const std::string& spec : options.grids) {
    std::string name, error;
    std::vector<double> values;
    if (!ParseGrid(spec, &name, &values, &error)) return fail(error);
    std::vector<int> slots;
    std::vector<std::string> names;
    std::string units;
    size_t start = 0;
    while (start <= name.size()) {
      const size_t plus = std::min(name.find('+', start), name.size());
      const int k = input_slot(name.substr(start, plus - start), &error);
      if (k < 0) return fail(error);
      if (!slots.empty() && model->variables[k].units != units)
        return fail("'" + name + "': the inputs of one axis need the same units ('" + units + "' and '" +
                    model->variables[k].units + "')");
      units = model->variables[k].units;
      slots.push_back(k);
      // A single AIAA input gets its short name (alpha, mach, …); others keep the name as written.
      const std::string written = name.substr(start, plus - start);
      const std::string short_name = TableName(model->variables[k]);
      const bool aiaa = short_name != model->variables[k].name && short_name != model->variables[k].var_id;
      names.push_back(slots.size() == 1 && plus == name.size() && aiaa ? short_name : written);
      start = plus + 1;
    }
    for (const std::vector<int>& other : axis_slots)
      for (int k : other)
        if (std::find(slots.begin(), slots.end(), k) != slots.end())
          return fail("'" + name + "': input '" + model->variables[k].var_id + "' is on two axes");
    axes.push_back({Join(names, "+"), units, values});
    axis_slots.push_back(slots);
    axis_specs.push_back(name);
    method.push_back("--grid " + spec);
  }
  std::vector<bool> increment_axis(axes.size(), false);
  for (const std::string& inc : options.increments) {
    const auto it = std::find(axis_specs.begin(), axis_specs.end(), inc);
    if (it == axis_specs.end()) return fail("--increment '" + inc + "' is not the INPUT of a --grid");
    increment_axis[it - axis_specs.begin()] = true;
    method.push_back("--increment " + inc);
  }
  std::vector<std::pair<int, double>> fixed;
  for (const std::string& spec : options.fixed) {
    const size_t eq = spec.find('=');
    double v;
    if (eq == std::string::npos || !ParseNumber(spec.substr(eq + 1), &v))
      return fail("--fix expects INPUT=VALUE, got '" + spec + "'");
    std::string error;
    const int k = input_slot(spec.substr(0, eq), &error);
    if (k < 0) return fail(error);
    fixed.emplace_back(k, v);
    method.push_back("--fix " + spec);
  }
  double damping_span = 0.0, damping_chord = 0.0;
  if (!options.damping_reference.empty()) {
    const size_t comma = options.damping_reference.find(',');
    if (comma == std::string::npos) return fail("--damping-reference expects SPAN,CHORD (model variables)");
    double* lengths[2] = {&damping_span, &damping_chord};
    const std::string names[2] = {options.damping_reference.substr(0, comma),
                                  options.damping_reference.substr(comma + 1)};
    for (int i = 0; i < 2; ++i) {
      const int k = model->FindVariable(names[i]);
      if (k < 0) return fail("--damping-reference: no variable '" + names[i] + "' in " + options.file);
      const sim::DavemlVariable& v = model->variables[k];
      double metre = 0.0;
      if (v.units == "f" || v.units == "ft") metre = 0.3048;
      else if (v.units == "m") metre = 1.0;
      else return fail("--damping-reference: '" + names[i] + "' has units '" + v.units + "', not f, ft or m");
      sim::DavemlWorkspace<double> w(*model);
      if (!(w.slots[k] > 0.0)) return fail("--damping-reference: '" + names[i] + "' has no positive initial value");
      *lengths[i] = w.slots[k] * metre;
    }
    method.push_back("--damping-reference " + options.damping_reference);
  }
  std::vector<int> out_slots;
  if (options.outputs.empty()) {
    for (const char* n : {"totalCoefficientOfLift", "totalCoefficientOfDrag",
                          "aeroBodyForceCoefficient_Y", "aeroBodyMomentCoefficient_Roll",
                          "aeroBodyMomentCoefficient_Pitch", "aeroBodyMomentCoefficient_Yaw"}) {
      const int k = model->FindVariableByName(n);
      if (k >= 0) out_slots.push_back(k);
    }
    if (out_slots.empty()) return fail("the model has no AIAA coefficient outputs; name them with --output");
  } else {
    for (const std::string& n : options.outputs) {
      const int k = model->FindVariable(n);
      if (k < 0) return fail("no variable '" + n + "' in " + options.file);
      out_slots.push_back(k);
      method.push_back("--output " + n);
    }
  }
  if (options.interpolation != "linear") method.push_back("--interpolation " + options.interpolation);
  method.push_back("--out " + options.out);

  size_t total = 1;
  for (const sim::TableAxis& a : axes) total *= a.breakpoints.size();
  if (total > 5000000) return fail("the grid has more than 5,000,000 points");
  std::vector<std::vector<double>> values(out_slots.size(), std::vector<double>(total));
  sim::DavemlWorkspace<double> ws(*model);
  const std::vector<double> initial = ws.slots;
  std::vector<size_t> index(axes.size(), 0);
  const bool any_increment = std::find(increment_axis.begin(), increment_axis.end(), true) != increment_axis.end();
  std::vector<double> base(out_slots.size(), 0.0);
  for (size_t n = 0; n < total; ++n) {
    // pass 0: the increment axes off the grid (the base the increment adds to); pass 1: all
    for (int pass = any_increment ? 0 : 1; pass < 2; ++pass) {
      ws.slots = initial;
      for (const auto& [k, v] : fixed) ws.slots[k] = v;
      for (size_t a = 0; a < axes.size(); ++a) {
        if (pass == 0 && increment_axis[a]) continue;
        for (int k : axis_slots[a]) ws.slots[k] = axes[a].breakpoints[index[a]];
      }
      const sim::DavemlStatus st = model->Evaluate(&ws);
      if (!st.ok) {
        std::fprintf(stderr, "sepsim aero export: evaluation failed at grid point %zu: %s\n", n,
                     st.message.c_str());
        return 1;
      }
      for (size_t o = 0; o < out_slots.size(); ++o) {
        if (pass == 0) base[o] = ws.slots[out_slots[o]];
        else values[o][n] = ws.slots[out_slots[o]] - (any_increment ? base[o] : 0.0);
      }
    }
    for (size_t a = axes.size(); a-- > 0;) {  // row-major: last axis fastest
      if (++index[a] < axes[a].breakpoints.size()) break;
      index[a] = 0;
    }
  }

  sim::TableSet set;
  std::string stem = options.file.substr(options.file.find_last_of('/') + 1);
  stem = stem.substr(0, stem.find_last_of('.'));
  set.name = model->name.empty() ? stem : model->name;
  set.description = any_increment
                        ? "Increment of the DAVE-ML model " + options.file + " due to " + Join(options.increments, ", ") +
                              " on a grid (adds to a table of the model without those inputs)"
                        : "Evaluation of the DAVE-ML model " + options.file + " on a grid";
  set.damping_span = damping_span;
  set.damping_chord = damping_chord;
  set.provenance = {{"source", options.file + (model->file_version.empty() ? "" : " (fileVersion " +
                                                                                    model->file_version + ")")},
                    {"method", Join(method, " ")}};
  set.axes = axes;
  set.interpolation = interpolation;
  set.out_of_range = sim::TableOutOfRange::kClamp;
  try {
    for (size_t o = 0; o < out_slots.size(); ++o) {
      const sim::DavemlVariable& v = model->variables[out_slots[o]];
      set.outputs.push_back({TableName(v), v.units,
                             sim::GriddedTable::Create(TableName(v), axes, values[o], interpolation,
                                                       sim::TableOutOfRange::kClamp)});
    }
    io::WriteAeroTableFile(set, options.out);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  std::printf("wrote %s: %zu outputs on %zu points (%s)\n", options.out.c_str(), out_slots.size(),
              total, Join([&] {
                std::vector<std::string> n;
                for (const auto& a : axes) n.push_back(a.name + "[" + std::to_string(a.breakpoints.size()) + "]");
                return n;
              }(), " x ").c_str());
  return 0;
}

}  // namespace sepsim::cli
