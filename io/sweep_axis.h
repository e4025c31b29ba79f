// The `--vary` grammar of parameter sweeps (`sepsim sweep`, optimize/sweep.h):
//
//   --vary PATH=START:STOP:STEP   e.g. separation.release_angle=10 deg:30 deg:5 deg
//
// START, STOP and STEP may each carry a unit; bare numbers take the unit of the others
// ("10:30:5 deg" is 10, 15, … 30 deg); without any unit the values are SI (radians for
// angles). The values are START + k·STEP for k = 0, 1, … while they do not pass STOP (STOP
// is included when it is reached within 1e-9 steps), so a negative STEP sweeps downwards.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "io/scenario_parameters.h"

namespace sepsim::io {

/// One axis of a sweep.
struct SweepAxis {
  std::string path;            ///< as written: one path, or linked paths "A,B"
  std::vector<std::string> paths;  ///< the parameters set to the axis value (linked: all)
  std::string unit;            ///< the unit the values are written in ("" = SI)
  double si_per_unit = 1.0;    ///< value_SI = value · si_per_unit
  std::vector<double> values;  ///< [unit]
  /// Table column: "PATH {unit}" (or PATH for SI values).
  std::string Column() const { return unit.empty() ? path : path + " {" + unit + "}"; }
};

/// Parses "PATH=START:STOP:STEP" or "PATH1,PATH2,…=START:STOP:STEP" (linked: every path
/// takes the axis value, e.g. the release angle of both links). With a lookup, each path must be a scenario parameter
/// (did-you-mean otherwise) and the unit must have the dimension of the scenario's value.
/// @return nullopt with *error set.
std::optional<SweepAxis> ParseSweepAxis(const std::string& text, const PathLookup& lookup,
                                        std::string* error);

}  // namespace sepsim::io
