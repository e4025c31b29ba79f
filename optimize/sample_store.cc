#include "optimize/sample_store.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <queue>
#include <sstream>
#include <stdexcept>

#include "io/text.h"

namespace sepsim::optimize {

namespace {

constexpr char kHeaderTag[] = "#sepsim-samples-v1";

double NowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string SystemError(const std::string& what, const std::string& path) {
  return what + " '" + path + "': " + std::strerror(errno);
}

std::string Hex8(uint32_t x) {
  char buffer[9];
  std::snprintf(buffer, sizeof buffer, "%08x", x);
  return buffer;
}

// Percent-encodes characters that would break a line or a field.
std::string EncodeReason(const std::string& text) {
  std::string out;
  for (unsigned char c : text) {
    if (c == ',' || c == '%' || c < 0x20 || c == 0x7f) {
      char buffer[4];
      std::snprintf(buffer, sizeof buffer, "%%%02X", c);
      out += buffer;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::string DecodeReason(const std::string& text) {
  std::string out;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '%' && i + 2 < text.size()) {
      const std::string hex = text.substr(i + 1, 2);
      out += static_cast<char>(std::strtol(hex.c_str(), nullptr, 16));
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

std::vector<std::string> Split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t end = line.find(separator, start);
    fields.push_back(line.substr(start, end == std::string::npos ? end : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return fields;
}

// Checks the trailing checksum; returns the content before it, or false.
bool CheckLine(const std::string& line, std::string* content) {
  const size_t comma = line.rfind(',');
  if (comma == std::string::npos || line.size() - comma - 1 != 8) return false;
  *content = line.substr(0, comma);
  return Hex8(Crc32(*content)) == line.substr(comma + 1);
}

std::string HeaderContent(const std::string& fingerprint, const std::vector<std::string>& columns) {
  std::string s = std::string(kHeaderTag) + "," + fingerprint;
  for (const std::string& c : columns) s += "," + EncodeReason(c);
  return s;
}

bool ParseDouble(const std::string& text, double* x) {
  if (text == "nan") {
    *x = std::nan("");
    return true;
  }
  // from_chars is correctly rounded, as strtod, and much faster; strtod for what it
  // alone reads (a leading '+', hexadecimal).
  const char* last = text.data() + text.size();
  const std::from_chars_result r = std::from_chars(text.data(), last, *x);
  if (r.ec == std::errc() && r.ptr == last) return true;
  char* end = nullptr;
  *x = std::strtod(text.c_str(), &end);
  return !text.empty() && end == text.c_str() + text.size();
}

bool ParseRecord(const std::string& content, size_t num_columns, SampleRecord* record) {
  const std::vector<std::string> fields = Split(content, ',');
  if (fields.size() != num_columns + 3) return false;
  char* end = nullptr;
  record->index = std::strtoull(fields[0].c_str(), &end, 10);
  if (fields[0].empty() || *end != '\0') return false;
  if (fields[1] == "ok") {
    record->ok = true;
  } else if (fields[1] == "failed") {
    record->ok = false;
  } else {
    return false;
  }
  record->values.resize(num_columns);
  for (size_t i = 0; i < num_columns; ++i) {
    if (!ParseDouble(fields[2 + i], &record->values[i])) return false;
  }
  record->reason = DecodeReason(fields.back());
  return true;
}

void WriteAll(int fd, const std::string& data, const std::string& path) {
  size_t written = 0;
  while (written < data.size()) {
    const ssize_t n = ::write(fd, data.data() + written, data.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(SystemError("cannot write", path));
    }
    written += static_cast<size_t>(n);
  }
}

}  // namespace

uint32_t Crc32(const std::string& data) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  uint32_t crc = 0xFFFFFFFFu;
  for (unsigned char byte : data) crc = table[(crc ^ byte) & 0xFFu] ^ (crc >> 8);
  return crc ^ 0xFFFFFFFFu;
}

std::string FormatExact(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buffer[64];
  const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof buffer, x);
  return std::string(buffer, r.ptr);
}

std::string EncodeRecordLine(const SampleRecord& record, size_t num_columns) {
  std::string content = std::to_string(record.index) + (record.ok ? ",ok" : ",failed");
  for (size_t i = 0; i < num_columns; ++i) {
    content += ",";
    content += FormatExact(i < record.values.size() ? record.values[i] : std::nan(""));
  }
  content += "," + EncodeReason(record.reason);
  return content + "," + Hex8(Crc32(content)) + "\n";
}

bool IndexSet::Insert(uint64_t index) {
  if (index >= bits_.size()) bits_.resize(std::max<uint64_t>(index + 1, 2 * bits_.size()), false);
  if (bits_[index]) return false;
  bits_[index] = true;
  ++size_;
  return true;
}

LogReadReport ScanSampleLog(const std::string& path, const std::vector<std::string>& columns,
                            const std::string& fingerprint,
                            const std::function<void(SampleRecord&&)>& visit) {
  LogReadReport report;
  std::ifstream in(path, std::ios::binary);
  if (!in) return report;
  const std::string expected_header = HeaderContent(fingerprint, columns);
  IndexSet seen;
  bool header_seen = false;
  // A line that failed its checks: torn if it is the last one, else damaged. Which one is
  // known only when the next line (or the end of the file) is reached.
  bool pending_bad = false;
  uint64_t pending_next = 0;
  auto settle_pending = [&] {  // the bad line was not the last
    if (!pending_bad) return;
    pending_bad = false;
    if (!header_seen) throw std::runtime_error("the header of sample log '" + path + "' is damaged");
    ++report.corrupt_lines;
    report.valid_bytes = pending_next;  // keep the damaged line; cutting would lose later ones
  };
  auto complete_line = [&](const std::string& line, uint64_t next) {
    settle_pending();
    std::string content;
    const bool valid = CheckLine(line, &content);
    if (!header_seen) {
      if (!valid) {
        pending_bad = true;
        pending_next = next;
        return;
      }
      if (content != expected_header) {
        throw std::runtime_error("sample log '" + path +
                                 "' belongs to another study (its fingerprint or columns "
                                 "differ); use a new output folder or the same study");
      }
      header_seen = true;
      report.valid_bytes = next;
      return;
    }
    SampleRecord record;
    if (valid && ParseRecord(content, columns.size(), &record)) {
      if (seen.Insert(record.index)) {
        ++report.records;
        visit(std::move(record));
      } else {
        ++report.duplicates;
      }
      report.valid_bytes = next;
    } else {
      pending_bad = true;
      pending_next = next;
    }
  };

  std::vector<char> block(size_t{1} << 20);
  std::string buffer;     // bytes read and not yet consumed as lines
  uint64_t consumed = 0;  // file offset of buffer[0]
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const size_t got = static_cast<size_t>(in.gcount());
    if (got == 0) break;
    buffer.append(block.data(), got);
    size_t position = 0;
    for (;;) {
      const size_t newline = buffer.find('\n', position);
      if (newline == std::string::npos) break;
      complete_line(buffer.substr(position, newline - position), consumed + newline + 1);
      position = newline + 1;
    }
    buffer.erase(0, position);
    consumed += position;
  }
  if (!buffer.empty()) {  // a last line without its newline: torn by a kill
    settle_pending();
    report.torn_tail = true;
  } else if (pending_bad) {  // the last line is bad: torn
    report.torn_tail = true;
  }
  return report;
}

LogContents ReadSampleLog(const std::string& path, const std::vector<std::string>& columns,
                          const std::string& fingerprint) {
  LogContents out;
  out.report = ScanSampleLog(path, columns, fingerprint, [&](SampleRecord&& r) {
    const uint64_t index = r.index;
    out.records.emplace(index, std::move(r));
  });
  return out;
}

std::map<uint64_t, SampleRecord> MergeRecords(const std::vector<LogContents>& logs) {
  std::map<uint64_t, SampleRecord> out;
  for (const LogContents& log : logs) {
    for (const auto& [index, record] : log.records) out.emplace(index, record);
  }
  return out;
}

// --------------------------------------------------------------------------------- SampleLog

SampleLog::SampleLog(const std::string& path, std::vector<std::string> columns,
                     std::string fingerprint, Options options)
    : path_(path),
      columns_(std::move(columns)),
      fingerprint_(std::move(fingerprint)),
      options_(options) {
  if (fingerprint_.find_first_of(",\n\r") != std::string::npos) {
    throw std::invalid_argument("sample log fingerprint must not contain commas or newlines");
  }
  report_ = ScanSampleLog(path_, columns_, fingerprint_,
                          [this](SampleRecord&& r) { done_.Insert(r.index); });

  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(SystemError("cannot open", path_));
  // Cut a torn tail so the next record starts on a fresh line.
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw std::runtime_error(SystemError("cannot stat", path_));
  if (static_cast<uint64_t>(st.st_size) != report_.valid_bytes) {
    if (::ftruncate(fd_, static_cast<off_t>(report_.valid_bytes)) != 0) {
      throw std::runtime_error(SystemError("cannot truncate", path_));
    }
  }
  if (report_.valid_bytes == 0) {
    const std::string header = HeaderContent(fingerprint_, columns_);
    WriteAll(fd_, header + "," + Hex8(Crc32(header)) + "\n", path_);
  }
  Sync();
}

SampleLog::~SampleLog() {
  if (fd_ >= 0) {
    ::fdatasync(fd_);
    ::close(fd_);
  }
}

void SampleLog::Append(const SampleRecord& record) {
  const std::string line = EncodeRecordLine(record, columns_.size());
  std::lock_guard<std::mutex> lock(mutex_);
  if (done_.Contains(record.index)) return;
  WriteAll(fd_, line, path_);
  done_.Insert(record.index);
  const double now = NowSeconds();
  if (options_.fsync == FsyncPolicy::kEveryRecord ||
      (options_.fsync == FsyncPolicy::kPeriodic &&
       now - last_sync_s_ >= options_.fsync_interval_s)) {
    ::fdatasync(fd_);
    last_sync_s_ = now;
  }
}

void SampleLog::Sync() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (::fdatasync(fd_) != 0) throw std::runtime_error(SystemError("cannot sync", path_));
  last_sync_s_ = NowSeconds();
}

bool SampleLog::IsDone(uint64_t index) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_.Contains(index);
}

size_t SampleLog::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return done_.size();
}

std::map<uint64_t, SampleRecord> SampleLog::records() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return ReadSampleLog(path_, columns_, fingerprint_).records;
}

// ------------------------------------------------------------------------------------ table

namespace {

// A sorted run file of MergedLogs: records in binary (index, ok, reason length, reason,
// the values' bytes), written and read by this process only.
void AppendRunRecord(const SampleRecord& r, size_t num_columns, std::string* out) {
  const uint64_t index = r.index;
  const uint8_t ok = r.ok ? 1 : 0;
  const uint32_t length = static_cast<uint32_t>(r.reason.size());
  out->append(reinterpret_cast<const char*>(&index), sizeof index);
  out->append(reinterpret_cast<const char*>(&ok), sizeof ok);
  out->append(reinterpret_cast<const char*>(&length), sizeof length);
  out->append(r.reason);
  for (size_t i = 0; i < num_columns; ++i) {
    const double x = i < r.values.size() ? r.values[i] : std::nan("");
    out->append(reinterpret_cast<const char*>(&x), sizeof x);
  }
}

class RunReader {
 public:
  RunReader(const std::string& path, size_t num_columns)
      : path_(path), in_(path, std::ios::binary), num_columns_(num_columns) {
    if (!in_) throw std::runtime_error(SystemError("cannot read", path));
    record_.values.resize(num_columns);
    Next();
  }
  bool done() const { return done_; }
  const SampleRecord& record() const { return record_; }
  void Next() {
    uint64_t index = 0;
    if (!in_.read(reinterpret_cast<char*>(&index), sizeof index)) {
      done_ = true;
      return;
    }
    uint8_t ok = 0;
    uint32_t length = 0;
    in_.read(reinterpret_cast<char*>(&ok), sizeof ok);
    in_.read(reinterpret_cast<char*>(&length), sizeof length);
    record_.index = index;
    record_.ok = ok != 0;
    record_.reason.resize(length);
    in_.read(record_.reason.data(), length);
    in_.read(reinterpret_cast<char*>(record_.values.data()),
             static_cast<std::streamsize>(num_columns_ * sizeof(double)));
    if (!in_) throw std::runtime_error("temporary merge file '" + path_ + "' is damaged");
  }

 private:
  std::string path_;
  std::ifstream in_;
  size_t num_columns_;
  SampleRecord record_;
  bool done_ = false;
};

// Calls visit for the records of sorted runs in index order (a k-way merge).
void MergeRuns(const std::vector<std::string>& paths, size_t num_columns,
               const std::function<void(const SampleRecord&)>& visit) {
  std::vector<std::unique_ptr<RunReader>> readers;
  using Head = std::pair<uint64_t, size_t>;  // (index, reader)
  std::priority_queue<Head, std::vector<Head>, std::greater<Head>> heads;
  for (const std::string& p : paths) {
    readers.push_back(std::make_unique<RunReader>(p, num_columns));
    if (!readers.back()->done()) heads.emplace(readers.back()->record().index, readers.size() - 1);
  }
  while (!heads.empty()) {
    const size_t k = heads.top().second;
    heads.pop();
    visit(readers[k]->record());
    readers[k]->Next();
    if (!readers[k]->done()) heads.emplace(readers[k]->record().index, k);
  }
}

// Buffered appends to a new file, for runs and tables.
class OutFile {
 public:
  explicit OutFile(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error(SystemError("cannot create", path));
  }
  ~OutFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  OutFile(const OutFile&) = delete;
  OutFile& operator=(const OutFile&) = delete;
  void Write(const std::string& text) {
    buffer_ += text;
    if (buffer_.size() >= (size_t{1} << 20)) Flush();
  }
  void Flush() {
    WriteAll(fd_, buffer_, path_);
    buffer_.clear();
  }
  // Flushes, syncs and closes.
  void Close(bool sync) {
    Flush();
    if (sync) ::fdatasync(fd_);
    ::close(fd_);
    fd_ = -1;
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::string buffer_;
};

constexpr size_t kMaxRunsMerged = 128;

}  // namespace

// ------------------------------------------------------------------------------ MergedLogs

MergedLogs::MergedLogs(const std::vector<std::string>& logs, std::vector<std::string> columns,
                       const std::string& fingerprint, uint64_t samples,
                       const std::string& scratch_dir, size_t run_records)
    : columns_(std::move(columns)), scratch_dir_(scratch_dir) {
  if (run_records == 0) {
    run_records = std::max<size_t>(
        1024, (size_t{16} << 20) / (sizeof(SampleRecord) + 8 * columns_.size() + 64));
  }
  try {
    IndexSet seen;  // across logs: the first log that holds an index wins
    std::vector<SampleRecord> chunk;
    for (const std::string& log : logs) {
      ScanSampleLog(log, columns_, fingerprint, [&](SampleRecord&& r) {
        if (r.index >= samples || !seen.Insert(r.index)) return;
        chunk.push_back(std::move(r));
        ++size_;
        if (chunk.size() >= run_records) WriteRun(&chunk);
      });
    }
    if (runs_.empty()) {
      std::sort(chunk.begin(), chunk.end(),
                [](const SampleRecord& a, const SampleRecord& b) { return a.index < b.index; });
      memory_ = std::move(chunk);
      return;
    }
    if (!chunk.empty()) WriteRun(&chunk);
    // Merge the first runs into one until at most kMaxRunsMerged files stay open at once.
    while (runs_.size() > kMaxRunsMerged) {
      const std::vector<std::string> group(runs_.begin(), runs_.begin() + kMaxRunsMerged);
      const std::string merged = RunPath();
      {
        OutFile out(merged);
        std::string bytes;
        MergeRuns(group, columns_.size(), [&](const SampleRecord& r) {
          bytes.clear();
          AppendRunRecord(r, columns_.size(), &bytes);
          out.Write(bytes);
        });
        out.Close(false);
      }
      for (const std::string& p : group) std::remove(p.c_str());
      runs_.erase(runs_.begin(), runs_.begin() + kMaxRunsMerged);
      runs_.push_back(merged);
    }
  } catch (...) {
    for (const std::string& p : runs_) std::remove(p.c_str());
    throw;
  }
}

MergedLogs::~MergedLogs() {
  for (const std::string& p : runs_) std::remove(p.c_str());
}

std::string MergedLogs::RunPath() {
  return scratch_dir_ + "/samples.merge." + std::to_string(::getpid()) + "." +
         std::to_string(next_run_++) + ".tmp";
}

void MergedLogs::WriteRun(std::vector<SampleRecord>* chunk) {
  std::sort(chunk->begin(), chunk->end(),
            [](const SampleRecord& a, const SampleRecord& b) { return a.index < b.index; });
  const std::string path = RunPath();
  runs_.push_back(path);
  OutFile out(path);
  std::string bytes;
  for (const SampleRecord& r : *chunk) {
    bytes.clear();
    AppendRunRecord(r, columns_.size(), &bytes);
    out.Write(bytes);
  }
  out.Close(false);
  chunk->clear();
}

void MergedLogs::ForEach(const std::function<void(const SampleRecord&)>& visit) const {
  if (runs_.empty()) {
    for (const SampleRecord& r : memory_) visit(r);
    return;
  }
  MergeRuns(runs_, columns_.size(), visit);
}

// ------------------------------------------------------------------------------------ table

void WriteSampleTable(const std::string& path, const std::vector<std::string>& columns,
                      const std::map<uint64_t, SampleRecord>& records) {
  WriteSampleTable(path, columns, [&records](const std::function<void(const SampleRecord&)>& visit) {
    for (const auto& [index, record] : records) visit(record);
  });
}

void WriteSampleTable(
    const std::string& path, const std::vector<std::string>& columns,
    const std::function<void(const std::function<void(const SampleRecord&)>&)>& for_each) {
  std::string header = "index,status";
  for (const std::string& c : columns) header += "," + io::CsvFieldOneLine(c);
  header += ",reason\n";
  const std::string temporary = path + ".tmp";
  {
    OutFile out(temporary);
    out.Write(header);
    std::string text;
    for_each([&](const SampleRecord& record) {
      text = std::to_string(record.index) + (record.ok ? ",ok" : ",failed");
      for (size_t i = 0; i < columns.size(); ++i) {
        text += ",";
        text += FormatExact(i < record.values.size() ? record.values[i] : std::nan(""));
      }
      text += "," + io::CsvFieldOneLine(record.reason) + "\n";
      out.Write(text);
    });
    out.Close(true);
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    throw std::runtime_error(SystemError("cannot rename to", path));
  }
}

}  // namespace sepsim::optimize
