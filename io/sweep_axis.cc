#include "io/sweep_axis.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "io/text.h"
#include "io/units.h"

namespace sepsim::io {

namespace {

// Splits "<number> [unit]" into the number and the unit text ("" when bare).
bool SplitQuantity(const std::string& text, double* number, std::string* unit) {
  const std::string t = TrimBlanks(text);
  char* end = nullptr;
  *number = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || !std::isfinite(*number)) return false;
  *unit = TrimBlanks(std::string(end));
  return true;
}

}  // namespace

std::optional<SweepAxis> ParseSweepAxis(const std::string& text, const PathLookup& lookup,
                                        std::string* error) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) {
    *error = "--vary '" + text + "': expected PATH=START:STOP:STEP";
    return std::nullopt;
  }
  SweepAxis axis;
  axis.path = TrimBlanks(text.substr(0, eq));
  const std::string range = text.substr(eq + 1);
  std::vector<std::string> parts;
  size_t from = 0;
  for (;;) {
    const auto colon = range.find(':', from);
    parts.push_back(range.substr(from, colon == std::string::npos ? std::string::npos : colon - from));
    if (colon == std::string::npos) break;
    from = colon + 1;
  }
  const std::string where = "--vary " + text;
  if (axis.path.empty() || parts.size() != 3) {
    *error = where + ": expected PATH=START:STOP:STEP (e.g. 'joints.aux_hinge.phases[0].until[0].threshold=10 deg:30 deg:5 deg')";
    return std::nullopt;
  }
  double number[3];
  std::string unit[3];
  for (int k = 0; k < 3; ++k) {
    if (!SplitQuantity(parts[k], &number[k], &unit[k])) {
      *error = where + ": '" + TrimBlanks(parts[k]) + "' is not a number with an optional unit";
      return std::nullopt;
    }
  }
  // The unit: the first one written; the others must have its dimension.
  std::optional<Unit> u;
  for (int k = 0; k < 3; ++k) {
    if (unit[k].empty()) continue;
    std::string unit_error;
    std::optional<Unit> uk = ParseUnit(unit[k], &unit_error);
    if (!uk) {
      *error = where + ": " + unit_error;
      return std::nullopt;
    }
    if (!u) {
      u = uk;
      axis.unit = unit[k];
    } else if (uk->dimension != u->dimension) {
      *error = where + ": '" + unit[k] + "' is " + DimensionName(uk->dimension) + " but '" +
               axis.unit + "' is " + DimensionName(u->dimension);
      return std::nullopt;
    }
    if (uk->factor != u->factor) number[k] = number[k] * uk->factor / u->factor;  // first unit
  }
  if (u) axis.si_per_unit = u->factor;
  for (size_t from_p = 0;;) {  // linked paths: "A,B"
    const auto comma = axis.path.find(',', from_p);
    const std::string p = TrimBlanks(axis.path.substr(
        from_p, comma == std::string::npos ? std::string::npos : comma - from_p));
    if (p.empty()) {
      *error = where + ": an empty path in '" + axis.path + "'";
      return std::nullopt;
    }
    if (std::find(axis.paths.begin(), axis.paths.end(), p) != axis.paths.end()) {
      *error = where + ": '" + p + "' is listed twice";
      return std::nullopt;
    }
    axis.paths.push_back(p);
    if (comma == std::string::npos) break;
    from_p = comma + 1;
  }
  if (lookup) {
    for (const std::string& p : axis.paths) {
      std::optional<PathInfo> info = lookup(p);
      if (!info) {
        *error = where + ": '" + p + "' is not a parameter of the scenario (see sepsim params)";
        // The scenario's shorthand `release_angle: A` is the first phase's angle condition.
        const std::string shorthand = ".release_angle";
        if (p.size() > shorthand.size() &&
            p.compare(p.size() - shorthand.size(), shorthand.size(), shorthand) == 0) {
          const std::string threshold = p.substr(0, p.size() - shorthand.size()) + ".phases[0].until[0].threshold";
          if (lookup(threshold))
            *error += "; the shorthand release_angle is the parameter '" + threshold + "'";
        }
        return std::nullopt;
      }
      if (u && info->dimension && *info->dimension != u->dimension) {
        *error = where + ": '" + axis.unit + "' is " + DimensionName(u->dimension) + " but " +
                 p + " is " + DimensionName(*info->dimension);
        return std::nullopt;
      }
    }
  }
  const double start = number[0], stop = number[1], step = number[2];
  if (step == 0.0 || (stop - start) * step < 0.0) {
    *error = where + ": STEP must be non-zero and go from START towards STOP";
    return std::nullopt;
  }
  const double count = std::floor((stop - start) / step + 1e-9);
  if (count > 1e6) {
    *error = where + ": more than a million values";
    return std::nullopt;
  }
  for (long k = 0; k <= static_cast<long>(count); ++k) axis.values.push_back(start + k * step);
  return axis;
}

}  // namespace sepsim::io
