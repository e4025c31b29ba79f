#include "optimize/sample_store.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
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

LogContents ReadSampleLog(const std::string& path, const std::vector<std::string>& columns,
                          const std::string& fingerprint) {
  LogContents out;
  std::ifstream in(path, std::ios::binary);
  if (!in) return out;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string data = buffer.str();

  const std::string expected_header = HeaderContent(fingerprint, columns);
  size_t position = 0;
  bool header_seen = false;
  while (position < data.size()) {
    const size_t newline = data.find('\n', position);
    const bool complete = newline != std::string::npos;
    const std::string line =
        data.substr(position, complete ? newline - position : std::string::npos);
    const size_t next = complete ? newline + 1 : data.size();
    const bool last = next >= data.size();
    std::string content;
    const bool valid = complete && CheckLine(line, &content);
    if (!header_seen) {
      if (!valid) {
        if (last) {  // a header torn by a kill right after creation: nothing was stored
          out.report.torn_tail = true;
          return out;
        }
        throw std::runtime_error("the header of sample log '" + path + "' is damaged");
      }
      if (content != expected_header) {
        throw std::runtime_error("sample log '" + path +
                                 "' belongs to another study (its fingerprint or columns "
                                 "differ); use a new output folder or the same study");
      }
      header_seen = true;
      out.report.valid_bytes = next;
      position = next;
      continue;
    }
    SampleRecord record;
    if (valid && ParseRecord(content, columns.size(), &record)) {
      if (out.records.count(record.index)) {
        ++out.report.duplicates;
      } else {
        out.records.emplace(record.index, std::move(record));
        ++out.report.records;
      }
      out.report.valid_bytes = next;
    } else if (last) {
      out.report.torn_tail = true;
    } else {
      ++out.report.corrupt_lines;
      out.report.valid_bytes = next;  // keep the damaged line; cutting would lose later ones
    }
    position = next;
  }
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
  LogContents existing = ReadSampleLog(path_, columns_, fingerprint_);
  records_ = std::move(existing.records);
  report_ = existing.report;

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
  if (records_.count(record.index)) return;
  WriteAll(fd_, line, path_);
  SampleRecord stored = record;
  stored.values.resize(columns_.size(), std::nan(""));
  records_.emplace(record.index, std::move(stored));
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
  return records_.count(index) > 0;
}

size_t SampleLog::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return records_.size();
}

std::map<uint64_t, SampleRecord> SampleLog::records() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return records_;
}

// ------------------------------------------------------------------------------------ table

void WriteSampleTable(const std::string& path, const std::vector<std::string>& columns,
                      const std::map<uint64_t, SampleRecord>& records) {
  std::string text = "index,status";
  for (const std::string& c : columns) text += "," + io::CsvFieldOneLine(c);
  text += ",reason\n";
  for (const auto& [index, record] : records) {
    text += std::to_string(index) + (record.ok ? ",ok" : ",failed");
    for (size_t i = 0; i < columns.size(); ++i) {
      text += ",";
      text += FormatExact(i < record.values.size() ? record.values[i] : std::nan(""));
    }
    text += "," + io::CsvFieldOneLine(record.reason) + "\n";
  }
  const std::string temporary = path + ".tmp";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error(SystemError("cannot create", temporary));
  try {
    WriteAll(fd, text, temporary);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::fdatasync(fd);
  ::close(fd);
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    throw std::runtime_error(SystemError("cannot rename to", path));
  }
}

}  // namespace sepsim::optimize
