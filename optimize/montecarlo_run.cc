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

}  // namespace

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
  std::set<uint64_t> done_elsewhere;
  for (const fs::path& p : StudyLogs(dir.string())) {
    if (p.filename() == own.filename()) continue;
    for (const auto& [index, record] : ReadSampleLog(p.string(), columns, study.fingerprint).records)
      done_elsewhere.insert(index);
  }
  SampleLog::Options log_options;
  log_options.fsync = options.fsync;
  SampleLog log(own.string(), columns, study.fingerprint, log_options);
  if (options.rank == 0) WriteStudyCopy(study, (dir / "study.yaml").string());

  MonteCarloResult result;
  std::vector<uint64_t> pending;
  uint64_t mine_total = 0, mine_done = 0;
  for (uint64_t i = 0; i < study.samples; ++i) {
    const bool done = log.IsDone(i) || done_elsewhere.count(i) > 0;
    if (done) ++result.resumed;
    if (i % static_cast<uint64_t>(options.ranks) != static_cast<uint64_t>(options.rank)) continue;
    ++mine_total;
    if (done) {
      ++mine_done;
    } else {
      pending.push_back(i);
    }
  }
  const bool limited = options.limit > 0 && pending.size() > options.limit;
  if (limited) pending.resize(options.limit);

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
  batch.already_done = mine_done;
  batch.total = mine_total;
  batch.cancel = options.cancel;
  const SampleFunction fn = [&study](uint64_t index) { return RunSample(study, index); };
  result.batch = RunBatch(pending, fn, batch);
  log.Sync();
  if (options.cancel && options.cancel->load() && result.batch.ran < pending.size()) {
    result.cancelled = true;
    return result;
  }
  if (limited || options.rank != 0) {
    result.complete = !limited && options.ranks == 1;
    return result;
  }
  // Rank 0: wait for the other ranks' parts, then merge.
  for (;;) {
    std::map<uint64_t, SampleRecord> records;
    try {
      records = ReadStudyRecords(study, dir.string());
    } catch (const std::exception&) {
      if (options.ranks == 1) throw;
      // Another rank may be writing its header right now: read again.
    }
    if (records.size() == study.samples) {
      result.records = std::move(records);
      result.complete = true;
      break;
    }
    if (options.ranks == 1) {
      throw std::runtime_error("study incomplete after the run: " + std::to_string(records.size()) +
                               " of " + std::to_string(study.samples) + " samples recorded");
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(options.merge_poll_s));
  }
  WriteStudyOutputs(study, result.records, dir.string());
  result.wrote_outputs = true;
  return result;
}

}  // namespace sepsim::optimize
