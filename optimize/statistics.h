// Statistics of Monte Carlo results: moments, percentiles, event probabilities with
// confidence intervals, rank correlation, running estimates, and the special functions
// behind them.
//
// * Mean and standard deviation: the sample mean and the unbiased (n - 1) sample standard
//   deviation, accumulated with Welford's algorithm (Welford 1962, Technometrics 4(3)).
// * Percentiles: Hyndman & Fan (1996, The American Statistician 50(4)) type 7, the
//   default of R, NumPy and Excel PERCENTILE.INC: with the sorted values x_(1..n) and
//   h = (n - 1) p, Q(p) = x_(⌊h⌋+1) + (h - ⌊h⌋) (x_(⌊h⌋+2) - x_(⌊h⌋+1)).
// * Probability of an event from k successes in n trials, with two-sided intervals:
//   - Wilson score interval (Wilson 1927, JASA 22(158)):
//       (p̂ + z²/2n ± z √(p̂(1-p̂)/n + z²/4n²)) / (1 + z²/n), z = Φ^-1(1 - α/2);
//   - Clopper–Pearson "exact" interval (Clopper & Pearson 1934, Biometrika 26(4)):
//       [B^-1(α/2; k, n-k+1), B^-1(1-α/2; k+1, n-k)], 0 when k = 0 and 1 when k = n,
//     where B^-1 is the inverse of the regularized incomplete beta I_x(a, b). Its coverage
//     is at least 1 - α for every p (conservative); Wilson's is close to 1 - α on average.
// * Regularized incomplete beta I_x(a, b): the continued fraction of Numerical Recipes 3rd
//   ed. §6.4 (modified Lentz), with the symmetry I_x(a,b) = 1 - I_{1-x}(b,a) where it
//   converges slowly; the inverse by bisection on [0, 1] to 1e-15 (I_x is monotone in x,
//   so bisection cannot fail), which is fast enough for a report.
// * Regularized incomplete gamma P(a, x), Q(a, x): series / continued fraction (Numerical
//   Recipes §6.2), for chi-square tail probabilities.
// * Kolmogorov–Smirnov p-value: the asymptotic Kolmogorov distribution with Stephens'
//   (1970) small-sample correction λ = (√n + 0.12 + 0.11/√n) D.
// * Spearman rank correlation: the Pearson correlation of the ranks, ties given the
//   average of the ranks they span (so it is exact with ties, not 1 - 6Σd²/(n(n²-1))).
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

namespace sepsim::optimize {

/// Running mean and standard deviation (Welford). Values in any unit; results in it.
class RunningMoments {
 public:
  void Add(double x);
  size_t count() const { return n_; }
  double mean() const { return mean_; }
  /// Unbiased sample variance (n - 1 denominator); NaN for n < 2.
  double variance() const;
  /// √variance(); NaN for n < 2.
  double sigma() const;

 private:
  size_t n_ = 0;
  double mean_ = 0.0;
  double m2_ = 0.0;
};

/// Mean of `values`; NaN when empty.
double Mean(const std::vector<double>& values);
/// Unbiased sample standard deviation; NaN for fewer than two values.
double StandardDeviation(const std::vector<double>& values);

/// Hyndman–Fan type 7 percentile. @param p probability in [0, 1] (0.5 = median).
/// @return NaN when empty. NaN values must be removed by the caller.
double Percentile(std::vector<double> values, double p);
/// Several percentiles with one sort.
std::vector<double> Percentiles(std::vector<double> values, const std::vector<double>& ps);

/// An estimated probability with a two-sided confidence interval.
struct ProbabilityEstimate {
  size_t successes = 0;
  size_t trials = 0;
  double estimate = 0.0;  ///< k / n (NaN when n = 0)
  double lower = 0.0;     ///< lower end of the interval
  double upper = 1.0;     ///< upper end of the interval
};

/// Wilson score interval. @param confidence e.g. 0.95.
ProbabilityEstimate WilsonInterval(size_t successes, size_t trials, double confidence = 0.95);
/// Clopper–Pearson exact interval. @param confidence e.g. 0.95.
ProbabilityEstimate ClopperPearsonInterval(size_t successes, size_t trials,
                                           double confidence = 0.95);

/// Spearman rank correlation of paired samples (ties averaged).
/// @return NaN if n < 2 or either sample is constant. @pre x.size() == y.size().
double SpearmanCorrelation(const std::vector<double>& x, const std::vector<double>& y);
/// Pearson correlation; NaN if n < 2 or either sample is constant.
double PearsonCorrelation(const std::vector<double>& x, const std::vector<double>& y);
/// Ranks 1..n with ties given their average rank.
std::vector<double> AverageRanks(const std::vector<double>& values);

/// Sample counts at which to report running estimates: about `per_decade` points per
/// decade, geometrically spaced from `first` to `total` (total always included).
std::vector<size_t> ConvergenceCheckpoints(size_t total, size_t first = 10,
                                           int per_decade = 10);

/// One point of a running (convergence) estimate.
struct RunningPoint {
  size_t count = 0;   ///< samples used: the first `count` values in sample-index order
  double value = 0.0; ///< the statistic of those samples
  double lower = 0.0; ///< interval (probabilities only; else equal to value)
  double upper = 0.0;
};

/// Running mean at each checkpoint count (values in sample-index order).
std::vector<RunningPoint> RunningMean(const std::vector<double>& values,
                                      const std::vector<size_t>& checkpoints);
/// Running standard deviation.
std::vector<RunningPoint> RunningSigma(const std::vector<double>& values,
                                       const std::vector<size_t>& checkpoints);
/// Running percentile p.
std::vector<RunningPoint> RunningPercentile(const std::vector<double>& values, double p,
                                            const std::vector<size_t>& checkpoints);
/// Running probability of `events` (1 = event happened) with Wilson intervals.
std::vector<RunningPoint> RunningProbability(const std::vector<bool>& events,
                                             const std::vector<size_t>& checkpoints,
                                             double confidence = 0.95);

/// Regularized incomplete beta I_x(a, b). @pre a, b > 0; x clamped to [0, 1].
double RegularizedIncompleteBeta(double a, double b, double x);
/// x with I_x(a, b) = p, by bisection (absolute accuracy 1e-15). @pre 0 ≤ p ≤ 1.
double InverseRegularizedIncompleteBeta(double a, double b, double p);
/// Regularized lower incomplete gamma P(a, x). @pre a > 0, x ≥ 0.
double RegularizedGammaP(double a, double x);
/// Upper: Q(a, x) = 1 - P(a, x), computed without cancellation.
double RegularizedGammaQ(double a, double x);
/// P(χ²_dof ≥ x): the p-value of a chi-square statistic.
double ChiSquareSurvival(double x, double dof);
/// P(D_n ≥ d) for the one-sample Kolmogorov–Smirnov statistic (asymptotic + Stephens).
double KolmogorovSmirnovPValue(double d, size_t n);
/// One-sample KS statistic D_n = sup |F_n(x) - F(x)| of `values` against `cdf`.
double KolmogorovSmirnovStatistic(std::vector<double> values,
                                  const std::function<double(double)>& cdf);

}  // namespace sepsim::optimize
