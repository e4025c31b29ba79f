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
#pragma once

#include <cstdint>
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
  /// A copy of the stored records, by index (call when no thread is appending).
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
  std::map<uint64_t, SampleRecord> records_;
  LogReadReport report_;
  double last_sync_s_ = 0.0;  ///< steady-clock time of the last fsync
};

/// Encodes one record as a log line (with checksum and newline).
std::string EncodeRecordLine(const SampleRecord& record, size_t num_columns);

/// Writes the per-sample table: header `index,status,<columns>,reason`, one row per record
/// sorted by index, CSV quoting for the reason. Atomic (temporary file + rename).
/// @throws std::runtime_error on I/O errors.
void WriteSampleTable(const std::string& path, const std::vector<std::string>& columns,
                      const std::map<uint64_t, SampleRecord>& records);

}  // namespace sepsim::optimize
