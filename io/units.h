// Units at the configuration boundary: parse "30000 ft", "10.02e6 slug*ft^2", "10 deg/s"
// into SI values (radians for angles), and convert SI values to named output units.
//
// A unit expression is a product of unit names with integer exponents: `*` or a space
// multiplies, `/` divides (left-associative: kg/m/s = kg/(m*s)), `^n` raises to an integer
// power (also negative), parentheses group, and the literal `1` stands for "no unit"
// ("1/s"). Every unit has a conversion factor to SI and a dimension vector over five base
// quantities (mass, length, time, temperature, angle). Angles are a base quantity here so
// that "deg/s" is never accepted where "1/s" (a shear) or a dimensionless value is meant.
//
// Conversion factors are exact definitions: ft = 0.3048 m, lbm = 0.45359237 kg,
// lbf = lbm * g0 with g0 = 9.80665 m/s^2, slug = lbf s^2/ft, nmi = 1852 m,
// degR = 5/9 K. Affine temperature scales (degC, degF) are deliberately absent.
//
// A bare number is SI, except that a quantity whose dimension is exactly an angle is in
// degrees (docs/ARCHITECTURE.md). Angular rates are not angles: a bare rate is rad/s.
#pragma once

#include <array>
#include <optional>
#include <string>

namespace sepsim::io {

/// Integer exponents of the base quantities: mass, length, time, temperature, angle.
struct Dimension {
  std::array<int, 5> exponent{0, 0, 0, 0, 0};

  static constexpr int kMassIndex = 0, kLengthIndex = 1, kTimeIndex = 2,
                       kTemperatureIndex = 3, kAngleIndex = 4;

  constexpr Dimension() = default;
  constexpr Dimension(int mass, int length, int time, int temperature = 0, int angle = 0)
      : exponent{mass, length, time, temperature, angle} {}

  Dimension operator*(const Dimension& other) const;
  Dimension operator/(const Dimension& other) const;
  Dimension Pow(int n) const;
  bool operator==(const Dimension& other) const { return exponent == other.exponent; }
  bool operator!=(const Dimension& other) const { return !(*this == other); }
};

/// Named dimensions used by the scenario schema.
namespace dim {
inline constexpr Dimension kDimensionless{0, 0, 0};
inline constexpr Dimension kMass{1, 0, 0};
inline constexpr Dimension kLength{0, 1, 0};
inline constexpr Dimension kTime{0, 0, 1};
inline constexpr Dimension kTemperature{0, 0, 0, 1, 0};
inline constexpr Dimension kAngle{0, 0, 0, 0, 1};
inline constexpr Dimension kArea{0, 2, 0};
inline constexpr Dimension kVolume{0, 3, 0};
inline constexpr Dimension kVelocity{0, 1, -1};
inline constexpr Dimension kAcceleration{0, 1, -2};
inline constexpr Dimension kAngularRate{0, 0, -1, 0, 1};
inline constexpr Dimension kAngularAcceleration{0, 0, -2, 0, 1};
inline constexpr Dimension kInverseTime{0, 0, -1};  ///< 1/s: frequency, wind shear
inline constexpr Dimension kForce{1, 1, -2};
inline constexpr Dimension kPressure{1, -1, -2};
inline constexpr Dimension kDensity{1, -3, 0};
inline constexpr Dimension kInertia{1, 2, 0};
inline constexpr Dimension kEnergy{1, 2, -2};  ///< also torque / moment
inline constexpr Dimension kPower{1, 2, -3};
inline constexpr Dimension kMassFlow{1, 0, -1};
inline constexpr Dimension kGravitationalParameter{0, 3, -2};
}  // namespace dim

/// Human name of a dimension ("length", "velocity", …), or its SI unit expression
/// ("kg*m^3/s") when it has no name.
std::string DimensionName(const Dimension& d);

/// The dimension's SI unit expression, e.g. "m/s^2", "kg*m^2", "rad/s", "1" (dimensionless).
std::string SiUnitExpression(const Dimension& d);

/// A parsed unit expression: value_SI = value * factor.
struct Unit {
  double factor = 1.0;
  Dimension dimension;
};

/// A quantity in SI units (radians for angles).
struct Quantity {
  double value = 0.0;
  Dimension dimension;
};

/// Options of ParseQuantity.
struct QuantityOptions {
  /// Unit of a bare number. Empty: SI, or degrees when the expected dimension is an angle.
  std::string bare_unit;
};

/// The outcome of parsing: a value or an error message (never both).
struct QuantityResult {
  std::optional<double> value;  ///< SI
  std::string error;            ///< e.g. "expected a length, got 'ft/s' (velocity)"
  explicit operator bool() const { return value.has_value(); }
};

/// Parses a unit expression ("slug*ft^2", "ft^3/s^2", "1/s", "%").
/// @return the unit, or nullopt with *error set (unknown unit with a did-you-mean, syntax).
std::optional<Unit> ParseUnit(const std::string& expression, std::string* error);

/// Parses "<number> [unit expression]" without a dimension check. A bare number is SI.
std::optional<Quantity> ParseAnyQuantity(const std::string& text, std::string* error,
                                         const std::string& bare_unit = "");

/// Parses "<number> [unit expression]" and checks its dimension against `expected`.
/// @param text      e.g. "30000 ft", "-1.5", "10 deg/s"
/// @param expected  the dimension the schema wants
/// @return the SI value, or an error message that names both dimensions.
QuantityResult ParseQuantity(const std::string& text, const Dimension& expected,
                             const QuantityOptions& options = {});

/// SI value of `value` given in `unit`. @throws std::invalid_argument on a bad unit.
double ToSi(double value, const std::string& unit);

/// Value in `unit` of an SI value (e.g. FromSi(0.3048, "ft") == 1).
/// @throws std::invalid_argument on an unknown unit expression.
double FromSi(double si, const std::string& unit);

/// Unit systems of outputs (CSV headers).
enum class UnitSystem { kSi, kUs };

/// The unit in which outputs of dimension `d` are written: SI with angles in degrees
/// (deg, deg/s) for kSi; ft, slug, lbf, psf, slug/ft^3, slug*ft^2, degR, deg for kUs.
/// Falls back to the SI expression for dimensions without a customary unit.
std::string OutputUnit(const Dimension& d, UnitSystem system);

/// Edit distance (optimal string alignment: insertions, deletions, substitutions and
/// adjacent transpositions) used by the did-you-mean suggestions.
int EditDistance(const std::string& a, const std::string& b);

/// The candidate closest to `word` if it is close enough to be a plausible typo
/// (distance ≤ 2, and less than half of the word's length), else "".
template <typename Range>
std::string ClosestMatch(const std::string& word, const Range& candidates);

}  // namespace sepsim::io

#include <algorithm>
#include <cctype>

namespace sepsim::io {

template <typename Range>
std::string ClosestMatch(const std::string& word, const Range& candidates) {
  auto lower = [](std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
  };
  const std::string w = lower(word);
  std::string best;
  int best_distance = 1 << 20;
  for (const auto& candidate : candidates) {
    const std::string c(candidate);
    if (c == word) return "";  // not a typo
    // The distance is at least the difference of the lengths, and no match is accepted
    // beyond 2: skip those without computing (a mistyped 100,000-character key).
    if (c.size() > w.size() + 2 || w.size() > c.size() + 2) continue;
    const int d = EditDistance(w, lower(c));  // case slips cost nothing
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  const int limit = std::min<int>(2, std::max<int>(1, static_cast<int>(word.size()) / 2));
  return best_distance <= limit ? best : "";
}

}  // namespace sepsim::io
