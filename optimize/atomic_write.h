// Output files that a reader never sees half written.
#pragma once

#include <filesystem>
#include <string>

namespace sepsim::optimize {

/// Writes `text` to `path` through a temporary file ("PATH.tmp") and a rename, so that the
/// file is either the old one or the whole new one.
/// @throws std::runtime_error naming the file when it cannot be created, written or renamed
void WriteFileAtomic(const std::filesystem::path& path, const std::string& text);

}  // namespace sepsim::optimize
