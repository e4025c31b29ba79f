// Our aerodynamic table file format (YAML, "sepsim-table 1"; documented in
// sim/aero/TABLES.md): one grid (axes with names, units and breakpoints), several outputs
// on it (values row-major, last axis fastest), interpolation and out-of-range policy, and
// the provenance (source, how it was made) written in the file.
//
// Also the loader that attaches a body's aero database (a table or a DAVE-ML model) to
// its AeroProblem, so sim/ never parses files.
#pragma once

#include <stdexcept>
#include <string>

#include "sim/aero/table.h"
#include "sim/problem/problem.h"

namespace sepsim::io {

class AeroTableError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Read a table file. @throws AeroTableError "file:line:column: message"
sim::TableSet ReadAeroTableFile(const std::string& path);
/// The same from text (`file_name` for messages).
sim::TableSet ReadAeroTableString(const std::string& text, const std::string& file_name);

/// The file text of a table set (numbers with 12 significant digits, one row of the last
/// axis per line). Requires provenance entries "source" and "method".
/// @throws AeroTableError when the provenance is missing
std::string AeroTableToString(const sim::TableSet& set);
/// Write AeroTableToString to `path`. @throws AeroTableError on I/O errors
void WriteAeroTableFile(const sim::TableSet& set, const std::string& path);

/// Load a.database_file into a.table (model kTable) or a.daveml (model kDaveml); a relative
/// path is taken relative to `base_dir` (the scenario's folder). No-op for other models.
/// A file is read once per process and the model shared (immutable) by every body that
/// names it, until the file's size or modification time changes.
/// @throws AeroTableError or DavemlError naming the file
/// (Model kTable: also each of a.increment_files into a.increment_tables.)
void LoadAeroDatabase(sim::AeroProblem* a, const std::string& base_dir);

/// One increment table of a table model: `file` resolved against `base_dir` (made
/// absolute in place) and read (shared like LoadAeroDatabase's). @throws AeroTableError
std::shared_ptr<const sim::TableSet> LoadAeroIncrement(std::string* file, const std::string& base_dir);

}  // namespace sepsim::io
