#include "optimize/calibration_study.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/atomic_write.h"
#include "io/calibration_study_reader.h"
#include "io/measurement_table.h"
#include "io/scenario.h"
#include "io/text.h"
#include "io/units.h"
#include "optimize/gradient.h"
#include "optimize/interference_traverse.h"
#include "optimize/random.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/simulate.h"

namespace sepsim::optimize {

namespace fs = std::filesystem;

namespace {

SolverSettings SettingsOf(const io::CalibrationSolverSpec& spec) {
  SolverSettings s;
  using Strategy = io::CalibrationSolverSpec::Strategy;
  if (spec.strategy)
    s.strategy = *spec.strategy == Strategy::kDogleg ? SolverSettings::Strategy::kDogleg
                                                     : SolverSettings::Strategy::kLevenbergMarquardt;
  s.max_iterations = spec.max_iterations.value_or(s.max_iterations);
  s.function_tolerance = spec.function_tolerance.value_or(s.function_tolerance);
  s.gradient_tolerance = spec.gradient_tolerance.value_or(s.gradient_tolerance);
  s.parameter_tolerance = spec.parameter_tolerance.value_or(s.parameter_tolerance);
  s.rank_tolerance = spec.rank_tolerance.value_or(s.rank_tolerance);
  if (spec.central_differences)
    s.derivatives = *spec.central_differences ? DerivativeMethod::kCentralDifference : DerivativeMethod::kJet;
  s.log_progress = spec.log_progress.value_or(s.log_progress);
  return s;
}

}  // namespace

StudyFile ReadStudyFile(const std::string& path) {
  io::ReadContext context(path);
  StudyFile s = io::ReadCalibrationStudy(&context, path);
  for (const io::DataSetSpec& d : s.data) {
    if (d.captive || d.body.empty() || d.entry.empty() || !s.scenarios.count(d.scenario)) continue;
    try {
      MakeInterferenceTraverseModel(s.scenarios.at(d.scenario), d.body, d.entry);
    } catch (const std::exception& e) {
      io::ErrorAt(&context, d.entry_at, e.what());
    }
  }
  context.ThrowIfErrors();
  return s;
}

namespace {

// The errors about a data set's file that belong to the study lines naming it: the file does
// not open, a channel or placement column is not in its header. Each reads
// "study.yaml:line:column: message".
void CheckDataFile(const DataSetSpec& d) {
  io::MeasurementTable t;
  try {
    t = io::ReadMeasurementTable(d.file);
  } catch (const std::exception& e) {
    throw StudyError(d.file_origin + ": " + e.what());
  }
  std::string errors;
  const auto check = [&](const std::string& name, const std::string& origin,
                         const std::string& what) {
    if (t.Column(name) >= 0) return;
    errors += (errors.empty() ? "" : "\n") + origin + ": " + io::MissingColumnMessage(t, name, what);
  };
  for (size_t k = 0; k < d.placement.size() && k < d.placement_origins.size(); ++k)
    check(d.placement[k], d.placement_origins[k], "a placement coordinate");
  for (size_t k = 0; k < d.channels.size() && k < d.channel_origins.size(); ++k)
    check(d.channels[k].name, d.channel_origins[k],
          d.captive ? "a channel of the data set" : "a measured increment");
  if (!errors.empty()) throw StudyError(errors);
}

}  // namespace

CalibrationStudy LoadStudy(const StudyFile& s) {
  CalibrationStudy study;
  study.name = s.name;
  study.unknowns = s.unknowns;
  study.solver = SettingsOf(s.solver);
  for (const DataSetSpec& d : s.data) {
    CheckDataFile(d);
    const sim::Problem& problem = s.scenarios.at(d.scenario);
    if (d.captive) {
      study.captive.push_back(LoadCaptiveTrajectory(d.name, d.file, problem, d.channels, d.loss));
      study.captive.back().scenario = d.scenario;
    } else {
      study.traverse.push_back(LoadTraverse(d.name, d.file, d.placement, d.channels,
                                            MakeInterferenceTraverseModel(problem, d.body, d.entry), d.loss));
      study.traverse.back().scenario = d.scenario;
    }
  }
  return study;
}

namespace {

bool IsAngleName(const std::string& n) { return n == "alpha" || n == "dalpha"; }

}  // namespace

std::vector<std::string> Synthesize(const StudyFile& s, const std::string& out_dir) {
  if (!s.synth.present) throw StudyError(s.file + ": the study has no 'synth' section");
  std::vector<std::string> written;
  for (const DataSetSpec& d : s.data) {
    const bool has = d.captive ? s.synth.captive.count(d.name) > 0 : s.synth.traverse.count(d.name) > 0;
    if (!has) continue;
    const sim::Problem& problem = s.scenarios.at(d.scenario);
    // The truth of this scenario: unqualified paths it reads, and "KEY:path" of its key.
    const std::map<std::string, double> known = KnownParameters(problem);
    sim::Parameters<double> truth;
    std::map<std::string, double> truth_here;
    for (const auto& [p, v] : s.synth.truth) {
      const size_t colon = p.find(':');
      if (colon == std::string::npos) {
        if (known.count(p)) truth_here[p] = v;
      } else if (p.substr(0, colon) == d.scenario) {
        truth_here[p.substr(colon + 1)] = v;
      }
    }
    for (const auto& [p, v] : truth_here) truth.Set(p, v);
    const std::string file = out_dir.empty() ? d.file : (fs::path(out_dir) / fs::path(d.file).filename()).string();
    if (!out_dir.empty()) fs::create_directories(out_dir);
    io::AtomicOutputFile out_file(file);
    std::ostream& out = out_file.stream();
    out << "# SYNTHETIC data set '" << d.name << "' made by `sepsim synth " << fs::path(s.file).filename().string()
        << "` (optimize/calibration_study.h Synthesize)\n";
    out << "# scenario '" << d.scenario << "': " << fs::path(s.scenario_files.at(d.scenario)).filename().string() << "\n";
    out << "# truth (SI):";
    if (truth_here.empty()) out << " the scenario's values";
    out << "\n";
    for (const auto& [p, v] : truth_here) out << "#   " << p << " = " << io::Num(v, 10) << "\n";
    out << "# noise: independent N(0, sigma^2) per value, seed " << s.synth.seed
        << ", Philox stream 'synth/" << d.name << "/<channel>', sample = row; sigma (SI):";
    for (const ChannelSigma& c : d.channels) out << " " << c.name << " " << io::Num(c.sigma, 10);
    out << "\n";
    if (d.captive) {
      const SynthCaptive& sc = s.synth.captive.at(d.name);
      sim::Problem p = problem;
      p.output.interval = sc.step;
      const sim::Model<double> model = sim::BuildModel(p, truth);
      if (!truth.Unused().empty()) throw StudyError(s.file + ": truth path '" + truth.Unused()[0] + "' is not read by scenario '" + d.scenario + "'");
      const sim::SimulationResult<double> res = sim::Simulate(model);
      if (!res.ok()) throw StudyError(s.file + ": the truth simulation of '" + d.name + "' failed: " + res.integration.message);
      const auto& ch = res.trajectory.channels;
      std::vector<int> cols;
      out << "time {s}";
      for (const ChannelSigma& c : d.channels) {
        int col = -1;
        for (size_t k = 0; k < ch.size(); ++k)
          if (ch[k].name == c.name) col = static_cast<int>(k);
        if (col < 0) throw StudyError(d.origin + ": data set '" + d.name + "': no channel '" + c.name + "' in scenario '" + d.scenario + "'");
        cols.push_back(col);
        out << "," << c.name << " {" << ch[col].si_unit << "}";
      }
      out << "\n";
      int row = 0;
      const auto& samples = res.trajectory.samples;
      size_t k = 0;
      for (int i = 0;; ++i) {
        const double t = sc.start + i * sc.step;
        if (t > sc.stop + 1e-9 * sc.step) break;
        while (k < samples.size() && samples[k][0] < t - 1e-9) ++k;
        if (k == samples.size() || std::abs(samples[k][0] - t) > 1e-9)
          throw StudyError(s.file + ": synth time " + io::Num(t, 10) + " s of '" + d.name + "' is not a sample time of the run (start " +
                           io::Num(p.start_time, 10) + " s, step " + io::Num(sc.step, 10) + " s, stop " + io::Num(p.stop_time, 10) + " s)");
        out << io::Num(t, 10);
        for (size_t c = 0; c < cols.size(); ++c) {
          Stream rng(s.synth.seed, StreamId("synth/" + d.name + "/" + d.channels[c].name), row);
          const double v = samples[k][cols[c]] + rng.Normal(0.0, d.channels[c].sigma);
          out << "," << io::Num(v * ch[cols[c]].si_scale, 10);
        }
        out << "\n";
        ++row;
      }
    } else {
      const SynthTraverse& st = s.synth.traverse.at(d.name);
      const auto model = MakeInterferenceTraverseModel(problem, d.body, d.entry);
      for (size_t k = 0; k < d.placement.size(); ++k)
        out << (k ? "," : "") << d.placement[k] << " {" << (IsAngleName(d.placement[k]) ? "deg" : "-") << "}";
      for (const ChannelSigma& c : d.channels) out << "," << c.name << " {-}";
      out << "\n";
      for (size_t row = 0; row < st.points.size(); ++row) {
        TraversePoint pt;
        pt.placement = st.points[row];
        pt.line = static_cast<int>(row) + 1;
        for (size_t k = 0; k < d.placement.size(); ++k) {
          const double v = pt.Get(d.placement[k]);
          out << (k ? "," : "") << io::Num(IsAngleName(d.placement[k]) ? v * 180.0 / M_PI : v, 10);
        }
        for (const ChannelSigma& c : d.channels) {
          Stream rng(s.synth.seed, StreamId("synth/" + d.name + "/" + c.name), row);
          out << "," << io::Num(model->Increment(c.name, pt, truth) + rng.Normal(0.0, c.sigma), 10);
        }
        out << "\n";
      }
    }
    out_file.Commit();
    written.push_back(file);
  }
  return written;
}

}  // namespace sepsim::optimize
