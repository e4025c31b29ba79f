// Crash-safe storage of Monte Carlo results, keyed by sample index.
//
// The log. Results go to an append-only text file as samples finish, in whatever order they
// finish. Each line is complete in itself and ends with its own checksum:
//
//   #sepsim-samples-v1,<fingerprint>,<column 1>,…,<column n>,<crc32>     (header, once)
//   <index>,<ok|failed>,<value 1>,…,<value n>,<reason>,<crc32>           (one per sample)
//
// where crc32 is the CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320; "123456789" →
// cbf43926) of everything before the last comma, as 8 lowercase hex digits; values are
// the shortest decimal strings that read back to the same double (std::to_chars), "nan"
// for a missing value; the reason is percent-encoded (',', '%', control characters).
//
// Robustness. A line goes to the file with one write(2) on an O_APPEND descriptor. A
// SIGKILL can therefore leave at most one torn line, the last, which has no newline or a
// bad checksum; on reopening, torn tail is cut off (ftruncate) and that sample is simply
// not done. A bad line elsewhere (a damaged disk) is skipped and its sample redone. A
// second valid record of an index is ignored (the first one wins; both come from the same
// (seed, index) and are equal).
//
// fsync policy. Data written by write(2) lives in the kernel's page cache and survives the
// death of the process, SIGKILL included, without fsync; fsync only protects against a
// crash of the machine (power loss, kernel panic). The default, kPeriodic, calls fdatasync
// at most once per `fsync_interval_s` (1 s) and on Sync()/destruction, so a machine crash
// loses at most about one second of samples — and they are redone on resume, never
// duplicated. kEveryRecord fsyncs each line (≈ 1-10 ms on disks: slower than a sample);
// kNever leaves it to the kernel.
//
// The table. WriteSampleTable writes the per-sample table sorted by index (a CSV with one
// row per sample), so it is byte-identical whatever order samples finished in, however many
// threads or ranks ran them, and however many times the study was resumed. It is written
// to a temporary file and renamed into place, so a reader never sees a half-written table.
//
// MPI: each rank keeps its own log (e.g. samples.rank3.log); ReadSampleLog reads any log
// and MergeRecords unites them for the table.
//
// Memory. An open log remembers which indices it holds as one bit per index (IndexSet),
// not the records. MergedLogs unites and sorts the logs of a large study without holding
// them: it reads each log line by line (ScanSampleLog), keeps the first record of each
// index, sorts runs of at most `run_records` records in memory and writes each to a
// temporary binary file beside the logs (samples.merge.<pid>.<k>.tmp, removed when done),
// then merges the runs (a k-way merge, at most 128 files at a time) whenever the records
// are wanted in index order. A study whose records fit in one run is sorted in memory.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace sepsim::optimize {

/// The result of one sample: its summary figures (one per column) or its failure.
struct SampleRecord {
  uint64_t index = 0;
  bool ok = true;
  std::string reason;          ///< why the sample failed ("" when ok)
  std::vector<double> values;  ///< one per column, in the column units; NaN = no value
};

/// CRC-32 (IEEE 802.3) of `data`. CRC32("123456789") = 0xCBF43926.
uint32_t Crc32(const std::string& data);

/// Shortest decimal text that reads back to exactly `x` ("nan", "inf", "-inf" too).
std::string FormatExact(double x);

/// When the log is forced to stable storage (see the file comment).
enum class FsyncPolicy { kNever, kPeriodic, kEveryRecord };

/// What was found in an existing log.
struct LogReadReport {
  size_t records = 0;              ///< valid sample records kept
  bool torn_tail = false;          ///< a last line without newline or with a bad checksum
  size_t corrupt_lines = 0;        ///< bad lines before the last one (skipped)
  size_t duplicates = 0;           ///< valid records of an index already seen (ignored)
  uint64_t valid_bytes = 0;        ///< length of the file up to the end of the last good line
};

/// The records of a log file, by index.
struct LogContents {
  std::map<uint64_t, SampleRecord> records;
  LogReadReport report;
};

/// A set of sample indices, one bit per index up to the largest inserted (1.25 MB per 10⁷).
class IndexSet {
 public:
  /// @return true if `index` was not in the set.
  bool Insert(uint64_t index);
  bool Contains(uint64_t index) const { return index < bits_.size() && bits_[index]; }
  size_t size() const { return size_; }

 private:
  std::vector<bool> bits_;
  size_t size_ = 0;
};

/// Reads a log line by line (memory does not grow with its length) and calls `visit` with
/// each valid record that is the first of its index in this log, in file order. Same
/// checks, exceptions and report as ReadSampleLog. A missing file gives no records.
LogReadReport ScanSampleLog(const std::string& path, const std::vector<std::string>& columns,
                            const std::string& fingerprint,
                            const std::function<void(SampleRecord&&)>& visit);

/// Reads a log. @throws std::runtime_error if the header (when present) has another
/// fingerprint or other columns than expected, or is itself damaged while records follow.
/// A missing or empty file gives no records.
LogContents ReadSampleLog(const std::string& path, const std::vector<std::string>& columns,
                          const std::string& fingerprint);

/// Unites the records of several logs (the first record of an index wins).
std::map<uint64_t, SampleRecord> MergeRecords(const std::vector<LogContents>& logs);

/// An open log: resumes what is on disk and appends new records. Thread-safe Append.
class SampleLog {
 public:
  struct Options {
    FsyncPolicy fsync = FsyncPolicy::kPeriodic;
    double fsync_interval_s = 1.0;  ///< [s] for kPeriodic
  };

  /// Opens or creates `path`. Existing valid records are loaded, a torn last line is cut
  /// off, and a header is written to a new file.
  /// @param columns      names of the values of a record (e.g. "bodies.aux1.mass [kg]")
  /// @param fingerprint  identifies the study (e.g. a hash of the study file and the seed):
  ///                     resuming a log of another study is refused. No commas or newlines.
  /// @throws std::runtime_error on I/O errors or a log of another study.
  SampleLog(const std::string& path, std::vector<std::string> columns,
            std::string fingerprint, Options options);
  SampleLog(const std::string& path, std::vector<std::string> columns,
            std::string fingerprint)
      : SampleLog(path, std::move(columns), std::move(fingerprint), Options{}) {}
  ~SampleLog();
  SampleLog(const SampleLog&) = delete;
  SampleLog& operator=(const SampleLog&) = delete;

  /// Appends a record (values padded with NaN / cut to the column count) and remembers it.
  /// A record of an index already stored is ignored. @throws std::runtime_error on I/O
  /// errors. Safe to call from several threads.
  void Append(const SampleRecord& record);
  /// Forces everything appended to stable storage.
  void Sync();

  bool IsDone(uint64_t index) const;
  /// Number of stored records.
  size_t size() const;
  /// The stored records, by index, read back from the file (call when no thread is
  /// appending).
  std::map<uint64_t, SampleRecord> records() const;
  const std::vector<std::string>& columns() const { return columns_; }
  /// What the resume found in the existing file.
  const LogReadReport& resume_report() const { return report_; }

 private:
  std::string path_;
  std::vector<std::string> columns_;
  std::string fingerprint_;
  Options options_;
  int fd_ = -1;
  mutable std::mutex mutex_;
  IndexSet done_;
  LogReadReport report_;
  double last_sync_s_ = 0.0;  ///< steady-clock time of the last fsync
};

/// Encodes one record as a log line (with checksum and newline).
std::string EncodeRecordLine(const SampleRecord& record, size_t num_columns);

/// The records of several logs (in the order given: the first record of an index wins)
/// with index < `samples`, in index order, in bounded memory (see the file comment).
class MergedLogs {
 public:
  /// @param scratch_dir  where the sorted runs go (the logs' folder).
  /// @param run_records  records sorted in memory at a time; 0 = about 16 MB of records.
  /// @throws what ScanSampleLog throws, or std::runtime_error on I/O errors.
  MergedLogs(const std::vector<std::string>& logs, std::vector<std::string> columns,
             const std::string& fingerprint, uint64_t samples, const std::string& scratch_dir,
             size_t run_records = 0);
  ~MergedLogs();
  MergedLogs(const MergedLogs&) = delete;
  MergedLogs& operator=(const MergedLogs&) = delete;
  /// Distinct indices found.
  uint64_t size() const { return size_; }
  /// Temporary run files in use (0 when the records were sorted in memory).
  size_t runs() const { return runs_.size(); }
  /// Calls `visit` for each record in index order; may be called again.
  void ForEach(const std::function<void(const SampleRecord&)>& visit) const;

 private:
  void WriteRun(std::vector<SampleRecord>* chunk);
  std::string RunPath();
  std::vector<std::string> columns_;
  std::string scratch_dir_;
  uint64_t size_ = 0;
  size_t next_run_ = 0;
  std::vector<SampleRecord> memory_;  // sorted, when no run was written
  std::vector<std::string> runs_;     // sorted run files
};

/// Writes the per-sample table: header `index,status,<columns>,reason`, one row per record
/// sorted by index, CSV quoting for the reason. Atomic (temporary file + rename).
/// @throws std::runtime_error on I/O errors.
void WriteSampleTable(const std::string& path, const std::vector<std::string>& columns,
                      const std::map<uint64_t, SampleRecord>& records);
/// The same from records given in index order by `for_each` (e.g. MergedLogs::ForEach),
/// written as they come.
void WriteSampleTable(
    const std::string& path, const std::vector<std::string>& columns,
    const std::function<void(const std::function<void(const SampleRecord&)>&)>& for_each);

}  // namespace sepsim::optimize
