// Monte Carlo studies: the study file, one sample's run, the study on threads and on MPI
// ranks with a crash-safe log, and its outputs (per-sample table and statistics).
// Implemented in montecarlo_study.cc (study and sample), montecarlo_run.cc (the run),
// montecarlo_statistics.cc and montecarlo_outputs.cc (the files written).
//
// The study file (YAML; documented in README.md "Monte Carlo"):
//
//   scenario: ../nesc/atmos_10_northward_cannonball.yaml   # relative to the study file
//   set: ["stop_time=80 s"]        # optional: overrides of the scenario, as `--set`
//   seed: 20261215                 # master seed (default 1; --seed overrides)
//   samples: 400                   # study size (--samples overrides)
//   dispersions: {...}             # optimize/dispersion.h
//   figures: [final_time_s, "events.ground.time_s"]   # optional; see SummaryFigures
//   probabilities:                 # optional: events whose probability is estimated
//     early_impact: "events.ground.time_s < 60 s"
//
// A sample: its inputs are DrawSample(spec, seed, index) (optimize/dispersion.h); they are
// set as sim::Parameters by path, the model is built and checked (positive masses, a
// physical inertia tensor), simulated, and the figures are read from its RunSummary JSON
// (io/run_output.h). A sample whose draw, build or integration fails is recorded as
// failed with the reason and its inputs; it never stops the study.
//
// Figures are read from the summary generically, by name (SummaryFigures), so figures that
// RunSummary gains later (clearances, peaks, loads) become available without a change here.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/study_specs.h"
#include "optimize/batch.h"
#include "optimize/dispersion.h"
#include "optimize/mpi_rank.h"
#include "optimize/sample_store.h"
#include "sim/dynamics/simulate.h"
#include "sim/problem/problem.h"

namespace sepsim::optimize {

// ------------------------------------------------------------------------------- figures

/// The scalar figures of a run summary, flattened to names in document order:
/// * nested objects join their keys with '.': "final.ball.altitude {m}";
/// * an array of objects that have a string "name" is keyed by that name, a repeated name
///   gets "#2", "#3", …: "events.ground.time_s"; other arrays by index: "x[0]";
/// * numbers are figures, booleans are 0/1; strings and nulls are skipped;
/// * the "integrator" section (steps, wall time: not a property of the flight, and the wall
///   time is not reproducible) is skipped unless `include_integrator`.
std::vector<std::pair<std::string, double>> SummaryFigures(const nlohmann::json& summary,
                                                           bool include_integrator = false);

/// The unit of a figure, from its name: the "{unit}" suffix ("final.ball.altitude {m}"),
/// or the last underscore-separated word of its last component if it is a unit
/// ("final_time_s" → "s", "min_clearance_m" → "m", "peak_alpha_deg" → "deg").
/// nullopt when the name says nothing.
std::optional<std::string> FigureUnit(const std::string& name);

/// A condition on one figure: `FIGURE OP THRESHOLD` with OP one of < <= > >= == !=, and a
/// threshold with a unit that is converted to the figure's unit (FigureUnit); a bare
/// threshold is in the figure's unit. A bare FIGURE means "FIGURE != 0" (booleans).
/// A figure without a value (NaN: e.g. an event that did not happen) satisfies no
/// condition.
struct Condition {
  enum class Op { kLess, kLessEqual, kGreater, kGreaterEqual, kEqual, kNotEqual };
  std::string name;        ///< the probability's name
  std::string text;        ///< the expression as written
  std::string figure;
  Op op = Op::kNotEqual;
  double threshold = 0.0;  ///< [unit of the figure]
  bool Holds(double value) const;
};

/// Parses a condition. @return nullopt with *error set (bad syntax, unknown unit, a unit of
/// another dimension than the figure's, a unit given for a figure whose unit is unknown).
std::optional<Condition> ParseCondition(const std::string& name, const std::string& text,
                                        std::string* error);

// --------------------------------------------------------------------------------- study

/// A loaded study: the scenario, the dispersions and what to keep of each run.
struct Study {
  std::string file;                    ///< the study file as given
  std::string scenario_file;           ///< absolute path of the scenario
  std::vector<std::string> overrides;  ///< the study's `set` list, then extra overrides
  sim::Problem problem;                ///< the scenario with the overrides applied
  uint64_t seed = 1;
  uint64_t samples = 0;
  DispersionSpec spec;
  std::vector<std::string> inputs;   ///< dispersed paths (DispersedPaths), SI values
  std::vector<std::string> figures;  ///< summary figures kept
  std::vector<Condition> probabilities;
  /// Identifies what a sample's values depend on (scenario, dispersions, seed, columns);
  /// a log of another fingerprint is refused on resume. Not the sample count: a study
  /// can be extended with --resume --samples M.
  std::string fingerprint;
  /// The study as YAML with the scenario and covariance files absolute and seed and
  /// samples explicit (what WriteStudyCopy writes).
  std::string resolved_yaml;
  /// The table columns: inputs, then figures.
  std::vector<std::string> Columns() const;
};

/// What the command line changes in the study file (io/study_specs.h).
using StudyOptions = io::MonteCarloStudyOptions;

/// A PathLookup over a scenario's parameters (io/scenario_parameters.h).
using io::ScenarioPathLookup;

/// Loads a study file: reads it, its scenario and dispersions (io::ReadMonteCarloStudy,
/// io/montecarlo_study_reader.h: paths checked against the scenario's parameters, units
/// against the scenario's values), then checks its figures and probabilities against the
/// nominal run. Without a `figures` list, the
/// figures are those of the nominal run's summary plus "events.<name>.time_s" of each
/// declared event (so an event that the nominal run misses still has a column).
/// @throws io::LoadError listing every problem ("file:line:column: message").
Study LoadStudy(const std::string& file, const StudyOptions& options = {});

/// Sample `index`'s parameters (the drawn inputs). @throws SamplingError.
sim::Parameters<double> SampleParameters(const Study& study, uint64_t index);

/// Checks a model built from dispersed parameters for what the scenario reader would have
/// refused: masses must be positive and inertia tensors positive definite and satisfy the
/// triangle inequality of principal moments. @throws std::invalid_argument naming the body.
void CheckDispersedModel(const sim::Model<double>& model);

/// Runs sample `index`: never throws for a failure of the sample (the record is failed,
/// with the reason, the inputs if they could be drawn, and NaN figures).
/// @param summary  if given, receives the run summary (null when it did not run).
SampleRecord RunSample(const Study& study, uint64_t index, nlohmann::json* summary = nullptr);

/// The record of a completed run: inputs and the figures read from `summary`.
SampleRecord RecordFromSummary(const Study& study, uint64_t index,
                               const std::map<std::string, double>& inputs,
                               const nlohmann::json& summary);

/// Writes the study as run, for replay: the file's keys with the scenario and covariance
/// files as absolute paths, and seed and samples explicit.
void WriteStudyCopy(const Study& study, const std::string& path);

// ------------------------------------------------------------------------------ running

/// The records of a study in index order: calls `visit` once for each. A source may be
/// asked for its records more than once (the statistics of a large study take two passes).
using RecordVisitor = std::function<void(const SampleRecord&)>;
using RecordSource = std::function<void(const RecordVisitor& visit)>;

/// Studies of at most this many samples get exact statistics (every value kept: sorted
/// percentiles, ranks for Spearman); larger ones get bounded-memory estimators with a stated
/// error (README.md "Monte Carlo"). At 10⁵ samples the exact buffers are ≈ 8 bytes × columns
/// × 10⁵ (a few tens of MB); beyond it, the sketch's guaranteed rank error (≈ 10⁻³ n) is
/// of the order of the scatter of a percentile's rank between studies (√(n p (1 − p)):
/// 44 to 220 ranks at 2·10⁵), and its actual error, which the second pass counts, is
/// smaller (NESC example at 2·10⁵: bound 160 ranks, actual at most 79).
constexpr uint64_t kExactStatisticsSamples = 100000;

struct MonteCarloOptions {
  std::string out_dir;
  int threads = 1;      ///< 0 = all cores
  bool resume = false;  ///< continue the study in out_dir (else out_dir must hold none)
  int rank = 0;         ///< this process's rank and the number of ranks
  int ranks = 1;
  /// Compute at most this many samples in this run (0 = all pending): a study stopped
  /// part-way, for tests.
  uint64_t limit = 0;
  std::function<void(const BatchProgress&)> progress;
  /// Stop early when set (BatchOptions::cancel): the samples done so far stay in the log
  /// (`resume` continues the study), no table or statistics are written.
  const std::atomic<bool>* cancel = nullptr;
  FsyncPolicy fsync = FsyncPolicy::kPeriodic;
  /// rank 0 polls the other ranks' logs this often until the study is complete.
  double merge_poll_s = 0.1;
  /// Studies of at most this many samples get exact statistics (StudyStatistics).
  uint64_t exact_statistics_samples = kExactStatisticsSamples;
  /// Records sorted in memory at a time when the logs are merged (MergedLogs); 0 = about
  /// 16 MB of records. Small values are for tests of the external merge.
  size_t merge_run_records = 0;
  /// Fill MonteCarloResult::records (studies of at most exact_statistics_samples samples).
  bool keep_records = true;
};

struct MonteCarloResult {
  BatchSummary batch;               ///< what this process computed
  uint64_t resumed = 0;             ///< samples found done on disk at the start
  bool complete = false;            ///< every sample 0..N−1 is recorded
  bool cancelled = false;           ///< stopped by MonteCarloOptions::cancel
  bool wrote_outputs = false;       ///< the table and statistics were written (rank 0)
  /// All records (rank 0, when complete), with keep_records and if the study has at most
  /// exact_statistics_samples samples: a larger study keeps none in memory (read
  /// samples.csv or MergedLogs).
  std::map<uint64_t, SampleRecord> records;
  nlohmann::json statistics;        ///< statistics.json (rank 0, when written)
};

/// The logs of a study in `out_dir` (samples.log, samples.rank*.log), sorted by name.
std::vector<std::string> StudyLogPaths(const std::string& out_dir);

/// Runs (or resumes) a study into options.out_dir:
///   samples.log or samples.rank<k>.log  the crash-safe log (optimize/sample_store.h)
///   study.yaml                          the study as run (WriteStudyCopy)
///   samples.csv                         the per-sample table, sorted by index
///   statistics.json, statistics.csv, probabilities.csv, sensitivity.csv, convergence.csv
/// Every process counts as done the records of all logs in out_dir. Rank k computes the
/// pending indices i ≡ k (mod ranks); rank 0 then waits until every index is in some log,
/// merges the logs and writes the table and statistics. Memory does not grow with the
/// study beyond one bit per sample (the indices done) and, up to exact_statistics_samples,
/// the exact statistics' values: the logs are merged in sorted runs on disk (MergedLogs)
/// and the table and statistics are written from them as they stream by.
/// @throws std::runtime_error on I/O errors, an existing study without `resume`, or a log
/// of another study.
MonteCarloResult RunMonteCarlo(const Study& study, const MonteCarloOptions& options);

/// All records of the logs in `out_dir` (samples.log, samples.rank*.log), merged (held in
/// memory: for a large study use MergedLogs over StudyLogPaths).
std::map<uint64_t, SampleRecord> ReadStudyRecords(const Study& study,
                                                  const std::string& out_dir);

/// The statistics of a study's records (samples 0..N−1 that are present): see
/// README.md "Monte Carlo" for the content.
nlohmann::json StudyStatistics(const Study& study,
                               const std::map<uint64_t, SampleRecord>& records);


/// The statistics of a study's records read from `records` (index order; records of
/// index ≥ samples are ignored). Exact, and the same bytes as StudyStatistics of a map,
/// when study.samples ≤ exact_samples; otherwise streaming: moments by Welford (one pass),
/// min/max and probabilities exact, percentiles from a QuantileSketch with their rank error
/// bound, Spearman's ρ from SketchSpearman with its error bound, each stated in the json
/// ("estimators", "percentile_rank_error", "spearman_error").
nlohmann::json StudyStatistics(const Study& study, const RecordSource& records,
                               uint64_t exact_samples = kExactStatisticsSamples);

/// The percentiles of the statistics, by name ("p05" → 0.05), in the order of their columns.
const std::vector<std::pair<std::string, double>>& StudyPercentiles();

/// Writes samples.csv, statistics.json and the CSV views of the statistics into `out_dir`.
void WriteStudyOutputs(const Study& study, const std::map<uint64_t, SampleRecord>& records,
                       const std::string& out_dir);
/// The same from records in index order (e.g. MergedLogs::ForEach), with the statistics
/// exact up to `exact_samples` samples (StudyStatistics). @return the statistics written.
nlohmann::json WriteStudyOutputs(const Study& study, const RecordSource& records,
                                 const std::string& out_dir,
                                 uint64_t exact_samples = kExactStatisticsSamples);

}  // namespace sepsim::optimize
