// A bounded-memory quantile sketch with a guaranteed rank error, for the percentiles and
// rank correlations of Monte Carlo studies too large to keep every value.
//
// Algorithm: the compactor hierarchy of Manku, Rajagopalan & Lindsay (1998, "Approximate
// medians and other quantiles in one pass and with limited memory", SIGMOD) in the form of
// Karnin, Lang & Liberty (2016, "Optimal quantile approximation in streams", FOCS; "KLL"),
// made deterministic. Level h holds values of weight 2^h, at most k of them. A value
// enters level 0; a level that reaches k values is compacted: sorted, and every other
// value (offset 0 or 1) moves to level h+1 with twice the weight (one value is held back
// when the count is odd), which may compact level h+1 in turn. The sketch holds at most
// k·H values for H ≤ ⌊log₂(n/k)⌋ + 2 levels (k = 4096: 32 KB a level, 13 levels at 10⁷).
// Equal capacities, not KLL's geometric ones: KLL's small low levels compact often, which
// costs nothing on average with random offsets but dominates a worst-case sum.
//
// Deterministic error accounting. A compaction of weight-w values changes the estimated
// rank R̂(x) = Σ weights of retained values ≤ x (and the same for < x) by +w or 0 for
// every x when it keeps offset 0, by −w or 0 when it keeps offset 1. KLL draws the offset
// at random; here each level alternates its offset, so the result depends only on the
// order of the values (fed in sample-index order, it is the same on any thread or rank
// count) and the rank error of every query is bounded by
//   E = max(Σ w over offset-0 compactions, Σ w over offset-1 compactions) ≈ n (H − 1)/(2k),
// which the sketch counts exactly as it runs (rank_error_bound()): E/n ≈ 10⁻³ at 10⁶ values
// with k = 4096 (quantile_sketch_test.cc). Actual errors are much smaller (the signs of
// successive compactions' errors at one x vary), which a second pass can measure exactly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace sepsim::optimize {

/// The sorted, weighted values of a QuantileSketch, for queries.
class QuantileSummary {
 public:
  /// @param weighted  (value, weight) pairs in any order.
  explicit QuantileSummary(std::vector<std::pair<double, uint64_t>> weighted,
                           uint64_t rank_error_bound);
  uint64_t count() const { return total_; }
  /// E: |R̂(x) − R(x)| ≤ E for every x, for both R(x) = #{≤ x} and #{< x}.
  uint64_t rank_error_bound() const { return error_; }
  /// The value x̂ of order t = ⌊(n−1)p⌋ + 1 (1-based) in the summary, i.e. the first with
  /// R̂(≤ x̂) ≥ t. Guarantee: x_(t−E) ≤ x̂ ≤ x_(t+E) for the exact order statistics x_(r)
  /// (ranks clamped to 1..n); the exact Hyndman–Fan type 7 percentile lies in
  /// [x_(t), x_(t+1)]. NaN when empty. @param p in [0, 1].
  double Quantile(double p) const;
  /// R̂(< x) and R̂(≤ x).
  uint64_t RankBelow(double x) const;
  uint64_t RankAtMost(double x) const;
  /// The estimated average rank of x among the values, (R̂(< x) + R̂(≤ x) + 1) / 2: the
  /// rank that SpearmanCorrelation gives x (ties averaged), within E.
  double MidRank(double x) const;

 private:
  std::vector<double> values_;        // sorted
  std::vector<uint64_t> cumulative_;  // cumulative_[i] = Σ weights of values_[0..i]
  uint64_t total_ = 0;
  uint64_t error_ = 0;
};

class QuantileSketch {
 public:
  static constexpr size_t kDefaultCapacity = 4096;
  /// @param k  capacity of each level (≥ 8).
  explicit QuantileSketch(size_t k = kDefaultCapacity);
  /// Adds a value (NaN must be dropped by the caller).
  void Add(double x);
  uint64_t count() const { return count_; }
  /// The bound E on the rank error of every query (see the file comment).
  uint64_t rank_error_bound() const { return error_up_ > error_down_ ? error_up_ : error_down_; }
  /// Values held (≤ k · levels()).
  size_t retained() const { return size_; }
  size_t levels() const { return levels_.size(); }
  QuantileSummary Summary() const;

 private:
  void Compact(size_t level);

  size_t k_;
  std::vector<std::vector<double>> levels_;
  std::vector<uint8_t> next_offset_;  // per level: the offset its next compaction keeps
  size_t size_ = 0;
  uint64_t count_ = 0;
  uint64_t error_up_ = 0;    // Σ weights of offset-0 compactions
  uint64_t error_down_ = 0;  // Σ weights of offset-1 compactions
};

/// The Spearman rank correlation of paired values in bounded memory: the Pearson
/// correlation of the average ranks that the summaries of the x values and of the y values
/// give each pair (QuantileSummary::MidRank), accumulated in one pass.
///
/// Error bound. Let n pairs be added and the summaries hold n_x ≥ n and n_y ≥ n values
/// (m_x = n_x − n values of x whose y is missing). The estimated rank of x_i differs from its
/// average rank among the pairs by a constant shift m_x/2 plus at most E_x + m_x/2, so the
/// normalised ranks u_i = rank/n carry errors |δu_i| ≤ ε_x = (E_x + m_x/2)/n (likewise
/// ε_y). With ŝ the standard deviations and ĉ the covariance of the estimated ranks (1/n
/// normalisation), the exact ones satisfy |s − ŝ| ≤ ε (Minkowski) and
/// |c − ĉ| ≤ Δ = ε_x (ŝ_v + ε_y) + ε_y (ŝ_u + ε_x) + ε_x ε_y (Cauchy–Schwarz), and
/// ErrorBound() is the largest distance from value() to c/(s_u s_v) over that box (clamped
/// to [−1, 1]); 2 when the box reaches s = 0.
/// The bound of SketchSpearman::ErrorBound from the statistics of the estimated ranks: a
/// correlation `rho_hat` = cov_hat/(su_hat sv_hat) of values each perturbed by at most ex
/// (resp. ey) from the exact ones; the largest |exact − rho_hat| (see above).
double CorrelationPerturbationBound(double rho_hat, double cov_hat, double su_hat,
                                    double sv_hat, double ex, double ey);

class SketchSpearman {
 public:
  SketchSpearman(const QuantileSummary* x, const QuantileSummary* y) : x_(x), y_(y) {}
  void Add(double x, double y) { AddRanks(x_->MidRank(x), y_->MidRank(y)); }
  /// Add with the ranks already looked up (x_->MidRank(x), y_->MidRank(y)).
  void AddRanks(double u, double v);
  uint64_t count() const { return n_; }
  /// NaN for fewer than two pairs or a constant sample.
  double value() const;
  /// Bound on |value() − SpearmanCorrelation of the pairs added|.
  double ErrorBound() const;

 private:
  const QuantileSummary* x_;
  const QuantileSummary* y_;
  uint64_t n_ = 0;
  double mean_u_ = 0.0, mean_v_ = 0.0;
  double suu_ = 0.0, svv_ = 0.0, suv_ = 0.0;  // Σ of centred products (Welford)
};

}  // namespace sepsim::optimize
