// A batch runner for Monte Carlo samples on a thread pool, with progress reports.
//
// Workers take sample indices from a shared atomic counter (dynamic scheduling: samples
// of uneven cost keep every thread busy) and call the sample function. The function's
// result depends only on its index (optimize/random.h streams), so which thread ran a
// sample, and when, cannot change it. An exception thrown by a sample (std::exception or
// anything else) is caught and recorded as that sample's failure with its reason; the
// batch never stops for it.
//
// Progress: done/total, rate and estimated time left, reported at most every
// `progress_interval_s` and once at the end. The rate counts only the samples of this run
// (a resumed study does not inflate it); the ETA is (total − done) / rate.
//
// Ranks: PendingIndices gives the indices a rank owns (i ≡ rank mod ranks, round-robin so
// that ranks share expensive regions of the input space evenly) that a log does not hold.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "optimize/sample_store.h"

namespace sepsim::optimize {

/// A snapshot of a batch's progress.
struct BatchProgress {
  uint64_t done = 0;       ///< samples finished, including those done before a resume
  uint64_t total = 0;      ///< samples of the study
  uint64_t failed = 0;     ///< failures among the samples of this run
  double elapsed_s = 0.0;  ///< [s] since this run started
  double rate = 0.0;       ///< [1/s] samples of this run per second (0 until one is done)
  double eta_s = 0.0;      ///< [s] estimated time left; +infinity while the rate is 0
};

/// The sample function: computes sample `index`. May throw: the runner records a failure.
/// It may also return a record with ok = false (e.g. an invalid dispersed geometry). The
/// runner sets the record's index.
using SampleFunction = std::function<SampleRecord(uint64_t index)>;

struct BatchOptions {
  /// Worker threads; 0 = std::thread::hardware_concurrency().
  int threads = 1;
  /// Called with every finished record, from the worker thread (must be thread-safe; e.g.
  /// SampleLog::Append). An exception it throws stops the batch (an I/O error is fatal).
  std::function<void(const SampleRecord&)> on_record;
  /// Values to store with a sample that threw (e.g. its dispersed inputs); none if empty.
  std::function<std::vector<double>(uint64_t index)> failure_values;
  /// Progress callback, called under a lock (one call at a time).
  std::function<void(const BatchProgress&)> progress;
  double progress_interval_s = 0.25;  ///< [s] minimum time between progress calls
  uint64_t already_done = 0;          ///< samples finished before this run (resume)
  uint64_t total = 0;                 ///< study size for progress; 0 = the indices given
  /// When given and set (from any thread), workers take no further sample: the samples
  /// running finish and are recorded, the batch returns what it ran (a clean stop, e.g. on
  /// Ctrl-C in the Python module).
  const std::atomic<bool>* cancel = nullptr;
};

/// What a batch did.
struct BatchSummary {
  uint64_t ran = 0;        ///< samples computed in this run
  uint64_t failed = 0;     ///< of which failed
  double elapsed_s = 0.0;  ///< [s] wall time
};

/// Runs `fn` for each index (in any order, on `options.threads` threads).
/// @throws what `on_record` threw (after the workers stopped).
BatchSummary RunBatch(const std::vector<uint64_t>& indices, const SampleFunction& fn,
                      const BatchOptions& options = {});

/// Runs samples 0 … num_samples−1 on `threads` threads and returns their records sorted
/// by index (convenience form without a log).
std::vector<SampleRecord> RunBatch(uint64_t num_samples, int threads, const SampleFunction& fn,
                                   const std::function<void(const BatchProgress&)>& progress = {});

/// The indices in [0, num_samples) with index % ranks == rank that `done` does not hold.
std::vector<uint64_t> PendingIndices(uint64_t num_samples, const SampleLog& done, int rank = 0,
                                     int ranks = 1);

/// "  1234/10000  12.3 %  456.7 samples/s  ETA 0:00:19  2 failed".
std::string FormatProgress(const BatchProgress& progress);

/// Prints FormatProgress on one terminal line, rewritten in place ("\r" … erase to end of
/// line), only when `stream` is a terminal (isatty), so logs and pipes stay clean.
class ProgressLine {
 public:
  explicit ProgressLine(std::FILE* stream = stderr);
  /// Whether the stream is a terminal (nothing is printed otherwise).
  bool enabled() const { return enabled_; }
  void operator()(const BatchProgress& progress);
  /// Ends the line (newline) if anything was printed.
  void Finish();

 private:
  std::FILE* stream_;
  bool enabled_;
  bool printed_ = false;
};

}  // namespace sepsim::optimize
