#include <algorithm>
#include "cli/sweep_command.h"

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "io/scenario.h"
#include "optimize/batch.h"
#include "optimize/gradient.h"
#include "optimize/montecarlo_study.h"
#include "optimize/sweep.h"

namespace sepsim::cli {

namespace fs = std::filesystem;

CLI::App* AddSweepCommand(CLI::App* app, SweepOptions* opt) {
  CLI::App* cmd = app->add_subcommand(
      "sweep",
      "Parameter sweep: runs the scenario on a grid of values of inputs by dotted path;\n"
      "writes DIR/sweep.csv (a row per run) and each run's outputs in DIR/run_<k>/");
  cmd->add_option("scenario", opt->scenario, "Scenario file (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--vary", opt->vary,
                  "PATH=START:STOP:STEP, values START, START+STEP, ... up to STOP (units on any of\n"
                  "the three; bare numbers take the unit given, SI without one); repeatable:\n"
                  "the grid is the product, the first --vary varying slowest; PATH1,PATH2=...\n"
                  "links paths: all take the axis value (e.g. the release angle of both links)")
      ->required();
  cmd->add_option("-o,--out", opt->out_dir, "Output folder (created)")->required();
  cmd->add_option("-j,--threads", opt->threads, "Worker threads (0 = all cores)")->capture_default_str();
  cmd->add_option("-s,--set", opt->overrides, "Override an input: PATH=VALUE; repeatable");
  cmd->footer(
      "Paths are those listed by 'sepsim params SCENARIO'.\n"
      "Outputs in DIR: sweep.csv (run, status, the varied values, every summary figure,\n"
      "reason), resolved.json, and run_<k>/history.csv, summary.json, parameters.json.\n"
      "Examples:\n"
      "  sepsim sweep problems/nesc/atmos_10_northward_cannonball.yaml \\\n"
      "      --vary 'bodies.ball.mass=0.5:1.5:0.25 slug' --out out/sweep_mass\n"
      "  sepsim sweep problems/examples/simple_hinge.yaml \\\n"
      "      --vary 'joints.aux_hinge.release_angle=10 deg:30 deg:5 deg' \\\n"
      "      --vary 'bodies.aux.mass=40000 kg:46000 kg:3000 kg' --out out/sweep --threads 2\n"
      "  sepsim sweep problems/shuttle_three_element.yaml --out out/sweep_release \\\n"
      "      --vary 'joints.upper_link.phases[0].until[0].threshold,joints.lower_link.phases[0].until[0].threshold=10 deg:30 deg:5 deg'");
  return cmd;
}

int SweepCommand(const SweepOptions& opt) {
  sim::Problem problem;
  try {
    problem = io::LoadScenario(opt.scenario, opt.overrides);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  std::vector<optimize::SweepAxis> axes;
  try {
    const optimize::PathLookup lookup = optimize::ScenarioPathLookup(opt.scenario, opt.overrides, problem);
    bool ok = true;
    for (const std::string& text : opt.vary) {
      std::string error;
      std::optional<optimize::SweepAxis> axis = optimize::ParseSweepAxis(text, lookup, &error);
      if (!axis) {
        const std::string path = text.substr(0, text.find('='));
        if (!lookup(path)) {
          const std::string guess = optimize::SuggestParameterPath(optimize::KnownParameters(problem), path);
          if (!guess.empty()) error += " (did you mean '" + guess + "'?)";
        }
        std::cerr << error << "\n";
        ok = false;
        continue;
      }
      for (const optimize::SweepAxis& a : axes)
        for (const std::string& p : a.paths)
          if (std::find(axis->paths.begin(), axis->paths.end(), p) != axis->paths.end()) {
            std::cerr << "--vary " << text << ": " << p << " is varied twice\n";
            ok = false;
          }
      axes.push_back(*axis);
    }
    if (!ok) return 2;
  } catch (const std::exception& e) {
    std::cerr << opt.scenario << ": " << e.what() << "\n";
    return 2;
  }
  optimize::SweepOptions so;
  so.out_dir = opt.out_dir;
  so.threads = opt.threads;
  so.tool_version = SEPSIM_VERSION;
  optimize::ProgressLine line(stderr);
  so.progress = [&line](const optimize::BatchProgress& p) { line(p); };
  optimize::SweepResult r;
  try {
    r = optimize::RunSweep(problem, axes, so);
  } catch (const std::exception& e) {
    line.Finish();
    std::cerr << e.what() << "\n";
    return 2;
  }
  line.Finish();
  const fs::path out = fs::absolute(opt.out_dir);
  std::printf("%s: %zu runs in %.2f s, %zu failed\ntable: %s\nruns:  %s\n", problem.name.c_str(),
              r.runs, r.batch.elapsed_s, r.failed, (out / "sweep.csv").string().c_str(),
              (out / "run_<k>").string().c_str());
  return 0;
}

}  // namespace sepsim::cli
