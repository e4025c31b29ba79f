// Running a Monte Carlo study: the samples on threads and ranks into crash-safe logs, then
// (rank 0) the merge and the outputs.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <limits>
#include <regex>
#include <stdexcept>
#include <thread>

#include "io/atomic_write.h"
#include "optimize/montecarlo_study.h"

namespace sepsim::optimize {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<fs::path> StudyLogs(const std::string& out_dir) {
  static const std::regex kLogName(R"(samples(\.rank[0-9]+)?\.log)");
  std::vector<fs::path> logs;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(out_dir, ec)) {
    if (e.is_regular_file() && std::regex_match(e.path().filename().string(), kLogName))
      logs.push_back(e.path());
  }
  std::sort(logs.begin(), logs.end());
  return logs;
}

// Indices in [0, samples) held by any of the logs.
uint64_t CountRecorded(const Study& study, const std::vector<std::string>& columns,
                       const std::string& out_dir) {
  IndexSet seen;
  for (const fs::path& p : StudyLogs(out_dir)) {
    ScanSampleLog(p.string(), columns, study.fingerprint, [&](SampleRecord&& r) {
      if (r.index < study.samples) seen.Insert(r.index);
    });
  }
  return seen.size();
}

// Pending indices are handed to the thread pool this many at a time, so that the list does
// not grow with the study (each batch ends when its slowest sample does: a few samples'
// time per 65,536).
constexpr uint64_t kPendingBatch = uint64_t{1} << 16;

}  // namespace

std::vector<std::string> StudyLogPaths(const std::string& out_dir) {
  std::vector<std::string> out;
  for (const fs::path& p : StudyLogs(out_dir)) out.push_back(p.string());
  return out;
}

std::map<uint64_t, SampleRecord> ReadStudyRecords(const Study& study, const std::string& out_dir) {
  std::vector<LogContents> logs;
  const std::vector<std::string> columns = study.Columns();
  for (const fs::path& p : StudyLogs(out_dir))
    logs.push_back(ReadSampleLog(p.string(), columns, study.fingerprint));
  std::map<uint64_t, SampleRecord> merged = MergeRecords(logs);
  for (auto it = merged.begin(); it != merged.end();) {
    it = it->first >= study.samples ? merged.erase(it) : std::next(it);
  }
  return merged;
}

MonteCarloResult RunMonteCarlo(const Study& study, const MonteCarloOptions& options) {
  if (options.ranks < 1 || options.rank < 0 || options.rank >= options.ranks)
    throw std::invalid_argument("RunMonteCarlo: need 0 <= rank < ranks");
  const fs::path dir(options.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the output folder: " + ec.message());
  const fs::path own = dir / (options.ranks > 1
                                  ? "samples.rank" + std::to_string(options.rank) + ".log"
                                  : std::string("samples.log"));
  if (!options.resume && (fs::exists(own) || fs::exists(dir / "samples.csv"))) {
    throw std::runtime_error(dir.string() +
                             " already holds a study: pass --resume to continue it, or "
                             "choose another --out");
  }
  const std::vector<std::string> columns = study.Columns();
  // Records of the other logs (other ranks, earlier runs with another rank count).
  IndexSet done_elsewhere;
  for (const fs::path& p : StudyLogs(dir.string())) {
    if (p.filename() == own.filename()) continue;
    ScanSampleLog(p.string(), columns, study.fingerprint,
                  [&](SampleRecord&& r) { done_elsewhere.Insert(r.index); });
  }
  SampleLog::Options log_options;
  log_options.fsync = options.fsync;
  SampleLog log(own.string(), columns, study.fingerprint, log_options);
  if (options.rank == 0) WriteStudyCopy(study, (dir / "study.yaml").string());

  MonteCarloResult result;
  const uint64_t ranks = static_cast<uint64_t>(options.ranks);
  const uint64_t rank = static_cast<uint64_t>(options.rank);
  auto done = [&](uint64_t i) { return log.IsDone(i) || done_elsewhere.Contains(i); };
  uint64_t mine_total = 0, mine_done = 0, mine_pending = 0;
  for (uint64_t i = 0; i < study.samples; ++i) {
    const bool d = done(i);
    if (d) ++result.resumed;
    if (i % ranks != rank) continue;
    ++mine_total;
    if (d) {
      ++mine_done;
    } else {
      ++mine_pending;
    }
  }
  const bool limited = options.limit > 0 && mine_pending > options.limit;
  const uint64_t to_run = limited ? options.limit : mine_pending;

  BatchOptions batch;
  batch.threads = options.threads;
  batch.on_record = [&log](const SampleRecord& r) { log.Append(r); };
  batch.failure_values = [&study](uint64_t index) {  // a sample that threw: its inputs
    std::map<std::string, double> inputs = DrawSample(study.spec, study.seed, index);
    std::vector<double> values = RecordFromSummary(study, index, inputs, nlohmann::json::object()).values;
    for (size_t k = study.inputs.size(); k < values.size(); ++k) values[k] = kNaN;
    return values;
  };
  batch.progress = options.progress;
  batch.total = mine_total;
  batch.cancel = options.cancel;
  const SampleFunction fn = [&study](uint64_t index) { return RunSample(study, index); };
  // The pending indices of this rank, in order, a batch at a time.
  std::vector<uint64_t> pending;
  uint64_t next = rank, handed = 0;
  bool cancelled = false;
  while (handed < to_run && !cancelled) {
    pending.clear();
    for (; next < study.samples && handed < to_run && pending.size() < kPendingBatch; next += ranks) {
      if (done(next)) continue;
      pending.push_back(next);
      ++handed;
    }
    batch.already_done = mine_done + result.batch.ran;
    const BatchSummary part = RunBatch(pending, fn, batch);
    result.batch.ran += part.ran;
    result.batch.failed += part.failed;
    result.batch.elapsed_s += part.elapsed_s;
    cancelled = options.cancel && options.cancel->load() && part.ran < pending.size();
  }
  log.Sync();
  if (cancelled) {
    result.cancelled = true;
    return result;
  }
  if (limited || options.rank != 0) {
    result.complete = !limited && options.ranks == 1;
    return result;
  }
  // Rank 0: wait for the other ranks' parts, then merge.
  for (;;) {
    uint64_t recorded = 0;
    try {
      recorded = CountRecorded(study, columns, dir.string());
    } catch (const std::exception&) {
      if (options.ranks == 1) throw;
      // Another rank may be writing its header right now: read again.
    }
    if (recorded == study.samples) break;
    if (options.ranks == 1) {
      throw std::runtime_error("study incomplete after the run: " + std::to_string(recorded) +
                               " of " + std::to_string(study.samples) + " samples recorded");
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(options.merge_poll_s));
  }
  result.complete = true;
  const MergedLogs merged(StudyLogPaths(dir.string()), columns, study.fingerprint, study.samples,
                          dir.string(), options.merge_run_records);
  const RecordSource source = [&merged](const RecordVisitor& visit) { merged.ForEach(visit); };
  result.statistics =
      WriteStudyOutputs(study, source, dir.string(), options.exact_statistics_samples);
  if (options.keep_records && study.samples <= options.exact_statistics_samples) {
    merged.ForEach([&result](const SampleRecord& r) { result.records.emplace(r.index, r); });
  }
  result.wrote_outputs = true;
  return result;
}

}  // namespace sepsim::optimize
