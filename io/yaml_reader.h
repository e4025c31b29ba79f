// A small typed reader over yaml-cpp nodes for scenario files.
//
// It reads keys with an expected dimension (io/units.h), tracks the dotted path of every
// value (bodies.ball.inertia.xx, wind.steady_ned[1]) and collects every error of a file as
// a Diagnostic "file:line:column: message" (yaml-cpp marks are 0-based; diagnostics are
// 1-based), so that a user sees all problems at once. Keys that no reader asked for are
// reported by CheckUnknownKeys with a did-you-mean suggestion.
//
// --set overrides edit the YAML tree before reading (ApplyOverride), so units, lists and
// validation work the same as in the file. A value that came from an override, or a
// section an override created, is reported with the location "--set PATH=VALUE".
#pragma once

#include <array>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "io/units.h"

namespace sepsim::io {

/// One error: where (file and 1-based line/column, or "--set PATH=VALUE") and what.
struct Diagnostic {
  std::string location;  ///< file name or "--set PATH=VALUE"
  int line = 0;          ///< 1-based; 0 when not known (then no line/column is printed)
  int column = 0;        ///< 1-based
  std::string message;
  /// "file:line:column: message", or "location: message" without a line.
  std::string ToString() const;
};

/// All diagnostics, one per line.
std::string FormatDiagnostics(const std::vector<Diagnostic>& diagnostics);

/// Thrown when a scenario has errors; what() lists all of them, one per line.
class LoadError : public std::runtime_error {
 public:
  explicit LoadError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// The YAML document of `file`.
/// @throws LoadError "file: cannot open WHAT" when it does not open, or
/// "file:line:column: message" at a syntax error
YAML::Node LoadYamlFile(const std::string& file, const std::string& what);

/// A command-line override "PATH=VALUE" (VALUE is YAML: "2 slug", "[0, 20 ft/s, 0]").
struct Override {
  std::string path;
  std::string value;
  /// "PATH=VALUE" (just PATH when there is no value, e.g. a malformed assignment).
  std::string Text() const { return value.empty() ? path : path + "=" + value; }
};

/// Splits "PATH=VALUE" at the first '='. @return nullopt (and *error) if there is none.
std::optional<Override> ParseOverride(const std::string& assignment, std::string* error);

/// The state shared by the readers of one file: its name, the overrides applied to it, the
/// sections those created, the unit of bare angles, and the diagnostics collected so far.
class ReadContext {
 public:
  explicit ReadContext(std::string file) : file_(std::move(file)) {}

  const std::string& file() const { return file_; }

  /// Records an error at a YAML mark (0-based) for the value at `path`. If an override set
  /// that value (or created its section), the location is the override instead.
  void Error(const YAML::Mark& mark, const std::string& path, const std::string& message);
  /// Records an error caused by a value anywhere under `path` (e.g. an inertia tensor that
  /// is not positive definite): located at the override if one set something inside.
  void SubtreeError(const YAML::Mark& mark, const std::string& path,
                    const std::string& message);
  /// Records an error at a --set override.
  void OverrideError(const Override& o, const std::string& message);

  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }
  bool ok() const { return diagnostics_.empty(); }
  /// @throws LoadError with every diagnostic (file order, then overrides) if there is any.
  void ThrowIfErrors() const;

  /// Overrides: registered by ApplyOverride.
  void AddOverride(const Override& o) { overrides_.push_back(o); }
  void AddCreatedSection(const std::string& path, size_t override_index) {
    created_[path] = override_index;
  }
  size_t override_count() const { return overrides_.size(); }
  /// The override that set `path` or a node enclosing it, or that created `path`.
  const Override* OverrideFor(const std::string& path) const;
  /// True if `path` exists only because an override created it.
  bool WasCreatedByOverride(const std::string& path) const { return created_.count(path) > 0; }

  /// Unit of bare numbers of angle fields: "deg" (the default) or "rad".
  std::string bare_angle_unit = "deg";

  /// Scenario key aero_source: "tables" (the default) or "daveml" (table-model bodies with
  /// a daveml_source fly that DAVE-ML model instead).
  std::string aero_source = "tables";

  /// Paths of lists whose elements are sections with a `name:` key and are addressed by
  /// that name in --set paths and diagnostics ("joints" → joints.aux1_hinge.theta).
  std::vector<std::string> lists_by_name;

 private:
  std::string file_;
  std::vector<Override> overrides_;
  std::map<std::string, size_t> created_;  ///< path → index in overrides_
  std::vector<Diagnostic> diagnostics_;
};

/// Joins a section path and a key: ("bodies.ball", "mass") → "bodies.ball.mass".
std::string ChildPath(const std::string& parent, const std::string& key);

/// Reads a scalar quantity from `node` (the value at `path`), checking its dimension.
std::optional<double> ReadQuantity(ReadContext* context, const YAML::Node& node,
                                   const std::string& path, const Dimension& expected);

/// A view of one mapping node ("section") of the scenario.
///
/// Every accessor registers its key as known; CheckUnknownKeys() then reports the keys
/// nobody asked for. Accessors never throw: they record diagnostics and return nullopt
/// (or the default) on error.
class MapReader {
 public:
  /// @param node  a map, or an undefined/null node (an absent section: all keys absent)
  MapReader(ReadContext* context, YAML::Node node, std::string path);

  const std::string& path() const { return path_; }
  ReadContext* context() const { return context_; }
  /// Mark of the section (its first key), or of its parent key when absent.
  YAML::Mark mark() const {
    return node_.IsDefined() && node_.Mark().line >= 0 ? node_.Mark() : parent_mark_;
  }
  /// True if the section is present in the file (or set by an override).
  bool present() const { return is_map_; }

  /// Registers `key` as known and returns whether it is present (and not null).
  bool Has(const std::string& key);
  /// Registers keys as known without reading them.
  void Known(std::initializer_list<const char*> keys);
  /// The value node of `key` (undefined if absent). Registers the key.
  YAML::Node Node(const std::string& key);
  /// Mark of the value of `key` if present, else of the section.
  YAML::Mark MarkOf(const std::string& key);

  /// Optional quantity in SI (nullopt if absent or invalid).
  std::optional<double> Quantity(const std::string& key, const Dimension& d);
  /// Quantity with a default [SI] when absent.
  double Quantity(const std::string& key, const Dimension& d, double default_si);
  /// Required quantity: a "missing required key" error when absent.
  std::optional<double> RequiredQuantity(const std::string& key, const Dimension& d);
  /// A list of exactly N quantities (elements at path[i]); `default_si` when absent.
  template <size_t N>
  std::array<double, N> Vector(const std::string& key, const Dimension& d,
                               const std::array<double, N>& default_si);
  /// Optional list of exactly N quantities.
  template <size_t N>
  std::optional<std::array<double, N>> OptionalVector(const std::string& key,
                                                       const Dimension& d);

  std::optional<std::string> String(const std::string& key);
  std::string String(const std::string& key, const std::string& default_value);
  std::optional<std::string> RequiredString(const std::string& key);
  /// true/false (also yes/no, on/off).
  bool Bool(const std::string& key, bool default_value);
  /// An integer; "1e6" is accepted when it is integral.
  long Integer(const std::string& key, long default_value);
  /// An integer within [lo, hi]; outside, the error names the range and `default_value`
  /// is returned.
  long Integer(const std::string& key, long default_value, long lo, long hi);
  /// One of `choices` (name → value); an error names the choices and the closest one.
  template <typename E>
  E Enum(const std::string& key, const std::vector<std::pair<std::string, E>>& choices,
         E default_value);

  /// A sub-section (absent → an empty reader; a non-map value → an error).
  MapReader Map(const std::string& key);
  /// A required sub-section.
  MapReader RequiredMap(const std::string& key);

  /// The entries of a map keyed by user names (e.g. bodies), in file order.
  struct Entry {
    std::string key;
    YAML::Mark key_mark;
    YAML::Node value;
  };
  std::vector<Entry> Entries() const;

  /// Records "missing required key 'key' in <section>".
  void MissingKey(const std::string& key);
  /// Records an error at the value of `key` (or at the section when absent).
  void Error(const std::string& key, const std::string& message);

  /// Reports present keys that no accessor registered, with a did-you-mean suggestion,
  /// and duplicate keys.
  void CheckUnknownKeys();

 private:
  std::optional<std::vector<double>> ReadList(const std::string& key, const Dimension& d,
                                              size_t n);
  std::optional<std::string> ScalarText(const std::string& key, const char* expected);

  ReadContext* context_;
  YAML::Node node_;
  YAML::Mark parent_mark_ = YAML::Mark::null_mark();  ///< where the parent names this section
  std::string path_;
  bool is_map_ = false;
  std::vector<std::string> known_;
};

/// Applies one override to the tree before validation. Sections on the path that are
/// missing are created (and remembered, so that a misspelled one is reported at "--set");
/// a list element can only be set in an existing list. An element of a list named in
/// context->lists_by_name is addressed by its `name:` (joints.aux1_hinge.roll); other list
/// elements by index (events[0].threshold).
/// @return false (with diagnostics in *context) if the path cannot be applied.
bool ApplyOverride(YAML::Node& root, const Override& o, ReadContext* context);

/// Convenience form. @throws LoadError (location "--set PATH=VALUE") on a bad path.
void ApplyOverride(YAML::Node& root, const std::string& path, const std::string& value);

// ----------------------------------------------------------------------------------------

template <size_t N>
std::array<double, N> MapReader::Vector(const std::string& key, const Dimension& d,
                                        const std::array<double, N>& default_si) {
  std::optional<std::array<double, N>> v = OptionalVector<N>(key, d);
  return v ? *v : default_si;
}

template <size_t N>
std::optional<std::array<double, N>> MapReader::OptionalVector(const std::string& key,
                                                               const Dimension& d) {
  std::optional<std::vector<double>> list = ReadList(key, d, N);
  if (!list) return std::nullopt;
  std::array<double, N> out{};
  for (size_t i = 0; i < N; ++i) out[i] = (*list)[i];
  return out;
}

template <typename E>
E MapReader::Enum(const std::string& key, const std::vector<std::pair<std::string, E>>& choices,
                  E default_value) {
  std::optional<std::string> text = ScalarText(key, "one of the names listed in SCENARIO.md");
  if (!text) return default_value;
  std::vector<std::string> names;
  for (const auto& [name, value] : choices) {
    if (name == *text) return value;
    names.push_back(name);
  }
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
  std::string message = ChildPath(path_, key) + ": unknown " + key + " '" + *text +
                        "' (choose " + list;
  const std::string guess = ClosestMatch(*text, names);
  if (!guess.empty()) message += "; did you mean '" + guess + "'?";
  Error(key, message + ")");
  return default_value;
}

}  // namespace sepsim::io
