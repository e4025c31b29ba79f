// The parameters of a scenario by dotted path (bodies.ball.mass, wind.steady_ned[1]): the
// paths a model reads, a did-you-mean for a path that is not one of them, and the lookup
// through which study readers (io/dispersion_reader.h) check paths, units and nominals.
#pragma once

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/units.h"
#include "sim/problem/problem.h"

namespace sepsim::io {

/// Every parameter path the model of `problem` reads, with its nominal value (SI).
/// @throws std::invalid_argument if the problem cannot be built.
std::map<std::string, double> KnownParameters(const sim::Problem& problem);

/// The closest known path to `path` (a did-you-mean), or "" when none is plausible.
std::string SuggestParameterPath(const std::map<std::string, double>& known,
                                 const std::string& path);

/// What the scenario knows about a path: its dimension and nominal SI value.
struct PathInfo {
  /// nullopt when the scenario does not say (e.g. a bare number in the file): the entry's
  /// own values decide, as without a lookup.
  std::optional<Dimension> dimension;
  double nominal = 0.0;  ///< [SI]
};
/// Lookup of a path in the scenario: nullopt for a path the scenario does not have.
using PathLookup = std::function<std::optional<PathInfo>(const std::string& path)>;

/// A PathLookup over a scenario's parameters (sim::Parameters paths and nominal values of
/// `problem`); the dimension of a path is that of the value written in the scenario file
/// (after `overrides`) when it has a unit, else unknown (the caller's values decide).
/// @throws std::invalid_argument if the problem cannot be built.
PathLookup ScenarioPathLookup(const std::string& scenario_file,
                              const std::vector<std::string>& overrides,
                              const sim::Problem& problem);

}  // namespace sepsim::io
