// `sepsim report OUTDIR`: an HTML report with PNG figures of a run, sweep or Monte Carlo
// folder, made by reports/make_report.py with Debian's matplotlib (/usr/bin/python3).
#pragma once

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

namespace sepsim::cli {

struct ReportOptions {
  std::string out_dir;     ///< folder written by sepsim run / sweep / montecarlo
  std::string report_dir;  ///< where report.html goes (default OUTDIR/report)
  int run = -1;            ///< a sweep's run replayed in 3-D (-1: the first that completed)
  int64_t sample = -1;     ///< a Monte Carlo sample replayed in 3-D (-1: the first that completed)
  int64_t trails = 50;     ///< Monte Carlo: samples 0 … trails−1 re-simulated for the trails
};

/// What kind of output folder `dir` is: "run" (history.csv), "sweep" (sweep.csv),
/// "montecarlo" (samples.csv + statistics.json), or "" if none.
std::string DetectOutputKind(const std::string& dir);

/// The report script: $SEPSIM_REPORT_SCRIPT, else SEPSIM_SOURCE_DIR/reports/make_report.py.
std::string ReportScriptPath();

/// Registers the subcommand (options and --help text) on `app`.
CLI::App* AddReportCommand(CLI::App* app, ReportOptions* options);

/// Exit status: 0 report written; 1 the report could not be made (no /usr/bin/python3,
/// no matplotlib, no script, unreadable outputs); 2 invalid input (not a sepsim folder).
int ReportCommand(const ReportOptions& options);

}  // namespace sepsim::cli
