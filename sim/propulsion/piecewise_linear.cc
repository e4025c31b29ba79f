#include "sim/propulsion/piecewise_linear.h"
#include "sim/core/default_scalars.h"

#include <algorithm>
#include <string>

namespace sepsim::sim {
namespace {

// Index i of the segment [x_i, x_{i+1}] holding v (n ≥ 2); v inside [x_0, x_{n−1}].
int Segment(const std::vector<double>& x, double v) {
  const auto it = std::upper_bound(x.begin(), x.end(), v);
  int i = static_cast<int>(it - x.begin()) - 1;
  return std::clamp(i, 0, static_cast<int>(x.size()) - 2);
}

}  // namespace

template <typename T>
T PiecewiseLinear<T>::Evaluate(const T& at) const {
  const int n = static_cast<int>(x.size());
  const double v = ValueOf(at);
  if (v < x.front() || v > x.back() || n == 1) {
    if (out_of_range == Extrapolation::kZero && !(n == 1 && v == x.front())) return T(0.0);
    return v < x.front() ? y.front() : y.back();
  }
  const int i = Segment(x, v);
  const double h = x[i + 1] - x[i];
  return y[i] + (y[i + 1] - y[i]) * ((at - x[i]) / h);
}

template <typename T>
T PiecewiseLinear<T>::Slope(const T& at) const {
  const int n = static_cast<int>(x.size());
  const double v = ValueOf(at);
  if (n == 1 || v < x.front() || v > x.back()) return T(0.0);
  const int i = Segment(x, v);
  return (y[i + 1] - y[i]) / (x[i + 1] - x[i]);
}

template <typename T>
T PiecewiseLinear<T>::Integral(const T& at) const {
  const int n = static_cast<int>(x.size());
  const double v = ValueOf(at);
  const bool hold = out_of_range == Extrapolation::kHold;
  if (v <= x.front()) return hold ? T(y.front() * (at - x.front())) : T(0.0);
  T sum(0.0);
  for (int i = 0; i + 1 < n; ++i) {
    if (v <= x[i]) break;
    const double h = x[i + 1] - x[i];
    if (v >= x[i + 1]) {
      sum += 0.5 * h * (y[i] + y[i + 1]);
    } else {
      const T s = at - x[i];
      const T y_at = y[i] + (y[i + 1] - y[i]) * (s / h);
      sum += 0.5 * s * (y[i] + y_at);
    }
  }
  if (v > x.back() && hold) sum += y.back() * (at - x.back());
  return sum;
}

template <typename T>
std::string ValidatePiecewiseLinear(const PiecewiseLinear<T>& f) {
  if (f.x.empty()) return "no breakpoints";
  if (f.x.size() != f.y.size())
    return std::to_string(f.x.size()) + " breakpoints but " + std::to_string(f.y.size()) +
           " values";
  for (size_t i = 1; i < f.x.size(); ++i)
    if (!(f.x[i] > f.x[i - 1]))
      return "breakpoints not strictly increasing at index " + std::to_string(i);
  return "";
}

#define SEPSIM_DEFINE_PIECEWISE_LINEAR(T) \
  template struct PiecewiseLinear<T>;  \
  template std::string ValidatePiecewiseLinear(const PiecewiseLinear<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DEFINE_PIECEWISE_LINEAR)
#undef SEPSIM_DEFINE_PIECEWISE_LINEAR

}  // namespace sepsim::sim
