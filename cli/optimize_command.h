// `sepsim optimize STUDY.yaml --out DIR`: design optimization (optimize/design.h).
#pragma once

#include <string>
#include <vector>

namespace sepsim::cli {

struct OptimizeOptions {
  std::string study;
  std::string out_dir = "out/optimize";
  std::vector<std::string> overrides;  ///< --set on the scenario
  std::string algorithm;               ///< overrides the study's, "" keeps it
  int max_evaluations = 0;             ///< overrides the study's when > 0
};

/// Exit status: 0 feasible optimum, 1 no feasible design (least-infeasible written) or a
/// failed simulation, 2 invalid input (nothing ran).
int OptimizeCommand(const OptimizeOptions& options);

/// The text of `sepsim optimize --help`'s footer: the study schema by example.
const char* OptimizeHelpFooter();

}  // namespace sepsim::cli
