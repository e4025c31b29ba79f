#include "io/units.h"

#include <algorithm>
#include <cmath>
#include <vector>
#include <stdexcept>

#include <gtest/gtest.h>

namespace sepsim::io {
namespace {

// Conversion factors are exact definitions, so values must agree to the last bits of a
// double (a few ulps from the products).
constexpr double kRel = 1e-15;
constexpr double kPi = 3.14159265358979323846;

double Si(const std::string& text, const Dimension& d) {
  QuantityResult r = ParseQuantity(text, d);
  EXPECT_TRUE(r) << text << ": " << r.error;
  return r.value.value_or(std::nan(""));
}

std::string ErrorOf(const std::string& text, const Dimension& d) {
  QuantityResult r = ParseQuantity(text, d);
  EXPECT_FALSE(r) << text;
  return r.error;
}

#define EXPECT_REL(a, b) EXPECT_NEAR(a, b, kRel * std::abs(b) + 1e-300)

TEST(Units, BriefExamples) {
  EXPECT_REL(Si("30000 ft", dim::kLength), 9144.0);
  EXPECT_REL(Si("0.1963495 ft^2", dim::kArea), 0.1963495 * 0.3048 * 0.3048);
  EXPECT_REL(Si("10 deg/s", dim::kAngularRate), 10 * kPi / 180);
  EXPECT_REL(Si("458 psf", dim::kPressure), 458 * 4.4482216152605 / (0.3048 * 0.3048));
  EXPECT_REL(Si("485397 lbm", dim::kMass), 485397 * 0.45359237);
  EXPECT_REL(Si("10.02e6 slug*ft^2", dim::kInertia),
             10.02e6 * 14.593902937206364 * 0.3048 * 0.3048);
  EXPECT_REL(Si("1.407644175720511e16 ft^3/s^2", dim::kGravitationalParameter),
             3.986004418e14);
  EXPECT_REL(Si("20 deg", dim::kAngle), 20 * kPi / 180);
  EXPECT_REL(Si("0.003 1/s", dim::kInverseTime), 0.003);
  EXPECT_REL(Si("32.174 ft/s^2", dim::kAcceleration), 32.174 * 0.3048);
  EXPECT_REL(Si("100 %", dim::kDimensionless), 1.0);
}

TEST(Units, EveryUnitClass) {
  // length
  EXPECT_REL(Si("1 km", dim::kLength), 1000.0);
  EXPECT_REL(Si("1 cm", dim::kLength), 0.01);
  EXPECT_REL(Si("1 mm", dim::kLength), 0.001);
  EXPECT_REL(Si("12 in", dim::kLength), 0.3048);
  EXPECT_REL(Si("1 nmi", dim::kLength), 1852.0);
  EXPECT_REL(Si("1 mi", dim::kLength), 1609.344);
  // time
  EXPECT_REL(Si("2 min", dim::kTime), 120.0);
  EXPECT_REL(Si("1 h", dim::kTime), 3600.0);
  EXPECT_REL(Si("5 ms", dim::kTime), 0.005);
  // mass
  EXPECT_REL(Si("1 g", dim::kMass), 0.001);
  EXPECT_REL(Si("1 slug", dim::kMass), 14.593902937206364);
  EXPECT_REL(Si("32.174 lbm", dim::kMass), 32.174 * 0.45359237);
  // force
  EXPECT_REL(Si("1 lbf", dim::kForce), 4.4482216152605);
  EXPECT_REL(Si("1 klbf", dim::kForce), 4448.2216152605);
  EXPECT_REL(Si("2 kN", dim::kForce), 2000.0);
  EXPECT_REL(Si("1 slug*ft/s^2", dim::kForce), 4.4482216152605);
  // pressure
  EXPECT_REL(Si("1 psi", dim::kPressure), 4.4482216152605 / (0.0254 * 0.0254));
  EXPECT_REL(Si("1 atm", dim::kPressure), 101325.0);
  EXPECT_REL(Si("1 bar", dim::kPressure), 1e5);
  EXPECT_REL(Si("3 kPa", dim::kPressure), 3000.0);
  EXPECT_REL(Si("1 N/m^2", dim::kPressure), 1.0);
  // temperature
  EXPECT_REL(Si("518.67 degR", dim::kTemperature), 288.15);
  EXPECT_REL(Si("300 K", dim::kTemperature), 300.0);
  // angle
  EXPECT_REL(Si("1 rad", dim::kAngle), 1.0);
  // energy, power, moment
  EXPECT_REL(Si("1 J", dim::kEnergy), 1.0);
  EXPECT_REL(Si("1 ft*lbf", dim::kEnergy), 0.3048 * 4.4482216152605);
  EXPECT_REL(Si("1 N m", dim::kEnergy), 1.0);  // a space multiplies
  EXPECT_REL(Si("2 W", dim::kPower), 2.0);
  // density
  EXPECT_REL(Si("1.225 kg/m^3", dim::kDensity), 1.225);
  EXPECT_REL(Si("0.0023769 slug/ft^3", dim::kDensity),
             0.0023769 * 14.593902937206364 / (0.3048 * 0.3048 * 0.3048));
  // velocity
  EXPECT_REL(Si("1 kt", dim::kVelocity), 1852.0 / 3600.0);
  EXPECT_REL(Si("100 fps", dim::kVelocity), 30.48);
  EXPECT_REL(Si("1 m*s^-1", dim::kVelocity), 1.0);
  EXPECT_REL(Si("1 m/(s)", dim::kVelocity), 1.0);
  // frequency
  EXPECT_REL(Si("50 Hz", dim::kInverseTime), 50.0);
  // exponent forms, grouping, left-associative division
  EXPECT_REL(Si("1 kg/m/s^2", dim::kPressure), 1.0);
  EXPECT_REL(Si("1 kg/(m*s^2)", dim::kPressure), 1.0);
  EXPECT_REL(Si("1 m^(2)", dim::kArea), 1.0);
}

TEST(Units, BareNumbers) {
  EXPECT_REL(Si("9144", dim::kLength), 9144.0);  // SI
  EXPECT_REL(Si("-1.5e3", dim::kMass), -1500.0);
  EXPECT_REL(Si("+2", dim::kTime), 2.0);
  EXPECT_REL(Si("90", dim::kAngle), kPi / 2);       // angles: degrees
  EXPECT_REL(Si("0.1", dim::kAngularRate), 0.1);    // rates are not angles: rad/s
  QuantityOptions rad;
  rad.bare_unit = "rad";
  EXPECT_REL(*ParseQuantity("0.5", dim::kAngle, rad).value, 0.5);
  EXPECT_REL(Si("30000ft", dim::kLength), 9144.0);  // no space needed
}

TEST(Units, WrongDimension) {
  EXPECT_EQ(ErrorOf("10 ft/s", dim::kLength), "expected a length, got 'ft/s' (velocity)");
  EXPECT_EQ(ErrorOf("2 lbf", dim::kMass), "expected a mass, got 'lbf' (force)");
  EXPECT_EQ(ErrorOf("10 deg/s", dim::kInverseTime),
            "expected a rate (1/s), got 'deg/s' (angular rate)");
  EXPECT_EQ(ErrorOf("3 ft", dim::kDimensionless),
            "expected a dimensionless number, got 'ft' (length)");
  EXPECT_EQ(ErrorOf("5 %", dim::kAngle), "expected an angle, got '%' (dimensionless)");
  EXPECT_EQ(ErrorOf("1 kg*m^3/s", dim::kLength), "expected a length, got 'kg*m^3/s' (kg*m^3/s)");
}

TEST(Units, BadText) {
  EXPECT_EQ(ErrorOf("10 fet", dim::kLength), "unknown unit 'fet' (did you mean 'ft'?)");
  EXPECT_EQ(ErrorOf("1 slg", dim::kMass), "unknown unit 'slg' (did you mean 'slug'?)");
  EXPECT_EQ(ErrorOf("2 ft2", dim::kArea), "unknown unit 'ft2' (did you mean 'ft^2'?)");
  EXPECT_EQ(ErrorOf("3 lb", dim::kMass),
            "'lb' is ambiguous: use 'lbm' (mass) or 'lbf' (force)");
  EXPECT_EQ(ErrorOf("1 slug*fot^2", dim::kInertia),
            "unknown unit 'fot' (did you mean 'ft'?) in unit 'slug*fot^2'");
  EXPECT_EQ(ErrorOf("heavy", dim::kMass), "expected a number (with an optional unit), got 'heavy'");
  EXPECT_EQ(ErrorOf("", dim::kMass), "expected a number, got an empty value");
  EXPECT_EQ(ErrorOf("1 m^0.5", dim::kLength), "exponents must be integers in unit 'm^0.5'");
  EXPECT_EQ(ErrorOf("1 m^", dim::kLength), "missing exponent after '^' in unit 'm^'");
  EXPECT_EQ(ErrorOf("1 (m", dim::kLength), "missing ')' in unit '(m'");
  // An exponent past std::stoi's range threw std::out_of_range out of the reader.
  EXPECT_EQ(ErrorOf("5 kg/m^92233720368568834775807", dim::kDensity),
            "exponent '92233720368568834775807' is out of range (at most 99 in size) in unit "
            "'kg/m^92233720368568834775807'");
  EXPECT_EQ(ErrorOf("1 m^-100", dim::kLength),
            "exponent '-100' is out of range (at most 99 in size) in unit 'm^-100'");
  EXPECT_EQ(ErrorOf("1 m//s", dim::kVelocity), "unexpected '/' in unit 'm//s'");
  EXPECT_EQ(ErrorOf("inf m", dim::kLength), "expected a finite number, got 'inf m'");
  EXPECT_EQ(ErrorOf("1 degC", dim::kTemperature),
            "affine temperature scales are not supported: use 'K' or 'degR'");
}

TEST(Units, FromSiAndOutputUnits) {
  EXPECT_REL(FromSi(9144.0, "ft"), 30000.0);
  EXPECT_REL(FromSi(kPi, "deg"), 180.0);
  EXPECT_REL(FromSi(14.593902937206364, "slug"), 1.0);
  EXPECT_REL(FromSi(101325.0, "atm"), 1.0);
  EXPECT_REL(FromSi(1.0, "ft/s"), 1.0 / 0.3048);
  EXPECT_REL(ToSi(1.0, "psf"), 4.4482216152605 / (0.3048 * 0.3048));
  EXPECT_THROW(FromSi(1.0, "furlong"), std::invalid_argument);
  EXPECT_EQ(OutputUnit(dim::kLength, UnitSystem::kUs), "ft");
  EXPECT_EQ(OutputUnit(dim::kLength, UnitSystem::kSi), "m");
  EXPECT_EQ(OutputUnit(dim::kAngle, UnitSystem::kSi), "deg");
  EXPECT_EQ(OutputUnit(dim::kAngularRate, UnitSystem::kUs), "deg/s");
  EXPECT_EQ(OutputUnit(dim::kPressure, UnitSystem::kUs), "psf");
  EXPECT_EQ(OutputUnit(dim::kInertia, UnitSystem::kUs), "slug*ft^2");
  EXPECT_EQ(OutputUnit(dim::kAcceleration, UnitSystem::kSi), "m/s^2");
  EXPECT_EQ(OutputUnit(dim::kDensity, UnitSystem::kSi), "kg/m^3");
  EXPECT_EQ(OutputUnit(dim::kPressure, UnitSystem::kSi), "kg/(m*s^2)");
  // Every US output unit parses back to its dimension.
  for (const Dimension& d : {dim::kMass, dim::kLength, dim::kArea, dim::kVelocity,
                             dim::kAcceleration, dim::kForce, dim::kPressure, dim::kDensity,
                             dim::kInertia, dim::kEnergy, dim::kTemperature}) {
    std::string error;
    std::optional<Unit> u = ParseUnit(OutputUnit(d, UnitSystem::kUs), &error);
    ASSERT_TRUE(u) << error;
    EXPECT_EQ(u->dimension, d) << OutputUnit(d, UnitSystem::kUs);
  }
}

TEST(Units, DidYouMean) {
  EXPECT_EQ(EditDistance("mass", "mas"), 1);
  EXPECT_EQ(EditDistance("rtol", "rotl"), 1);  // transposition
  EXPECT_EQ(ClosestMatch("mas", std::vector<std::string>{"mass", "inertia"}), "mass");
  EXPECT_EQ(ClosestMatch("Mass", std::vector<std::string>{"mass"}), "mass");
  EXPECT_EQ(ClosestMatch("zzz", std::vector<std::string>{"mass"}), "");
  EXPECT_EQ(ClosestMatch(std::string(100000, 'm'), std::vector<std::string>{"mass"}), "");
}

// The optimal-string-alignment distance on the whole (n + 1) x (m + 1) table, written
// directly from its recurrence: the reference for the three-row version.
int FullTableDistance(const std::string& a, const std::string& b) {
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  for (size_t i = 0; i <= n; ++i) d[i][0] = static_cast<int>(i);
  for (size_t j = 0; j <= m; ++j) d[0][j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

TEST(Units, EditDistanceEqualsTheFullTableOnRandomWords) {
  // Three letters, lengths 0..9: repeats and adjacent swaps are frequent, so transpositions
  // two rows back are exercised; the distance is an integer, so equality is exact.
  unsigned state = 12345u;
  auto next = [&state] { return (state = state * 1103515245u + 12345u) >> 16; };
  for (int k = 0; k < 3000; ++k) {
    std::string a(next() % 10, 'a'), b(next() % 10, 'a');
    for (char& c : a) c = static_cast<char>('a' + next() % 3);
    for (char& c : b) c = static_cast<char>('a' + next() % 3);
    ASSERT_EQ(EditDistance(a, b), FullTableDistance(a, b)) << "'" << a << "' vs '" << b << "'";
  }
}

}  // namespace
}  // namespace sepsim::io
