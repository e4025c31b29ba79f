// Measurement tables (calibration data files): CSV with a header of named columns and
// their units, read into plain data.
#pragma once

#include <string>
#include <vector>

namespace sepsim::io {

/// A measurement table: CSV, first non-comment line a header of `name {unit}` (or bare
/// name) cells, then rows of numbers; lines starting with '#' are comments (provenance).
struct MeasurementTable {
  std::string file;
  std::vector<std::string> comments;  ///< the '#' lines, without the '#'
  std::vector<std::string> names;     ///< column names without units
  std::vector<std::string> units;     ///< column units as written ("" when none)
  std::vector<std::vector<double>> rows;  ///< as written (file units); NaN kept
  std::vector<int> lines;             ///< 1-based line number of each row
  int header_line = 0;                ///< 1-based line of the header
  std::vector<int> header_columns;    ///< 1-based column (byte) where each name starts
  /// "file:line:column" of column `c`'s header cell, for the errors about that column.
  std::string HeaderAt(int c) const;
  int Column(const std::string& name) const;  ///< -1 when absent
};
/// @throws std::runtime_error "file:line: message" (cannot open, not a number, wrong count).
MeasurementTable ReadMeasurementTable(const std::string& file);
/// "file: no column 'NAME' (WHAT) in the header", with a did-you-mean from the header.
std::string MissingColumnMessage(const MeasurementTable& t, const std::string& name,
                                 const std::string& what);

}  // namespace sepsim::io
