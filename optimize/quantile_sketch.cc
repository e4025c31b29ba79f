#include "optimize/quantile_sketch.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace sepsim::optimize {

QuantileSummary::QuantileSummary(std::vector<std::pair<double, uint64_t>> weighted,
                                 uint64_t rank_error_bound)
    : error_(rank_error_bound) {
  std::sort(weighted.begin(), weighted.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  values_.reserve(weighted.size());
  cumulative_.reserve(weighted.size());
  for (const auto& [value, weight] : weighted) {
    total_ += weight;
    values_.push_back(value);
    cumulative_.push_back(total_);
  }
}

double QuantileSummary::Quantile(double p) const {
  if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("quantile p must be in [0, 1]");
  if (total_ == 0) return std::numeric_limits<double>::quiet_NaN();
  const uint64_t t =
      static_cast<uint64_t>(std::floor(static_cast<double>(total_ - 1) * p)) + 1;
  const size_t i = static_cast<size_t>(
      std::lower_bound(cumulative_.begin(), cumulative_.end(), t) - cumulative_.begin());
  return values_[std::min(i, values_.size() - 1)];
}

uint64_t QuantileSummary::RankBelow(double x) const {
  const size_t i =
      static_cast<size_t>(std::lower_bound(values_.begin(), values_.end(), x) - values_.begin());
  return i == 0 ? 0 : cumulative_[i - 1];
}

uint64_t QuantileSummary::RankAtMost(double x) const {
  const size_t i =
      static_cast<size_t>(std::upper_bound(values_.begin(), values_.end(), x) - values_.begin());
  return i == 0 ? 0 : cumulative_[i - 1];
}

double QuantileSummary::MidRank(double x) const {
  return 0.5 * (static_cast<double>(RankBelow(x)) + static_cast<double>(RankAtMost(x)) + 1.0);
}

QuantileSketch::QuantileSketch(size_t k) : k_(k) {
  if (k < 8) throw std::invalid_argument("quantile sketch capacity must be at least 8");
  levels_.emplace_back();
  next_offset_.push_back(0);
}

void QuantileSketch::Add(double x) {
  levels_[0].push_back(x);
  ++size_;
  ++count_;
  for (size_t h = 0; h < levels_.size() && levels_[h].size() >= k_; ++h) Compact(h);
}

void QuantileSketch::Compact(size_t h) {
  if (h + 1 >= levels_.size()) {
    levels_.emplace_back();
    next_offset_.push_back(0);
  }
  std::vector<double>& level = levels_[h];
  std::sort(level.begin(), level.end());
  // Hold back the largest value when the count is odd: the compacted ones are a prefix.
  const size_t held = level.size() % 2;
  const size_t compacted = level.size() - held;
  const uint8_t offset = next_offset_[h];
  next_offset_[h] ^= 1;
  std::vector<double>& up = levels_[h + 1];
  for (size_t i = offset; i < compacted; i += 2) up.push_back(level[i]);
  (offset == 0 ? error_up_ : error_down_) += uint64_t{1} << h;
  if (held) level[0] = level.back();
  level.resize(held);
  size_ -= compacted / 2;
}

QuantileSummary QuantileSketch::Summary() const {
  std::vector<std::pair<double, uint64_t>> weighted;
  weighted.reserve(size_);
  for (size_t h = 0; h < levels_.size(); ++h) {
    for (double v : levels_[h]) weighted.emplace_back(v, uint64_t{1} << h);
  }
  return QuantileSummary(std::move(weighted), rank_error_bound());
}

void SketchSpearman::AddRanks(double u, double v) {
  ++n_;
  const double n = static_cast<double>(n_);
  const double du = u - mean_u_;
  mean_u_ += du / n;
  const double dv = v - mean_v_;
  mean_v_ += dv / n;
  suu_ += du * (u - mean_u_);
  svv_ += dv * (v - mean_v_);
  suv_ += du * (v - mean_v_);
}

double SketchSpearman::value() const {
  if (n_ < 2 || suu_ <= 0.0 || svv_ <= 0.0) return std::numeric_limits<double>::quiet_NaN();
  return suv_ / std::sqrt(suu_ * svv_);
}

double CorrelationPerturbationBound(double rho, double c, double su, double sv, double ex,
                                    double ey) {
  const double delta = ex * (sv + ey) + ey * (su + ex) + ex * ey;
  const double su_lo = su - ex, sv_lo = sv - ey, su_hi = su + ex, sv_hi = sv + ey;
  if (su_lo <= 0.0 || sv_lo <= 0.0) return 2.0;
  const double c_hi = c + delta, c_lo = c - delta;
  const double hi = std::min(1.0, c_hi >= 0.0 ? c_hi / (su_lo * sv_lo) : c_hi / (su_hi * sv_hi));
  const double lo = std::max(-1.0, c_lo >= 0.0 ? c_lo / (su_hi * sv_hi) : c_lo / (su_lo * sv_lo));
  return std::max(hi - rho, rho - lo);
}

double SketchSpearman::ErrorBound() const {
  const double rho = value();
  if (std::isnan(rho)) return std::numeric_limits<double>::quiet_NaN();
  const double n = static_cast<double>(n_);
  // Ranks normalised by n: u = rank / n.
  const double su = std::sqrt(suu_ / n) / n, sv = std::sqrt(svv_ / n) / n;
  const double c = suv_ / n / (n * n);
  const double mx = static_cast<double>(x_->count() - n_), my = static_cast<double>(y_->count() - n_);
  const double ex = (static_cast<double>(x_->rank_error_bound()) + 0.5 * mx) / n;
  const double ey = (static_cast<double>(y_->rank_error_bound()) + 0.5 * my) / n;
  return CorrelationPerturbationBound(rho, c, su, sv, ex, ey);
}

}  // namespace sepsim::optimize
