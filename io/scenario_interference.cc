#include "io/scenario_interference.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "io/aero_table_file.h"
#include "io/units.h"
#include "sim/aero/interference.h"

namespace sepsim::io {
namespace {
std::string Format(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}
// The scale of each output the table has (a scale is refused for the others).
nlohmann::ordered_json ScaleJson(const sim::InterferenceProblem& ip) {
  static const char* const kNames[6] = {"dCA", "dCY", "dCN", "dCl", "dCm", "dCn"};
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (int k = 0; k < 6; ++k)
    if (ip.table && ip.table->FindOutput(kNames[k]) >= 0) j[kNames[k]] = ip.scale[k];
  return j;
}
}  // namespace

void ReadInterference(MapReader section, sim::AeroProblem* a) {
  if (!section.present()) return;
  ReadContext* c = section.context();
  for (const MapReader::Entry& e : section.Entries()) {
    const std::string path = ChildPath(section.path(), e.key);
    MapReader m(c, e.value, path);
    if (!m.present()) {
      c->Error(e.key_mark, path, path + ": expected an interference entry (relative_to, table, …)");
      continue;
    }
    sim::InterferenceProblem ip;
    ip.name = e.key;
    ip.line = e.key_mark.line + 1;
    ip.column = e.key_mark.column + 1;
    ip.relative_to = m.RequiredString("relative_to").value_or("");
    const std::optional<std::string> table = m.RequiredString("table");
    const std::optional<double> L = m.RequiredQuantity("reference_length", dim::kLength);
    ip.reference_length = L.value_or(0.0);
    if (L && *L <= 0.0) m.Error("reference_length", ChildPath(path, "reference_length") + ": must be positive");
    MapReader blend = m.Map("blend");
    ip.blend_inner = blend.Quantity("inner", dim::kDimensionless, ip.blend_inner);
    ip.blend_outer = blend.Quantity("outer", dim::kDimensionless, ip.blend_outer);
    blend.CheckUnknownKeys();
    if (!(ip.blend_inner >= 0.0 && ip.blend_outer > ip.blend_inner))
      m.Error("blend", ChildPath(path, "blend") + ": needs 0 <= inner < outer (body lengths), got inner " +
                           Format(ip.blend_inner) + ", outer " + Format(ip.blend_outer));
    MapReader mate = m.Map("mate");
    ip.mate_dx_over_l = mate.Quantity("dx_over_l", dim::kDimensionless, 0.0);
    ip.mate_dz_over_l = mate.Quantity("dz_over_l", dim::kDimensionless, 0.0);
    ip.mate_gap_over_l = mate.Quantity("gap_over_l", dim::kDimensionless, 0.0);
    mate.CheckUnknownKeys();
    if (ip.mate_dz_over_l > 0.0)
      mate.Error("dz_over_l", ChildPath(ChildPath(path, "mate"), "dz_over_l") +
                                  ": must be <= 0: in the pair's frame B's CG is at dz = -rho/L "
                                  "(rho: its distance from the other body's axis)");
    ip.axis_radius = m.Quantity("axis_radius", dim::kDimensionless, ip.axis_radius);
    if (!(ip.axis_radius > 0.0))
      m.Error("axis_radius", ChildPath(path, "axis_radius") + ": must be positive (body lengths), got " +
                                 Format(ip.axis_radius));
    ip.mirror_roll = m.Enum<bool>("mirror", {{"none", false}, {"roll", true}}, false);
    static const char* const kNames[6] = {"dCA", "dCY", "dCN", "dCl", "dCm", "dCn"};
    MapReader scale = m.Map("scale");
    MapReader bias = m.Map("bias");
    bool scale_given[6] = {false, false, false, false, false, false};
    for (int k = 0; k < 6; ++k) {
      if (scale.Has(kNames[k])) {
        ip.scale[k] = scale.Quantity(kNames[k], dim::kDimensionless, 1.0);
        scale_given[k] = true;
      }
      ip.bias[k] = bias.Quantity(kNames[k], dim::kDimensionless, 0.0);
    }
    scale.CheckUnknownKeys();
    bias.CheckUnknownKeys();
    m.CheckUnknownKeys();
    if (table) {
      std::filesystem::path p(*table);
      const std::filesystem::path base = std::filesystem::path(c->file()).parent_path();
      if (p.is_relative() && !base.empty()) p = base / p;
      ip.table_file = p.lexically_normal().string();
      try {
        auto set = std::make_shared<const sim::TableSet>(ReadAeroTableFile(ip.table_file));
        for (const sim::TableAxis& ax : set->axes) {
          sim::PlacementCoordinate pc;
          if (!sim::ParsePlacementCoordinate(ax.name, &pc))
            m.Error("table", ChildPath(path, "table") + ": " + ip.table_file + ": axis '" + ax.name +
                                 "' is not one of " + sim::PlacementCoordinateNames() +
                                 (ax.name == "dy_over_l"
                                      ? " (the placement is in the pair's plane, which contains B's CG, "
                                        "so dy is 0 by construction)"
                                      : ""));
        }
        for (int k = 0; k < 6; ++k)
          if (scale_given[k] && set->FindOutput(kNames[k]) < 0)
            scale.Error(kNames[k], ChildPath(ChildPath(path, "scale"), kNames[k]) + ": the table " +
                                       ip.table_file + " has no output " + kNames[k] +
                                       " to scale (a bias may be given for any output)");
        for (const sim::TableSet::Output& o : set->outputs)
          if (sim::InterferenceOutputIndex(o.name) < 0)
            m.Error("table", ChildPath(path, "table") + ": " + ip.table_file + ": output '" + o.name +
                                 "' is not one of dCA, dCY, dCN, dCl, dCm, dCn");
        ip.table = std::move(set);
      } catch (const std::exception& ex) {
        m.Error("table", ChildPath(path, "table") + ": " + ex.what());
      }
    }
    a->interference.push_back(std::move(ip));
  }
}

void CheckInterference(ReadContext* context, const std::vector<sim::BodyProblem>& bodies) {
  std::vector<std::string> names;
  for (const sim::BodyProblem& b : bodies) names.push_back(b.name);
  for (const sim::BodyProblem& b : bodies)
    for (const sim::InterferenceProblem& ip : b.aero.interference) {
      const std::string path = "bodies." + b.name + ".aero.interference." + ip.name + ".relative_to";
      YAML::Mark mark;
      mark.line = ip.line - 1;
      mark.column = ip.column - 1;
      if (ip.relative_to.empty()) continue;  // already reported as missing
      if (ip.relative_to == b.name) {
        context->Error(mark, path, path + ": the other body must not be '" + b.name + "' itself");
      } else if (std::find(names.begin(), names.end(), ip.relative_to) == names.end()) {
        std::string msg = path + ": no body '" + ip.relative_to + "'";
        const std::string guess = ClosestMatch(ip.relative_to, names);
        if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
        context->Error(mark, path, msg);
      }
    }
}

nlohmann::ordered_json InterferenceJson(const sim::AeroProblem& a) {
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const sim::InterferenceProblem& ip : a.interference)
    j[ip.name] = {{"relative_to", ip.relative_to},
                  {"table", ip.table_file},
                  {"reference_length", ip.reference_length},
                  {"blend", {{"inner", ip.blend_inner}, {"outer", ip.blend_outer}}},
                  {"axis_radius", ip.axis_radius},
                  {"mirror", ip.mirror_roll ? "roll" : "none"},
                  {"bias", {{"dCA", ip.bias[0]}, {"dCY", ip.bias[1]}, {"dCN", ip.bias[2]},
                            {"dCl", ip.bias[3]}, {"dCm", ip.bias[4]}, {"dCn", ip.bias[5]}}},
                  {"scale", ScaleJson(ip)},
                  {"mate",
                   {{"dx_over_l", ip.mate_dx_over_l},
                    {"dz_over_l", ip.mate_dz_over_l},
                    {"gap_over_l", ip.mate_gap_over_l}}}};
  return j;
}

}  // namespace sepsim::io
