// Saturations of the controllers and of the throttle: limits on a value and on its rate.
//
// Each function reads the *value* of its arguments to choose a branch and passes the
// derivatives of the selected branch through, so a Jet derivative is finite everywhere:
// inside the limits it is the derivative of the unsaturated expression, on a limit it is
// the derivative of the limit (zero for constant limits). At the corner itself the
// derivative is the one-sided one of the branch selected (the "inside" branch at equality).
//
// RateLimitedFollowerRate is the one integrated limiter used by both the first paper's
// "flow-limited" effector (Control Equations, Figure 5) and the throttle level:
//   u = (c − y) / τ                         (first-order follower, time constant τ)
//   ẏ = clamp(u, −r, r)                     (rate ("flow") limit r)
//   ẏ = 0  if y ≥ y_max and ẏ > 0,  or y ≤ y_min and ẏ < 0   (position limit: held)
// The first paper's loop integrates (c − δ) directly, i.e. τ = 1 s (gain 1/s).
#pragma once

#include "sim/core/scalar.h"

namespace sepsim::sim {

/// Clamp with scalar-typed (possibly differentiated) limits; value comparisons only.
/// @pre ValueOf(lo) ≤ ValueOf(hi).
template <typename T>
T ClampT(const T& x, const T& lo, const T& hi) {
  if (ValueOf(x) < ValueOf(lo)) return lo;
  if (ValueOf(x) > ValueOf(hi)) return hi;
  return x;
}

/// Rate of a rate- and position-limited first-order follower of command c (see file
/// comment). Units: y and c in the same unit [u]; time_constant [s]; rate_limit [u/s];
/// y_min, y_max [u].
/// @pre time_constant > 0, rate_limit > 0, y_min ≤ y_max.
template <typename T>
T RateLimitedFollowerRate(const T& command, const T& y, const T& time_constant,
                          const T& rate_limit, const T& y_min, const T& y_max) {
  const T u = (command - y) / time_constant;
  const T ydot = ClampT(u, T(-rate_limit), rate_limit);
  const double v = ValueOf(ydot);
  if ((ValueOf(y) >= ValueOf(y_max) && v > 0.0) || (ValueOf(y) <= ValueOf(y_min) && v < 0.0))
    return T(0.0);
  return ydot;
}

}  // namespace sepsim::sim
