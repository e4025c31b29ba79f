#include "io/yaml_reader.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "io/text.h"

namespace sepsim::io {

namespace {

std::string WithArticle(const std::string& noun) {
  const char c = noun.empty() ? 'x' : noun[0];
  const bool vowel = c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u';
  return (vowel ? "an " : "a ") + noun;
}

std::string DescribeNode(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a section (key: value pairs)";
  return "'" + node.Scalar() + "'";
}

// Finds the value of `key` in a map node (first occurrence); undefined if absent.
YAML::Node FindValue(const YAML::Node& map, const std::string& key) {
  if (!map.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  for (YAML::const_iterator it = map.begin(); it != map.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == key) return it->second;
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

bool StartsWithPath(const std::string& path, const std::string& prefix) {
  if (path.size() < prefix.size() || path.compare(0, prefix.size(), prefix) != 0) return false;
  return path.size() == prefix.size() || path[prefix.size()] == '.' || path[prefix.size()] == '[';
}

std::string SectionName(const std::string& path) {
  return path.empty() ? "the top level" : path;
}

}  // namespace

// ---------------------------------------------------------------------------- diagnostics

std::string Diagnostic::ToString() const {
  std::ostringstream s;
  s << location;
  if (line > 0) s << ":" << line << ":" << column;
  s << ": " << message;
  return s.str();
}

std::string FormatDiagnostics(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const Diagnostic& d : diagnostics) {
    if (!out.empty()) out += "\n";
    out += d.ToString();
  }
  return out;
}

LoadError::LoadError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(FormatDiagnostics(diagnostics)), diagnostics_(std::move(diagnostics)) {}

std::optional<Override> ParseOverride(const std::string& assignment, std::string* error) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    if (error) *error = "expected PATH=VALUE, got '" + assignment + "'";
    return std::nullopt;
  }
  return Override{TrimBlanks(assignment.substr(0, eq)), TrimBlanks(assignment.substr(eq + 1))};
}

YAML::Node LoadYamlFile(const std::string& file, const std::string& what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw LoadError({Diagnostic{file, 0, 0, "cannot open " + what}});
  std::ostringstream text;
  text << in.rdbuf();
  if (std::optional<Utf8Fault> f = FindInvalidUtf8(text.str())) {
    throw LoadError({Diagnostic{file, f->line, f->column, f->Message(what)}});
  }
  try {
    return YAML::Load(text.str());
  } catch (const YAML::ParserException& e) {
    throw LoadError({Diagnostic{file, e.mark.line + 1, e.mark.column + 1, e.msg}});
  }
}

void ReadContext::Error(const YAML::Mark& mark, const std::string& path,
                        const std::string& message) {
  if (const Override* o = OverrideFor(path)) {
    OverrideError(*o, message);
    return;
  }
  Diagnostic d;
  d.location = file_;
  // Without a mark (an empty document, a section absent up to the top) the error is about
  // the file as a whole: located at its start.
  d.line = mark.line >= 0 ? mark.line + 1 : 1;
  d.column = mark.line >= 0 ? mark.column + 1 : 1;
  d.message = message;
  diagnostics_.push_back(std::move(d));
}

void ReadContext::SubtreeError(const YAML::Mark& mark, const std::string& path,
                               const std::string& message) {
  for (const Override& o : overrides_) {
    if (StartsWithPath(o.path, path)) {
      OverrideError(o, message);
      return;
    }
  }
  Error(mark, path, message);
}

void ReadContext::OverrideError(const Override& o, const std::string& message) {
  diagnostics_.push_back(Diagnostic{"--set " + o.Text(), 0, 0, message});
}

void ReadContext::ThrowIfErrors() const {
  if (diagnostics_.empty()) return;
  std::vector<Diagnostic> sorted = diagnostics_;
  // File diagnostics in file order, then the overrides; within a line, by column.
  std::stable_sort(sorted.begin(), sorted.end(), [this](const Diagnostic& a, const Diagnostic& b) {
    const bool a_file = a.location == file_, b_file = b.location == file_;
    if (a_file != b_file) return a_file;
    if (!a_file) return false;
    return std::make_pair(a.line, a.column) < std::make_pair(b.line, b.column);
  });
  throw LoadError(std::move(sorted));
}

const Override* ReadContext::OverrideFor(const std::string& path) const {
  // The last override wins, as it does when applied.
  for (auto it = overrides_.rbegin(); it != overrides_.rend(); ++it) {
    if (StartsWithPath(path, it->path)) return &*it;
  }
  for (const auto& [created, index] : created_) {
    if (StartsWithPath(path, created)) return &overrides_[index];
  }
  return nullptr;
}

std::string ChildPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

// ----------------------------------------------------------------------------- quantities

std::optional<double> ReadQuantity(ReadContext* context, const YAML::Node& node,
                                   const std::string& path, const Dimension& expected) {
  const std::string wanted = WithArticle(DimensionName(expected));
  if (!node.IsScalar()) {
    context->Error(node.Mark(), path,
                   path + ": expected " + wanted + ", got " + DescribeNode(node));
    return std::nullopt;
  }
  const std::string& text = node.Scalar();
  const char first = text.empty() ? ' ' : text[0];
  if (!(std::isdigit(static_cast<unsigned char>(first)) || first == '-' || first == '+' ||
        first == '.')) {
    context->Error(node.Mark(), path,
                   path + ": expected " + wanted + " (a number with an optional unit), got '" +
                       text + "'");
    return std::nullopt;
  }
  QuantityOptions options;
  if (expected == dim::kAngle) options.bare_unit = context->bare_angle_unit;
  QuantityResult r = ParseQuantity(text, expected, options);
  if (!r) {
    context->Error(node.Mark(), path, path + ": " + r.error);
    return std::nullopt;
  }
  return r.value;
}

// ----------------------------------------------------------------------------- MapReader

MapReader::MapReader(ReadContext* context, YAML::Node node, std::string path)
    : context_(context), node_(std::move(node)), path_(std::move(path)) {
  if (!node_.IsDefined() || node_.IsNull()) return;
  if (!node_.IsMap()) {
    context_->Error(node_.Mark(), path_,
                    SectionName(path_) + ": expected a section (key: value pairs), got " +
                        DescribeNode(node_));
    return;
  }
  is_map_ = true;
}

void MapReader::Known(std::initializer_list<const char*> keys) {
  for (const char* k : keys) known_.emplace_back(k);
}

YAML::Node MapReader::Node(const std::string& key) {
  known_.push_back(key);
  if (!is_map_) return YAML::Node(YAML::NodeType::Undefined);
  return FindValue(node_, key);
}

bool MapReader::Has(const std::string& key) {
  YAML::Node v = Node(key);
  return v.IsDefined() && !v.IsNull();
}

YAML::Mark MapReader::MarkOf(const std::string& key) {
  YAML::Node v = Node(key);
  return v.IsDefined() && v.Mark().line >= 0 ? v.Mark() : mark();
}

void MapReader::MissingKey(const std::string& key) {
  // A present key with an empty value is "missing" too, located at the key's value.
  context_->Error(MarkOf(key), path_,
                  "missing required key '" + key + "' in " + SectionName(path_));
}

void MapReader::Error(const std::string& key, const std::string& message) {
  YAML::Node v = Node(key);
  context_->Error(v.IsDefined() ? v.Mark() : mark(),
                  v.IsDefined() ? ChildPath(path_, key) : path_, message);
}

std::optional<double> MapReader::Quantity(const std::string& key, const Dimension& d) {
  YAML::Node v = Node(key);
  if (!v.IsDefined() || v.IsNull()) return std::nullopt;
  return ReadQuantity(context_, v, ChildPath(path_, key), d);
}

double MapReader::Quantity(const std::string& key, const Dimension& d, double default_si) {
  std::optional<double> q = Quantity(key, d);
  return q ? *q : default_si;
}

std::optional<double> MapReader::RequiredQuantity(const std::string& key, const Dimension& d) {
  if (!Has(key)) {
    MissingKey(key);
    return std::nullopt;
  }
  return Quantity(key, d);
}

std::optional<std::vector<double>> MapReader::ReadList(const std::string& key,
                                                       const Dimension& d, size_t n) {
  YAML::Node v = Node(key);
  if (!v.IsDefined() || v.IsNull()) return std::nullopt;
  const std::string path = ChildPath(path_, key);
  const std::string what = std::to_string(n) + " values (" + DimensionName(d) + ")";
  if (!v.IsSequence()) {
    context_->Error(v.Mark(), path,
                    path + ": expected a list of " + what + ", got " + DescribeNode(v));
    return std::nullopt;
  }
  if (v.size() != n) {
    context_->Error(v.Mark(), path,
                    path + ": expected a list of " + what + ", got " + std::to_string(v.size()) +
                        (v.size() == 1 ? " element" : " elements"));
    return std::nullopt;
  }
  std::vector<double> out(n, 0.0);
  bool ok = true;
  for (size_t i = 0; i < n; ++i) {
    std::optional<double> q =
        ReadQuantity(context_, v[i], path + "[" + std::to_string(i) + "]", d);
    if (q) {
      out[i] = *q;
    } else {
      ok = false;
    }
  }
  if (!ok) return std::nullopt;
  return out;
}

std::optional<std::string> MapReader::ScalarText(const std::string& key, const char* expected) {
  YAML::Node v = Node(key);
  if (!v.IsDefined() || v.IsNull()) return std::nullopt;
  if (!v.IsScalar()) {
    const std::string path = ChildPath(path_, key);
    context_->Error(v.Mark(), path,
                    path + ": expected " + expected + ", got " + DescribeNode(v));
    return std::nullopt;
  }
  return v.Scalar();
}

std::optional<std::string> MapReader::String(const std::string& key) {
  return ScalarText(key, "a text value");
}

std::string MapReader::String(const std::string& key, const std::string& default_value) {
  std::optional<std::string> s = String(key);
  return s ? *s : default_value;
}

std::optional<std::string> MapReader::RequiredString(const std::string& key) {
  if (!Has(key)) {
    MissingKey(key);
    return std::nullopt;
  }
  return String(key);
}

bool MapReader::Bool(const std::string& key, bool default_value) {
  std::optional<std::string> s = ScalarText(key, "true or false");
  if (!s) return default_value;
  std::string lower = *s;
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "true" || lower == "yes" || lower == "on") return true;
  if (lower == "false" || lower == "no" || lower == "off") return false;
  Error(key, ChildPath(path_, key) + ": expected true or false, got '" + *s + "'");
  return default_value;
}

long MapReader::Integer(const std::string& key, long default_value) {
  std::optional<std::string> s = ScalarText(key, "an integer");
  if (!s) return default_value;
  std::string error;
  std::optional<io::Quantity> q = ParseAnyQuantity(*s, &error);
  if (!q || q->dimension != dim::kDimensionless || q->value != std::floor(q->value) ||
      std::abs(q->value) > 9.0e18) {
    Error(key, ChildPath(path_, key) + ": expected an integer, got '" + *s + "'");
    return default_value;
  }
  return static_cast<long>(q->value);
}

long MapReader::Integer(const std::string& key, long default_value, long lo, long hi) {
  const size_t before = context_->diagnostics().size();
  const long n = Integer(key, default_value);
  if (context_->diagnostics().size() != before) return default_value;
  if (n < lo || n > hi) {
    Error(key, ChildPath(path_, key) + ": must be within [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "], got " + std::to_string(n));
    return default_value;
  }
  return n;
}

MapReader MapReader::Map(const std::string& key) {
  YAML::Node v = Node(key);
  MapReader section(context_, v, ChildPath(path_, key));
  section.parent_mark_ = MarkOf(key);  // an absent section's errors are located at its parent
  return section;
}

MapReader MapReader::RequiredMap(const std::string& key) {
  if (!Has(key)) MissingKey(key);
  return Map(key);
}

std::vector<MapReader::Entry> MapReader::Entries() const {
  std::vector<Entry> entries;
  if (!is_map_) return entries;
  for (YAML::const_iterator it = node_.begin(); it != node_.end(); ++it) {
    if (!it->first.IsScalar()) continue;
    entries.push_back(Entry{it->first.Scalar(), it->first.Mark(), it->second});
  }
  return entries;
}

void MapReader::CheckUnknownKeys() {
  if (!is_map_) return;
  std::map<std::string, int> first_line;
  for (YAML::const_iterator it = node_.begin(); it != node_.end(); ++it) {
    const YAML::Node k = it->first;  // a copy: it-> yields a temporary proxy
    if (!k.IsScalar()) {
      context_->Error(k.Mark(), path_,
                      SectionName(path_) + ": keys must be names, got " + DescribeNode(k));
      continue;
    }
    const std::string& key = k.Scalar();
    const std::string path = ChildPath(path_, key);
    if (auto [pos, inserted] = first_line.emplace(key, k.Mark().line + 1); !inserted) {
      context_->Error(k.Mark(), path,
                      "duplicate key '" + key + "' in " + SectionName(path_) +
                          " (first at line " + std::to_string(pos->second) + ")");
      continue;
    }
    if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
    std::string message = "unknown key '" + key + "' in " + SectionName(path_);
    const std::string guess = ClosestMatch(key, known_);
    if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
    context_->Error(k.Mark(), path, message);
  }
}

// ------------------------------------------------------------------------------ overrides

namespace {

struct PathSegment {
  std::string key;
  std::vector<long> indices;
};

std::optional<std::vector<PathSegment>> ParsePath(const std::string& path, std::string* error) {
  std::vector<PathSegment> segments;
  size_t i = 0;
  auto is_name = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  };
  while (true) {
    PathSegment seg;
    const size_t start = i;
    while (i < path.size() && is_name(path[i])) ++i;
    seg.key = path.substr(start, i - start);
    if (seg.key.empty()) {
      *error = "bad path '" + path + "': expected a key name at character " +
               std::to_string(start + 1);
      return std::nullopt;
    }
    while (i < path.size() && path[i] == '[') {
      const size_t close = path.find(']', i);
      long index = -1;
      const char* b = path.data() + i + 1;
      const char* e = path.data() + (close == std::string::npos ? path.size() : close);
      auto [ptr, ec] = std::from_chars(b, e, index);
      if (close == std::string::npos || ec != std::errc() || ptr != e || index < 0) {
        *error = "bad path '" + path + "': expected [index] with an index >= 0";
        return std::nullopt;
      }
      seg.indices.push_back(index);
      i = close + 1;
    }
    segments.push_back(std::move(seg));
    if (i == path.size()) break;
    if (path[i] != '.') {
      *error = "bad path '" + path + "': unexpected '" + std::string(1, path[i]) + "'";
      return std::nullopt;
    }
    ++i;
  }
  return segments;
}

std::vector<std::string> MapKeys(const YAML::Node& map) {
  std::vector<std::string> keys;
  if (!map.IsMap()) return keys;
  for (YAML::const_iterator it = map.begin(); it != map.end(); ++it) {
    if (it->first.IsScalar()) keys.push_back(it->first.Scalar());
  }
  return keys;
}

}  // namespace

bool ApplyOverride(YAML::Node& root, const Override& o, ReadContext* context) {
  context->AddOverride(o);
  const size_t index = context->override_count() - 1;
  std::string error;
  std::optional<std::vector<PathSegment>> segments = ParsePath(o.path, &error);
  if (!segments) {
    context->OverrideError(o, error);
    return false;
  }
  if (std::optional<Utf8Fault> f = FindInvalidUtf8(o.path + "=" + o.value)) {
    context->OverrideError(o, f->Message("an override"));
    return false;
  }
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    context->OverrideError(o, "cannot parse the value '" + o.value + "': " + e.msg);
    return false;
  }
  if (value.IsNull()) {
    context->OverrideError(o, "empty value for '" + o.path + "'");
    return false;
  }
  if (!root.IsDefined() || root.IsNull()) root = YAML::Node(YAML::NodeType::Map);

  YAML::Node current = root;
  std::string path;
  for (size_t s = 0; s < segments->size(); ++s) {
    const PathSegment& seg = (*segments)[s];
    const bool last = s + 1 == segments->size();
    if (current.IsSequence() &&
        std::find(context->lists_by_name.begin(), context->lists_by_name.end(), path) !=
            context->lists_by_name.end()) {
      // A list of named sections: the segment is an element's name.
      std::vector<std::string> names;
      long found = -1;
      for (size_t i = 0; i < current.size(); ++i) {
        YAML::Node n = FindValue(current[i], "name");
        if (!n.IsScalar()) continue;
        names.push_back(n.Scalar());
        if (n.Scalar() == seg.key && found < 0) found = static_cast<long>(i);
      }
      const std::string list_path = path;
      path = ChildPath(path, seg.key);
      if (found < 0) {
        std::string message = "no element named '" + seg.key + "' in " + list_path +
                              ", so '" + o.path + "' cannot be set";
        const std::string guess = ClosestMatch(seg.key, names);
        if (!guess.empty()) message += " (did you mean '" + ChildPath(list_path, guess) + "'?)";
        context->OverrideError(o, message);
        return false;
      }
      if (last && seg.indices.empty()) {
        current[static_cast<size_t>(found)] = value;
        return true;
      }
      if (!seg.indices.empty()) {
        context->OverrideError(o, "'" + path + "' is a section, not a list: cannot set '" +
                                      o.path + "'");
        return false;
      }
      YAML::Node element = current[static_cast<size_t>(found)];
      current.reset(element);
      continue;
    }
    if (!current.IsMap()) {
      context->OverrideError(o, "'" + SectionName(path) + "' is " + DescribeNode(current) +
                                    ", not a section: cannot set '" + o.path + "'");
      return false;
    }
    const std::string parent_path = path;
    path = ChildPath(path, seg.key);
    YAML::Node child = FindValue(current, seg.key);
    if (last && seg.indices.empty()) {
      current[seg.key] = value;
      return true;
    }
    if (!child.IsDefined()) {
      if (!seg.indices.empty()) {
        std::string message = "'" + path + "' is not in the scenario, so '" + o.path +
                              "' cannot be set; set the whole list (--set '" + path +
                              "=[...]')";
        const std::string guess = ClosestMatch(seg.key, MapKeys(current));
        if (!guess.empty()) message += " (did you mean '" + ChildPath(parent_path, guess) + "'?)";
        context->OverrideError(o, message);
        return false;
      }
      current[seg.key] = YAML::Node(YAML::NodeType::Map);
      context->AddCreatedSection(path, index);
    }
    // Rebind with reset: `child = …` on a yaml-cpp Node assigns into the node it refers to
    // (here the undefined result of FindValue), which corrupted the tree a created section
    // hangs in (the next lookup under it crashed).
    child.reset(current[seg.key]);
    for (size_t k = 0; k < seg.indices.size(); ++k) {
      const long i = seg.indices[k];
      if (!child.IsSequence()) {
        context->OverrideError(o, "'" + path + "' is " + DescribeNode(child) +
                                      ", not a list: cannot set '" + o.path + "'");
        return false;
      }
      if (static_cast<size_t>(i) >= child.size()) {
        context->OverrideError(o, "index " + std::to_string(i) + " is out of range: '" + path +
                                      "' has " + std::to_string(child.size()) + " elements");
        return false;
      }
      path += "[" + std::to_string(i) + "]";
      if (last && k + 1 == seg.indices.size()) {
        child[static_cast<size_t>(i)] = value;
        return true;
      }
      YAML::Node element = child[static_cast<size_t>(i)];
      child.reset(element);
    }
    current.reset(child);
  }
  return true;
}

void ApplyOverride(YAML::Node& root, const std::string& path, const std::string& value) {
  ReadContext context("--set");
  if (!ApplyOverride(root, Override{path, value}, &context)) context.ThrowIfErrors();
}

}  // namespace sepsim::io
