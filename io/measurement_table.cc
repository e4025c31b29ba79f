#include "io/measurement_table.h"

#include <algorithm>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "io/text.h"
#include "io/units.h"

namespace sepsim::io {

int MeasurementTable::Column(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

std::string MeasurementTable::HeaderAt(int c) const {
  const int column = c >= 0 && c < static_cast<int>(header_columns.size()) ? header_columns[c] : 1;
  return file + ":" + std::to_string(header_line) + ":" + std::to_string(column);
}

MeasurementTable ReadMeasurementTable(const std::string& file) {
  std::ifstream stream(file, std::ios::binary);
  if (!stream) throw std::runtime_error(file + ": cannot open");
  std::ostringstream text;
  text << stream.rdbuf();
  if (std::optional<Utf8Fault> f = FindInvalidUtf8(text.str())) {
    throw std::runtime_error(file + ":" + std::to_string(f->line) + ":" + std::to_string(f->column) +
                             ": " + f->Message("a data file"));
  }
  std::istringstream in(text.str());
  MeasurementTable t;
  t.file = file;
  std::string line;
  int line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (Trim(line).empty()) continue;
    if (line[0] == '#') {
      t.comments.push_back(line.substr(1));
      continue;
    }
    std::vector<std::string> cells;
    {
      std::stringstream ss(line);
      std::string cell;
      while (std::getline(ss, cell, ',')) cells.push_back(Trim(cell));
      if (line.back() == ',') cells.push_back("");
    }
    if (!header) {
      header = true;
      t.header_line = line_no;
      size_t at = 0;
      for (const std::string& cell : cells) {
        // Column of the cell's first character (cells are trimmed; find from the last one).
        const size_t found = cell.empty() ? std::string::npos : line.find(cell, at);
        t.header_columns.push_back(static_cast<int>(found == std::string::npos ? at : found) + 1);
        if (found != std::string::npos) at = found + cell.size();
        std::string name = cell, unit;
        const auto open = cell.find('{');
        if (open != std::string::npos && cell.back() == '}') {
          name = Trim(cell.substr(0, open));
          unit = Trim(cell.substr(open + 1, cell.size() - open - 2));
        }
        if (name.empty())
          throw std::runtime_error(file + ":" + std::to_string(line_no) + ":" +
                                   std::to_string(t.header_columns.back()) + ": empty column name");
        t.names.push_back(name);
        t.units.push_back(unit);
      }
      continue;
    }
    if (cells.size() != t.names.size()) {
      throw std::runtime_error(file + ":" + std::to_string(line_no) + ": " +
                               std::to_string(cells.size()) + " values, the header has " +
                               std::to_string(t.names.size()) + " columns");
    }
    std::vector<double> row;
    for (size_t c = 0; c < cells.size(); ++c) {
      char* end = nullptr;
      const double v = std::strtod(cells[c].c_str(), &end);
      if (cells[c].empty() || *end != '\0') {
        throw std::runtime_error(file + ":" + std::to_string(line_no) + ": column '" +
                                 t.names[c] + "': not a number: '" + cells[c] + "'");
      }
      row.push_back(v);
    }
    t.rows.push_back(std::move(row));
    t.lines.push_back(line_no);
  }
  if (!header) {
    throw std::runtime_error(file + ":" + std::to_string(std::max(line_no, 1)) +
                             ": no header line (a line of column names, 'name {unit}')");
  }
  if (t.rows.empty()) throw std::runtime_error(t.HeaderAt(0) + ": no data rows after the header");
  return t;
}

std::string MissingColumnMessage(const MeasurementTable& t, const std::string& name,
                                 const std::string& what) {
  std::string msg = t.HeaderAt(0) + ": no column '" + name + "' (" + what + ") in the header";
  const std::string s = ClosestMatch(name, t.names);
  if (!s.empty()) msg += " (did you mean '" + s + "'?)";
  return msg;
}

}  // namespace sepsim::io
