// `sepsim sweep`: a grid of runs over scenario parameters (optimize/sweep.h).
#pragma once

#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace sepsim::cli {

struct SweepOptions {
  std::string scenario;
  std::vector<std::string> vary;  ///< PATH=START:STOP:STEP, one per axis
  std::string out_dir;
  int threads = 0;  ///< 0 = all cores
  std::vector<std::string> overrides;
};

/// Registers the subcommand (options and --help text) on `app`.
CLI::App* AddSweepCommand(CLI::App* app, SweepOptions* options);

/// Exit status: 0 every run done (failed runs are in the table), 2 invalid input.
int SweepCommand(const SweepOptions& options);

}  // namespace sepsim::cli
