// The sepsim commands, one function each (the CLI's main only parses arguments).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace sepsim::cli {

struct RunOptions {
  std::string scenario;
  std::string out_dir = "out/run";
  std::vector<std::string> overrides;
  std::string units;  ///< "", "si" or "us"
  /// Replay sample `sample` of the study file `scenario` (cli/montecarlo_command.h).
  std::optional<uint64_t> sample;
  std::optional<uint64_t> seed;  ///< with `sample`: replaces the study's seed
};
/// Exit status: 0 run completed (reached the end or a stop event), 1 run failed
/// (outputs so far are written), 2 invalid input (nothing ran).
int RunCommand(const RunOptions& options);

struct ParamsOptions {
  std::string scenario;
  std::vector<std::string> overrides;
};
int ParamsCommand(const ParamsOptions& options);

}  // namespace sepsim::cli
