// Parameters by dotted path: where the plain-double Problem meets the scalar type T.
//
// BuildModel<T> reads every number of the Problem through Parameters<T>::Get(path,
// nominal). A parameter that was set (a design variable, a calibration unknown, a Jet
// seed, a dispersion) replaces the nominal value. Because the paths are produced where
// the numbers are read, the set of known paths is exactly the set of numbers the model
// uses: a recording pass lists them, and a path that was set but never read is an error.
#pragma once

#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace sepsim::sim {

template <typename T>
class Parameters {
 public:
  Parameters() = default;
  explicit Parameters(std::map<std::string, T> values) : values_(std::move(values)) {}

  void Set(const std::string& path, const T& value) { values_[path] = value; }

  /// The value at `path`: the one set, or T(nominal). Records the path and its nominal.
  T Get(const std::string& path, double nominal) const {
    known_[path] = nominal;
    const auto it = values_.find(path);
    if (it == values_.end()) return T(nominal);
    used_.insert(path);
    return it->second;
  }

  /// Paths read so far, with their nominal (Problem) values.
  const std::map<std::string, double>& Known() const { return known_; }

  /// Paths that were set but never read (unknown to the model).
  std::vector<std::string> Unused() const {
    std::vector<std::string> unused;
    for (const auto& [path, value] : values_)
      if (!used_.count(path)) unused.push_back(path);
    return unused;
  }

  const std::map<std::string, T>& Values() const { return values_; }

  /// True when some path that begins with `prefix` was set.
  bool AnySetUnder(const std::string& prefix) const {
    const auto it = values_.lower_bound(prefix);
    return it != values_.end() && it->first.compare(0, prefix.size(), prefix) == 0;
  }

 private:
  std::map<std::string, T> values_;
  mutable std::set<std::string> used_;
  mutable std::map<std::string, double> known_;
};

/// "a.b" + "c" → "a.b.c"; index → "a.b[2]".
inline std::string Path(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}
inline std::string Path(const std::string& prefix, int index) {
  return prefix + "[" + std::to_string(index) + "]";
}

}  // namespace sepsim::sim
