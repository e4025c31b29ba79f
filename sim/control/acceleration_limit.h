// Acceleration-limit throttle law: the throttle of a body's engines commanded so that the
// sensed (non-gravitational) acceleration of the body stays at or below a limit — the
// second paper's ground rule "acceleration limit of 3 g" (Table 4, item 4), met there by
// throttling.
//
// Sensed: a_s = |a − g|, the magnitude of the specific force at the body's CG (what an
// accelerometer there reads): the aerodynamic, propulsive and spring loads and, for a body
// held by joints, the joint reactions, over the current mass. Commanded:
//   c_lim = min(τ_max, τ · a_max / a_s)                                   [-]
// with τ the current throttle level (a state) and τ_max the schedule's maximum level.
// The body's throttle level then follows min(C(t), c_lim) — C the schedule's own command —
// with the schedule's rate-limited first-order follower (throttle.h):
//   τ̇ = clamp((min(C, c_lim) − τ) / τ_f, −r, r).
// Why τ·a_max/a_s: where the sensed acceleration is proportional to the level (thrust of the
// throttled engines alone, a_s = κ τ), c_lim = a_max/κ is exactly the level that gives a_max,
// whatever τ is, so the level is a plain first-order follower of it with time constant τ_f
// and the right-hand side is Lipschitz (no algebraic loop, no switching: Jet derivatives
// stay finite). Where other loads act (a_s = |κ τ − d|, drag d; or an unthrottled thrust
// e added), the fixed point τ = c_lim is still exactly a_s = a_max, approached with the
// time constant τ_f/(1 + d/a_max) (drag) or τ_f/(1 − e/a_max) (e < a_max; otherwise the
// limit cannot be met by throttling and the level falls to τ_min).
// Tracking: c_lim falls as the mass burns off (ċ/c = −a_max/(g0 Isp) for a constant-Isp
// engine at the limit), so the follower lags it by about τ_f: the level, and the
// acceleration, sit a fraction ≈ τ_f·a_max/(g0 Isp) above the limit (1.3e-4 for 3 g at
// Isp 453 s and τ_f = 0.02 s; exact value and test: tests/acceleration_limit_test.cc).
// Above the floor a_s ≤ τ·a_max/τ_max (no thrust, nothing sensed) c_lim = τ_max: no limit.
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in
// acceleration_limit.cc.
#pragma once

#include <string>

#include "sim/core/default_scalars.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

template <typename T>
struct AccelerationLimitLaw {
  T a_max{3.0 * 9.80665};  ///< [m/s^2] the limit on the sensed acceleration |a − g|

  /// Throttle command c_lim [-] at level τ [-] and sensed acceleration a_s [m/s^2], at most
  /// max_level [-] (see file comment). Value comparisons only.
  T Command(const T& level, const T& sensed, const T& max_level) const;
};

/// Empty string if usable (a_max > 0 and finite); otherwise what is wrong.
template <typename T>
std::string ValidateAccelerationLimitLaw(const AccelerationLimitLaw<T>& law);

#define SEPSIM_DECLARE_ACCELERATION_LIMIT(T) extern template struct AccelerationLimitLaw<T>;
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_ACCELERATION_LIMIT)
#undef SEPSIM_DECLARE_ACCELERATION_LIMIT

}  // namespace sepsim::sim
