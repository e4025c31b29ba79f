#include "optimize/random.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace sepsim::optimize {

namespace {

constexpr uint32_t kPhiloxM0 = 0xD2511F53u;
constexpr uint32_t kPhiloxM1 = 0xCD9E8D57u;
constexpr uint32_t kPhiloxW0 = 0x9E3779B9u;  // golden ratio
constexpr uint32_t kPhiloxW1 = 0xBB67AE85u;  // sqrt(3) - 1

inline void MulHiLo(uint32_t a, uint32_t b, uint32_t* hi, uint32_t* lo) {
  const uint64_t product = static_cast<uint64_t>(a) * static_cast<uint64_t>(b);
  *hi = static_cast<uint32_t>(product >> 32);
  *lo = static_cast<uint32_t>(product);
}

inline std::array<uint32_t, 4> PhiloxRound(const std::array<uint32_t, 4>& c,
                                           const std::array<uint32_t, 2>& k) {
  uint32_t hi0, lo0, hi1, lo1;
  MulHiLo(kPhiloxM0, c[0], &hi0, &lo0);
  MulHiLo(kPhiloxM1, c[2], &hi1, &lo1);
  return {hi1 ^ c[1] ^ k[0], lo1, hi0 ^ c[3] ^ k[1], lo0};
}

constexpr double k2Pow53Inv = 1.0 / 9007199254740992.0;  // 2^-53

}  // namespace

std::array<uint32_t, 4> Philox4x32_10(const std::array<uint32_t, 4>& counter,
                                      const std::array<uint32_t, 2>& key) {
  std::array<uint32_t, 4> c = counter;
  std::array<uint32_t, 2> k = key;
  c = PhiloxRound(c, k);
  for (int round = 1; round < 10; ++round) {
    k[0] += kPhiloxW0;
    k[1] += kPhiloxW1;
    c = PhiloxRound(c, k);
  }
  return c;
}

uint32_t StreamId(const std::string& name) {
  uint32_t h = 2166136261u;  // FNV-1a offset basis
  for (unsigned char ch : name) {
    h ^= ch;
    h *= 16777619u;  // FNV prime
  }
  return h;
}

Stream::Stream(uint64_t master_seed, uint32_t stream_id, uint64_t sample_index)
    : key_{static_cast<uint32_t>(master_seed), static_cast<uint32_t>(master_seed >> 32)},
      counter_{0u, stream_id, static_cast<uint32_t>(sample_index),
               static_cast<uint32_t>(sample_index >> 32)} {}

uint32_t Stream::NextUint32() {
  if (next_ == 4) {
    buffer_ = Philox4x32_10(counter_, key_);
    // 2^32 blocks = 2^34 words per (sample, stream): never reached by a dispersion.
    ++counter_[0];
    next_ = 0;
  }
  ++words_used_;
  return buffer_[next_++];
}

uint64_t Stream::NextUint64() {
  const uint64_t hi = NextUint32();
  const uint64_t lo = NextUint32();
  return (hi << 32) | lo;
}

double Stream::Uniform() { return static_cast<double>(NextUint64() >> 11) * k2Pow53Inv; }

double Stream::UniformOpen() {
  return (static_cast<double>(NextUint64() >> 11) + 0.5) * k2Pow53Inv;
}

double Stream::Uniform(double a, double b) { return a + (b - a) * Uniform(); }

double Stream::Normal() { return InverseNormalCdf(UniformOpen()); }

double Stream::Normal(double mean, double sigma) { return mean + sigma * Normal(); }

double Stream::TruncatedNormal(double mean, double sigma, double lower, double upper,
                               int max_redraws) {
  for (int attempt = 0; attempt <= max_redraws; ++attempt) {
    const double x = Normal(mean, sigma);
    if (x >= lower && x <= upper) return x;
  }
  std::ostringstream s;
  s.precision(17);
  s << "truncated normal (mean " << mean << ", sigma " << sigma << ", window [" << lower
    << ", " << upper << "]) drew " << (max_redraws + 1)
    << " values outside its window; widen the window or raise max_redraws";
  throw SamplingError(s.str());
}

size_t Stream::Discrete(const std::vector<double>& weights) {
  double total = 0.0;
  for (double w : weights) {
    if (!(w >= 0.0) || !std::isfinite(w)) {
      throw std::invalid_argument("discrete weights must be finite and non-negative");
    }
    total += w;
  }
  if (!(total > 0.0)) throw std::invalid_argument("discrete weights must have a positive sum");
  const double target = Uniform() * total;
  double cumulative = 0.0;
  for (size_t k = 0; k < weights.size(); ++k) {
    cumulative += weights[k];
    if (target < cumulative) return k;
  }
  // Rounding of the running sum can leave target ≥ cumulative: the last positive weight.
  for (size_t k = weights.size(); k-- > 0;) {
    if (weights[k] > 0.0) return k;
  }
  return weights.size() - 1;
}

double InverseNormalCdf(double p) {
  if (std::isnan(p) || p < 0.0 || p > 1.0) return std::numeric_limits<double>::quiet_NaN();
  if (p == 0.0) return -std::numeric_limits<double>::infinity();
  if (p == 1.0) return std::numeric_limits<double>::infinity();
  // Coefficients of AS241 PPND16 (Wichura 1988), as in R's nmath/qnorm.c.
  const double q = p - 0.5;
  if (std::fabs(q) <= 0.425) {
    const double r = 0.180625 - q * q;
    return q *
           (((((((r * 2509.0809287301226727 + 33430.575583588128105) * r +
                 67265.770927008700853) * r + 45921.953931549871457) * r +
               13731.693765509461125) * r + 1971.5909503065514427) * r +
             133.14166789178437745) * r + 3.387132872796366608) /
           (((((((r * 5226.495278852545925 + 28729.085735721942674) * r +
                 39307.89580009271061) * r + 21213.794301586595867) * r +
               5394.1960214247511077) * r + 687.1870074920579083) * r +
             42.313330701600911252) * r + 1.0);
  }
  double r = q < 0.0 ? p : 1.0 - p;
  r = std::sqrt(-std::log(r));
  double value;
  if (r <= 5.0) {
    r -= 1.6;
    value = (((((((r * 7.7454501427834140764e-4 + 0.0227238449892691845833) * r +
                  0.24178072517745061177) * r + 1.27045825245236838258) * r +
                3.64784832476320460504) * r + 5.7694972214606914055) * r +
              4.6303378461565452959) * r + 1.42343711074968357734) /
            (((((((r * 1.05075007164441684324e-9 + 5.475938084995344946e-4) * r +
                  0.0151986665636164571966) * r + 0.14810397642748007459) * r +
                0.68976733498510000455) * r + 1.6763848301838038494) * r +
              2.05319162663775882187) * r + 1.0);
  } else {
    r -= 5.0;
    value = (((((((r * 2.01033439929228813265e-7 + 2.71155556874348757815e-5) * r +
                  0.0012426609473880784386) * r + 0.026532189526576123093) * r +
                0.29656057182850489123) * r + 1.7848265399172913358) * r +
              5.4637849111641143699) * r + 6.6579046435011037772) /
            (((((((r * 2.04426310338993978564e-15 + 1.4215117583164458887e-7) * r +
                  1.8463183175100546818e-5) * r + 7.868691311456132591e-4) * r +
                0.0148753612908506148525) * r + 0.13692988092273580531) * r +
              0.59983220655588793769) * r + 1.0);
  }
  return q < 0.0 ? -value : value;
}

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

}  // namespace sepsim::optimize
