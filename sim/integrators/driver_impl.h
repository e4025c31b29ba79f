// Internal to sim/integrators: definition of RunDriver<T> (declared in stepper.h),
// included only by the .cc files that instantiate it (one per scalar type).
//
// Events. After each accepted step every event function is evaluated at the step end; a
// sign change that starts from a nonzero value and matches the EventSpec direction fires
// the event. Its root is bracketed on the step and located on the dense output by the
// Illinois method (Dowell & Jarratt 1971) on values, to options.event_tolerance in time;
// of several events in one step the earliest is handled (the others are found again in
// the steps that follow). The event time then receives its derivatives by one Newton step
// on the Jet-valued event function (implicit-function theorem):
//   t_e = t_v − g(t_v, x(t_v)) / ġ,   x_e = x(t_v) + f(t_v, x(t_v))·(t_e − t_v),
// with ġ the value of dg/dt along the solution (central difference on dense output).
// The Newton step moves the value by at most the tolerance; its derivative part is
// −(∂g/∂p)/ġ. After the event the fired function is disarmed until it is seen nonzero at
// a step end, so the root just handled is not found again.
//
// Projection. After every accepted step (and after a handled event) the system may move
// the state onto its invariant manifold (OdeSystem::Project: the joint constraints with
// mechanism.drift: projection); outputs and event location before it use the step's own
// dense output, and a projected state gets f anew (the event functions keep the step
// end's values, so no crossing is lost to the projection).
//
// Known discontinuities. Before each step of an adaptive method the system is asked for
// the next time at which f jumps or kinks (OdeSystem::NextDiscontinuity: table knots of
// time schedules); the step lands on it exactly and the stepper resumes with f from the
// right side (Stepper::Resume). A step across such a knot would be rejected until it is a
// few ULPs of local error wide; landing costs one extra evaluation.
#pragma once

#include "sim/core/cancel.h"
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <string>

#include "sim/integrators/stepper.h"

namespace sepsim::sim::internal {

template <typename T>
class Driver {
 public:
  Driver(OdeSystem<T>& system, Stepper<T>& stepper, IntegratorStats* stats,
         const IntegratorOptions& options, double t_end)
      : system_(system), stepper_(stepper), stats_(stats), options_(options), t_end_(t_end),
        adaptive_(options.adaptive && options.method != IntegratorMethod::kRk4) {}

  IntegrationResult<T> Run(const T& t0, const VectorX<T>& x0);

 private:
  IntegrationResult<T> Fail(std::string message) {
    IntegrationResult<T> r;
    r.status = IntegrationStatus::kFailed;
    r.message = std::move(message);
    r.t_final = stepper_.t();
    r.x_final = stepper_.x();
    r.events = std::move(events_);
    r.stats = *stats_;
    return r;
  }
  void Output(const T& t, const VectorX<T>& x) {
    system_.Output(t, x);
    last_output_ = ValueOf(t);
  }
  /// Time of output k ≥ 1.
  double OutputTime(long k) const {
    return t0_ + static_cast<double>(k) * options_.output_interval;
  }
  /// Writes the output times τ ≤ bound (τ < bound when !inclusive) that fall in the current
  /// step and before the end time, by dense output.
  void EmitOutputs(double bound, bool inclusive);
  /// Skips output times up to bound + eps (they coincide with an event output).
  void SkipOutputs(double bound);
  /// Event functions' values at (t, x), into *values (size of Events()).
  bool EvalEvents(const T& t, const VectorX<T>& x, Eigen::VectorXd* values, std::string* msg);
  /// Value of event function k on the dense output at time value tau.
  double EventOnDense(int k, double tau);
  bool Fires(int k, double g0, double g1) const;
  double LocateRoot(int k, double a, double ga, double b, double gb);
  void ResizeEvents() {
    const int m = static_cast<int>(system_.Events().size());
    if (g_.size() != m) {
      g_.resize(m);
      g_old_.resize(m);
      g_new_.resize(m);
      g_event_.resize(m);
    }
  }

  OdeSystem<T>& system_;
  Stepper<T>& stepper_;
  IntegratorStats* stats_;
  const IntegratorOptions& options_;
  const double t_end_;
  const bool adaptive_;    ///< steps chosen by error control (lands on discontinuities)
  double t0_ = 0.0;
  double eps_time_ = 0.0;  ///< [s] two times closer than this are the same output time
  double last_output_ = -std::numeric_limits<double>::infinity();
  long next_output_ = 1;
  std::vector<EventRecord> events_;
  VectorX<T> xd_;          ///< dense-output state (event location, event state)
  VectorX<T> xo_;          ///< dense-output state at output times
  VectorX<T> fe_;          ///< f at the located event
  VectorX<T> g_;           ///< event functions (T)
  Eigen::VectorXd g_old_;  ///< values at the step start (0: disarmed)
  Eigen::VectorXd g_new_;  ///< values at the step end
  Eigen::VectorXd g_event_;  ///< values at the located event time, before it is handled
  std::vector<int> fired_;   ///< the events handled at one event time (earliest first)
};

template <typename T>
void Driver<T>::EmitOutputs(double bound, bool inclusive) {
  if (options_.output_interval <= 0.0) return;
  const double t_start = ValueOf(stepper_.t());
  for (;;) {
    const double tau = OutputTime(next_output_);
    if (tau >= t_end_ - eps_time_) return;  // the final output covers it
    if (inclusive ? tau > bound + eps_time_ : tau >= bound - eps_time_) return;
    const double tau_c = std::max(tau, t_start);
    stepper_.Dense(tau_c, &xo_);
    const T t_out = stepper_.t() + (tau_c - t_start);
    Output(t_out, xo_);
    ++next_output_;
  }
}

template <typename T>
void Driver<T>::SkipOutputs(double bound) {
  if (options_.output_interval <= 0.0) return;
  while (OutputTime(next_output_) <= bound + eps_time_) ++next_output_;
}

template <typename T>
bool Driver<T>::EvalEvents(const T& t, const VectorX<T>& x, Eigen::VectorXd* values,
                           std::string* msg) {
  const int m = static_cast<int>(g_.size());
  if (m == 0) return true;
  system_.EventFunctions(t, x, &g_);
  for (int k = 0; k < m; ++k) {
    (*values)[k] = ValueOf(g_[k]);
    if (!std::isfinite((*values)[k])) {
      *msg = "non-finite event function '" + system_.Events()[k].name +
             "' at t = " + FormatTime(ValueOf(t)) + " s";
      return false;
    }
  }
  return true;
}

template <typename T>
double Driver<T>::EventOnDense(int k, double tau) {
  stepper_.Dense(tau, &xd_);
  const T t = stepper_.t() + (tau - ValueOf(stepper_.t()));
  system_.EventFunctions(t, xd_, &g_);
  return ValueOf(g_[k]);
}

template <typename T>
bool Driver<T>::Fires(int k, double g0, double g1) const {
  switch (system_.Events()[k].direction) {
    case EventDirection::kRising:
      return g0 < 0.0 && g1 >= 0.0;
    case EventDirection::kFalling:
      return g0 > 0.0 && g1 <= 0.0;
    case EventDirection::kEither:
      return (g0 < 0.0 && g1 >= 0.0) || (g0 > 0.0 && g1 <= 0.0);
  }
  return false;
}

// Illinois variant of regula falsi on [a, b] with ga·gb < 0 (or gb = 0). Returns the end
// of the final bracket on the side of b (past the crossing), within tol of the root.
template <typename T>
double Driver<T>::LocateRoot(int k, double a, double ga, double b, double gb) {
  const double tol = std::max(options_.event_tolerance, eps_time_);
  if (gb == 0.0) return b;
  int side = 0;
  double width_before = b - a;
  for (int iter = 0; iter < 200 && b - a > tol; ++iter) {
    double c = (a * gb - b * ga) / (gb - ga);
    // Every fourth iteration must have halved the bracket, otherwise bisect (the
    // one-sided convergence of regula falsi on strongly curved g).
    if (iter % 4 == 3) {
      if (b - a > 0.5 * width_before) c = 0.5 * (a + b);
      width_before = b - a;
    }
    if (!(c > a && c < b)) c = 0.5 * (a + b);
    const double gc = EventOnDense(k, c);
    if (gc == 0.0) return c;
    if ((gc > 0.0) == (gb > 0.0)) {
      b = c;
      gb = gc;
      if (side == -1) ga *= 0.5;
      side = -1;
    } else {
      a = c;
      ga = gc;
      if (side == +1) gb *= 0.5;
      side = +1;
    }
  }
  return b;
}

template <typename T>
IntegrationResult<T> Driver<T>::Run(const T& t0, const VectorX<T>& x0) {
  const int n = system_.StateSize();
  t0_ = ValueOf(t0);
  eps_time_ = 64.0 * DBL_EPSILON * std::max({1.0, std::abs(t0_), std::abs(t_end_)});
  xd_.resize(n);
  xo_.resize(n);
  fe_.resize(n);
  ResizeEvents();
  std::string msg;

  Output(t0, x0);
  if (!stepper_.Restart(t0, x0, &msg)) return Fail(msg);
  if (!EvalEvents(t0, x0, &g_old_, &msg)) return Fail(msg);

  while (ValueOf(stepper_.t()) < t_end_) {
    if (CancelRequested()) return Fail("cancelled at t = " + FormatTime(ValueOf(stepper_.t())) + " s");
    if (stats_->steps >= options_.max_steps)
      return Fail("too many steps (" + std::to_string(stats_->steps) +
                  ") at t = " + FormatTime(ValueOf(stepper_.t())) + " s");
    // Known discontinuities of f in time (table knots): the step lands on the next one.
    // Fixed-step runs keep their uniform grid.
    double t_stop = t_end_;
    if (adaptive_)
      t_stop = std::min(t_end_, system_.NextDiscontinuity(ValueOf(stepper_.t()) + eps_time_));
    if (!stepper_.Step(t_stop, &msg)) return Fail(msg);
    ++stats_->steps;
    const double ta = ValueOf(stepper_.t());
    const double tb = ValueOf(stepper_.t_new());

    // Earliest firing event in (ta, tb].
    if (!EvalEvents(stepper_.t_new(), stepper_.x_new(), &g_new_, &msg)) return Fail(msg);
    int k_fired = -1;
    double t_v = std::numeric_limits<double>::infinity();
    for (int k = 0; k < g_new_.size(); ++k) {
      if (!Fires(k, g_old_[k], g_new_[k])) continue;
      const double root = LocateRoot(k, ta, g_old_[k], tb, g_new_[k]);
      if (root < t_v) {
        t_v = root;
        k_fired = k;
      }
    }

    if (k_fired < 0) {
      EmitOutputs(tb, true);
      if (options_.output_interval <= 0.0 && tb < t_end_)
        Output(stepper_.t_new(), stepper_.x_new());
      stepper_.Commit();
      g_old_.swap(g_new_);  // swaps storage, no allocation
      bool projected = false;
      const RhsStatus ps = system_.Project(stepper_.t(), stepper_.mutable_x(), &projected);
      if (!ps.ok) return Fail(RhsFailureMessage(ps.message, ValueOf(stepper_.t())));
      if (t_stop < t_end_ && tb == t_stop) {  // landed on a discontinuity: f from the right
        if (!stepper_.Resume(&msg)) return Fail(msg);
      } else if (projected) {
        if (!stepper_.StateChanged(&msg)) return Fail(msg);
      }
      // g_old_ keeps the event values of the step's own end: were they taken at the
      // projected state, a threshold the projection steps across (by ~1e-11) would show
      // no sign change in the next step and its event would be lost; this way the next
      // step sees the crossing and locates it at its start.
      continue;
    }

    // ġ (value) by a difference on the dense output around t_v, inside the step.
    const double h = tb - ta;
    const double delta = 1e-4 * h;
    const double t_lo = std::max(ta, t_v - delta), t_hi = std::min(tb, t_v + delta);
    double g_dot = 0.0;
    if (t_hi > t_lo)
      g_dot = (EventOnDense(k_fired, t_hi) - EventOnDense(k_fired, t_lo)) / (t_hi - t_lo);
    if (!std::isfinite(g_dot) || g_dot == 0.0)
      g_dot = h > 0.0 ? (g_new_[k_fired] - g_old_[k_fired]) / h : 0.0;

    // Jet-valued event function and Newton step (implicit-function theorem).
    const T t_vT = stepper_.t() + (t_v - ta);
    stepper_.Dense(t_v, &xd_);
    system_.EventFunctions(t_vT, xd_, &g_);
    T dt = T(0.0);
    if (std::isfinite(g_dot) && g_dot != 0.0) {
      dt = -g_[k_fired] / g_dot;
      SetValue(&dt, std::clamp(ValueOf(dt), ta - t_v, tb - t_v));
      if (!IsFiniteScalar(ValueOf(dt))) dt = T(0.0);
    }
    const RhsStatus st = system_.Derivative(t_vT, xd_, &fe_);
    ++stats_->evaluations;
    if (!st.ok) return Fail(RhsFailureMessage(st.message, t_v));
    const int bad = FirstNonFinite(fe_);
    if (bad >= 0)
      return Fail("non-finite derivative of " + system_.StateName(bad) +
                  " at t = " + FormatTime(t_v) + " s");
    const T t_e = t_vT + dt;
    xd_ += fe_ * dt;

    EmitOutputs(ValueOf(t_e), false);
    SkipOutputs(ValueOf(t_e));
    // Events that crossed by t_e as well: their roots lie between the earliest root t_v
    // and t_e (within the event tolerance), so they happen at the same time and are
    // handled there, after the earliest, in index order. Left to the next step, a
    // crossing already past at t_e would show no sign change and be lost.
    if (!EvalEvents(t_e, xd_, &g_event_, &msg)) return Fail(msg);
    fired_.clear();
    fired_.push_back(k_fired);
    for (int j = 0; j < g_event_.size(); ++j)
      if (j != k_fired && Fires(j, g_old_[j], g_event_[j])) fired_.push_back(j);
    const int m_before = static_cast<int>(g_.size());

    Output(t_e, xd_);
    EventAction action = EventAction::kContinue;
    for (const int k : fired_) {
      // An event set changed by a handled event no longer matches the indices found.
      if (static_cast<int>(system_.Events().size()) != m_before) break;
      EventRecord record;
      record.index = k;
      record.name = system_.Events()[k].name;
      record.time = ValueOf(t_e);
      events_.push_back(record);
      ++stats_->events;
      action = system_.HandleEvent(k, t_e, &xd_);
      if (action == EventAction::kStop) break;
      // the joints still attached, onto their constraints
      bool projected = false;
      const RhsStatus ps = system_.Project(t_e, &xd_, &projected);
      if (!ps.ok) return Fail(RhsFailureMessage(ps.message, ValueOf(t_e)));
    }
    Output(t_e, xd_);
    if (action == EventAction::kStop) {
      IntegrationResult<T> r;
      r.status = IntegrationStatus::kStoppedByEvent;
      r.t_final = t_e;
      r.x_final = xd_;
      r.events = std::move(events_);
      r.stats = *stats_;
      return r;
    }
    if (!stepper_.Restart(t_e, xd_, &msg)) return Fail(msg);
    ResizeEvents();
    if (!EvalEvents(t_e, stepper_.x(), &g_old_, &msg)) return Fail(msg);
    if (static_cast<int>(g_.size()) == m_before)
      for (const int k : fired_) g_old_[k] = 0.0;  // disarm
  }

  IntegrationResult<T> r;
  r.status = IntegrationStatus::kReachedEnd;
  r.t_final = stepper_.t();
  r.x_final = stepper_.x();
  if (ValueOf(r.t_final) > last_output_) Output(r.t_final, r.x_final);
  r.events = std::move(events_);
  r.stats = *stats_;
  return r;
}

template <typename T>
IntegrationResult<T> RunDriver(OdeSystem<T>& system, Stepper<T>& stepper, IntegratorStats* stats,
                               const T& t0, const VectorX<T>& x0, double t_end,
                               const IntegratorOptions& options) {
  Driver<T> driver(system, stepper, stats, options, t_end);
  return driver.Run(t0, x0);
}

}  // namespace sepsim::sim::internal
