#include "sim/aero/table.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <glog/logging.h>

namespace sepsim::sim {
namespace {

// Derivative at x of the Lagrange basis polynomial of node j over nodes xs[0..n).
double LagrangeDerivative(const double* xs, int n, int j, double x) {
  double sum = 0.0;
  for (int k = 0; k < n; ++k) {
    if (k == j) continue;
    double prod = 1.0 / (xs[j] - xs[k]);
    for (int m = 0; m < n; ++m) {
      if (m == j || m == k) continue;
      prod *= (x - xs[m]) / (xs[j] - xs[m]);
    }
    sum += prod;
  }
  return sum;
}

// Largest c in [0, n−2] with bp[c] ≤ v (value-based cell lookup; v at a breakpoint takes the
// cell to its right, except at the last breakpoint).
int FindCell(const std::vector<double>& bp, double v) {
  const int n = static_cast<int>(bp.size());
  int lo = 0, hi = n - 2;
  if (v <= bp[0]) return 0;
  if (v >= bp[n - 2]) return n - 2;
  while (lo < hi) {  // invariant: bp[lo] ≤ v < bp[hi + 1]
    const int mid = (lo + hi + 1) / 2;
    if (bp[mid] <= v) lo = mid; else hi = mid - 1;
  }
  return lo;
}

}  // namespace

std::string TableStatus::Message(const std::string& table_name,
                                 const std::vector<TableAxis>& axes) const {
  if (ok) return "";
  std::ostringstream os;
  os << "table '" << table_name << "': " << (axis >= 0 && axis < static_cast<int>(axes.size())
                                                 ? "axis '" + axes[axis].name + "'"
                                                 : std::string("axis"))
     << " value " << value << " is outside [" << lo << ", " << hi << "]";
  return os.str();
}

GriddedTable GriddedTable::Create(std::string name, std::vector<TableAxis> axes,
                                  std::vector<double> values, TableInterpolation interpolation,
                                  TableOutOfRange out_of_range) {
  const auto fail = [&](const std::string& what) {
    throw std::invalid_argument("table '" + name + "': " + what);
  };
  if (axes.empty()) fail("needs at least one axis");
  if (static_cast<int>(axes.size()) > kMaxTableAxes)
    fail("has " + std::to_string(axes.size()) + " axes; at most " +
         std::to_string(kMaxTableAxes) + " are supported");
  size_t total = 1;
  for (const TableAxis& a : axes) {
    if (a.breakpoints.empty()) fail("axis '" + a.name + "' has no breakpoints");
    for (size_t i = 0; i < a.breakpoints.size(); ++i) {
      if (!std::isfinite(a.breakpoints[i])) fail("axis '" + a.name + "' has a non-finite breakpoint");
      if (i > 0 && !(a.breakpoints[i] > a.breakpoints[i - 1]))
        fail("axis '" + a.name + "' breakpoints are not strictly increasing at index " +
             std::to_string(i) + " (" + std::to_string(a.breakpoints[i - 1]) + ", " +
             std::to_string(a.breakpoints[i]) + ")");
    }
    total *= a.breakpoints.size();
  }
  if (values.size() != total)
    fail("has " + std::to_string(values.size()) + " values; the axes need " +
         std::to_string(total));
  GriddedTable t;
  t.name_ = std::move(name);
  t.axes_ = std::move(axes);
  t.values_ = std::move(values);
  t.interpolation_ = interpolation;
  t.out_of_range_ = out_of_range;
  t.warned_ = std::make_shared<std::atomic<bool>>(false);
  const int d = static_cast<int>(t.axes_.size());
  t.strides_.assign(d, 1);
  for (int k = d - 2; k >= 0; --k)
    t.strides_[k] = t.strides_[k + 1] * static_cast<int>(t.axes_[k + 1].breakpoints.size());
  // Node slopes of the cubic option (see the header).
  t.slopes_.resize(d);
  for (int k = 0; k < d; ++k) {
    const std::vector<double>& x = t.axes_[k].breakpoints;
    const int n = static_cast<int>(x.size());
    t.slopes_[k].resize(n);
    for (int i = 0; i < n; ++i) {
      SlopeStencil& s = t.slopes_[k][i];
      if (n == 1) continue;
      if (n <= 3) {
        s.first = 0;
        s.count = n;
        for (int j = 0; j < n; ++j) s.w[j] = LagrangeDerivative(x.data(), n, j, x[i]);
        continue;
      }
      const bool w1 = i - 2 >= 0 && i + 1 <= n - 1;
      const bool w2 = i - 1 >= 0 && i + 2 <= n - 1;
      if (w1 && w2) {
        s.first = i - 2;
        s.count = 5;
        for (int j = 0; j < 4; ++j) {
          s.w[j] += 0.5 * LagrangeDerivative(&x[i - 2], 4, j, x[i]);
          s.w[j + 1] += 0.5 * LagrangeDerivative(&x[i - 1], 4, j, x[i]);
        }
      } else {
        const int first = w1 ? i - 2 : w2 ? i - 1 : (i == 0 ? 0 : n - 4);
        s.first = first;
        s.count = 4;
        for (int j = 0; j < 4; ++j) s.w[j] = LagrangeDerivative(&x[first], 4, j, x[i]);
      }
    }
  }
  return t;
}

template <typename T>
TableStatus GriddedTable::LocateAxis(int k, const T& x, TableAxisWeights<T>* out) const {
  TableAxisWeights<T>& w = *out;
  TableStatus status;
  const TableAxis& a = axes_[k];
  const std::vector<double>& bp = a.breakpoints;
  const int n = static_cast<int>(bp.size());
  if (n == 1) {  // a single breakpoint: the value does not depend on this input
    w.first = 0;
    w.count = 1;
    w.w[0] = T(1.0);
    return status;
  }
  T xk = x;
  const double v = ValueOf(xk);
  const bool below = v < bp.front() && !a.extrapolate_below;
  const bool above = v > bp.back() && !a.extrapolate_above;
  if (below || above || !std::isfinite(v)) {
    if (out_of_range_ == TableOutOfRange::kError || !std::isfinite(v)) {
      status.ok = false;
      status.axis = k;
      status.value = v;
      status.lo = bp.front();
      status.hi = bp.back();
      return status;
    }
    // A relaxed load first: once warned, no write to the flag every clamped lookup shares.
    if (warned_ && !warned_->load(std::memory_order_relaxed) && !warned_->exchange(true))
      LOG(WARNING) << "table '" << name_ << "': axis '" << a.name << "' value " << v
                   << " is outside [" << bp.front() << ", " << bp.back()
                   << "]; clamped (warned once per table)";
    xk = T(below ? bp.front() : bp.back());
  }
  const int c = FindCell(bp, ValueOf(xk));
  const double h = bp[c + 1] - bp[c];
  const T t = (xk - T(bp[c])) / h;
  if (interpolation_ == TableInterpolation::kLinear) {
    w.first = c;
    w.count = 2;
    w.w[0] = T(1.0) - t;
    w.w[1] = t;
    return status;
  }
  // Cubic Hermite on the cell, as weights over the nodes the slopes reach.
  const SlopeStencil& s0 = slopes_[k][c];
  const SlopeStencil& s1 = slopes_[k][c + 1];
  const int lo = std::min(c, s0.first);
  const int hi = std::max(c + 1, s1.first + s1.count - 1);
  w.first = lo;
  w.count = hi - lo + 1;
  const T t2 = t * t, t3 = t2 * t;
  const T h00 = T(2.0) * t3 - T(3.0) * t2 + T(1.0);
  const T h01 = T(3.0) * t2 - T(2.0) * t3;
  const T h10 = (t3 - T(2.0) * t2 + t) * h;
  const T h11 = (t3 - t2) * h;
  for (int j = 0; j < w.count; ++j) w.w[j] = T(0.0);
  w.w[c - lo] += h00;
  w.w[c + 1 - lo] += h01;
  for (int j = 0; j < s0.count; ++j) w.w[s0.first + j - lo] += h10 * s0.w[j];
  for (int j = 0; j < s1.count; ++j) w.w[s1.first + j - lo] += h11 * s1.w[j];
  return status;
}

template <typename T, typename V>
T GriddedTable::Combine(const TableAxisWeights<T>* const* axes, const V* values) const {
  // Tensor-product sum over the node boxes (odometer over the axes, last axis fastest).
  // One and two axes (nearly every aerodynamic table) unrolled: the same operations in
  // the same order as the general loop, so the result is the same to the bit.
  const int d = dimension();
  if (d == 1) {
    const TableAxisWeights<T>& a = *axes[0];
    T sum(0.0);
    for (int i = 0; i < a.count; ++i) {
      T weight(1.0);
      weight *= a.w[i];
      sum += weight * values[(a.first + i) * strides_[0]];
    }
    return sum;
  }
  if (d == 2) {
    const TableAxisWeights<T>& a = *axes[0];
    const TableAxisWeights<T>& b = *axes[1];
    T sum(0.0);
    for (int i = 0; i < a.count; ++i) {
      const int row = (a.first + i) * strides_[0];
      for (int j = 0; j < b.count; ++j) {
        T weight(1.0);
        weight *= a.w[i];
        weight *= b.w[j];
        sum += weight * values[row + (b.first + j) * strides_[1]];
      }
    }
    return sum;
  }
  std::array<int, kMaxTableAxes> idx{};
  T sum(0.0);
  while (true) {
    int flat = 0;
    T weight(1.0);
    for (int k = 0; k < d; ++k) {
      flat += (axes[k]->first + idx[k]) * strides_[k];
      weight *= axes[k]->w[idx[k]];
    }
    sum += weight * values[flat];
    int k = d - 1;
    while (k >= 0 && ++idx[k] == axes[k]->count) idx[k--] = 0;
    if (k < 0) break;
  }
  return sum;
}

template <typename T, typename V>
TableStatus GriddedTable::EvaluateValues(const T* x, const V* values, T* y) const {
  const int d = dimension();
  std::array<TableAxisWeights<T>, kMaxTableAxes> w;
  std::array<const TableAxisWeights<T>*, kMaxTableAxes> pw;
  for (int k = 0; k < d; ++k) {
    const TableStatus status = LocateAxis(k, x[k], &w[k]);
    if (!status.ok) return status;
    pw[k] = &w[k];
  }
  *y = Combine(pw.data(), values);
  return {};
}

template TableStatus GriddedTable::LocateAxis(int, const double&, TableAxisWeights<double>*) const;
template TableStatus GriddedTable::LocateAxis(int, const Jet8&, TableAxisWeights<Jet8>*) const;
template double GriddedTable::Combine(const TableAxisWeights<double>* const*, const double*) const;
template Jet8 GriddedTable::Combine(const TableAxisWeights<Jet8>* const*, const double*) const;
template Jet8 GriddedTable::Combine(const TableAxisWeights<Jet8>* const*, const Jet8*) const;
template TableStatus GriddedTable::EvaluateValues(const double*, const double*, double*) const;
template TableStatus GriddedTable::EvaluateValues(const Jet8*, const double*, Jet8*) const;
template TableStatus GriddedTable::EvaluateValues(const Jet8*, const Jet8*, Jet8*) const;  // [interference]

bool ParseInterpolation(const std::string& word, TableInterpolation* out) {
  if (word == "linear") *out = TableInterpolation::kLinear;
  else if (word == "cubic") *out = TableInterpolation::kCubic;
  else return false;
  return true;
}

bool ParseOutOfRange(const std::string& word, TableOutOfRange* out) {
  if (word == "clamp") *out = TableOutOfRange::kClamp;
  else if (word == "error") *out = TableOutOfRange::kError;
  else return false;
  return true;
}

const char* ToString(TableInterpolation i) { return i == TableInterpolation::kLinear ? "linear" : "cubic"; }
const char* ToString(TableOutOfRange o) { return o == TableOutOfRange::kClamp ? "clamp" : "error"; }

int TableSet::FindOutput(const std::string& output_name) const {
  for (size_t i = 0; i < outputs.size(); ++i)
    if (outputs[i].name == output_name) return static_cast<int>(i);
  return -1;
}

int TableSet::FindAxis(const std::string& axis_name) const {
  for (size_t i = 0; i < axes.size(); ++i)
    if (axes[i].name == axis_name) return static_cast<int>(i);
  return -1;
}

}  // namespace sepsim::sim
