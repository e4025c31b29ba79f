// Tests of the crash-safe sample log, the sorted table and the batch runner.
#include "optimize/sample_store.h"

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "optimize/batch.h"
#include "optimize/dispersion.h"
#include "optimize/random.h"

namespace sepsim::optimize {
namespace {

const std::vector<std::string> kColumns = {"bodies.aux1.mass [kg]", "clearance, min [m]",
                                           "alpha_peak [deg]"};
constexpr char kFingerprint[] = "study-3f2a";
constexpr uint64_t kSamples = 200;

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string TempPath(const std::string& name) {
  const std::string path = testing::TempDir() + "/sepsim_" + name + "_" +
                           std::to_string(::getpid());
  std::remove(path.c_str());
  return path;
}

// A deterministic "simulation": values from the sample's own stream, some NaN, and a
// failure with an awkward reason (comma, newline, percent) every 17th sample.
SampleRecord Simulate(uint64_t index) {
  Stream s(11, StreamId("fake"), index);
  SampleRecord r;
  r.index = index;
  if (index % 17 == 5) throw std::runtime_error("integrator: step size 1e-14 s, t = 3.2%\nat x");
  r.values = {80000 + 100 * s.Normal(), s.Uniform(0.0, 3.0),
              index % 23 == 0 ? std::nan("") : 60 * s.Uniform()};
  return r;
}

// What RunBatch records for a sample (the failure as the runner records it).
SampleRecord Recorded(uint64_t index) {
  try {
    return Simulate(index);
  } catch (const std::exception& e) {
    SampleRecord r;
    r.index = index;
    r.ok = false;
    r.reason = e.what();
    return r;
  }
}

TEST(Crc32, StandardCheckValue) {
  EXPECT_EQ(Crc32("123456789"), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
  EXPECT_EQ(Crc32(""), 0u);
}

TEST(FormatExact, ShortestRoundTrip) {
  EXPECT_EQ(FormatExact(0.1), "0.1");
  EXPECT_EQ(FormatExact(-2.5e-300), "-2.5e-300");
  EXPECT_EQ(FormatExact(std::nan("")), "nan");
  EXPECT_EQ(FormatExact(-INFINITY), "-inf");
  Stream s(1, 2, 3);
  for (int k = 0; k < 1000; ++k) {
    const double x = s.Normal() * std::pow(10.0, 40 * s.Uniform() - 20);
    EXPECT_EQ(std::strtod(FormatExact(x).c_str(), nullptr), x);
  }
}

TEST(SampleLog, RecordLineFormat) {
  SampleRecord r;
  r.index = 42;
  r.ok = false;
  r.reason = "bad, geometry";
  r.values = {1.5};
  const std::string line = EncodeRecordLine(r, 2);
  const std::string content = "42,failed,1.5,nan,bad%2C geometry";
  char crc[9];
  std::snprintf(crc, sizeof crc, "%08x", Crc32(content));
  EXPECT_EQ(line, content + "," + crc + "\n");
}

// The reference: all samples in index order, one uninterrupted run.
std::string UninterruptedTable() {
  const std::string log_path = TempPath("ref.log"), table = TempPath("ref.csv");
  {
    SampleLog log(log_path, kColumns, kFingerprint);
    for (uint64_t i = 0; i < kSamples; ++i) log.Append(Recorded(i));
    WriteSampleTable(table, kColumns, log.records());
  }
  const std::string bytes = ReadBytes(table);
  std::remove(log_path.c_str());
  std::remove(table.c_str());
  return bytes;
}

// Finishes a study from whatever `log_path` holds, on `threads` threads; returns the table.
std::string ResumeAndFinish(const std::string& log_path, int threads, LogReadReport* report) {
  SampleLog log(log_path, kColumns, kFingerprint);
  if (report) *report = log.resume_report();
  BatchOptions options;
  options.threads = threads;
  options.on_record = [&](const SampleRecord& r) { log.Append(r); };
  options.already_done = log.size();
  options.total = kSamples;
  RunBatch(PendingIndices(kSamples, log), Simulate, options);
  const std::string table = log_path + ".csv";
  WriteSampleTable(table, kColumns, log.records());
  const std::string bytes = ReadBytes(table);
  std::remove(table.c_str());
  return bytes;
}

TEST(SampleLog, TornTailAndShuffledOrderResumeToTheSameBytes) {
  const std::string reference = UninterruptedTable();
  ASSERT_FALSE(reference.empty());
  EXPECT_EQ(reference.rfind("index,status,bodies.aux1.mass [kg],\"clearance, min [m]\","
                            "alpha_peak [deg],reason\n0,ok,",
                            0),
            0u);
  EXPECT_NE(reference.find("\n5,failed,nan,nan,nan,\"integrator: step size 1e-14 s, t = 3.2% at x\"\n"),
            std::string::npos);

  const std::string path = TempPath("torn.log");
  std::vector<uint64_t> order(kSamples);
  std::iota(order.begin(), order.end(), uint64_t{0});
  Stream shuffle(5, 5, 5);  // Fisher–Yates with our own engine: the same on every machine
  for (size_t k = order.size() - 1; k > 0; --k) {
    std::swap(order[k], order[static_cast<size_t>(shuffle.Uniform() * (k + 1))]);
  }
  {
    SampleLog log(path, kColumns, kFingerprint, {FsyncPolicy::kNever, 0.0});
    for (size_t k = 0; k < 120; ++k) log.Append(Recorded(order[k]));
  }
  // Simulated SIGKILL in the middle of a write: half of the next record's line.
  const std::string torn = EncodeRecordLine(Recorded(order[120]), kColumns.size());
  {
    std::ofstream out(path, std::ios::app | std::ios::binary);
    out << torn.substr(0, torn.size() / 2);
  }
  LogReadReport report;
  // First resume: only 30 more samples, then "killed" again (torn again).
  {
    SampleLog log(path, kColumns, kFingerprint);
    report = log.resume_report();
    EXPECT_TRUE(report.torn_tail);
    EXPECT_EQ(report.records, 120u);
    EXPECT_FALSE(log.IsDone(order[120]));
    const std::vector<uint64_t> pending = PendingIndices(kSamples, log);
    EXPECT_EQ(pending.size(), kSamples - 120);
    for (size_t k = 0; k < 30; ++k) log.Append(Recorded(pending[pending.size() - 1 - k]));
  }
  {
    std::ofstream out(path, std::ios::app | std::ios::binary);
    out << torn.substr(0, 7);
  }
  // Second resume on two threads finishes the study.
  const std::string resumed = ResumeAndFinish(path, 2, &report);
  EXPECT_TRUE(report.torn_tail);
  EXPECT_EQ(report.records, 150u);
  EXPECT_EQ(resumed, reference);

  // The log holds every index exactly once, and a further resume finds nothing to do.
  const LogContents contents = ReadSampleLog(path, kColumns, kFingerprint);
  EXPECT_EQ(contents.records.size(), kSamples);
  EXPECT_EQ(contents.report.duplicates, 0u);
  EXPECT_FALSE(contents.report.torn_tail);
  EXPECT_EQ(ResumeAndFinish(path, 1, nullptr), reference);
  std::remove(path.c_str());
}

TEST(SampleLog, CorruptMiddleLineIsRedone) {
  const std::string reference = UninterruptedTable();
  const std::string path = TempPath("corrupt.log");
  {
    SampleLog log(path, kColumns, kFingerprint);
    for (uint64_t i = 0; i < 100; ++i) log.Append(Recorded(i));
  }
  std::string bytes = ReadBytes(path);
  // Flip a digit inside the 11th line (header + 10 records before it): index 10's record.
  size_t line_start = 0;
  for (int k = 0; k < 11; ++k) line_start = bytes.find('\n', line_start) + 1;
  const size_t digit = bytes.find_first_of("123456789", line_start + 5);
  bytes[digit] = bytes[digit] == '9' ? '8' : '9';
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;

  LogReadReport report;
  EXPECT_EQ(ResumeAndFinish(path, 2, &report), reference);
  EXPECT_EQ(report.corrupt_lines, 1u);
  EXPECT_FALSE(report.torn_tail);
  EXPECT_EQ(report.records, 99u);
  std::remove(path.c_str());
}

TEST(SampleLog, RefusesTheLogOfAnotherStudyAndRestartsATornHeader) {
  const std::string path = TempPath("other.log");
  { SampleLog log(path, kColumns, kFingerprint); }
  EXPECT_THROW(SampleLog(path, kColumns, "another-study"), std::runtime_error);
  EXPECT_THROW(SampleLog(path, {"x"}, kFingerprint), std::runtime_error);
  // Killed while writing the header: nothing stored, the log starts afresh.
  std::ofstream(path, std::ios::binary | std::ios::trunc) << "#sepsim-samples-v1,stu";
  SampleLog log(path, kColumns, kFingerprint);
  EXPECT_TRUE(log.resume_report().torn_tail);
  EXPECT_EQ(log.size(), 0u);
  log.Append(Recorded(0));
  EXPECT_EQ(ReadSampleLog(path, kColumns, kFingerprint).records.size(), 1u);
  std::remove(path.c_str());
}

// A real SIGKILL: a child process appends records on four threads and is killed while it
// is still running; the resumed study equals the uninterrupted one byte for byte. The
// child cannot finish first: its sample 150 never returns (so its batch never ends), and
// the parent kills it only after the child has said, through a pipe, that 40 records are
// on disk — the other threads keep appending meanwhile, so the kill may land in a write.
TEST(SampleLog, SurvivesSigkill) {
  const std::string reference = UninterruptedTable();
  const std::string path = TempPath("sigkill.log");
  constexpr uint64_t kNeverReturns = 150;
  int ready[2];
  ASSERT_EQ(::pipe(ready), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(ready[0]);
    SampleLog log(path, kColumns, kFingerprint, {FsyncPolicy::kNever, 0.0});
    std::atomic<int> appended{0};
    BatchOptions options;
    options.threads = 4;
    options.on_record = [&](const SampleRecord& r) {
      log.Append(r);
      if (++appended == 40 && ::write(ready[1], "x", 1) != 1) ::_exit(3);
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    };
    RunBatch(PendingIndices(kSamples, log),
             [](uint64_t index) {
               for (;;) {
                 if (index != kNeverReturns) return Simulate(index);
                 ::pause();
               }
             },
             options);
    ::_exit(2);  // not reached
  }
  ::close(ready[1]);
  char byte = 0;
  const ssize_t got = ::read(ready[0], &byte, 1);  // blocks until 40 records are written
  ::close(ready[0]);
  ::kill(child, SIGKILL);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_EQ(got, 1) << "the child ended before writing 40 records (status " << status << ")";
  ASSERT_TRUE(WIFSIGNALED(status)) << "status " << status;
  LogReadReport report;
  EXPECT_EQ(ResumeAndFinish(path, 2, &report), reference);
  EXPECT_GE(report.records, 40u);
  EXPECT_LT(report.records, kSamples);
  std::remove(path.c_str());
}

TEST(SampleTable, MergedRankLogsEqualTheSingleLog) {
  const std::string reference = UninterruptedTable();
  std::vector<LogContents> logs;
  for (int rank = 0; rank < 3; ++rank) {
    const std::string path = TempPath("rank" + std::to_string(rank) + ".log");
    {
      SampleLog log(path, kColumns, kFingerprint);
      BatchOptions options;
      options.on_record = [&](const SampleRecord& r) { log.Append(r); };
      RunBatch(PendingIndices(kSamples, log, rank, 3), Simulate, options);
    }
    logs.push_back(ReadSampleLog(path, kColumns, kFingerprint));
    std::remove(path.c_str());
  }
  const std::string table = TempPath("merged.csv");
  WriteSampleTable(table, kColumns, MergeRecords(logs));
  EXPECT_EQ(ReadBytes(table), reference);
  std::remove(table.c_str());
}

TEST(MergedLogs, SortedRunsOnDiskGiveTheTableOfTheRecordsInMemory) {
  // Three logs in shuffled order: even indices; odd ones plus a second copy of the first
  // 40 (ignored: the first log wins); and 150..209, of which 200.. are beyond the study,
  // ending in a torn line. Merged in memory, in runs of 7 records (29 files), and in runs
  // of one record (200 files: merged 128 at a time first), the table is the same bytes.
  const std::string reference = UninterruptedTable();
  const std::string dir = TempPath("merge_dir");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  std::vector<uint64_t> order(210);
  std::iota(order.begin(), order.end(), uint64_t{0});
  std::shuffle(order.begin(), order.end(), std::mt19937(5));
  const std::vector<std::string> paths = {dir + "/a.log", dir + "/b.log", dir + "/c.log"};
  {
    SampleLog a(paths[0], kColumns, kFingerprint), b(paths[1], kColumns, kFingerprint),
        c(paths[2], kColumns, kFingerprint);
    for (uint64_t i : order) {
      if (i < kSamples && i % 2 == 0) a.Append(Recorded(i));
      if ((i < kSamples && i % 2 == 1) || i < 40) b.Append(Recorded(i));
      if (i >= 150) c.Append(Recorded(i));
    }
  }
  std::ofstream(paths[2], std::ios::app | std::ios::binary) << "17,ok,1,2";  // torn
  for (const size_t run_records : {size_t{0}, size_t{7}, size_t{1}}) {
    SCOPED_TRACE(run_records);
    std::string table;
    {
      const MergedLogs merged(paths, kColumns, kFingerprint, kSamples, dir, run_records);
      EXPECT_EQ(merged.size(), kSamples);
      EXPECT_EQ(merged.runs(), run_records == 0 ? 0u : run_records == 7 ? 29u : 73u);
      table = TempPath("merged_runs.csv");
      WriteSampleTable(table, kColumns, [&](const std::function<void(const SampleRecord&)>& visit) {
        merged.ForEach(visit);
      });
      EXPECT_EQ(ReadBytes(table), reference);
      uint64_t count = 0, last = 0;  // a second pass gives the records again, in order
      merged.ForEach([&](const SampleRecord& r) {
        EXPECT_TRUE(count == 0 || r.index > last);
        last = r.index;
        ++count;
      });
      EXPECT_EQ(count, kSamples);
    }
    std::remove(table.c_str());
    size_t files = 0;  // the runs are removed with the MergedLogs
    for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.path().extension() == ".tmp";
    EXPECT_EQ(files, 0u);
  }
  std::filesystem::remove_all(dir);
}

// ------------------------------------------------------------------------------- runner

TEST(RunBatch, FailedSamplesAreRecordedAndTheRestComplete) {
  BatchOptions options;
  options.threads = 3;
  std::vector<SampleRecord> records(100);
  options.on_record = [&](const SampleRecord& r) { records[r.index] = r; };
  options.failure_values = [](uint64_t index) { return std::vector<double>{double(index)}; };
  std::vector<uint64_t> indices(100);
  std::iota(indices.begin(), indices.end(), uint64_t{0});
  const BatchSummary summary = RunBatch(
      indices,
      [](uint64_t index) -> SampleRecord {
        if (index == 13) throw std::runtime_error("invalid dispersed geometry: overlap 2 cm");
        if (index == 14) throw 7;  // not a std::exception
        if (index == 15) return SampleRecord{0, false, "", {}};
        return SampleRecord{0, true, "", {double(index) * 2}};
      },
      options);
  EXPECT_EQ(summary.ran, 100u);
  EXPECT_EQ(summary.failed, 3u);
  EXPECT_FALSE(records[13].ok);
  EXPECT_EQ(records[13].reason, "invalid dispersed geometry: overlap 2 cm");
  EXPECT_EQ(records[13].values, std::vector<double>{13.0});  // its inputs, for replay
  EXPECT_EQ(records[14].reason, "unknown exception");
  EXPECT_EQ(records[15].reason, "failed (no reason given)");
  for (uint64_t i = 16; i < 100; ++i) {
    EXPECT_TRUE(records[i].ok);
    EXPECT_EQ(records[i].index, i);
    EXPECT_EQ(records[i].values, std::vector<double>{2.0 * i});
  }
}

// A cancel flag set from outside (here by the 10th record, as Ctrl-C in the Python module
// sets it from another thread) stops the workers after the samples they are running: every
// sample taken is recorded, none after, and the batch returns normally.
TEST(RunBatch, CancelStopsAfterTheRunningSamples) {
  std::atomic<bool> cancel{false};
  std::mutex m;
  std::set<uint64_t> recorded;
  BatchOptions options;
  options.threads = 2;
  options.cancel = &cancel;
  options.on_record = [&](const SampleRecord& r) {
    std::lock_guard<std::mutex> lock(m);
    recorded.insert(r.index);
    if (recorded.size() == 10) cancel = true;
  };
  std::vector<uint64_t> indices(100000);
  std::iota(indices.begin(), indices.end(), uint64_t{0});
  std::atomic<uint64_t> started{0};
  const BatchSummary summary = RunBatch(
      indices, [&](uint64_t index) { ++started; return SampleRecord{0, true, "", {double(index)}}; },
      options);
  EXPECT_GE(summary.ran, 10u);
  EXPECT_LE(summary.ran, 11u);  // the other thread's sample in flight when the flag was set
  EXPECT_EQ(summary.ran, recorded.size());
  EXPECT_EQ(started.load(), recorded.size());
}

TEST(RunBatch, ThreadCountDoesNotChangeTheTable) {
  const DispersionSpec spec = [] {
    io::ReadContext context("study.yaml");
    const YAML::Node root = YAML::Load(R"(
dispersions:
  m: {normal: {mean: 80000 kg, sigma: 100 kg}}
  a: {truncated_normal: {mean: 0 deg, sigma: 2 deg, lower: -3 deg, upper: 3 deg}}
  g: {multivariate_normal: {paths: [x, y], mean: [0, 0], covariance: [[1, 0.5], [0.5, 2]]}}
)");
    return ReadDispersionSpec(&context, root["dispersions"], "dispersions");
  }();
  const std::vector<std::string> paths = DispersedPaths(spec);
  auto sample = [&](uint64_t index) {
    const std::map<std::string, double> x = DrawSample(spec, 123456789, index);
    SampleRecord r;
    for (const std::string& p : paths) r.values.push_back(x.at(p));
    r.values.push_back(std::sin(r.values[0]) * r.values[2]);  // an "output"
    return r;
  };
  std::vector<std::string> columns = paths;
  columns.push_back("output");
  std::string first;
  for (int threads : {1, 2, 4}) {
    const std::vector<SampleRecord> records = RunBatch(500, threads, sample);
    std::map<uint64_t, SampleRecord> by_index;
    for (const SampleRecord& r : records) by_index[r.index] = r;
    const std::string table = TempPath("threads.csv");
    WriteSampleTable(table, columns, by_index);
    const std::string bytes = ReadBytes(table);
    std::remove(table.c_str());
    if (first.empty()) {
      first = bytes;
    } else {
      EXPECT_EQ(bytes, first) << threads << " threads";
    }
  }
}

TEST(RunBatch, ProgressReportsDoneRateAndEta) {
  std::vector<BatchProgress> reports;
  BatchOptions options;
  options.threads = 2;
  options.progress_interval_s = 0.0;  // every sample
  options.progress = [&](const BatchProgress& p) { reports.push_back(p); };
  options.already_done = 50;
  options.total = 150;
  std::vector<uint64_t> indices(100);
  std::iota(indices.begin(), indices.end(), uint64_t{50});
  RunBatch(indices,
           [](uint64_t) {
             std::this_thread::sleep_for(std::chrono::microseconds(200));
             return SampleRecord{};
           },
           options);
  ASSERT_EQ(reports.size(), 101u);  // one per sample and the final one
  for (size_t k = 1; k < reports.size(); ++k) EXPECT_GE(reports[k].done, reports[k - 1].done);
  EXPECT_EQ(reports.front().done, 51u);
  EXPECT_EQ(reports.back().done, 150u);
  EXPECT_EQ(reports.back().total, 150u);
  EXPECT_GT(reports.back().rate, 0.0);
  EXPECT_EQ(reports.back().eta_s, 0.0);
  // Mid-way the ETA is (total − done) / rate.
  const BatchProgress& mid = reports[50];
  EXPECT_NEAR(mid.eta_s, (150.0 - mid.done) / mid.rate, 1e-9 * mid.eta_s);

  BatchProgress p;
  p.done = 1234;
  p.total = 10000;
  p.failed = 2;
  p.rate = 456.7;
  p.eta_s = 19.2;
  EXPECT_EQ(FormatProgress(p), "    1234/10000   12.3 %  456.7 samples/s  ETA 0:00:19  2 failed");
  p.rate = 0;
  p.eta_s = std::numeric_limits<double>::infinity();
  p.failed = 0;
  EXPECT_EQ(FormatProgress(p), "    1234/10000   12.3 %  0.0 samples/s  ETA --:--");
}

TEST(ProgressLine, SilentWhenNotATerminal) {
  std::FILE* file = std::tmpfile();
  ASSERT_NE(file, nullptr);
  ProgressLine line(file);
  EXPECT_FALSE(line.enabled());
  line(BatchProgress{});
  line.Finish();
  EXPECT_EQ(std::ftell(file), 0L);
  std::fclose(file);
}

TEST(RunBatch, RecordSinkErrorStopsTheBatch) {
  BatchOptions options;
  options.threads = 2;
  options.on_record = [](const SampleRecord& r) {
    if (r.index == 3) throw std::runtime_error("disk full");
  };
  std::vector<uint64_t> indices(1000);
  std::iota(indices.begin(), indices.end(), uint64_t{0});
  EXPECT_THROW(RunBatch(indices, [](uint64_t) { return SampleRecord{}; }, options),
               std::runtime_error);
}

TEST(PendingIndices, RanksPartitionTheStudy) {
  const std::string path = TempPath("pending.log");
  SampleLog log(path, kColumns, kFingerprint);
  log.Append(Recorded(4));
  std::set<uint64_t> all;
  size_t count = 0;
  for (int rank = 0; rank < 3; ++rank) {
    for (uint64_t i : PendingIndices(10, log, rank, 3)) {
      EXPECT_EQ(i % 3, uint64_t(rank));
      all.insert(i);
      ++count;
    }
  }
  EXPECT_EQ(count, 9u);
  EXPECT_EQ(all.size(), 9u);
  EXPECT_EQ(all.count(4), 0u);
  EXPECT_THROW(PendingIndices(10, log, 3, 3), std::invalid_argument);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace sepsim::optimize
