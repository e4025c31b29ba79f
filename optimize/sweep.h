// Parameter sweeps: the first paper's "multiple-run capability". A grid of values of
// scenario parameters (by dotted path, sim/problem/parameters.h), one run per grid point,
// each run's outputs kept, one summary table.
//
//   --vary PATH=START:STOP:STEP   e.g. separation.release_angle=10 deg:30 deg:5 deg
//
// (grammar: io/sweep_axis.h). The grid is the Cartesian product of the axes, the first
// --vary varying slowest: run k has axis values (k / (n_2 ⋯ n_m) mod n_1, …).
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/sweep_axis.h"
#include "optimize/batch.h"
#include "optimize/dispersion.h"
#include "sim/problem/problem.h"

namespace sepsim::optimize {

using io::ParseSweepAxis;
using io::SweepAxis;

/// The grid: one row per run, one value per axis (in the axis unit), first axis slowest.
std::vector<std::vector<double>> SweepGrid(const std::vector<SweepAxis>& axes);

struct SweepOptions {
  std::string out_dir;
  int threads = 1;  ///< 0 = all cores
  std::function<void(const BatchProgress&)> progress;
  std::string tool_version;  ///< written in each summary.json
};

struct SweepResult {
  BatchSummary batch;
  size_t runs = 0;
  size_t failed = 0;
  std::vector<std::string> figures;  ///< the figure columns of the table
};

/// Runs the grid into out_dir:
///   run_<k>/history.csv, run_<k>/summary.json, run_<k>/parameters.json   each run
///   resolved.json   the base scenario (the varied values are in each parameters.json)
///   sweep.csv       "run,status,<axis columns>,<figures>,reason", a row per run in run
///                   order; the figures are the union of every run's summary figures
///                   (optimize/montecarlo_study.h SummaryFigures) in order of first appearance
/// A run that fails (invalid model, integration failure) has status "failed", NaN figures
/// and the reason; its outputs up to the failure are kept. Never stops the sweep.
/// @throws std::runtime_error on I/O errors.
SweepResult RunSweep(const sim::Problem& problem, const std::vector<SweepAxis>& axes,
                     const SweepOptions& options);

}  // namespace sepsim::optimize
