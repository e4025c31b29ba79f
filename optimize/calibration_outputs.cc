#include "optimize/calibration_outputs.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "io/aero_table_file.h"
#include "io/atomic_write.h"
#include "sim/aero/table.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/simulate.h"

namespace sepsim::optimize {
namespace {

namespace fs = std::filesystem;

namespace fs = std::filesystem;

// Bare numbers of angle keys are read as degrees by the scenario reader: give the unit.
std::string UnitOf(const std::string& path) {
  if (path.find(".euler.") != std::string::npos || path.find(".latitude") != std::string::npos ||
      path.find(".longitude") != std::string::npos)
    return "rad";
  if (path.find(".initial.rates.") != std::string::npos) return "rad/s";
  return "";
}

// UnitOf, knowing the joints of the study's scenarios: a phase condition's threshold is an
// angle (rad), a time (s) or a length (m) by its kind; a joint's roll and theta are angles.
std::function<std::string(const std::string&)> StudyUnitOf(const StudyFile& s) {
  return [&s](const std::string& label) -> std::string {
    const size_t colon = label.find(':');
    const std::string key = colon == std::string::npos ? "" : label.substr(0, colon);
    const std::string path = colon == std::string::npos ? label : label.substr(colon + 1);
    const std::string u = UnitOf(path);
    if (!u.empty() || path.compare(0, 7, "joints.") != 0) return u;
    for (const auto& [k, problem] : s.scenarios) {
      if (!key.empty() && k != key) continue;
      for (const sim::JointProblem& j : problem.joints) {
        const std::string prefix = "joints." + j.name + ".";
        if (path.compare(0, prefix.size(), prefix) != 0) continue;
        const std::string rest = path.substr(prefix.size());
        if (rest == "roll" || rest == "theta") return "rad";
        if (rest == "theta_rate") return "rad/s";
        for (size_t p = 0; p < j.phases.size(); ++p)
          for (size_t c = 0; c < j.phases[p].until.size(); ++c)
            if (rest == "phases[" + std::to_string(p) + "].until[" + std::to_string(c) + "].threshold") {
              switch (j.phases[p].until[c].kind) {
                case sim::JointConditionProblem::Kind::kAngle: return "rad";
                case sim::JointConditionProblem::Kind::kTime: return "s";
                case sim::JointConditionProblem::Kind::kLinkLength: return "m";
                default: return "";
              }
            }
      }
    }
    return "";
  };
}

// Calibrated copies of the interference tables whose values were unknowns.
std::vector<std::string> WriteCalibratedTables(const StudyFile& s,
                                               const CalibrationResult& r,
                                               const std::string& dir) {
  std::vector<std::string> files;
  std::set<std::string> done;
  for (const auto& [key, problem] : s.scenarios) {
    // The estimates that apply to this scenario (unqualified, or qualified with its key).
    std::map<std::string, double> est;
    for (const auto& e : r.unknowns) {
      const size_t colon = e.path.find(':');
      if (colon == std::string::npos) est[e.path] = e.estimate;
      else if (e.path.substr(0, colon) == key) est[e.path.substr(colon + 1)] = e.estimate;
    }
    for (const sim::BodyProblem& b : problem.bodies)
      for (const sim::InterferenceProblem& ip : b.aero.interference) {
        const std::string prefix = "bodies." + b.name + ".aero.interference." + ip.name;
        if (!ip.table || done.count(prefix)) continue;
        sim::TableSet set = *ip.table;
        bool changed = false;
        for (sim::TableSet::Output& o : set.outputs) {
          std::vector<double> v = o.table.values();
          for (size_t k = 0; k < v.size(); ++k) {
            const auto it = est.find(prefix + "." + o.name + ".values[" + std::to_string(k) + "]");
            if (it != est.end()) {
              v[k] = it->second;
              changed = true;
            }
          }
          o.table = sim::GriddedTable::Create(o.table.name(), set.axes, v, set.interpolation, set.out_of_range);
        }
        if (!changed) continue;
        done.insert(prefix);
        set.provenance.emplace_back("calibrated", "values estimated by `sepsim calibrate " +
                                                      fs::path(s.file).filename().string() +
                                                      "` (estimates.csv, covariance.csv beside this file)");
        const std::string f = (fs::path(dir) / (b.name + "." + ip.name + ".calibrated.yaml")).string();
        io::WriteAeroTableFile(set, f);
        files.push_back(f);
      }
  }
  return files;
}

// fit_<data set>.csv: the measured values and the model before (initial unknowns) and after
// (estimate) at every data point, SI units (optimize/STUDY.md), for `sepsim report`.
std::vector<std::string> WriteFitCsvs(const StudyFile& s, const CalibrationStudy& study,
                                      const CalibrationResult& r, const std::string& dir) {
  std::vector<std::string> files;
  for (const DataSetFit& f : r.data_sets) {
    std::map<std::string, std::string> unit;  // channel → SI unit
    std::vector<std::string> placement;
    const std::vector<TraversePoint>* points = nullptr;
    if (f.captive) {
      for (const auto& d : study.captive)
        if (d.name == f.name)
          for (const sim::Channel& c : sim::ModelChannels(sim::BuildModel(d.problem, sim::Parameters<double>()))) {
            // Values stay SI (as fit.json's sigma): the display unit of an angle is deg.
            std::string u = c.si_unit;
            if (c.si_scale != 1.0) {
              const size_t k = u.find("deg");
              u = k == std::string::npos ? "SI" : u.replace(k, 3, "rad");
            }
            unit[c.name] = u;
          }
    } else {
      for (const auto& d : study.traverse)
        if (d.name == f.name) {
          placement = d.placement_names;
          points = &d.points;
        }
    }
    const std::string file = (fs::path(dir) / ("fit_" + f.name + ".csv")).string();
    io::AtomicOutputFile o_file(file);
    std::ostream& o = o_file.stream();
    o << "# data set '" << f.name << "' (" << (f.captive ? "captive trajectory" : "traverse") << ", " << f.file
      << ") of study " << s.file << "\n"
      << "# measured values and the model at the initial unknowns and at the estimate, SI units (angles rad)\n";
    o.precision(12);
    if (f.captive) {
      o << "time {s}";
    } else {
      for (size_t k = 0; k < placement.size(); ++k)
        o << (k ? "," : "") << placement[k] << " {" << (placement[k].find("alpha") != std::string::npos ? "rad" : "-")
          << "}";
    }
    for (const std::string& c : f.channels) {
      const std::string u = unit.count(c) && !unit[c].empty() ? unit[c] : "-";
      for (const char* what : {"measured", "initial", "fitted"}) o << "," << c << " " << what << " {" << u << "}";
    }
    o << "\n";
    for (int i = 0; i < f.measured.rows(); ++i) {
      if (f.captive) {
        o << f.times[i];
      } else {
        for (size_t k = 0; k < placement.size(); ++k) o << (k ? "," : "") << (*points)[i].Get(placement[k]);
      }
      for (int c = 0; c < f.measured.cols(); ++c)
        o << "," << f.measured(i, c) << "," << f.initial(i, c) << "," << f.fitted(i, c);
      o << "\n";
    }
    files.push_back(file);
    o_file.Commit();
  }
  return files;
}

nlohmann::ordered_json FitJson(const CalibrationResult& r) {
  nlohmann::ordered_json j;
  j["converged"] = r.converged;
  j["termination"] = r.termination;
  j["iterations"] = r.iterations;
  j["num_residuals"] = r.num_residuals;
  j["dof"] = r.dof;
  j["chi2_initial"] = r.chi2_initial;
  j["chi2"] = r.chi2;
  j["chi2_per_dof"] = std::isfinite(r.chi2_per_dof) ? nlohmann::ordered_json(r.chi2_per_dof) : nullptr;
  j["covariance_ok"] = r.covariance_ok;
  j["covariance_message"] = r.covariance_message;
  j["unidentifiable"] = r.unidentifiable;
  j["solve_time_s"] = r.solve_time;
  j["total_time_s"] = r.total_time;
  j["simulations"] = r.simulations;
  j["jet_passes"] = r.jet_passes;
  nlohmann::ordered_json ch = nlohmann::ordered_json::array();
  for (const auto& c : r.channels)
    ch.push_back({{"data_set", c.data_set}, {"channel", c.channel}, {"count", c.count}, {"sigma", c.sigma},
                  {"rms_initial", c.rms_initial}, {"rms", c.rms}});
  j["channels"] = ch;
  nlohmann::ordered_json un = nlohmann::ordered_json::array();
  for (const auto& e : r.unknowns)
    un.push_back({{"path", e.path}, {"initial", e.initial}, {"estimate", e.estimate},
                  {"sigma", std::isfinite(e.sigma) ? nlohmann::ordered_json(e.sigma) : nullptr},
                  {"at_bound", e.at_bound}});
  j["unknowns"] = un;
  return j;
}

}  // namespace

CalibrationOutputs WriteCalibrationOutputs(const StudyFile& s, const CalibrationStudy& study,
                                           const CalibrationResult& r, const std::string& out_dir) {
  CalibrationOutputs outputs;
  fs::create_directories(out_dir);
  const std::vector<std::string> comments = {"study " + s.file, r.ceres_report};
  {
    io::AtomicOutputFile f_file(fs::path(out_dir) / "estimates.csv");
    std::ostream& f = f_file.stream();
    WriteEstimatesCsv(r, f, comments);
    f_file.Commit();
  }
  if (r.covariance_ok) {
    io::AtomicOutputFile f_file(fs::path(out_dir) / "covariance.csv");
    std::ostream& f = f_file.stream();
    WriteCovarianceCsv(r, f, comments);
    f_file.Commit();
  }
  {
    io::AtomicOutputFile f_file(fs::path(out_dir) / "fit.json");
    std::ostream& f = f_file.stream();
    nlohmann::ordered_json j = FitJson(r);
    j["study"] = s.file;
    j["name"] = s.name;
    nlohmann::ordered_json files = nlohmann::ordered_json::array();
    for (const auto& d : r.data_sets) files.push_back("fit_" + d.name + ".csv");
    j["fit_files"] = files;
    // Events of each captive data set's run at the estimate (the releases the fit went
    // through), for the report's time axes.
    nlohmann::ordered_json events = nlohmann::ordered_json::object();
    for (const CaptiveTrajectoryData& d : study.captive) {
      sim::Parameters<double> p;
      const std::map<std::string, double> known = KnownParameters(d.problem);
      for (size_t k = 0; k < study.unknowns.size(); ++k) {
        const Unknown& u = study.unknowns[k];
        if ((u.scenario.empty() || u.scenario == d.scenario) && known.count(u.path)) p.Set(u.path, r.estimate[k]);
      }
      const sim::SimulationResult<double> run = sim::Simulate(sim::BuildModel(d.problem, p));
      nlohmann::ordered_json list = nlohmann::ordered_json::array();
      for (const auto& e : run.integration.events) list.push_back({{"name", e.name}, {"time_s", e.time}});
      events[d.name] = list;
    }
    j["events_at_estimate"] = events;
    f << j.dump(2) << "\n";
    f_file.Commit();
  }
  {
    io::AtomicOutputFile f_file(fs::path(out_dir) / "overrides.txt");
    std::ostream& f = f_file.stream();
    f << "# calibrated values as PATH=VALUE (parameter paths; SI, angles with their unit)\n";
    for (const std::string& l : CalibratedOverrides(r, StudyUnitOf(s))) f << l << "\n";
    f_file.Commit();
  }
  if (s.scenarios.size() > 1 && r.covariance_ok) {
    // covariance.KEY.csv: the unknowns that apply to scenario KEY, by their plain paths,
    // readable as that scenario's correlated dispersion (Monte Carlo covariance_file).
    for (const auto& [key, problem] : s.scenarios) {
      const std::map<std::string, double> known = KnownParameters(problem);
      std::vector<int> keep;
      for (size_t j = 0; j < study.unknowns.size(); ++j) {
        const Unknown& u = study.unknowns[j];
        if ((u.scenario.empty() || u.scenario == key) && known.count(u.path)) keep.push_back(static_cast<int>(j));
      }
      if (keep.empty()) continue;
      CalibrationResult sub = r;
      sub.unknowns.clear();
      sub.covariance.resize(keep.size(), keep.size());
      for (size_t a = 0; a < keep.size(); ++a) {
        sub.unknowns.push_back(r.unknowns[keep[a]]);
        sub.unknowns.back().path = study.unknowns[keep[a]].path;
        for (size_t b = 0; b < keep.size(); ++b) sub.covariance(a, b) = r.covariance(keep[a], keep[b]);
      }
      io::AtomicOutputFile f_file(fs::path(out_dir) / ("covariance." + key + ".csv"));
      std::ostream& f = f_file.stream();
      WriteCovarianceCsv(sub, f, {"study " + s.file + ", the unknowns of scenario '" + key + "'", r.ceres_report});
      f_file.Commit();
    }
  }
  if (s.scenarios.size() > 1) {
    // One file per scenario: the lines that apply to it, without the "KEY:" qualifier,
    // ready for `sepsim run SCENARIO --set LINE`.
    for (const auto& [key, file] : s.scenario_files) {
      io::AtomicOutputFile f_file(fs::path(out_dir) / ("overrides." + key + ".txt"));
      std::ostream& f = f_file.stream();
      f << "# calibrated values for scenario '" << key << "' (" << file << ") as PATH=VALUE for\n"
        << "# `sepsim run SCENARIO --set LINE`; interference table values (…values[k]) cannot be set\n"
        << "# one by one: point the scenario's table at BODY.ENTRY.calibrated.yaml beside this file\n";
      const std::map<std::string, double> known = KnownParameters(s.scenarios.at(key));
      for (const std::string& l : CalibratedOverrides(r, StudyUnitOf(s))) {
        const size_t colon = l.find(':'), eq = l.find('=');
        if (colon == std::string::npos || colon > eq) {
          if (known.count(l.substr(0, eq))) f << l << "\n";
        } else if (l.substr(0, colon) == key) {
          f << l.substr(colon + 1) << "\n";
        }
      }
      f_file.Commit();
    }
  }
  outputs.report = FormatReport(r);
  {
    io::AtomicOutputFile f_file(fs::path(out_dir) / "report.txt");
    std::ostream& f = f_file.stream();
    f << outputs.report;
    f_file.Commit();
  }
  outputs.tables = WriteCalibratedTables(s, r, out_dir);
  WriteFitCsvs(s, study, r, out_dir);
  return outputs;
}

}  // namespace sepsim::optimize
