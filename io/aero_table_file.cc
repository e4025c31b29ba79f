#include "io/aero_table_file.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <system_error>

#include <yaml-cpp/yaml.h>

#include "io/atomic_write.h"
#include "io/daveml_reader.h"
#include "io/text.h"

namespace sepsim::io {
namespace {

[[noreturn]] void Fail(const std::string& file, const YAML::Node& n, const std::string& msg) {
  std::ostringstream os;
  os << file;
  // Without a mark (an empty document) the error is about the file as a whole: its start.
  if (n && n.Mark().line >= 0) os << ":" << n.Mark().line + 1 << ":" << n.Mark().column + 1;
  else os << ":1:1";
  os << ": " << msg;
  throw AeroTableError(os.str());
}

std::string Str(const std::string& file, const YAML::Node& parent, const char* key, bool required) {
  const YAML::Node n = parent[key];
  if (!n) {
    if (required) Fail(file, parent, "missing key '" + std::string(key) + "'");
    return "";
  }
  if (!n.IsScalar()) Fail(file, n, "'" + std::string(key) + "' must be a text");
  return n.as<std::string>();
}

// A number list is a YAML sequence, or a text of numbers separated by blanks, commas or line
// breaks (a literal block `values: |`, what the exporter writes: yaml-cpp makes one string of
// it instead of a node per number, ten times faster on the HL-20 tables). In a literal block
// the text's k-th line is the file's line after the `|` plus k, indented, so a bad number is
// reported at its own line and column; in any other scalar, at the scalar.
struct NumberText {
  const std::string& file;
  const std::string& text;  ///< the whole file
};

// Line `line0` (0-based) of `text`: its start offset, or npos.
size_t LineStart(const std::string& text, int line0) {
  size_t pos = 0;
  for (int k = 0; k < line0; ++k) {
    pos = text.find('\n', pos);
    if (pos == std::string::npos) return pos;
    ++pos;
  }
  return pos;
}

std::vector<double> NumbersInText(const NumberText& src, const YAML::Node& n, const std::string& what) {
  const std::string s = n.as<std::string>();
  const YAML::Mark mark = n.Mark();
  const bool literal = mark.pos >= 0 && static_cast<size_t>(mark.pos) < src.text.size() &&
                       src.text[static_cast<size_t>(mark.pos)] == '|';
  // The block's content lines start on the file line after the indicator.
  size_t line_start = literal ? LineStart(src.text, mark.line + 1) : std::string::npos;
  int line = 0;  // content line, 0-based
  std::vector<double> v;
  size_t i = 0, content_line_begin = 0;
  auto fail = [&](size_t at, const std::string& msg) {
    std::ostringstream os;
    os << src.file;
    if (literal && line_start != std::string::npos) {
      size_t indent = 0;
      while (line_start + indent < src.text.size() && src.text[line_start + indent] == ' ') ++indent;
      os << ":" << mark.line + 2 + line << ":" << indent + (at - content_line_begin) + 1;
    } else {
      os << ":" << mark.line + 1 << ":" << mark.column + 1;
    }
    os << ": " << what << ": " << msg;
    throw AeroTableError(os.str());
  };
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
      content_line_begin = i;
      if (line_start != std::string::npos) {
        line_start = src.text.find('\n', line_start);
        if (line_start != std::string::npos) ++line_start;
      }
      continue;
    }
    if (c == ' ' || c == '\t' || c == ',' || c == '\r') {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != ',' && s[j] != '\n' && s[j] != '\r') ++j;
    const std::string word = s.substr(i, j - i);
    const char* first = s.data() + i;
    // from_chars takes no leading '+'; skipped before a digit or point only ("+-6" is no number).
    if (*first == '+' && j > i + 1 && (std::isdigit(static_cast<unsigned char>(first[1])) || first[1] == '.')) ++first;
    double x = 0.0;
    const std::from_chars_result r = std::from_chars(first, s.data() + j, x);
    if (r.ec == std::errc::result_out_of_range) fail(i, "'" + word + "' is out of the range of a double");
    if (r.ec != std::errc() || r.ptr != s.data() + j) fail(i, "'" + word + "' is not a number");
    if (!std::isfinite(x)) fail(i, "'" + word + "' is not a finite number");
    v.push_back(x);
    i = j;
  }
  return v;
}

// `parent`: the section that should hold the list, where a missing list is reported.
std::vector<double> Numbers(const NumberText& src, const YAML::Node& parent, const char* key,
                            const std::string& what) {
  const std::string& file = src.file;
  const YAML::Node n = parent[key];
  if (n && n.IsScalar()) return NumbersInText(src, n, what);
  if (!n || !n.IsSequence()) Fail(file, n && n.Mark().line >= 0 ? n : parent, what + " must be a list of numbers");
  std::vector<double> v;
  v.reserve(n.size());
  for (const YAML::Node& x : n) {
    try {
      v.push_back(x.as<double>());
    } catch (const YAML::Exception&) {
      Fail(file, x, what + ": '" + x.as<std::string>("?") + "' is not a number");
    }
  }
  return v;
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') { out += "\\n"; continue; }
    out += c;
  }
  return out + "\"";
}

}  // namespace

sim::TableSet ReadAeroTableString(const std::string& text, const std::string& file) {
  if (std::optional<Utf8Fault> f = FindInvalidUtf8(text)) {
    throw AeroTableError(file + ":" + std::to_string(f->line) + ":" + std::to_string(f->column) +
                         ": " + f->Message("a table file"));
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw AeroTableError(file + ":" + std::to_string(e.mark.line + 1) + ":" +
                         std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) Fail(file, root, "a table file is a YAML map (see sim/aero/TABLES.md)");
  const std::string format = Str(file, root, "format", true);
  if (format != "sepsim-table 1") Fail(file, root["format"], "format '" + format + "' is not 'sepsim-table 1'");
  for (const auto& kv : root) {
    const std::string k = kv.first.as<std::string>();
    if (k != "format" && k != "name" && k != "description" && k != "provenance" && k != "interpolation" &&
        k != "out_of_range" && k != "axes" && k != "outputs" && k != "damping_reference")
      Fail(file, kv.first, "unknown key '" + k + "'");
  }
  const NumberText src{file, text};
  sim::TableSet set;
  set.name = Str(file, root, "name", true);
  set.description = Str(file, root, "description", false);
  const YAML::Node prov = root["provenance"];
  if (!prov || !prov.IsMap()) Fail(file, root, "missing map 'provenance' (source, method, …)");
  for (const auto& kv : prov) set.provenance.emplace_back(kv.first.as<std::string>(), kv.second.as<std::string>(""));
  if (!prov["source"] || !prov["method"]) Fail(file, prov, "provenance needs 'source' and 'method'");
  const std::string interp = Str(file, root, "interpolation", true);
  if (!sim::ParseInterpolation(interp, &set.interpolation))
    Fail(file, root["interpolation"], "interpolation '" + interp + "' is not linear or cubic");
  const std::string oor = Str(file, root, "out_of_range", true);
  if (!sim::ParseOutOfRange(oor, &set.out_of_range))
    Fail(file, root["out_of_range"], "out_of_range '" + oor + "' is not clamp or error");
  if (const YAML::Node d = root["damping_reference"]) {
    // {units: ft|m, span: N, chord: N}: the lengths the damping outputs are normalised by.
    if (!d.IsMap()) Fail(file, d, "damping_reference must be a map {units: ft|m, span: N, chord: N}");
    for (const auto& kv : d) {
      const std::string k = kv.first.as<std::string>();
      if (k != "units" && k != "span" && k != "chord") Fail(file, kv.first, "damping_reference: unknown key '" + k + "'");
    }
    const std::string units = Str(file, d, "units", true);
    double metre = 0.0;
    if (units == "ft" || units == "f") metre = 0.3048;
    else if (units == "m") metre = 1.0;
    else Fail(file, d["units"], "damping_reference.units '" + units + "' is not ft, f or m");
    for (const char* key : {"span", "chord"}) {
      const YAML::Node n = d[key];
      if (!n) Fail(file, d, "damping_reference: missing key '" + std::string(key) + "'");
      double v = 0.0;
      try {
        v = n.as<double>();
      } catch (const YAML::Exception&) {
        Fail(file, n, "damping_reference." + std::string(key) + ": '" + n.as<std::string>("?") + "' is not a number");
      }
      if (!(v > 0.0) || !std::isfinite(v)) Fail(file, n, "damping_reference." + std::string(key) + " must be positive");
      (std::string(key) == "span" ? set.damping_span : set.damping_chord) = v * metre;
    }
  }
  const YAML::Node axes = root["axes"];
  if (!axes || !axes.IsSequence() || axes.size() == 0) Fail(file, root, "'axes' must be a non-empty list");
  for (const YAML::Node& a : axes) {
    sim::TableAxis ax;
    ax.name = Str(file, a, "name", true);
    ax.units = Str(file, a, "units", true);
    ax.breakpoints = Numbers(src, a, "breakpoints", "axis '" + ax.name + "' breakpoints");
    set.axes.push_back(ax);
  }
  const YAML::Node outs = root["outputs"];
  if (!outs || !outs.IsSequence() || outs.size() == 0) Fail(file, root, "'outputs' must be a non-empty list");
  for (const YAML::Node& o : outs) {
    sim::TableSet::Output out;
    out.name = Str(file, o, "name", true);
    out.units = Str(file, o, "units", true);
    if (set.FindOutput(out.name) >= 0) Fail(file, o, "output '" + out.name + "' appears twice");
    try {
      out.table = sim::GriddedTable::Create(set.name + "." + out.name, set.axes,
                                            Numbers(src, o, "values", "output '" + out.name + "' values"),
                                            set.interpolation, set.out_of_range);
    } catch (const std::invalid_argument& e) {
      Fail(file, o, e.what());
    }
    set.outputs.push_back(std::move(out));
  }
  return set;
}

sim::TableSet ReadAeroTableFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw AeroTableError(path + ": cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ReadAeroTableString(ss.str(), path);
}

std::string AeroTableToString(const sim::TableSet& set) {
  bool source = false, method = false;
  for (const auto& [k, v] : set.provenance) {
    source |= k == "source";
    method |= k == "method";
  }
  if (!source || !method) throw AeroTableError("table '" + set.name + "': provenance needs 'source' and 'method'");
  std::ostringstream os;
  os << "# sepsim aerodynamic table (format: sim/aero/TABLES.md)\n";
  os << "format: sepsim-table 1\n";
  os << "name: " << Quote(set.name) << "\n";
  if (!set.description.empty()) os << "description: " << Quote(set.description) << "\n";
  os << "provenance:\n";
  for (const auto& [k, v] : set.provenance) os << "  " << k << ": " << Quote(v) << "\n";
  os << "interpolation: " << sim::ToString(set.interpolation) << "\n";
  os << "out_of_range: " << sim::ToString(set.out_of_range) << "\n";
  if (set.damping_span > 0.0 || set.damping_chord > 0.0) {
    os << "damping_reference:  # the damping outputs are per p*span/2V, q*chord/2V, r*span/2V\n";
    os << "  units: ft\n  span: " << Num(set.damping_span / 0.3048, 12) << "\n  chord: "
       << Num(set.damping_chord / 0.3048, 12) << "\n";
  }
  os << "axes:  # values below are row-major: the last axis varies fastest\n";
  for (const sim::TableAxis& a : set.axes) {
    os << "  - name: " << Quote(a.name) << "\n    units: " << Quote(a.units) << "\n    breakpoints: [";
    for (size_t i = 0; i < a.breakpoints.size(); ++i) os << (i ? ", " : "") << Num(a.breakpoints[i], 12);
    os << "]\n";
  }
  os << "outputs:\n";
  const size_t row = set.axes.empty() ? 1 : set.axes.back().breakpoints.size();
  for (const sim::TableSet::Output& o : set.outputs) {
    // A literal block of numbers, a row of the last axis per line (read ten times faster
    // than a YAML list).
    os << "  - name: " << Quote(o.name) << "\n    units: " << Quote(o.units) << "\n    values: |";
    const std::vector<double>& v = o.table.values();
    for (size_t i = 0; i < v.size(); ++i) {
      os << (i % row == 0 ? "\n      " : " ") << Num(v[i], 12);
    }
    os << "\n";
  }
  return os.str();
}

void WriteAeroTableFile(const sim::TableSet& set, const std::string& path) {
  try {
    WriteFileAtomic(path, AeroTableToString(set));
  } catch (const std::runtime_error& e) {
    throw AeroTableError(e.what());
  }
}

namespace {

// One read per database file and process: bodies that name the same file (the
// three-element case: three bodies on the HL-20, 25–45 ms to read each) share the
// immutable model, and so do the specialisations cached per model. The key includes the
// file's size and modification time, so a file rewritten during the process is read again.
// The last kKeep models read stay loaded after their last user is gone, so a process that
// loads scenarios one after another (a notebook, the fuzz targets, Python threads) reads
// each file once, not once per scenario (the HL-20 tables: 2.4 MB of YAML).
template <typename Model, typename Read>
std::shared_ptr<const Model> SharedDatabase(const std::string& path, Read&& read) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  const auto time = std::filesystem::last_write_time(path, ec);
  if (ec) return std::make_shared<const Model>(read(path));  // the reader reports the error
  const std::string key = path + "\n" + std::to_string(size) + "\n" +
                          std::to_string(time.time_since_epoch().count());
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<const Model>> cache;
  {
    std::lock_guard<std::mutex> lock(mutex);
    if (auto it = cache.find(key); it != cache.end())
      if (std::shared_ptr<const Model> model = it->second.lock()) return model;
  }
  auto model = std::make_shared<const Model>(read(path));  // outside the lock (slow)
  std::lock_guard<std::mutex> lock(mutex);
  std::weak_ptr<const Model>& slot = cache[key];
  if (std::shared_ptr<const Model> other = slot.lock()) return other;  // another thread won
  slot = model;
  constexpr size_t kKeep = 16;
  static std::deque<std::shared_ptr<const Model>> recent;
  recent.push_back(model);
  if (recent.size() > kKeep) recent.pop_front();
  return model;
}

}  // namespace

std::shared_ptr<const sim::TableSet> LoadAeroIncrement(std::string* file, const std::string& base_dir) {
  std::filesystem::path q(*file);
  if (q.is_relative() && !base_dir.empty()) q = std::filesystem::path(base_dir) / q;
  *file = std::filesystem::absolute(q).lexically_normal().string();
  return SharedDatabase<sim::TableSet>(*file, [](const std::string& f) { return ReadAeroTableFile(f); });
}

void LoadAeroDatabase(sim::AeroProblem* a, const std::string& base_dir) {
  using Model = sim::AeroProblem::Model;
  if (a->model != Model::kTable && a->model != Model::kDaveml) return;
  std::filesystem::path p(a->database_file);
  if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
  a->database_file = std::filesystem::absolute(p).lexically_normal().string();
  if (a->model == Model::kTable) {
    a->table = SharedDatabase<sim::TableSet>(a->database_file, [](const std::string& f) { return ReadAeroTableFile(f); });
    a->increment_tables.clear();
    for (std::string& file : a->increment_files)
      a->increment_tables.push_back(LoadAeroIncrement(&file, base_dir));
  } else
    a->daveml = SharedDatabase<sim::DavemlModel>(a->database_file, [](const std::string& f) { return ReadDavemlFile(f); });
}

}  // namespace sepsim::io
