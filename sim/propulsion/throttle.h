// Throttle schedule: a piecewise-linear command followed by a rate-limited level, which is
// an integrated state of the simulation (one number per schedule).
//
//   c(t) = τ_0                       t < t_s   (before the schedule starts: initial level)
//   c(t) = C(t − t_s)                t ≥ t_s   (piecewise-linear table, held at its ends)
//   τ̇    = clamp((c − τ)/τ_f, −r, r), held at τ_min / τ_max   (RateLimitedFollowerRate)
// r is the rate limit [1/s] (fraction of full thrust per second), τ_f a short follower time
// constant [s]: far from the command the level moves at exactly ±r (the first paper's
// three-element study: "orbiter thrust throttled at 35 % per sec. to 10 %", Figure 14),
// within r·τ_f of it the level approaches exponentially, so the right-hand side is
// Lipschitz and the Jet derivatives stay finite (a pure sign(c − τ)·r would chatter at
// equilibrium). From 100 % to 10 % at r = 0.35/s the ramp lasts (1 − 0.1)/0.35 = 2.571 s;
// the level reaches 0.1 + r·τ_f at (0.9 − r τ_f)/r and then decays as
// r τ_f exp(−(t − t_1)/τ_f) onto the command (tested in throttle_test.cc).
// t_s is a parameter (T): a schedule started at an event carries the event time's
// derivatives.
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in throttle.cc.
#pragma once

#include <string>

#include "sim/core/default_scalars.h"
#include "sim/core/scalar.h"
#include "sim/propulsion/piecewise_linear.h"

namespace sepsim::sim {

template <typename T>
struct ThrottleSchedule {
  T initial_level{1.0};     ///< [-] τ_0, level and command before t_s
  T start_time{0.0};        ///< [s] t_s, simulation time where the table's time 0 is
  PiecewiseLinear<T> command;  ///< [s] → [-] C(t − t_s); held at its ends
  T rate_limit{0.35};       ///< [1/s] r
  T time_constant{0.02};    ///< [s] τ_f
  T min_level{0.0};         ///< [-] τ_min
  T max_level{1.0};         ///< [-] τ_max

  static constexpr int kStateSize = 1;  ///< the level τ
  int StateSize() const { return kStateSize; }
  /// Commanded level c(t) [-].
  T Command(const T& time) const;
  /// τ̇ [1/s] at time [s] and level τ [-].
  T LevelRate(const T& time, const T& level) const;
  /// As Command / LevelRate with the start given from outside (a schedule started by an
  /// event: `started` once its trigger fired, `start` [s] the trigger's time).
  T CommandFrom(const T& time, bool started, const T& start) const;
  T LevelRateFrom(const T& time, const T& level, bool started, const T& start) const;
};

/// Empty string if the schedule is usable (table valid, r > 0, τ_f > 0,
/// 0 ≤ τ_min ≤ τ_0 ≤ τ_max); otherwise what is wrong.
template <typename T>
std::string ValidateThrottleSchedule(const ThrottleSchedule<T>& schedule);

#define SEPSIM_DECLARE_THROTTLE_SCHEDULE(T) extern template struct ThrottleSchedule<T>;
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_THROTTLE_SCHEDULE)
#undef SEPSIM_DECLARE_THROTTLE_SCHEDULE

}  // namespace sepsim::sim
