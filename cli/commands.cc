#include "cli/commands.h"

#include <filesystem>
#include <fstream>
#include <iostream>

#include <glog/logging.h>

#include "cli/montecarlo_command.h"
#include "io/atomic_write.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "optimize/montecarlo_study.h"
#include "sim/dynamics/simulate.h"
#include "sim/core/cancel.h"

namespace sepsim::cli {

namespace {

// Load and validate; prints every error and returns false when the scenario is invalid.
bool Load(const std::string& path, const std::vector<std::string>& overrides, sim::Problem* problem) {
  try {
    *problem = io::LoadScenario(path, overrides);
    return true;
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return false;
  }
}

}  // namespace

int RunCommand(const RunOptions& opt) {
  sim::Problem problem;
  sim::Parameters<double> parameters;  // the nominal values, or a study sample's inputs
  nlohmann::json sample;
  if (opt.sample) {
    if (!LoadSample(opt.scenario, *opt.sample, opt.seed, opt.overrides, &problem, &parameters,
                    &sample))
      return 2;
  } else if (!Load(opt.scenario, opt.overrides, &problem)) {
    return 2;
  }
  if (opt.units == "si") problem.output.units = sim::OutputProblem::Units::kSi;
  if (opt.units == "us") problem.output.units = sim::OutputProblem::Units::kUs;
  sim::Model<double> model;
  try {
    model = sim::BuildModel(problem, parameters);
    if (opt.sample) optimize::CheckDispersedModel(model);
  } catch (const std::exception& e) {
    std::cerr << opt.scenario << ": " << e.what() << "\n";
    return 2;
  }
  namespace fs = std::filesystem;
  try {
    io::BeginRunOutputs(opt.out_dir, &problem);
    if (opt.sample) io::WriteFileAtomic(fs::path(opt.out_dir) / "sample.json", sample.dump(2) + "\n");
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  LOG(INFO) << "running " << opt.scenario;
  const sim::SimulationResult<double> result = sim::Simulate(model);
  if (sim::CancelRequested()) {
    std::cerr << "sepsim run: interrupted (" << result.integration.message
              << "); history.csv and summary.json not written\n";
    return 130;
  }
  try {
    io::FinishRunOutputs(opt.out_dir, model, result, SEPSIM_VERSION);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  const fs::path out = fs::absolute(opt.out_dir);
  if (!result.ok()) {
    std::cerr << "run failed: " << result.integration.message << "\n"
              << "outputs up to the failure are in " << out.string() << "\n";
    return 1;
  }
  std::cout << problem.name << ": " << (result.integration.events.empty() ? "reached " : "stopped at ")
            << "t = " << result.integration.t_final << " s in " << result.integration.stats.steps
            << " steps (" << result.wall_time * 1e3 << " ms)\n"
            << "results: " << (out / "history.csv").string() << "\n"
            << "         " << (out / "summary.json").string() << "\n"
            << "         " << (out / "resolved.json").string() << "\n";
  return 0;
}

int ParamsCommand(const ParamsOptions& opt) {
  sim::Problem problem;
  if (!Load(opt.scenario, opt.overrides, &problem)) return 2;
  sim::Parameters<double> params;
  try {
    sim::BuildModel(problem, params);
  } catch (const std::exception& e) {
    std::cerr << opt.scenario << ": " << e.what() << "\n";
    return 2;
  }
  for (const auto& [path, value] : params.Known()) std::cout << path << " = " << value << "\n";
  return 0;
}

}  // namespace sepsim::cli
