// The output folder of a design study (`sepsim optimize`, `sepsim.optimize` in Python):
// history.csv, result.json, optimum_overrides.txt, optimized_scenario.json (when every
// variable is a scenario key), and nominal/, optimum/ (runs of both designs, like
// `sepsim run`).
#pragma once

#include <string>

#include "optimize/design.h"
#include "optimize/design_study.h"

namespace sepsim::optimize {

struct DesignOutputs {
  bool scenario_written = false;  ///< optimized_scenario.json was written
  bool runs = false;              ///< nominal/ and optimum/ were written
  std::string run_error;          ///< why they were not ("" when they were)
};

/// Writes the outputs of `result` into `out_dir` (which must exist). `study_file` is named
/// in optimum_overrides.txt; `tool_version` in the runs' summary.json.
DesignOutputs WriteDesignOutputs(const DesignStudy& study, const DesignResult& result,
                                 const std::string& study_file, const std::string& out_dir,
                                 const std::string& tool_version);

}  // namespace sepsim::optimize
