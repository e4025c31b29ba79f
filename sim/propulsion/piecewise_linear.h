// A one-dimensional piecewise-linear function y(x) on strictly increasing breakpoints:
// the throttle command (time → level), a thruster's thrust history (time → force) and a
// spring's force law (displacement → force) are all of this kind.
//
//   y(x) = y_i + (y_{i+1} − y_i) (x − x_i) / (x_{i+1} − x_i),   x_i ≤ x ≤ x_{i+1}
//   ∫_{x_0}^{x} y dx  exact (trapezoids over the whole segments, the partial one at x)
//
// Breakpoints are double (segment selection reads the value of x only, so a Jet x takes
// the segment of its value); values are T, so they can be parameters. Outside
// [x_0, x_{n−1}] the function holds its end values (kHold) or is zero (kZero) — the
// choice is explicit per function. A function with one breakpoint is constant (kHold) or
// zero except at that point (kZero).
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in piecewise_linear.cc.
#pragma once

#include <string>
#include <vector>

#include "sim/core/default_scalars.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

enum class Extrapolation { kHold, kZero };

template <typename T>
struct PiecewiseLinear {
  std::vector<double> x;  ///< [unit of x] strictly increasing breakpoints (≥ 1)
  std::vector<T> y;       ///< [unit of y] values at the breakpoints, same length as x
  Extrapolation out_of_range = Extrapolation::kHold;

  /// y(at). @pre x.size() == y.size() ≥ 1 (see Validate).
  T Evaluate(const T& at) const;
  /// dy/dx at `at` (the slope of the segment holding its value; 0 outside with either
  /// policy). At a breakpoint the slope of the segment to its right.
  T Slope(const T& at) const;
  /// ∫_{x_0}^{at} y dx [unit of y · unit of x]; out-of-range policy applies beyond the
  /// ends (holds the end value, or adds nothing), and below x_0 the integral is negative.
  T Integral(const T& at) const;
};

/// Empty string when the breakpoints are ≥ 1, strictly increasing and as many as the
/// values; otherwise what is wrong.
template <typename T>
std::string ValidatePiecewiseLinear(const PiecewiseLinear<T>& f);

#define SEPSIM_DECLARE_PIECEWISE_LINEAR(T) extern template struct PiecewiseLinear<T>;
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_PIECEWISE_LINEAR)
#undef SEPSIM_DECLARE_PIECEWISE_LINEAR

}  // namespace sepsim::sim
