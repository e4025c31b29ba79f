// Tests of the bounded-memory quantile sketch and the sketch Spearman correlation against
// exact values on seeded data. The sketch's bound E is a proven worst case that the sketch
// counts as it runs (see quantile_sketch.h), so every check of a rank or a correlation
// against its bound has no slack: one rank beyond E is a failure.
#include "optimize/quantile_sketch.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "optimize/random.h"
#include "optimize/statistics.h"

namespace sepsim::optimize {
namespace {

// Seeded data sets: smooth (normal), heavy ties (five values), and sorted input (every
// compaction sees values larger than all before it).
std::vector<double> Data(const std::string& kind, size_t n) {
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) {
    Stream s(20261222, StreamId(kind), i);
    if (kind == "normal") v[i] = s.Normal(3.0, 2.0);
    if (kind == "ties") v[i] = static_cast<double>(s.NextUint32() % 5);
    if (kind == "sorted") v[i] = static_cast<double>(i);
  }
  return v;
}

uint64_t CountBelow(const std::vector<double>& sorted, double x) {
  return static_cast<uint64_t>(std::lower_bound(sorted.begin(), sorted.end(), x) - sorted.begin());
}
uint64_t CountAtMost(const std::vector<double>& sorted, double x) {
  return static_cast<uint64_t>(std::upper_bound(sorted.begin(), sorted.end(), x) - sorted.begin());
}

void CheckRanks(const std::vector<double>& values, size_t k) {
  QuantileSketch sketch(k);
  for (double x : values) sketch.Add(x);
  const QuantileSummary summary = sketch.Summary();
  std::vector<double> sorted = values;
  std::sort(sorted.begin(), sorted.end());
  const uint64_t n = sorted.size();
  const uint64_t e = summary.rank_error_bound();
  ASSERT_EQ(summary.count(), n);
  // Memory: at most k values a level, ⌊log₂(n/k)⌋ + 2 levels.
  EXPECT_LE(sketch.retained(), k * sketch.levels());
  EXPECT_LE(sketch.levels(), static_cast<size_t>(std::floor(std::log2(double(n) / double(k)))) + 2);
  // Every rank query within E, at 1,000 points across the data and between values.
  for (size_t i = 0; i < n; i += std::max<size_t>(1, n / 1000)) {
    for (double x : {sorted[i], sorted[i] + 0.5}) {
      const int64_t below = static_cast<int64_t>(summary.RankBelow(x)) - CountBelow(sorted, x);
      const int64_t at_most = static_cast<int64_t>(summary.RankAtMost(x)) - CountAtMost(sorted, x);
      ASSERT_LE(std::llabs(below), static_cast<int64_t>(e)) << "x = " << x;
      ASSERT_LE(std::llabs(at_most), static_cast<int64_t>(e)) << "x = " << x;
    }
  }
  // Percentiles: x_(t−E) ≤ estimate ≤ x_(t+E), t = ⌊(n−1)p⌋ + 1 (1-based ranks).
  for (double p : {0.0, 0.01, 0.05, 0.1, 0.5, 0.9, 0.95, 0.99, 1.0}) {
    const uint64_t t = static_cast<uint64_t>(std::floor(static_cast<double>(n - 1) * p)) + 1;
    const uint64_t lo = t > e ? t - e : 1, hi = std::min(n, t + e);
    const double q = summary.Quantile(p);
    EXPECT_GE(q, sorted[lo - 1]) << "p = " << p;
    EXPECT_LE(q, sorted[hi - 1]) << "p = " << p;
  }
}

TEST(QuantileSketch, ExactWhileNothingIsCompacted) {
  // Fewer values than the first capacity (k + 1): nothing compacted, E = 0, the order
  // statistic itself.
  const std::vector<double> v = Data("normal", 1000);
  QuantileSketch sketch(4096);
  for (double x : v) sketch.Add(x);
  EXPECT_EQ(sketch.rank_error_bound(), 0u);
  std::vector<double> sorted = v;
  std::sort(sorted.begin(), sorted.end());
  const QuantileSummary s = sketch.Summary();
  EXPECT_EQ(s.Quantile(0.5), sorted[499]);  // t = ⌊999 · 0.5⌋ + 1 = 500
  EXPECT_EQ(s.Quantile(0.0), sorted.front());
  EXPECT_EQ(s.Quantile(1.0), sorted.back());
  EXPECT_EQ(s.MidRank(sorted[10]), 11.0);
}

TEST(QuantileSketch, RankErrorWithinItsBound) {
  // A small k (64) makes many levels and compactions on 20,000 values, so the bound is
  // exercised far from its exact regime; the default k on 200,000 values is the study case.
  for (const char* kind : {"normal", "ties", "sorted"}) {
    SCOPED_TRACE(kind);
    CheckRanks(Data(kind, 20000), 64);
    CheckRanks(Data(kind, 200000), QuantileSketch::kDefaultCapacity);
  }
}

TEST(QuantileSketch, StatedErrorOfTheDefaultSketch) {
  // The figure the documentation states: E/n ≈ 10⁻³ with k = 4096 at 10⁶ values (measured
  // 1.00e-3: 8 compacting levels × n/k compactions each, half of them of each sign).
  QuantileSketch sketch;
  const std::vector<double> v = Data("normal", 1000000);
  for (double x : v) sketch.Add(x);
  EXPECT_GT(sketch.rank_error_bound(), 0u);
  EXPECT_LT(static_cast<double>(sketch.rank_error_bound()) / 1e6, 1.1e-3);
  EXPECT_EQ(sketch.levels(), 9u);
  EXPECT_LE(sketch.retained(), QuantileSketch::kDefaultCapacity * sketch.levels());
}

TEST(QuantileSketch, DependsOnlyOnTheValuesInOrder) {
  // The same values in the same order give the same summary (no randomness, no address
  // or time dependence): the study feeds values in sample-index order.
  const std::vector<double> v = Data("normal", 50000);
  QuantileSketch a(256), b(256);
  for (double x : v) a.Add(x);
  for (double x : v) b.Add(x);
  const QuantileSummary sa = a.Summary(), sb = b.Summary();
  EXPECT_EQ(sa.rank_error_bound(), sb.rank_error_bound());
  for (double p = 0.0; p <= 1.0; p += 0.01) EXPECT_EQ(sa.Quantile(p), sb.Quantile(p));
}

TEST(SketchSpearman, WithinItsBoundOfTheExactCorrelation) {
  // y = x + noise (ρ_s ≈ 0.9), y with ties (rounded), and y missing for 10 % of the pairs
  // (the summary of x then holds values that have no pair: the bound's m_x term).
  const size_t n = 30000;  // > k: the default sketch compacts too (3 levels)
  for (const size_t k : {size_t{64}, QuantileSketch::kDefaultCapacity}) {
    for (int variant = 0; variant < 3; ++variant) {
      SCOPED_TRACE(::testing::Message() << "k " << k << " variant " << variant);
      std::vector<double> x(n), y(n);
      for (size_t i = 0; i < n; ++i) {
        Stream s(7, StreamId("spearman"), i);
        x[i] = s.Normal();
        y[i] = x[i] + 0.5 * s.Normal();
        if (variant == 1) y[i] = std::round(y[i]);
        if (variant == 2 && i % 10 == 3) y[i] = std::nan("");
      }
      QuantileSketch sx(k), sy(k);
      std::vector<double> px, py;
      for (size_t i = 0; i < n; ++i) {
        sx.Add(x[i]);
        if (std::isnan(y[i])) continue;
        sy.Add(y[i]);
        px.push_back(x[i]);
        py.push_back(y[i]);
      }
      const QuantileSummary qx = sx.Summary(), qy = sy.Summary();
      SketchSpearman rho(&qx, &qy);
      for (size_t i = 0; i < px.size(); ++i) rho.Add(px[i], py[i]);
      const double exact = SpearmanCorrelation(px, py);
      EXPECT_LE(std::fabs(rho.value() - exact), rho.ErrorBound()) << rho.value() << " vs " << exact;
      // The default sketch states a useful bound (about 12 E/n).
      if (k == QuantileSketch::kDefaultCapacity && variant != 2) {
        EXPECT_LT(rho.ErrorBound(), 0.01);
      }
    }
  }
  // Exact when nothing is compacted: 1,000 pairs, E = 0.
  std::vector<double> x, y;
  QuantileSketch sx, sy;
  for (size_t i = 0; i < 1000; ++i) {
    Stream s(8, StreamId("small"), i);
    x.push_back(s.Normal());
    y.push_back(x.back() * x.back() + s.Normal());
    sx.Add(x.back());
    sy.Add(y.back());
  }
  const QuantileSummary qx = sx.Summary(), qy = sy.Summary();
  SketchSpearman rho(&qx, &qy);
  for (size_t i = 0; i < x.size(); ++i) rho.Add(x[i], y[i]);
  EXPECT_NEAR(rho.value(), SpearmanCorrelation(x, y), 1e-12);  // rounding of two formulas
  EXPECT_EQ(rho.ErrorBound(), 0.0);
}

TEST(SketchSpearman, PerturbationBoundHoldsAndIsNearlyReachedByTheWorstPerturbation) {
  // The bound's claim: any perturbation of the ranks by at most ε moves the correlation by
  // at most the bound. The perturbation δu = ε sign(v − v̄), δv = ε sign(u − ū) moves the
  // covariance by about the Cauchy–Schwarz term itself, so it must stay inside the bound
  // and reach a good part of it (the bound's other part is the σ box, which this
  // perturbation barely moves).
  const size_t n = 2000;
  std::vector<double> x(n), y(n);
  for (size_t i = 0; i < n; ++i) {
    Stream s(9, StreamId("perturb"), i);
    x[i] = s.Normal();
    y[i] = 0.6 * x[i] + s.Normal();
  }
  std::vector<double> u = AverageRanks(x), v = AverageRanks(y);
  for (size_t i = 0; i < n; ++i) {
    u[i] /= static_cast<double>(n);
    v[i] /= static_cast<double>(n);
  }
  const double mu = Mean(u), mv = Mean(v);
  for (const double eps : {0.002, 0.01}) {
    for (const double sign : {1.0, -1.0}) {
      std::vector<double> up(n), vp(n);
      for (size_t i = 0; i < n; ++i) {
        up[i] = u[i] + sign * eps * (v[i] > mv ? 1.0 : -1.0);
        vp[i] = v[i] + sign * eps * (u[i] > mu ? 1.0 : -1.0);
      }
      const double exact = PearsonCorrelation(u, v), moved = PearsonCorrelation(up, vp);
      // Statistics of the perturbed ranks (1/n normalisation), as SketchSpearman has them.
      const double mup = Mean(up), mvp = Mean(vp);
      double c = 0.0, suu = 0.0, svv = 0.0;
      for (size_t i = 0; i < n; ++i) {
        c += (up[i] - mup) * (vp[i] - mvp);
        suu += (up[i] - mup) * (up[i] - mup);
        svv += (vp[i] - mvp) * (vp[i] - mvp);
      }
      const double nn = static_cast<double>(n);
      const double bound = CorrelationPerturbationBound(moved, c / nn, std::sqrt(suu / nn),
                                                        std::sqrt(svv / nn), eps, eps);
      SCOPED_TRACE(::testing::Message() << "eps " << eps << " sign " << sign);
      EXPECT_LE(std::fabs(moved - exact), bound);
      EXPECT_GT(std::fabs(moved - exact), 0.3 * bound);
    }
  }
}

}  // namespace
}  // namespace sepsim::optimize
