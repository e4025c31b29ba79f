#include "io/run_output.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "io/atomic_write.h"
#include "io/scenario.h"

namespace sepsim::io {

void WriteTimeHistoryCsv(const sim::Trajectory<double>& trajectory, sim::OutputProblem::Units units,
                         std::ostream& out) {
  const bool us = units == sim::OutputProblem::Units::kUs;
  const auto& ch = trajectory.channels;
  for (size_t c = 0; c < ch.size(); ++c) {
    out << (c ? "," : "") << ch[c].name << " {" << (us ? ch[c].us_unit : ch[c].si_unit) << "}";
  }
  out << "\n";
  char buf[64];
  for (const auto& row : trajectory.samples) {
    for (size_t c = 0; c < ch.size(); ++c) {
      const double v = row[c] * (us ? ch[c].us_scale : ch[c].si_scale);
      std::snprintf(buf, sizeof buf, "%.12g", v);
      out << (c ? "," : "") << buf;
    }
    out << "\n";
  }
}

void BeginRunOutputs(const std::filesystem::path& dir, const sim::Problem* resolved) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the output folder: " + ec.message());
  std::filesystem::remove(dir / "summary.json", ec);
  if (ec) throw std::runtime_error((dir / "summary.json").string() + ": cannot remove the earlier run's: " + ec.message());
  if (resolved) WriteFileAtomic(dir / "resolved.json", ResolvedScenarioJson(*resolved) + "\n");
}

nlohmann::json FinishRunOutputs(const std::filesystem::path& dir, const sim::Model<double>& model,
                                const sim::SimulationResult<double>& result,
                                const std::string& tool_version) {
  {
    AtomicOutputFile csv(dir / "history.csv");
    WriteTimeHistoryCsv(result.trajectory, model.output_units, csv.stream());
    csv.Commit();
  }
  nlohmann::json summary = RunSummary(model, result, tool_version);
  WriteFileAtomic(dir / "summary.json", summary.dump(2) + "\n");
  return summary;
}

nlohmann::json RunSummary(const sim::Model<double>& model, const sim::SimulationResult<double>& r,
                          const std::string& tool_version) {
  using nlohmann::json;
  json s;
  s["tool"] = "sepsim " + tool_version;
  s["scenario"] = model.name;
  const auto status = r.integration.status;
  s["status"] = status == sim::IntegrationStatus::kReachedEnd       ? "reached_end"
                : status == sim::IntegrationStatus::kStoppedByEvent ? "stopped_by_event"
                                                                    : "failed";
  s["message"] = r.integration.message;
  s["final_time_s"] = r.integration.t_final;
  json fin = json::object();
  if (!r.trajectory.samples.empty()) {
    const auto& last = r.trajectory.samples.back();
    for (size_t c = 0; c < r.trajectory.channels.size(); ++c) {
      const auto& ch = r.trajectory.channels[c];
      // Final values in SI display units (angles in degrees), keyed "name {unit}".
      fin[ch.name + " {" + ch.si_unit + "}"] = last[c] * ch.si_scale;
    }
  }
  s["final"] = fin;
  json ev = json::array();
  for (const auto& e : r.integration.events) ev.push_back({{"name", e.name}, {"time_s", e.time}});
  s["events"] = ev;
  // Propellant tanks: initial and final propellant, and the burnout (depletion) time.
  if (!model.tanks.empty()) {
    json tanks = json::array();
    for (const sim::TankModel<double>& tank : model.tanks) {
      json t = {{"tank", tank.name},
                {"body", model.bodies[tank.body].name},
                {"propellant_initial_kg", tank.initial}};
      const std::string channel = tank.name + ".propellant";
      if (!r.trajectory.samples.empty())
        for (size_t c = 0; c < r.trajectory.channels.size(); ++c)
          if (r.trajectory.channels[c].name == channel)
            t["propellant_final_kg"] = r.trajectory.samples.back()[c];
      t["depleted"] = false;
      t["burnout_time_s"] = nullptr;
      for (const auto& e : r.integration.events)
        if (e.name == tank.name + ".depleted") {
          t["depleted"] = true;
          t["burnout_time_s"] = e.time;
          break;
        }
      tanks.push_back(t);
    }
    s["burnout"] = tanks;
  }
  const auto& st = r.integration.stats;
  s["integrator"] = {{"method", sim::IntegratorMethodName(model.integrator.method)},
                     {"rtol", model.integrator.rtol},
                     {"atol", model.integrator.atol},
                     {"steps", st.steps},
                     {"rejected_steps", st.rejected},
                     {"rhs_evaluations", st.evaluations},
                     {"events", st.events},
                     {"wall_time_s", r.wall_time}};
  // how drift was controlled (mechanism.drift: auto resolves by the method)
  if (!model.mechanism.joints.empty()) {
    s["integrator"]["joint_drift"] = model.mechanism.project ? "projection" : "baumgarte";
    if (!model.mechanism.project)
      s["integrator"]["baumgarte_rate_per_s"] = model.mechanism.baumgarte_alpha;
  }
  s.update(SeparationSummary(model, r));  // release, clearance, loads, pilots
  return s;
}

}  // namespace sepsim::io
