// Helpers shared by the environment unit tests: reference-table reading, the tolerance
// implied by a printed number, and derivative checks. Test-only (no .cc, not in the library).
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sim/core/scalar.h"

namespace sepsim::sim::testing {

/// Folder of the third-party reference data (never copied into the project).
inline std::string SharedDataDir() { return SEPSIM_SHARED_DATA_DIR; }

inline bool SharedDataPresent() { return std::filesystem::is_directory(SharedDataDir()); }

/// A CSV table: '#' lines are comments, the first other line names the columns. Cells
/// are kept as printed, so a test can tell how many digits the source gave.
struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::map<std::string, std::string>> rows;
};

inline CsvTable ReadCsv(const std::string& path) {
  CsvTable table;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot open " << path;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (line.back() == ',') cells.push_back("");
    if (table.columns.empty()) {
      table.columns = cells;
      continue;
    }
    std::map<std::string, std::string> row;
    for (size_t i = 0; i < table.columns.size() && i < cells.size(); ++i)
      row[table.columns[i]] = cells[i];
    table.rows.push_back(row);
  }
  return table;
}

/// Half a unit in the last printed digit of `printed` ("1.278E+5" → 50, "101325" → 0.5,
/// "0.3639178" → 5e-8): the rounding error of a correctly rounded table entry.
inline double HalfUnitInLastDigit(const std::string& printed) {
  std::string mantissa = printed;
  int exponent = 0;
  const size_t e = printed.find_first_of("eE");
  if (e != std::string::npos) {
    mantissa = printed.substr(0, e);
    exponent = std::stoi(printed.substr(e + 1));
  }
  const size_t dot = mantissa.find('.');
  const int decimals = dot == std::string::npos ? 0 : static_cast<int>(mantissa.size() - dot - 1);
  return 0.5 * std::pow(10.0, exponent - decimals);
}

/// Jet with value x and derivative 1 in slot `slot`.
inline Jet8 Seed(double x, int slot = 0) { return Jet8(x, slot); }

/// Central difference (f(x + δ) − f(x − δ)) / 2δ of a scalar function of a scalar.
template <typename F>
double CentralDifference(const F& f, double x, double step) {
  return (f(x + step) - f(x - step)) / (2.0 * step);
}

/// Second-order one-sided difference (−3f(x) + 4f(x ± δ) − f(x ± 2δ)) / (±2δ); `step`
/// carries the side (positive: forward).
template <typename F>
double OneSidedDifference(const F& f, double x, double step) {
  return (-3.0 * f(x) + 4.0 * f(x + step) - f(x + 2.0 * step)) / (2.0 * step);
}

}  // namespace sepsim::sim::testing
