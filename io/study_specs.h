// Study specs: the plain data of a study file, read in io with the scenario reader's
// machinery (io/yaml_reader.h) and run by optimize/.
//
// A reader checks what the file itself says (keys, types, units, the files it names) and
// reports it as "file:line:column: message". What can only be checked against the code
// that runs the study (the figures a run summary has, the conditions on them) is checked
// by optimize; every value such a check may complain about carries its SourceLocation, so
// those errors have the same form and come in file order after the reader's.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "io/dispersion_spec.h"
#include "io/yaml_reader.h"
#include "sim/problem/problem.h"

namespace sepsim::io {

/// Where a value is in a study file: its YAML mark and dotted path (ReadContext::Error).
struct SourceLocation {
  YAML::Mark mark = YAML::Mark::null_mark();
  std::string path;
};

/// A value with the place it was read from.
template <typename T>
struct Located {
  T value{};
  SourceLocation at;
};

/// Records an error at a located value.
inline void ErrorAt(ReadContext* context, const SourceLocation& at, const std::string& message) {
  context->Error(at.mark, at.path, message);
}

// ----------------------------------------------------------------------------- Monte Carlo

/// What the command line changes in a Monte Carlo study file.
struct MonteCarloStudyOptions {
  std::optional<uint64_t> samples;  ///< replaces the file's `samples`
  std::optional<uint64_t> seed;     ///< replaces the file's `seed`
  std::vector<std::string> extra_overrides;  ///< applied after the study's `set`
};

/// The `figures` list of a Monte Carlo study as written.
struct FigureListSpec {
  SourceLocation at;     ///< the list
  bool is_list = false;  ///< false: `figures` is not a list
  /// The names, at figures[i]; nullopt for an element that is not a scalar.
  std::vector<Located<std::optional<std::string>>> names;
};

/// One entry of a Monte Carlo study's `probabilities`: a name and a condition on a figure.
struct ProbabilitySpec {
  std::string name;
  SourceLocation key_at;  ///< the name's key
  /// The condition text; nullopt when the value is not a scalar.
  std::optional<Located<std::string>> condition;
};

/// A Monte Carlo study file (format: optimize/montecarlo_study.h), read by
/// ReadMonteCarloStudy (io/montecarlo_study_reader.h).
struct MonteCarloStudySpec {
  std::string file;                    ///< the study file as given
  std::string scenario_file;           ///< absolute path of the scenario
  SourceLocation scenario_at;          ///< the `scenario` key's value
  std::vector<std::string> overrides;  ///< the study's `set` list, then extra overrides
  sim::Problem problem;                ///< the scenario with the overrides applied
  uint64_t seed = 1;
  uint64_t samples = 0;
  DispersionSpec dispersions;
  std::vector<std::string> inputs;  ///< dispersed paths (DispersedPaths)
  /// The `figures` list; nullopt when absent (all figures of the nominal run).
  std::optional<FigureListSpec> figures;
  std::vector<ProbabilitySpec> probabilities;
  /// Why `probabilities` is not a map, if it is not (reported by the check, at its place).
  std::optional<Located<std::string>> probabilities_error;
  /// The study as YAML with the scenario and covariance files absolute and seed and
  /// samples explicit.
  std::string as_run_yaml;
};

}  // namespace sepsim::io
