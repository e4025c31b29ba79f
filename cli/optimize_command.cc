#include "cli/optimize_command.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "io/run_output.h"
#include "io/scenario.h"
#include "optimize/design.h"
#include "optimize/design_outputs.h"
#include "optimize/design_study.h"
#include "optimize/gradient.h"
#include "sim/core/cancel.h"

namespace sepsim::cli {

const char* OptimizeHelpFooter() {
  return "Study file (YAML), e.g. problems/examples/design_hinge.yaml:\n"
         "  scenario: simple_hinge.yaml            # relative to the study file\n"
         "  set: ['bodies.aux.mass=40000 kg']     # optional scenario overrides\n"
         "  variables:                             # any numeric input by dotted path (sepsim params)\n"
         "    joints.aux_hinge.phases[0].until[0].threshold: {lower: 10 deg, upper: 30 deg, initial: 20 deg}\n"
         "    # one value for several paths: {lower: .., upper: .., also: ['joints.J2.l1']}\n"
         "  objective:                             # maximize|minimize: CHANNEL\n"
         "    maximize: core.aux.dz\n"
         "    measure: value_at                    # max min final value_at time_to\n"
         "    time: 3 s\n"
         "  constraints:                           # upper: figure <= bound, lower: figure >= bound\n"
         "    - {name: alpha, channel: aux.alpha, measure: max, upper: 60 deg, rho: 200}\n"
         "    # max/min over several channels: also: [aux2.alpha, aux3.alpha]\n"
         "    # window: from: 1 s, to: 5 s, until_event: EVENT (ends at the event's first occurrence)\n"
         "    - {name: dv, channel: core.delta_v_loss, measure: final, upper: 32 ft/s}  # performance: {core: core}\n"
         "  algorithm: slsqp                       # slsqp mma cobyla nelder_mead direct_l isres multistart\n"
         "  options: {max_evaluations: 100, starts: 4, seed: 1, local: slsqp, gradient: jet}  # or central\n"
         "  robust: {samples: 20, seed: 1, dispersions: {bodies.aux.mass: {normal: {mean_delta: 0 kg, sigma: 300 kg}}}}\n"
         "max/min are smoothed by Kreisselmeier-Steinhauser: max <= KS <= max + ln(N)/rho for N samples\n"
         "(rho in 1/SI unit of the channel; default: the bound is 1 % of the channel's range at the start).\n"
         "Nelder-Mead and DIRECT-L take constraints only as a quadratic penalty.\n"
         "Writes DIR/history.csv (every evaluation), DIR/result.json (optimum, constraints, KS bounds),\n"
         "DIR/optimum_overrides.txt (--set lines), DIR/nominal/ and DIR/optimum/ (runs of both\n"
         "designs; sepsim report DIR) and, when the paths are scenario keys, DIR/optimized_scenario.json.\n"
         "Example:\n"
         "  sepsim optimize problems/examples/design_hinge.yaml --out out/design_hinge\n";
}


int OptimizeCommand(const OptimizeOptions& opt) {
  optimize::DesignStudy study;
  try {
    study = optimize::LoadDesignStudy(opt.study, opt.overrides);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  if (!opt.algorithm.empty() && !optimize::ParseAlgorithm(opt.algorithm, &study.options.algorithm)) {
    std::cerr << "--algorithm: unknown algorithm '" << opt.algorithm << "'\n";
    return 2;
  }
  if (opt.max_evaluations > 0) study.options.max_evaluations = opt.max_evaluations;
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) {
    std::cerr << opt.out_dir << ": cannot create the output folder: " << ec.message() << "\n";
    return 2;
  }
  optimize::DesignResult result;
  try {
    result = optimize::OptimizeDesign(study);
  } catch (const std::exception& e) {
    if (sim::CancelRequested()) {
      std::cerr << "sepsim optimize: interrupted; no results written\n";
      return 130;
    }
    std::cerr << e.what() << "\n";
    return 2;
  }
  if (sim::CancelRequested()) {
    std::cerr << "sepsim optimize: interrupted; no results written\n";
    return 130;
  }
  const fs::path out(opt.out_dir);
  const optimize::DesignOutputs outputs =
      optimize::WriteDesignOutputs(study, result, opt.study, opt.out_dir, SEPSIM_VERSION);
  const bool scenario_written = outputs.scenario_written, runs = outputs.runs;
  if (!runs) std::cerr << outputs.run_error << "\n";
  optimize::WriteDesignReport(result, std::cout);
  std::cout << "\nresults: " << (fs::absolute(out) / "history.csv").string() << "\n"
            << "         " << (fs::absolute(out) / "result.json").string() << "\n"
            << "         " << (fs::absolute(out) / "optimum_overrides.txt").string() << "\n";
  if (scenario_written)
    std::cout << "         " << (fs::absolute(out) / "optimized_scenario.json").string() << "\n";
  if (runs)
    std::cout << "         " << (fs::absolute(out) / "nominal").string() << "/, "
              << (fs::absolute(out) / "optimum").string() << "/ (runs of both designs; sepsim report "
              << out.string() << ")\n";
  else
    std::cout << "(no optimized_scenario.json: some variable paths are not scenario keys that --set can "
                 "reach; optimum_overrides.txt lists the values by parameter path)\n";
  if (!result.feasible || result.stopped_by_failure) {
    std::cerr << result.message << "\n";
    return 1;
  }
  return 0;
}

}  // namespace sepsim::cli
