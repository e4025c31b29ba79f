// Tests of the Philox engine, the streams and our distributions.
//
// Statistical tests use fixed seeds, so they are deterministic; each states its
// significance: the probability that a correct sampler would fail it with a seed picked at
// random. We use α = 0.001 for every goodness-of-fit test (one false alarm per thousand
// seeds: rare enough that a failure means a bug, yet sensitive: with n = 10^5 draws a KS
// test at α = 0.001 detects a CDF error of 0.006).
#include "optimize/random.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "optimize/statistics.h"

namespace sepsim::optimize {
namespace {

constexpr double kAlpha = 1e-3;  // significance of every goodness-of-fit test (see above)
constexpr uint64_t kSeed = 20240601;

TEST(Philox, KnownAnswerVectorsOfRandom123) {
  // Random123 1.14 examples/kat_vectors, "philox4x32 10" lines: counter, key, output.
  using Words = std::array<uint32_t, 4>;
  EXPECT_EQ(Philox4x32_10({0, 0, 0, 0}, {0, 0}),
            (Words{0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}));
  EXPECT_EQ(Philox4x32_10({0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff},
                          {0xffffffff, 0xffffffff}),
            (Words{0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}));
  EXPECT_EQ(Philox4x32_10({0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344},
                          {0xa4093822, 0x299f31d0}),
            (Words{0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}));
}

TEST(StreamId, IsFnv1a32) {
  // Published FNV-1a 32-bit test values (Fowler/Noll/Vo reference test suite).
  EXPECT_EQ(StreamId(""), 0x811c9dc5u);
  EXPECT_EQ(StreamId("a"), 0xe40c292cu);
  EXPECT_EQ(StreamId("foobar"), 0xbf9cf968u);
}

// Golden values: computed once with this implementation (after it matched the vectors
// above) and frozen, so that any change of the stream layout, the uniform or the normal
// conversion — which would silently change every published study — fails here.
TEST(Stream, GoldenFirstOutputs) {
  const uint32_t id = StreamId("bodies.aux1.mass");
  EXPECT_EQ(id, 3463967682u);
  Stream words(kSeed, id, 7);
  EXPECT_EQ(words.NextUint32(), 0x47d25665u);
  EXPECT_EQ(words.NextUint32(), 0x9cddd08cu);
  EXPECT_EQ(words.NextUint32(), 0xec4270b7u);
  EXPECT_EQ(words.NextUint32(), 0x5ebf33b3u);
  // The stream's block is Philox((0, id, 7, 0), seed): the words above are that block.
  EXPECT_EQ(Philox4x32_10({0, id, 7, 0}, {static_cast<uint32_t>(kSeed), 0}),
            (std::array<uint32_t, 4>{0x47d25665u, 0x9cddd08cu, 0xec4270b7u, 0x5ebf33b3u}));

  Stream uniforms(kSeed, id, 7);
  EXPECT_EQ(uniforms.Uniform(), 0.2805532453611399);
  EXPECT_EQ(uniforms.Uniform(), 0.92288879849251937);
  EXPECT_EQ(uniforms.Uniform(), 0.8513353134194197);
  // The first uniform is the top 53 bits of 0x47d256659cddd08c.
  EXPECT_EQ(0.2805532453611399,
            static_cast<double>(0x47d256659cddd08cull >> 11) / 9007199254740992.0);

  Stream normals(kSeed, id, 7);
  EXPECT_EQ(normals.Normal(), -0.5811987786607693);
  EXPECT_EQ(normals.Normal(), 1.4247744747906936);
  EXPECT_EQ(normals.Normal(), 1.0421775420118353);
}

TEST(Stream, DependsOnlyOnSeedStreamAndIndex) {
  auto first_words = [](uint64_t seed, uint32_t id, uint64_t index) {
    Stream s(seed, id, index);
    std::vector<uint32_t> w;
    for (int k = 0; k < 12; ++k) w.push_back(s.NextUint32());
    return w;
  };
  EXPECT_EQ(first_words(kSeed, 5, 123), first_words(kSeed, 5, 123));
  EXPECT_NE(first_words(kSeed, 5, 123), first_words(kSeed, 5, 124));
  EXPECT_NE(first_words(kSeed, 5, 123), first_words(kSeed, 6, 123));
  EXPECT_NE(first_words(kSeed, 5, 123), first_words(kSeed + 1, 5, 123));
  // Index bits above 32 are used (counter word 3).
  EXPECT_NE(first_words(kSeed, 5, 1), first_words(kSeed, 5, 1 + (uint64_t{1} << 32)));
  // Seed bits above 32 are used (key word 1).
  EXPECT_NE(first_words(1, 5, 1), first_words(1 + (uint64_t{1} << 32), 5, 1));
  // Consecutive blocks differ (the block counter advances).
  const std::vector<uint32_t> w = first_words(kSeed, 5, 123);
  EXPECT_NE(std::vector<uint32_t>(w.begin(), w.begin() + 4),
            std::vector<uint32_t>(w.begin() + 4, w.begin() + 8));
}

TEST(InverseNormalCdf, KnownQuantiles) {
  // Reference quantiles to 16 digits (Boost.Math / R qnorm). AS241 is accurate to about
  // 1e-16 relative; 4e-16 allows two ulps of rounding in our and the reference's sums.
  EXPECT_EQ(InverseNormalCdf(0.5), 0.0);
  EXPECT_NEAR(InverseNormalCdf(0.975), 1.959963984540054, 4e-16 * 1.96);
  EXPECT_NEAR(InverseNormalCdf(0.025), -1.959963984540054, 4e-16 * 1.96);
  EXPECT_NEAR(InverseNormalCdf(0.8413447460685429), 1.0, 4e-16);
  EXPECT_NEAR(InverseNormalCdf(1e-10), -6.3613409024040566, 4e-16 * 6.4);
  EXPECT_NEAR(InverseNormalCdf(1e-300), -37.047096299361201, 4e-16 * 37.1);
  EXPECT_EQ(InverseNormalCdf(0.0), -INFINITY);
  EXPECT_EQ(InverseNormalCdf(1.0), INFINITY);
  EXPECT_TRUE(std::isnan(InverseNormalCdf(1.5)));
}

TEST(InverseNormalCdf, InvertsTheCdfOverAllThreeRegions) {
  // Φ(Φ^-1(p)) = p: the central rational (|p − ½| ≤ 0.425), the r ≤ 5 tail and the far
  // tail (p < e^-25 ≈ 1.4e-11). erfc is good to a few ulps and the quantile to 1e-16
  // relative; the derivative φ(x) x / Φ(x) ≤ x² + 1 amplifies that to at most ~1e-13 at
  // p = 1e-15 (x ≈ −8), hence the tolerance.
  for (double p : {1e-15, 1e-12, 1e-11, 3e-9, 1e-6, 0.001, 0.02, 0.0749, 0.0751, 0.2, 0.5,
                   0.77, 0.9251, 0.99, 0.999999}) {
    EXPECT_NEAR(NormalCdf(InverseNormalCdf(p)) / p, 1.0, 1e-13) << "p = " << p;
  }
  // Monotone across the region boundaries.
  double previous = -INFINITY;
  for (int k = 1; k < 20000; ++k) {
    const double x = InverseNormalCdf(k / 20000.0);
    EXPECT_GT(x, previous);
    previous = x;
  }
}

TEST(Uniform, RangeAndKolmogorovSmirnov) {
  Stream s(kSeed, StreamId("uniform"), 0);
  std::vector<double> u, open;
  for (int k = 0; k < 100000; ++k) {
    u.push_back(s.Uniform());
    open.push_back(s.UniformOpen());
  }
  EXPECT_GE(*std::min_element(u.begin(), u.end()), 0.0);
  EXPECT_LT(*std::max_element(u.begin(), u.end()), 1.0);
  EXPECT_GT(*std::min_element(open.begin(), open.end()), 0.0);
  EXPECT_LT(*std::max_element(open.begin(), open.end()), 1.0);
  auto cdf = [](double x) { return std::clamp(x, 0.0, 1.0); };
  EXPECT_GT(KolmogorovSmirnovPValue(KolmogorovSmirnovStatistic(u, cdf), u.size()), kAlpha);
  EXPECT_GT(KolmogorovSmirnovPValue(KolmogorovSmirnovStatistic(open, cdf), open.size()),
            kAlpha);
  // Uniform(a, b) maps [0, 1) onto [a, b).
  Stream t(kSeed, StreamId("uniform"), 0);
  EXPECT_EQ(t.Uniform(-2.0, 6.0), -2.0 + 8.0 * u[0]);
}

TEST(Uniform, AcrossSampleIndicesIsUniform) {
  // The first uniform of each of 10^5 consecutive samples: the counter-based streams of
  // neighbouring indices must not be related.
  std::vector<double> u;
  for (uint64_t i = 0; i < 100000; ++i) u.push_back(Stream(kSeed, 77, i).Uniform());
  auto cdf = [](double x) { return std::clamp(x, 0.0, 1.0); };
  EXPECT_GT(KolmogorovSmirnovPValue(KolmogorovSmirnovStatistic(u, cdf), u.size()), kAlpha);
  // Lag-1 correlation between samples i and i+1: sd 1/√n = 0.0032; 3.29 sd is the
  // two-sided α = 0.001 bound.
  std::vector<double> a(u.begin(), u.end() - 1), b(u.begin() + 1, u.end());
  EXPECT_LT(std::fabs(PearsonCorrelation(a, b)), 3.29 / std::sqrt(double(a.size())));
}

TEST(Normal, MomentsAndKolmogorovSmirnov) {
  Stream s(kSeed, StreamId("normal"), 3);
  const int n = 100000;
  std::vector<double> x;
  for (int k = 0; k < n; ++k) x.push_back(s.Normal(10.0, 2.0));
  // Mean: sd of the sample mean σ/√n; variance: sd of s² ≈ σ² √(2/(n−1)). 3.29 sd is the
  // two-sided α = 0.001 bound for each.
  EXPECT_NEAR(Mean(x), 10.0, 3.29 * 2.0 / std::sqrt(n));
  const double sd = StandardDeviation(x);
  EXPECT_NEAR(sd * sd, 4.0, 3.29 * 4.0 * std::sqrt(2.0 / (n - 1)));
  auto cdf = [](double v) { return NormalCdf((v - 10.0) / 2.0); };
  EXPECT_GT(KolmogorovSmirnovPValue(KolmogorovSmirnovStatistic(x, cdf), x.size()), kAlpha);
  // Tail mass beyond ±3σ: p = 0.0026998; binomial sd √(np(1−p)) ≈ 16.4 of 270.
  const double p3 = 2.0 * NormalCdf(-3.0);
  const auto tails = std::count_if(x.begin(), x.end(),
                                   [](double v) { return std::fabs(v - 10.0) > 6.0; });
  EXPECT_NEAR(double(tails), n * p3, 3.29 * std::sqrt(n * p3 * (1 - p3)));
  // One uniform per normal.
  EXPECT_EQ(s.words_used(), uint64_t{2} * n);
}

TEST(TruncatedNormal, RedrawsIntoTheWindowWithoutPilingOnTheBounds) {
  Stream s(kSeed, StreamId("truncated"), 11);
  const double mean = 1.0, sigma = 0.5, lower = 0.6, upper = 2.2;
  const int n = 100000;
  std::vector<double> x;
  for (int k = 0; k < n; ++k) x.push_back(s.TruncatedNormal(mean, sigma, lower, upper, 1000));
  EXPECT_GE(*std::min_element(x.begin(), x.end()), lower);
  EXPECT_LE(*std::max_element(x.begin(), x.end()), upper);
  // Clipping would put P(X < lower) = 21 % of the draws exactly on the bound.
  EXPECT_EQ(std::count(x.begin(), x.end(), lower) + std::count(x.begin(), x.end(), upper), 0);
  const double a = (lower - mean) / sigma, b = (upper - mean) / sigma;
  const double z = NormalCdf(b) - NormalCdf(a);
  auto cdf = [&](double v) {
    return std::clamp((NormalCdf((v - mean) / sigma) - NormalCdf(a)) / z, 0.0, 1.0);
  };
  EXPECT_GT(KolmogorovSmirnovPValue(KolmogorovSmirnovStatistic(x, cdf), x.size()), kAlpha);
  // Mean of the truncated normal: μ + σ (φ(a) − φ(b)) / Z; sd of the estimate ≤ σ/√n.
  auto phi = [](double t) { return std::exp(-0.5 * t * t) / std::sqrt(2.0 * M_PI); };
  EXPECT_NEAR(Mean(x), mean + sigma * (phi(a) - phi(b)) / z, 3.29 * sigma / std::sqrt(n));
}

TEST(TruncatedNormal, RedrawLimitIsAnError) {
  Stream s(kSeed, StreamId("truncated"), 0);
  // A window 8σ out: acceptance 6e-16, so 11 draws fail with certainty.
  EXPECT_THROW(s.TruncatedNormal(0.0, 1.0, 8.0, 9.0, 10), SamplingError);
  try {
    s.TruncatedNormal(0.0, 1.0, 8.0, 9.0, 10);
  } catch (const SamplingError& e) {
    EXPECT_NE(std::string(e.what()).find("drew 11 values outside"), std::string::npos);
  }
}

TEST(Discrete, ChiSquareAgainstTheWeights) {
  Stream s(kSeed, StreamId("discrete"), 5);
  const std::vector<double> weights = {1.0, 2.0, 0.0, 3.0, 4.0};
  const int n = 100000;
  std::vector<double> counts(weights.size(), 0.0);
  for (int k = 0; k < n; ++k) counts[s.Discrete(weights)] += 1.0;
  EXPECT_EQ(counts[2], 0.0);  // a zero weight is never chosen
  double chi2 = 0.0;
  int cells = 0;
  for (size_t k = 0; k < weights.size(); ++k) {
    if (weights[k] == 0.0) continue;
    const double expected = n * weights[k] / 10.0;
    chi2 += (counts[k] - expected) * (counts[k] - expected) / expected;
    ++cells;
  }
  EXPECT_GT(ChiSquareSurvival(chi2, cells - 1), kAlpha) << "chi2 = " << chi2;
  EXPECT_THROW(s.Discrete({0.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(s.Discrete({1.0, -1.0}), std::invalid_argument);
}

}  // namespace
}  // namespace sepsim::optimize
