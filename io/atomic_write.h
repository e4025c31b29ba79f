// Output files that a reader never sees half written.
//
// Every output is written to a temporary file beside it ("NAME.tmp", same folder, so the
// rename stays inside one file system) and renamed over NAME when complete. rename(2)
// replaces the name in one step: a process killed at any point (SIGKILL included) leaves
// either the previous complete file or the new complete one, never a truncated file, at
// worst a stray NAME.tmp that the next write replaces. No fsync: the guarantee is against
// the death of the process, not against a crash of the machine.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace sepsim::io {

/// An output file under construction. Write through stream(), then Commit(); a file not
/// committed (an exception, an early return) is removed and NAME is left as it was.
class AtomicOutputFile {
 public:
  /// Creates NAME.tmp. @throws std::runtime_error naming the file when it cannot be created
  explicit AtomicOutputFile(std::filesystem::path path);
  ~AtomicOutputFile();
  AtomicOutputFile(const AtomicOutputFile&) = delete;
  AtomicOutputFile& operator=(const AtomicOutputFile&) = delete;

  std::ostream& stream() { return out_; }
  /// Flushes, closes and renames into place.
  /// @throws std::runtime_error naming the file when writing or renaming failed
  void Commit();

 private:
  std::filesystem::path path_;
  std::filesystem::path temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Writes `text` to `path` through AtomicOutputFile.
/// @throws std::runtime_error naming the file when it cannot be created, written or renamed
void WriteFileAtomic(const std::filesystem::path& path, const std::string& text);

}  // namespace sepsim::io
