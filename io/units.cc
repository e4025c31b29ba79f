#include "io/units.h"

#include <charconv>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "io/text.h"

namespace sepsim::io {

Dimension Dimension::operator*(const Dimension& other) const {
  Dimension r;
  for (int i = 0; i < 5; ++i) r.exponent[i] = exponent[i] + other.exponent[i];
  return r;
}

Dimension Dimension::operator/(const Dimension& other) const {
  Dimension r;
  for (int i = 0; i < 5; ++i) r.exponent[i] = exponent[i] - other.exponent[i];
  return r;
}

Dimension Dimension::Pow(int n) const {
  Dimension r;
  for (int i = 0; i < 5; ++i) r.exponent[i] = exponent[i] * n;
  return r;
}

namespace {

// Exact definitions.
constexpr double kFoot = 0.3048;                 // m
constexpr double kInch = 0.0254;                 // m
constexpr double kPoundMass = 0.45359237;        // kg
constexpr double kStandardGravity = 9.80665;     // m/s^2
constexpr double kPoundForce = kPoundMass * kStandardGravity;  // N
constexpr double kSlug = kPoundForce / kFoot;    // kg (lbf s^2 / ft)
constexpr double kPi = 3.14159265358979323846;

const std::map<std::string, Unit>& UnitTable() {
  using namespace dim;
  static const std::map<std::string, Unit> table = {
      // length
      {"m", {1.0, kLength}},
      {"km", {1000.0, kLength}},
      {"cm", {0.01, kLength}},
      {"mm", {0.001, kLength}},
      {"ft", {kFoot, kLength}},
      {"in", {kInch, kLength}},
      {"nmi", {1852.0, kLength}},
      {"mi", {1609.344, kLength}},
      // time
      {"s", {1.0, kTime}},
      {"ms", {0.001, kTime}},
      {"min", {60.0, kTime}},
      {"h", {3600.0, kTime}},
      // mass
      {"kg", {1.0, kMass}},
      {"g", {0.001, kMass}},
      {"lbm", {kPoundMass, kMass}},
      {"slug", {kSlug, kMass}},
      // force
      {"N", {1.0, kForce}},
      {"kN", {1000.0, kForce}},
      {"lbf", {kPoundForce, kForce}},
      {"klbf", {1000.0 * kPoundForce, kForce}},
      // pressure
      {"Pa", {1.0, kPressure}},
      {"kPa", {1000.0, kPressure}},
      {"MPa", {1.0e6, kPressure}},
      {"psf", {kPoundForce / (kFoot * kFoot), kPressure}},
      {"psi", {kPoundForce / (kInch * kInch), kPressure}},
      {"atm", {101325.0, kPressure}},
      {"bar", {1.0e5, kPressure}},
      // temperature (absolute scales only)
      {"K", {1.0, kTemperature}},
      {"degR", {5.0 / 9.0, kTemperature}},
      // angle
      {"rad", {1.0, kAngle}},
      {"deg", {kPi / 180.0, kAngle}},
      // energy, power
      {"J", {1.0, kEnergy}},
      {"kJ", {1000.0, kEnergy}},
      {"W", {1.0, kPower}},
      {"kW", {1000.0, kPower}},
      // others
      {"%", {0.01, kDimensionless}},
      {"kt", {1852.0 / 3600.0, kVelocity}},
      {"fps", {kFoot, kVelocity}},
      {"Hz", {1.0, kInverseTime}},
      {"g0", {kStandardGravity, kAcceleration}},
  };
  return table;
}

// Names people type that are ambiguous or belong to another system: say why not.
const std::map<std::string, std::string>& RejectedNames() {
  static const std::map<std::string, std::string> names = {
      {"lb", "'lb' is ambiguous: use 'lbm' (mass) or 'lbf' (force)"},
      {"degC", "affine temperature scales are not supported: use 'K' or 'degR'"},
      {"degF", "affine temperature scales are not supported: use 'K' or 'degR'"},
      {"sec", "use 's' for seconds"},
      {"hr", "use 'h' for hours"},
      {"kts", "use 'kt' for knots"},
  };
  return names;
}

std::vector<std::string> UnitNames() {
  std::vector<std::string> names;
  for (const auto& [name, unit] : UnitTable()) names.push_back(name);
  return names;
}

// Recursive-descent parser of unit expressions.
class UnitParser {
 public:
  explicit UnitParser(const std::string& text) : s_(text) {}

  std::optional<Unit> Parse(std::string* error) {
    SkipSpaces();
    if (pos_ == s_.size()) return Unit{};
    std::optional<Unit> u = Expression();
    if (u && (SkipSpaces(), pos_ != s_.size())) {
      Fail(std::string("unexpected '") + s_[pos_] + "'");
      u.reset();
    }
    if (!u && error) *error = error_;
    return u;
  }

 private:
  void SkipSpaces() {
    while (pos_ < s_.size() && (s_[pos_] == ' ' || s_[pos_] == '\t')) ++pos_;
  }
  void Fail(const std::string& message) {
    if (error_.empty()) error_ = message + " in unit '" + s_ + "'";
  }
  // An error about one unit name: the expression is named only if it has more in it.
  void FailName(const std::string& name, const std::string& message) {
    if (!error_.empty()) return;
    error_ = message;
    if (TrimBlanks(s_) != name) error_ += " in unit '" + s_ + "'";
  }
  static bool IsNameStart(char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '%' || c == '_';
  }

  // expression := term { ('*' | '/' | implicit) term }
  std::optional<Unit> Expression() {
    std::optional<Unit> left = Term();
    while (left) {
      const size_t before = pos_;
      SkipSpaces();
      if (pos_ >= s_.size() || s_[pos_] == ')') break;
      char op = '*';
      if (s_[pos_] == '*' || s_[pos_] == '/') {
        op = s_[pos_++];
        SkipSpaces();
      } else if (pos_ == before) {
        Fail(std::string("unexpected '") + s_[pos_] + "'");
        return std::nullopt;
      }
      std::optional<Unit> right = Term();
      if (!right) return std::nullopt;
      if (op == '*') {
        left->factor *= right->factor;
        left->dimension = left->dimension * right->dimension;
      } else {
        left->factor /= right->factor;
        left->dimension = left->dimension / right->dimension;
      }
    }
    return left;
  }

  // term := primary [ '^' integer ]
  std::optional<Unit> Term() {
    std::optional<Unit> base = Primary();
    if (!base) return std::nullopt;
    const size_t after_base = pos_;
    SkipSpaces();
    if (pos_ >= s_.size() || s_[pos_] != '^') pos_ = after_base;  // a space may multiply
    if (pos_ < s_.size() && s_[pos_] == '^') {
      ++pos_;
      SkipSpaces();
      bool paren = pos_ < s_.size() && s_[pos_] == '(';
      if (paren) ++pos_;
      const size_t start = pos_;
      if (pos_ < s_.size() && (s_[pos_] == '-' || s_[pos_] == '+')) ++pos_;
      while (pos_ < s_.size() && std::isdigit(static_cast<unsigned char>(s_[pos_]))) ++pos_;
      if (pos_ < s_.size() && s_[pos_] == '.') {
        Fail("exponents must be integers");
        return std::nullopt;
      }
      const std::string digits = s_.substr(start, pos_ - start);
      if (digits.empty() || digits == "-" || digits == "+") {
        Fail("missing exponent after '^'");
        return std::nullopt;
      }
      if (paren) {
        if (pos_ >= s_.size() || s_[pos_] != ')') {
          Fail("missing ')'");
          return std::nullopt;
        }
        ++pos_;
      }
      // A unit to a power beyond ±99 is a typing error, and std::stoi would overflow.
      const std::string magnitude = digits.substr(digits[0] == '-' || digits[0] == '+' ? 1 : 0);
      if (magnitude.size() > 2) {
        Fail("exponent '" + digits + "' is out of range (at most 99 in size)");
        return std::nullopt;
      }
      const int n = std::stoi(digits);
      base->factor = std::pow(base->factor, n);
      base->dimension = base->dimension.Pow(n);
    }
    return base;
  }

  // primary := name | '(' expression ')' | '1'
  std::optional<Unit> Primary() {
    if (pos_ >= s_.size()) {
      Fail("missing unit");
      return std::nullopt;
    }
    const char c = s_[pos_];
    if (c == '(') {
      ++pos_;
      SkipSpaces();
      std::optional<Unit> inner = Expression();
      if (!inner) return std::nullopt;
      SkipSpaces();
      if (pos_ >= s_.size() || s_[pos_] != ')') {
        Fail("missing ')'");
        return std::nullopt;
      }
      ++pos_;
      return inner;
    }
    if (c == '1') {
      ++pos_;
      return Unit{};
    }
    if (!IsNameStart(c)) {
      Fail(std::string("unexpected '") + c + "'");
      return std::nullopt;
    }
    const size_t start = pos_;
    while (pos_ < s_.size() && (IsNameStart(s_[pos_]) ||
                                std::isdigit(static_cast<unsigned char>(s_[pos_])))) {
      ++pos_;
    }
    const std::string name = s_.substr(start, pos_ - start);
    const auto& table = UnitTable();
    if (auto it = table.find(name); it != table.end()) return it->second;
    if (auto it = RejectedNames().find(name); it != RejectedNames().end()) {
      FailName(name, it->second);
      return std::nullopt;
    }
    std::string hint;
    // "ft2" → "ft^2"
    size_t digits_at = name.find_first_of("0123456789");
    if (digits_at != std::string::npos && digits_at > 0 &&
        table.count(name.substr(0, digits_at))) {
      hint = name.substr(0, digits_at) + "^" + name.substr(digits_at);
    } else {
      hint = ClosestMatch(name, UnitNames());
    }
    if (hint.empty()) {
      FailName(name, "unknown unit '" + name + "'");
    } else {
      FailName(name, "unknown unit '" + name + "' (did you mean '" + hint + "'?)");
    }
    return std::nullopt;
  }

  const std::string& s_;
  size_t pos_ = 0;
  std::string error_;
};

std::string WithArticle(const std::string& noun) {
  const char c = noun.empty() ? 'x' : noun[0];
  const bool vowel = c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u';
  return (vowel ? "an " : "a ") + noun;
}

}  // namespace

std::string SiUnitExpression(const Dimension& d) {
  static const char* kNames[5] = {"kg", "m", "s", "K", "rad"};
  std::string numerator, denominator;
  int n_den = 0;
  for (int i = 0; i < 5; ++i) {
    const int e = d.exponent[i];
    if (e == 0) continue;
    std::string& part = e > 0 ? numerator : denominator;
    if (!part.empty()) part += "*";
    part += kNames[i];
    if (std::abs(e) != 1) part += "^" + std::to_string(std::abs(e));
    if (e < 0) ++n_den;
  }
  if (numerator.empty()) numerator = "1";
  if (denominator.empty()) return numerator;
  return numerator + "/" + (n_den > 1 ? "(" + denominator + ")" : denominator);
}

std::string DimensionName(const Dimension& d) {
  using namespace dim;
  static const std::vector<std::pair<Dimension, const char*>> kNamed = {
      {kDimensionless, "dimensionless number"},
      {kMass, "mass"},
      {kLength, "length"},
      {kTime, "time"},
      {kTemperature, "temperature"},
      {kAngle, "angle"},
      {kArea, "area"},
      {kVolume, "volume"},
      {kVelocity, "velocity"},
      {kAcceleration, "acceleration"},
      {kAngularRate, "angular rate"},
      {kAngularAcceleration, "angular acceleration"},
      {kInverseTime, "rate (1/s)"},
      {kForce, "force"},
      {kPressure, "pressure"},
      {kDensity, "density"},
      {kInertia, "moment of inertia"},
      {kEnergy, "energy or moment"},
      {kPower, "power"},
      {kMassFlow, "mass flow rate"},
      {kGravitationalParameter, "gravitational parameter (m^3/s^2)"},
  };
  for (const auto& [dimension, name] : kNamed) {
    if (dimension == d) return name;
  }
  return SiUnitExpression(d);
}

std::optional<Unit> ParseUnit(const std::string& expression, std::string* error) {
  UnitParser parser(expression);
  return parser.Parse(error);
}

namespace {

// "<number> [unit]" → number, the unit text as written, and the SI quantity.
struct ParsedText {
  std::string unit_text;
  Quantity quantity;
};

std::optional<ParsedText> ParseText(const std::string& text, const std::string& bare_unit,
                                    std::string* error) {
  auto fail = [&](const std::string& message) -> std::optional<ParsedText> {
    if (error) *error = message;
    return std::nullopt;
  };
  const std::string t = Trim(text);
  if (t.empty()) return fail("expected a number, got an empty value");
  const char* end = t.data() + t.size();
  const char* p = t.data();
  bool negative = false;
  if (*p == '+' || *p == '-') {
    negative = *p == '-';
    ++p;
  }
  double number = 0.0;
  const auto [ptr, ec] = std::from_chars(p, end, number);
  if (ec != std::errc() || ptr == p) {
    return fail("expected a number (with an optional unit), got '" + t + "'");
  }
  // from_chars accepts "inf" and "nan"; a scenario never means them.
  if (!std::isfinite(number)) return fail("expected a finite number, got '" + t + "'");
  if (negative) number = -number;
  ParsedText parsed;
  parsed.unit_text = Trim(std::string(ptr, end));
  const std::string& expression = parsed.unit_text.empty() ? bare_unit : parsed.unit_text;
  std::string unit_error;
  std::optional<Unit> unit = ParseUnit(expression, &unit_error);
  if (!unit) return fail(unit_error);
  parsed.quantity = Quantity{number * unit->factor, unit->dimension};
  return parsed;
}

}  // namespace

std::optional<Quantity> ParseAnyQuantity(const std::string& text, std::string* error,
                                         const std::string& bare_unit) {
  std::optional<ParsedText> parsed = ParseText(text, bare_unit, error);
  if (!parsed) return std::nullopt;
  return parsed->quantity;
}

QuantityResult ParseQuantity(const std::string& text, const Dimension& expected,
                             const QuantityOptions& options) {
  QuantityResult result;
  std::string bare = options.bare_unit;
  if (bare.empty() && expected == dim::kAngle) bare = "deg";
  std::optional<ParsedText> parsed = ParseText(text, bare, &result.error);
  if (!parsed) return result;
  // A bare number is SI in the expected dimension unless the schema names its unit.
  if (parsed->unit_text.empty() && bare.empty()) {
    result.value = parsed->quantity.value;
    return result;
  }
  const Dimension& got = parsed->quantity.dimension;
  if (got != expected) {
    const std::string wanted = "expected " + WithArticle(DimensionName(expected));
    if (parsed->unit_text.empty()) {
      result.error = wanted + ", got a bare number (give a unit, e.g. '" + Trim(text) + " " +
                     SiUnitExpression(expected) + "')";
    } else {
      result.error = wanted + ", got '" + parsed->unit_text + "' (" +
                     (got == dim::kDimensionless ? "dimensionless" : DimensionName(got)) + ")";
    }
    return result;
  }
  result.value = parsed->quantity.value;
  return result;
}

double ToSi(double value, const std::string& unit) {
  std::string error;
  std::optional<Unit> u = ParseUnit(unit, &error);
  if (!u) throw std::invalid_argument(error);
  return value * u->factor;
}

double FromSi(double si, const std::string& unit) {
  std::string error;
  std::optional<Unit> u = ParseUnit(unit, &error);
  if (!u) throw std::invalid_argument(error);
  return si / u->factor;
}

std::string OutputUnit(const Dimension& d, UnitSystem system) {
  using namespace dim;
  // Angles in degrees in both systems (what engineers read on a plot).
  if (d == kAngle) return "deg";
  if (d == kAngularRate) return "deg/s";
  if (d == kAngularAcceleration) return "deg/s^2";
  if (system == UnitSystem::kSi) return SiUnitExpression(d);
  static const std::vector<std::pair<Dimension, const char*>> kUs = {
      {kDimensionless, "1"},   {kMass, "slug"},          {kLength, "ft"},
      {kTime, "s"},            {kTemperature, "degR"},   {kArea, "ft^2"},
      {kVolume, "ft^3"},       {kVelocity, "ft/s"},      {kAcceleration, "ft/s^2"},
      {kInverseTime, "1/s"},   {kForce, "lbf"},          {kPressure, "psf"},
      {kDensity, "slug/ft^3"}, {kInertia, "slug*ft^2"},  {kEnergy, "ft*lbf"},
      {kPower, "ft*lbf/s"},    {kMassFlow, "slug/s"},    {kGravitationalParameter, "ft^3/s^2"},
  };
  for (const auto& [dimension, unit] : kUs) {
    if (dimension == d) return unit;
  }
  return SiUnitExpression(d);
}

int EditDistance(const std::string& a, const std::string& b) {
  // Three rows of the (n + 1) x (m + 1) table: the transposition reaches two rows back.
  const size_t n = a.size(), m = b.size();
  std::vector<int> back2(m + 1), back1(m + 1), row(m + 1);
  for (size_t j = 0; j <= m; ++j) back1[j] = static_cast<int>(j);
  for (size_t i = 1; i <= n; ++i) {
    row[0] = static_cast<int>(i);
    for (size_t j = 1; j <= m; ++j) {
      const int cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({back1[j] + 1, row[j - 1] + 1, back1[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        row[j] = std::min(row[j], back2[j - 2] + 1);
      }
    }
    std::swap(back2, back1);
    std::swap(back1, row);
  }
  return back1[m];
}

}  // namespace sepsim::io
