// `sepsim montecarlo`: a Monte Carlo dispersion study (optimize/montecarlo_study.h), and the replay of
// one of its samples by `sepsim run STUDY.yaml --sample I`.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "sim/problem/parameters.h"
#include "sim/problem/problem.h"

namespace sepsim::cli {

struct MonteCarloOptions {
  std::string study;
  std::string out_dir;
  std::optional<uint64_t> samples;
  std::optional<uint64_t> seed;
  int threads = -1;  ///< -1: all cores, or 1 per rank when there are several ranks
  bool resume = false;
  std::vector<std::string> overrides;
};

/// Registers the subcommand (options and --help text) on `app`.
CLI::App* AddMonteCarloCommand(CLI::App* app, MonteCarloOptions* options);

/// Exit status: 0 study complete (failed samples are outcomes, not errors), 2 invalid input
/// or an I/O error.
int MonteCarloCommand(const MonteCarloOptions& options);

/// For `sepsim run STUDY --sample I`: the study's scenario and sample I's parameters, and a
/// description of the sample (index, seed, fingerprint, inputs) for DIR/sample.json.
/// Prints the errors and returns false if the study is invalid or the sample cannot be
/// drawn.
bool LoadSample(const std::string& study_file, uint64_t index, std::optional<uint64_t> seed,
                const std::vector<std::string>& overrides, sim::Problem* problem,
                sim::Parameters<double>* parameters, nlohmann::json* description);

/// For `sepsim report` of a Monte Carlo folder: re-simulates samples 0 … min(trails,
/// samples) − 1 and `selected` of the study file (DIR/study.yaml, the study as run; loaded
/// once) and writes each into out_root/sample_<i>/ as `sepsim run STUDY --sample I` would
/// (history.csv, summary.json, resolved.json, sample.json): the same run as in the study,
/// its inputs depending only on (seed, index). A sample that cannot be drawn, built or
/// written is skipped with a message; one whose run fails keeps its outputs up to the failure.
/// @return the indices written, or nullopt (printed) if the study cannot be loaded or
/// `selected` is not one of its samples.
std::optional<std::vector<uint64_t>> WriteSampleRuns(const std::string& study_file,
                                                     std::optional<uint64_t> selected, uint64_t trails,
                                                     const std::filesystem::path& out_root);

}  // namespace sepsim::cli
