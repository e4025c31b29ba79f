// Tests of the statistics against hand values, published values and their own theory.
#include "optimize/statistics.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "optimize/random.h"

namespace sepsim::optimize {
namespace {

TEST(Moments, HandValues) {
  const std::vector<double> x = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(Mean(x), 5.0);
  // Σ(x − 5)² = 32, n − 1 = 7.
  EXPECT_DOUBLE_EQ(StandardDeviation(x), std::sqrt(32.0 / 7.0));
  EXPECT_TRUE(std::isnan(StandardDeviation({1.0})));
  EXPECT_TRUE(std::isnan(Mean({})));
  // Welford keeps its digits where the naive Σx² − n x̄² loses them all.
  RunningMoments m;
  for (double v : {1e9 + 4, 1e9 + 7, 1e9 + 13, 1e9 + 16}) m.Add(v);
  EXPECT_DOUBLE_EQ(m.variance(), 30.0);
}

TEST(Percentile, HyndmanFanType7) {
  // Values of R quantile(type = 7) / NumPy percentile (linear).
  EXPECT_DOUBLE_EQ(Percentile({1, 2, 3, 4}, 0.25), 1.75);
  EXPECT_DOUBLE_EQ(Percentile({4, 3, 2, 1}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Percentile({1, 2, 3, 4, 5, 6, 7, 8, 9, 10}, 0.9), 9.1);
  EXPECT_DOUBLE_EQ(Percentile({3, 1, 2}, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Percentile({3, 1, 2}, 1.0), 3.0);
  EXPECT_DOUBLE_EQ(Percentile({42}, 0.3), 42.0);
  const std::vector<double> ps = Percentiles({10, 20, 30, 40, 50}, {0.1, 0.5, 0.99});
  EXPECT_DOUBLE_EQ(ps[0], 14.0);
  EXPECT_DOUBLE_EQ(ps[1], 30.0);
  EXPECT_DOUBLE_EQ(ps[2], 49.6);
}

TEST(Wilson, ClosedForm) {
  const double z = 1.959963984540054;
  // 5/10: centre ½, half-width z √(0.025 + z²/400) / (1 + z²/10).
  const ProbabilityEstimate half = WilsonInterval(5, 10);
  const double w = z * std::sqrt(0.025 + z * z / 400.0) / (1.0 + z * z / 10.0);
  EXPECT_NEAR(half.lower, 0.5 - w, 1e-15);
  EXPECT_NEAR(half.upper, 0.5 + w, 1e-15);
  EXPECT_NEAR(half.lower, 0.2366, 5e-5);  // published to four digits
  // 0/10: [0, (z²/n) / (1 + z²/n)].
  const ProbabilityEstimate none = WilsonInterval(0, 10);
  EXPECT_EQ(none.lower, 0.0);
  EXPECT_NEAR(none.upper, (z * z / 10.0) / (1.0 + z * z / 10.0), 1e-15);
  const ProbabilityEstimate all = WilsonInterval(10, 10);
  EXPECT_NEAR(all.lower, 1.0 - none.upper, 1e-15);
  EXPECT_EQ(all.upper, 1.0);
}

TEST(ClopperPearson, PublishedValues) {
  // Bisection to 1e-15 on an incomplete beta good to ~1e-13: 1e-10 is generous.
  // 0/10 and 10/10 have closed forms 1 − 0.025^(1/10) and 0.025^(1/10).
  const double edge = 1.0 - std::pow(0.025, 0.1);
  ProbabilityEstimate e = ClopperPearsonInterval(0, 10);
  EXPECT_EQ(e.lower, 0.0);
  EXPECT_NEAR(e.upper, edge, 1e-10);
  EXPECT_NEAR(e.upper, 0.3085, 5e-5);  // tables: [0, 0.3085]
  e = ClopperPearsonInterval(10, 10);
  EXPECT_NEAR(e.lower, 1.0 - edge, 1e-10);
  EXPECT_EQ(e.upper, 1.0);
  e = ClopperPearsonInterval(5, 10);
  EXPECT_NEAR(e.lower, 0.1870860284, 1e-9);  // tables: [0.1871, 0.8129]
  EXPECT_NEAR(e.upper, 0.8129139716, 1e-9);
  EXPECT_NEAR(e.lower + e.upper, 1.0, 1e-12);  // symmetric at k = n/2
}

// I_x(a, b) by finite sums for integer a and b (binomial tail) or where one of them is ½
// and the other an integer or ½ (Student t of even degrees of freedom, arcsine): an
// evaluation that shares nothing with the continued fraction under test.
double FiniteSumIncompleteBeta(double a, double b, double x) {
  const auto is_integer = [](double v) { return v == std::floor(v); };
  if (a == 0.5 && b == 0.5) return 2.0 / M_PI * std::asin(std::sqrt(x));
  if (a == 0.5) return 1.0 - FiniteSumIncompleteBeta(b, a, 1.0 - x);
  if (b == 0.5) {
    EXPECT_TRUE(is_integer(a));
    double c = 1.0, power = 1.0, sum = 0.0;  // C(2k, k)/4^k and y^k
    for (int k = 0; k < static_cast<int>(a); ++k) {
      sum += c * power;
      c *= (2.0 * k + 1.0) / (2.0 * k + 2.0);
      power *= x;
    }
    return 1.0 - std::sqrt(1.0 - x) * sum;
  }
  EXPECT_TRUE(is_integer(a) && is_integer(b));
  // Terms t_j = C(n, j) x^j (1 − x)^(n − j), n = a + b − 1, relative to the mode's.
  const int n = static_cast<int>(a + b) - 1, k = static_cast<int>(a);
  const int mode = std::clamp(static_cast<int>(std::floor((n + 1) * x)), 0, n);
  const double ratio = x / (1.0 - x);
  std::vector<double> t(n + 1, 0.0);
  t[mode] = 1.0;
  for (int j = mode; j < n; ++j) t[j + 1] = t[j] * (n - j) / (j + 1.0) * ratio;
  for (int j = mode; j > 0; --j) t[j - 1] = t[j] * j / ((n - j + 1.0) * ratio);
  double head = 0.0, tail = 0.0;  // j < a and j ≥ a; the smaller one is used
  for (int j = 0; j < k; ++j) head += t[j];
  for (int j = n; j >= k; --j) tail += t[j];
  return tail <= head ? tail / (head + tail) : 1.0 - head / (head + tail);
}

TEST(IncompleteBeta, SpecialCasesAndReference) {
  // I_x(1, 1) = x; I_x(a, 1) = x^a; I_x(1, b) = 1 − (1 − x)^b.
  EXPECT_NEAR(RegularizedIncompleteBeta(1, 1, 0.3), 0.3, 1e-15);
  EXPECT_NEAR(RegularizedIncompleteBeta(3.5, 1, 0.7), std::pow(0.7, 3.5), 1e-14);
  EXPECT_NEAR(RegularizedIncompleteBeta(1, 4, 0.2), 1 - std::pow(0.8, 4), 1e-14);
  EXPECT_NEAR(InverseRegularizedIncompleteBeta(3.5, 1, std::pow(0.7, 3.5)), 0.7, 1e-14);
  // Two references computed by finite sums, with neither the continued fraction nor lgamma:
  // * integer a, b: I_x(a, b) = P(Binomial(a + b − 1, x) ≥ a) (Abramowitz & Stegun 26.5.24),
  //   the binomial terms by their ratio from the mode, normalised by their own sum;
  // * integer a, b = ½: I_y(a, ½) = 1 − √(1 − y) Σ_{k<a} C(2k, k)/4^k y^k, the Student t
  //   distribution of even degrees of freedom 2a at y = ν/(ν + t²) (A&S 26.7.3, 26.7.1),
  //   a = ½ by symmetry I_x(a, b) = 1 − I_{1−x}(b, a), and I_x(½, ½) = (2/π) asin √x.
  // Both are accurate to ~1e-15·√(terms). Our continued fraction is good to ~1e-13 absolute
  // over these parameters (7e-13 at a = 1000, b = 900), hence 2e-12.
  for (double a : {0.5, 1.0, 3.0, 10.0, 100.0, 1000.0}) {
    for (double b : {0.5, 2.0, 7.0, 50.0, 900.0}) {
      for (int i = 1; i < 20; ++i) {
        const double x = i / 20.0;
        EXPECT_NEAR(RegularizedIncompleteBeta(a, b, x), FiniteSumIncompleteBeta(a, b, x), 2e-12)
            << a << " " << b << " " << x;
      }
    }
  }
  // Published quantiles of Student's t (two-sided 5 %: t = 12.7062047361747 for 1 degree
  // of freedom, 2.22813885198627 for 10, 1.98397151852355 for 100): P(|T| > t) =
  // I_{ν/(ν+t²)}(ν/2, ½) = 0.05, odd ν included (a = 0.5, 50, where the sums above do not go).
  EXPECT_NEAR(RegularizedIncompleteBeta(0.5, 0.5, 1.0 / (1.0 + 12.7062047361747 * 12.7062047361747)),
              0.05, 1e-13);
  EXPECT_NEAR(RegularizedIncompleteBeta(5.0, 0.5, 10.0 / (10.0 + 2.22813885198627 * 2.22813885198627)),
              0.05, 1e-13);
  EXPECT_NEAR(RegularizedIncompleteBeta(50.0, 0.5, 100.0 / (100.0 + 1.98397151852355 * 1.98397151852355)),
              0.05, 1e-13);
  EXPECT_NEAR(RegularizedIncompleteBeta(1.5, 0.5, 3.0 / (3.0 + 3.18244630528371 * 3.18244630528371)),
              0.05, 1e-13);  // ν = 3
}

TEST(ChiSquareAndKs, TailProbabilities) {
  // 95th percentiles of χ²: 3.841458820694124 (1 dof), 18.307038053275146 (10 dof).
  EXPECT_NEAR(ChiSquareSurvival(3.841458820694124, 1), 0.05, 1e-12);
  EXPECT_NEAR(ChiSquareSurvival(18.307038053275146, 10), 0.05, 1e-12);
  EXPECT_NEAR(ChiSquareSurvival(2.0, 2), std::exp(-1.0), 1e-14);  // χ²_2 is exponential
  // Kolmogorov distribution: P(K > 1.3581) = 0.05, P(K > 1.6276) = 0.01 (tables, 4
  // digits); with n = 10^8 the Stephens correction is negligible.
  const double n = 1e8;
  EXPECT_NEAR(KolmogorovSmirnovPValue(1.3581 / std::sqrt(n), size_t(n)), 0.05, 1e-4);
  EXPECT_NEAR(KolmogorovSmirnovPValue(1.6276 / std::sqrt(n), size_t(n)), 0.01, 1e-4);
  // Both series agree where they switch (λ = 1.18).
  const double below = KolmogorovSmirnovPValue(1.1799999 / std::sqrt(n), size_t(n));
  const double above = KolmogorovSmirnovPValue(1.1800001 / std::sqrt(n), size_t(n));
  EXPECT_NEAR(below, above, 1e-6);
}

TEST(Spearman, TiesAveraged) {
  // SciPy's spearmanr documentation example: 0.8207826816681233 (y has a tie).
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 3, 4, 5}, {5, 6, 7, 8, 7}), 0.8207826816681233,
              1e-15);
  const std::vector<double> ranks = AverageRanks({10, 20, 20, 5, 20});
  EXPECT_EQ(ranks, (std::vector<double>{2, 4, 4, 1, 4}));
  // Rank correlation is invariant under monotone maps.
  std::vector<double> x, y;
  for (int i = 0; i < 50; ++i) {
    x.push_back(i * 0.37);
    y.push_back(std::exp(i * 0.2));
  }
  EXPECT_DOUBLE_EQ(SpearmanCorrelation(x, y), 1.0);
  for (double& v : y) v = -v;
  EXPECT_DOUBLE_EQ(SpearmanCorrelation(x, y), -1.0);
  EXPECT_TRUE(std::isnan(SpearmanCorrelation({1, 2, 3}, {4, 4, 4})));
}

TEST(Running, EstimatesAtCheckpoints) {
  const std::vector<size_t> c = ConvergenceCheckpoints(1000, 10, 1);
  EXPECT_EQ(c, (std::vector<size_t>{10, 100, 1000}));
  const std::vector<size_t> fine = ConvergenceCheckpoints(1000);
  EXPECT_EQ(fine.front(), 10u);
  EXPECT_EQ(fine.back(), 1000u);
  EXPECT_EQ(fine.size(), 21u);  // 10 per decade over two decades, plus the end

  std::vector<double> x;
  std::vector<bool> events;
  for (int i = 0; i < 1000; ++i) {
    x.push_back(i);
    events.push_back(i % 4 == 0);
  }
  const std::vector<RunningPoint> mean = RunningMean(x, c);
  ASSERT_EQ(mean.size(), 3u);
  EXPECT_DOUBLE_EQ(mean[0].value, 4.5);
  EXPECT_DOUBLE_EQ(mean[2].value, 499.5);
  const std::vector<RunningPoint> sigma = RunningSigma(x, c);
  EXPECT_DOUBLE_EQ(sigma[0].value, StandardDeviation({0, 1, 2, 3, 4, 5, 6, 7, 8, 9}));
  const std::vector<RunningPoint> median = RunningPercentile(x, 0.5, c);
  EXPECT_DOUBLE_EQ(median[1].value, 49.5);
  const std::vector<RunningPoint> p = RunningProbability(events, c);
  EXPECT_DOUBLE_EQ(p[2].value, 0.25);
  EXPECT_DOUBLE_EQ(p[2].lower, WilsonInterval(250, 1000).lower);
  EXPECT_LT(p[0].upper - p[0].lower, 0.6);
  EXPECT_GT(p[0].upper - p[0].lower, p[2].upper - p[2].lower);  // narrows with n
}

// Exact coverage of an interval rule: Σ_k Binom(k; n, p) [p ∈ CI(k)].
template <typename Rule>
double ExactCoverage(size_t n, double p, Rule rule) {
  double coverage = 0.0;
  for (size_t k = 0; k <= n; ++k) {
    const ProbabilityEstimate e = rule(k, n);
    if (e.lower <= p && p <= e.upper) {
      coverage += std::exp(std::lgamma(n + 1.0) - std::lgamma(k + 1.0) -
                           std::lgamma(n - k + 1.0) + k * std::log(p) +
                           (n - k) * std::log1p(-p));
    }
  }
  return coverage;
}

// "The confidence interval of a known probability covers it at the stated rate."
// R = 4000 seeded studies of n = 200 trials of an event of probability p = 0.05 (a failure
// rate a study is meant to bound). The number of studies whose interval covers p is
// Binomial(R, C), C the exact coverage of the rule at (n, p), computed above. We accept
// the count inside its two-sided 99.9 % band C R ± 3.29 √(R C (1 − C)) (+1 for the
// discreteness), and require the observed rate to be consistent with the stated 95 %
// (Clopper–Pearson: C ≥ 0.95 exactly, since it is conservative; Wilson: within the
// 0.93–0.97 range Brown, Cai & DasGupta 2001 report for its coverage at n p ≥ 5).
TEST(ConfidenceIntervals, CoverKnownProbabilityAtTheStatedRate) {
  const size_t n = 200, repetitions = 4000;
  const double p = 0.05;
  size_t covered_cp = 0, covered_wilson = 0;
  for (size_t r = 0; r < repetitions; ++r) {
    Stream s(987654321, StreamId("coverage"), r);
    size_t k = 0;
    for (size_t t = 0; t < n; ++t) k += s.Uniform() < p ? 1 : 0;
    const ProbabilityEstimate cp = ClopperPearsonInterval(k, n);
    const ProbabilityEstimate w = WilsonInterval(k, n);
    covered_cp += (cp.lower <= p && p <= cp.upper) ? 1 : 0;
    covered_wilson += (w.lower <= p && p <= w.upper) ? 1 : 0;
  }
  const double c_cp =
      ExactCoverage(n, p, [](size_t k, size_t m) { return ClopperPearsonInterval(k, m); });
  const double c_w =
      ExactCoverage(n, p, [](size_t k, size_t m) { return WilsonInterval(k, m); });
  EXPECT_GE(c_cp, 0.95);
  EXPECT_GT(c_w, 0.93);
  EXPECT_LT(c_w, 0.97);
  const double R = static_cast<double>(repetitions);
  EXPECT_NEAR(double(covered_cp), c_cp * R, 3.29 * std::sqrt(R * c_cp * (1 - c_cp)) + 1)
      << "exact coverage " << c_cp;
  EXPECT_NEAR(double(covered_wilson), c_w * R, 3.29 * std::sqrt(R * c_w * (1 - c_w)) + 1)
      << "exact coverage " << c_w;
  // And the observed Clopper–Pearson rate is not significantly below 95 %.
  EXPECT_GE(double(covered_cp), 0.95 * R - 3.29 * std::sqrt(R * 0.95 * 0.05));
}

}  // namespace
}  // namespace sepsim::optimize
