#include "io/atomic_write.h"

#include <stdexcept>
#include <system_error>
#include <utility>

namespace sepsim::io {

AtomicOutputFile::AtomicOutputFile(std::filesystem::path path)
    : path_(std::move(path)), temporary_(path_.string() + ".tmp") {
  out_.open(temporary_, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error(temporary_.string() + ": cannot create");
}

AtomicOutputFile::~AtomicOutputFile() {
  if (committed_) return;
  out_.close();
  std::error_code ec;
  std::filesystem::remove(temporary_, ec);  // nothing to report from a destructor
}

void AtomicOutputFile::Commit() {
  out_.flush();
  const bool written = static_cast<bool>(out_);
  out_.close();
  if (!written || out_.fail()) throw std::runtime_error(temporary_.string() + ": write failed");
  std::error_code ec;
  std::filesystem::rename(temporary_, path_, ec);
  if (ec) throw std::runtime_error(path_.string() + ": cannot rename into place: " + ec.message());
  committed_ = true;
}

void WriteFileAtomic(const std::filesystem::path& path, const std::string& text) {
  AtomicOutputFile file(path);
  file.stream() << text;
  file.Commit();
}

}  // namespace sepsim::io
