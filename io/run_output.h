// Outputs of `sepsim run`: the time-history CSV (units in the header), the JSON summary.
#pragma once

#include <filesystem>
#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/dynamics/simulate.h"

namespace sepsim::io {

/// Write the trajectory as CSV: header `time {s},ball.altitude {ft},…`, one row per sample,
/// values in the display units of `units` (angles in degrees).
void WriteTimeHistoryCsv(const sim::Trajectory<double>& trajectory, sim::OutputProblem::Units units,
                         std::ostream& out);

/// The run summary: status, message, final values of every channel (SI), events,
/// integrator statistics, wall time.
nlohmann::json RunSummary(const sim::Model<double>& model, const sim::SimulationResult<double>& result,
                          const std::string& tool_version);

/// Separation figures (release times, minimum clearances, peak loads, α/β,
/// pilot acceleration, recontact), merged into RunSummary (README "What a run reports").
nlohmann::json SeparationSummary(const sim::Model<double>& model,
                                 const sim::SimulationResult<double>& result);

/// Starts the outputs of a run in `dir` (created when missing): removes the summary.json of
/// an earlier run there (summary.json is written last and says that the run finished, so a
/// run killed part way never leaves one beside its own files) and, when `resolved` is given,
/// writes resolved.json. Every file goes through a temporary file and a rename
/// (io/atomic_write.h). @throws std::runtime_error naming the file or folder
void BeginRunOutputs(const std::filesystem::path& dir, const sim::Problem* resolved);

/// Ends the outputs of a run in `dir`: history.csv, then summary.json, each through a
/// temporary file and a rename. Returns the summary. @throws std::runtime_error naming the file
nlohmann::json FinishRunOutputs(const std::filesystem::path& dir, const sim::Model<double>& model,
                                const sim::SimulationResult<double>& result,
                                const std::string& tool_version);

}  // namespace sepsim::io
