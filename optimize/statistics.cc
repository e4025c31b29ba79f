#include "optimize/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "optimize/random.h"

namespace sepsim::optimize {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Sorted-data type 7 percentile.
double SortedPercentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return kNaN;
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("percentile p must be in [0, 1]");
  const double h = (static_cast<double>(sorted.size()) - 1.0) * p;
  const size_t lo = static_cast<size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  return sorted[lo] + (h - static_cast<double>(lo)) * (sorted[lo + 1] - sorted[lo]);
}

double ZForConfidence(double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("confidence must be in (0, 1)");
  }
  return InverseNormalCdf(1.0 - 0.5 * (1.0 - confidence));
}

// Continued fraction of the incomplete beta (Numerical Recipes 3rd ed., betacf).
double BetaContinuedFraction(double a, double b, double x) {
  constexpr double kTiny = 1e-300;
  constexpr double kEpsilon = 1e-16;
  const double qab = a + b, qap = a + 1.0, qam = a - 1.0;
  double c = 1.0;
  double d = 1.0 - qab * x / qap;
  if (std::fabs(d) < kTiny) d = kTiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 10000; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1.0 + aa * d;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = 1.0 + aa / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < kEpsilon) break;
  }
  return h;
}

template <typename Getter>
std::vector<RunningPoint> Running(size_t n, const std::vector<size_t>& checkpoints,
                                  Getter statistic_of_first) {
  std::vector<RunningPoint> out;
  for (size_t count : checkpoints) {
    if (count == 0 || count > n) continue;
    RunningPoint point;
    point.count = count;
    point.value = statistic_of_first(count);
    point.lower = point.upper = point.value;
    out.push_back(point);
  }
  return out;
}

}  // namespace

// ------------------------------------------------------------------------------ moments

void RunningMoments::Add(double x) {
  ++n_;
  const double delta = x - mean_;
  mean_ += delta / static_cast<double>(n_);
  m2_ += delta * (x - mean_);
}

double RunningMoments::variance() const {
  return n_ < 2 ? kNaN : m2_ / static_cast<double>(n_ - 1);
}

double RunningMoments::sigma() const { return std::sqrt(variance()); }

double Mean(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  RunningMoments m;
  for (double v : values) m.Add(v);
  return m.mean();
}

double StandardDeviation(const std::vector<double>& values) {
  RunningMoments m;
  for (double v : values) m.Add(v);
  return m.sigma();
}

double Percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  return SortedPercentile(values, p);
}

std::vector<double> Percentiles(std::vector<double> values, const std::vector<double>& ps) {
  std::sort(values.begin(), values.end());
  std::vector<double> out;
  out.reserve(ps.size());
  for (double p : ps) out.push_back(SortedPercentile(values, p));
  return out;
}

// ------------------------------------------------------------------------ probabilities

ProbabilityEstimate WilsonInterval(size_t successes, size_t trials, double confidence) {
  if (successes > trials) throw std::invalid_argument("successes > trials");
  ProbabilityEstimate e;
  e.successes = successes;
  e.trials = trials;
  if (trials == 0) {
    e.estimate = kNaN;
    return e;  // [0, 1]: no information
  }
  const double z = ZForConfidence(confidence);
  const double n = static_cast<double>(trials);
  const double p = static_cast<double>(successes) / n;
  const double z2 = z * z;
  const double center = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half =
      z * std::sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / (1.0 + z2 / n);
  e.estimate = p;
  e.lower = successes == 0 ? 0.0 : std::max(0.0, center - half);
  e.upper = successes == trials ? 1.0 : std::min(1.0, center + half);
  return e;
}

ProbabilityEstimate ClopperPearsonInterval(size_t successes, size_t trials,
                                           double confidence) {
  if (successes > trials) throw std::invalid_argument("successes > trials");
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw std::invalid_argument("confidence must be in (0, 1)");
  }
  ProbabilityEstimate e;
  e.successes = successes;
  e.trials = trials;
  if (trials == 0) {
    e.estimate = kNaN;
    return e;
  }
  const double alpha = 1.0 - confidence;
  const double k = static_cast<double>(successes), n = static_cast<double>(trials);
  e.estimate = k / n;
  e.lower = successes == 0 ? 0.0 : InverseRegularizedIncompleteBeta(k, n - k + 1.0, alpha / 2);
  e.upper = successes == trials
                ? 1.0
                : InverseRegularizedIncompleteBeta(k + 1.0, n - k, 1.0 - alpha / 2);
  return e;
}

// -------------------------------------------------------------------------- correlation

std::vector<double> AverageRanks(const std::vector<double>& values) {
  const size_t n = values.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return values[a] < values[b]; });
  std::vector<double> ranks(n);
  size_t i = 0;
  while (i < n) {
    size_t j = i + 1;
    while (j < n && values[order[j]] == values[order[i]]) ++j;
    // Positions i..j-1 (0-based) hold ranks i+1..j: their average.
    const double rank = 0.5 * (static_cast<double>(i + 1) + static_cast<double>(j));
    for (size_t k = i; k < j; ++k) ranks[order[k]] = rank;
    i = j;
  }
  return ranks;
}

double PearsonCorrelation(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) throw std::invalid_argument("correlation of unequal lengths");
  const size_t n = x.size();
  if (n < 2) return kNaN;
  const double mx = Mean(x), my = Mean(y);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const double dx = x[i] - mx, dy = y[i] - my;
    sxy += dx * dy;
    sxx += dx * dx;
    syy += dy * dy;
  }
  if (sxx == 0.0 || syy == 0.0) return kNaN;
  return sxy / std::sqrt(sxx * syy);
}

double SpearmanCorrelation(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) throw std::invalid_argument("correlation of unequal lengths");
  return PearsonCorrelation(AverageRanks(x), AverageRanks(y));
}

// ---------------------------------------------------------------------- running estimates

std::vector<size_t> ConvergenceCheckpoints(size_t total, size_t first, int per_decade) {
  std::vector<size_t> out;
  if (total == 0) return out;
  first = std::max<size_t>(1, std::min(first, total));
  const double step = std::pow(10.0, 1.0 / std::max(1, per_decade));
  for (double c = static_cast<double>(first); c < static_cast<double>(total); c *= step) {
    const size_t count = static_cast<size_t>(std::llround(c));
    if (out.empty() || count > out.back()) out.push_back(count);
  }
  if (out.empty() || out.back() != total) out.push_back(total);
  return out;
}

std::vector<RunningPoint> RunningMean(const std::vector<double>& values,
                                      const std::vector<size_t>& checkpoints) {
  std::vector<RunningPoint> out;
  RunningMoments m;
  size_t next = 0;
  for (size_t c : checkpoints) {
    if (c == 0 || c > values.size()) continue;
    while (next < c) m.Add(values[next++]);
    out.push_back({c, m.mean(), m.mean(), m.mean()});
  }
  return out;
}

std::vector<RunningPoint> RunningSigma(const std::vector<double>& values,
                                       const std::vector<size_t>& checkpoints) {
  std::vector<RunningPoint> out;
  RunningMoments m;
  size_t next = 0;
  for (size_t c : checkpoints) {
    if (c == 0 || c > values.size()) continue;
    while (next < c) m.Add(values[next++]);
    out.push_back({c, m.sigma(), m.sigma(), m.sigma()});
  }
  return out;
}

std::vector<RunningPoint> RunningPercentile(const std::vector<double>& values, double p,
                                            const std::vector<size_t>& checkpoints) {
  return Running(values.size(), checkpoints, [&](size_t count) {
    return Percentile(std::vector<double>(values.begin(), values.begin() + count), p);
  });
}

std::vector<RunningPoint> RunningProbability(const std::vector<bool>& events,
                                             const std::vector<size_t>& checkpoints,
                                             double confidence) {
  std::vector<RunningPoint> out;
  size_t next = 0, k = 0;
  for (size_t c : checkpoints) {
    if (c == 0 || c > events.size()) continue;
    while (next < c) k += events[next++] ? 1 : 0;
    const ProbabilityEstimate e = WilsonInterval(k, c, confidence);
    out.push_back({c, e.estimate, e.lower, e.upper});
  }
  return out;
}

// ---------------------------------------------------------------------- special functions

double RegularizedIncompleteBeta(double a, double b, double x) {
  if (!(a > 0.0 && b > 0.0)) throw std::invalid_argument("incomplete beta needs a, b > 0");
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double log_front = std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                           a * std::log(x) + b * std::log1p(-x);
  const double front = std::exp(log_front);
  // The continued fraction converges fast for x < (a+1)/(a+b+2); use symmetry beyond.
  if (x < (a + 1.0) / (a + b + 2.0)) return front * BetaContinuedFraction(a, b, x) / a;
  return 1.0 - front * BetaContinuedFraction(b, a, 1.0 - x) / b;
}

double InverseRegularizedIncompleteBeta(double a, double b, double p) {
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("probability must be in [0, 1]");
  if (p == 0.0) return 0.0;
  if (p == 1.0) return 1.0;
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200 && hi - lo > 1e-15; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (RegularizedIncompleteBeta(a, b, mid) < p) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

double RegularizedGammaP(double a, double x) {
  if (!(a > 0.0) || x < 0.0) throw std::invalid_argument("incomplete gamma needs a > 0, x ≥ 0");
  if (x == 0.0) return 0.0;
  if (x >= a + 1.0) return 1.0 - RegularizedGammaQ(a, x);
  // Series: P = e^-x x^a / Γ(a+1) Σ x^n / ((a+1)…(a+n)).
  double term = 1.0 / a, sum = term, ap = a;
  for (int n = 0; n < 100000; ++n) {
    ap += 1.0;
    term *= x / ap;
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * 1e-16) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

double RegularizedGammaQ(double a, double x) {
  if (!(a > 0.0) || x < 0.0) throw std::invalid_argument("incomplete gamma needs a > 0, x ≥ 0");
  if (x < a + 1.0) return 1.0 - RegularizedGammaP(a, x);
  // Continued fraction (modified Lentz), Numerical Recipes gcf.
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < 1e-16) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

double ChiSquareSurvival(double x, double dof) {
  if (x <= 0.0) return 1.0;
  return RegularizedGammaQ(0.5 * dof, 0.5 * x);
}

double KolmogorovSmirnovPValue(double d, size_t n) {
  if (n == 0) return 1.0;
  const double sn = std::sqrt(static_cast<double>(n));
  const double lambda = (sn + 0.12 + 0.11 / sn) * d;
  if (lambda <= 0.0) return 1.0;
  constexpr double kPi = 3.14159265358979323846;
  if (lambda < 1.18) {
    // K(λ) = √(2π)/λ Σ exp(-(2k-1)² π² / (8λ²)) converges fast for small λ.
    double sum = 0.0;
    for (int k = 1; k <= 20; ++k) {
      const double m = 2.0 * k - 1.0;
      sum += std::exp(-m * m * kPi * kPi / (8.0 * lambda * lambda));
    }
    return std::clamp(1.0 - std::sqrt(2.0 * kPi) / lambda * sum, 0.0, 1.0);
  }
  // Q(λ) = 2 Σ (-1)^(k-1) exp(-2k²λ²).
  double sum = 0.0, sign = 1.0;
  for (int k = 1; k <= 100; ++k) {
    const double term = std::exp(-2.0 * k * k * lambda * lambda);
    sum += sign * term;
    sign = -sign;
    if (term < 1e-17) break;
  }
  return std::clamp(2.0 * sum, 0.0, 1.0);
}

double KolmogorovSmirnovStatistic(std::vector<double> values,
                                  const std::function<double(double)>& cdf) {
  std::sort(values.begin(), values.end());
  const double n = static_cast<double>(values.size());
  double d = 0.0;
  for (size_t i = 0; i < values.size(); ++i) {
    const double f = cdf(values[i]);
    d = std::max({d, static_cast<double>(i + 1) / n - f, f - static_cast<double>(i) / n});
  }
  return d;
}

}  // namespace sepsim::optimize
