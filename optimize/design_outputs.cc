#include "optimize/design_outputs.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <vector>

#include "io/atomic_write.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "optimize/gradient.h"

namespace sepsim::optimize {

namespace fs = std::filesystem;

namespace {

// DIR/<name>/: history.csv, summary.json and resolved.json of the (nominal-sample) run at x,
// like `sepsim run`, for `sepsim report DIR` (nominal vs optimized). Returns false, with
// the reason in *error, when the run cannot be made.
bool WriteDesignRun(const DesignStudy& study, const sim::Problem& resolved,
                    const Eigen::VectorXd& x, const std::filesystem::path& dir,
                    const std::string& tool_version, std::string* error) {
  try {
    sim::Parameters<double> params;
    for (size_t i = 0; i < study.variables.size(); ++i) {
      params.Set(study.variables[i].path, x[i]);
      for (const std::string& a : study.variables[i].also) params.Set(a, x[i]);
    }
    const sim::Model<double> model = sim::BuildModel(study.problem, params);
    const sim::SimulationResult<double> result = sim::Simulate(model);
    io::BeginRunOutputs(dir, &resolved);
    io::FinishRunOutputs(dir, model, result, tool_version);
    return true;
  } catch (const std::exception& e) {
    *error = dir.string() + ": " + e.what();
    return false;
  }
}

}  // namespace

DesignOutputs WriteDesignOutputs(const DesignStudy& study, const DesignResult& result,
                                 const std::string& study_file, const std::string& out_dir,
                                 const std::string& tool_version) {
  DesignOutputs outputs;
  const fs::path out(out_dir);
  {
    io::AtomicOutputFile f(out / "history.csv");
    WriteDesignHistoryCsv(result, f.stream());
    f.Commit();
  }
  io::WriteFileAtomic(out / "result.json", DesignResultJson(result) + "\n");
  {
    io::AtomicOutputFile f(out / "optimum_overrides.txt");
    f.stream() << "# " << (result.feasible ? "optimum" : "least-infeasible design") << " of " << study_file
               << " (parameter paths; pass each line to sepsim run --set)\n";
    for (const std::string& o : result.overrides) f.stream() << o << "\n";
    f.Commit();
  }
  // The optimized scenario, when every variable is a scenario key that --set can reach.
  bool& scenario_written = outputs.scenario_written;
  try {
    std::vector<std::string> all = study.scenario_overrides;
    all.insert(all.end(), result.overrides.begin(), result.overrides.end());
    sim::Problem optimized = study.problem;
    // Re-load through the scenario file so that the overrides are checked as keys.
    if (!study.problem.source_file.empty()) {
      optimized = io::LoadScenario(study.problem.source_file, all);
      const std::map<std::string, double> known = KnownParameters(optimized);
      bool same = true;
      for (size_t i = 0; i < result.paths.size(); ++i) {
        const auto it = known.find(result.paths[i]);
        same = same && it != known.end() &&
               std::abs(it->second - result.x_optimum[i]) <= 1e-9 * std::max(1.0, std::abs(result.x_optimum[i]));
      }
      if (same) {
        io::WriteFileAtomic(out / "optimized_scenario.json", io::ResolvedScenarioJson(optimized) + "\n");
        scenario_written = true;
      }
    }
  } catch (const std::exception&) {
  }
  // The runs of the initial and the optimized design, for the report. Shapes and every
  // other input are the scenario's; only the variables differ (resolved.json of the
  // optimum is the optimized scenario when it could be re-loaded, else the study's).
  sim::Problem optimized_problem = study.problem;
  if (scenario_written) {
    try {
      std::vector<std::string> all = study.scenario_overrides;
      all.insert(all.end(), result.overrides.begin(), result.overrides.end());
      optimized_problem = io::LoadScenario(study.problem.source_file, all);
    } catch (const std::exception&) {
    }
  }
  outputs.runs = WriteDesignRun(study, study.problem, result.x_initial, out / "nominal", tool_version,
                                &outputs.run_error) &&
                 WriteDesignRun(study, optimized_problem, result.x_optimum, out / "optimum", tool_version,
                                &outputs.run_error);
  return outputs;
}

}  // namespace sepsim::optimize
