// Internal to sim/integrators: the one-step interface shared by the explicit Runge–Kutta
// methods and CVODE, and the driver that turns steps into a run (output times, event
// location on dense output, event-time derivatives, restarts, failures, statistics).
//
// A Stepper<T> owns the current point (t, x) and, after Step(), the step end
// (t_new, x_new) and a dense output valid on [t, t_new]. The driver decides what to do
// with the step (output, events) and then calls Commit() or Restart().
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/core/default_scalars.h"
#include "sim/integrators/integrator.h"

namespace sepsim::sim::internal {

/// "%.9g" of a time, for messages.
std::string FormatTime(double t);
/// The message of a failed right-hand side at time t: the system's own message, with
/// " at t = … s" appended when it does not say when.
std::string RhsFailureMessage(const std::string& message, double t);

/// Index of the first component whose value is not finite, or −1.
template <typename T>
int FirstNonFinite(const VectorX<T>& x) {
  for (int i = 0; i < x.size(); ++i)
    if (!IsFiniteScalar(ValueOf(x[i]))) return i;
  return -1;
}

/// Sets the value part of a scalar, keeping its derivatives.
inline void SetValue(double* x, double v) { *x = v; }
template <int N>
inline void SetValue(ceres::Jet<double, N>* x, double v) {
  x->a = v;
}

template <typename T>
class Stepper {
 public:
  virtual ~Stepper() = default;

  /// (Re)starts at (t, x): evaluates f, discards the step history (FSAL, multistep
  /// data) and chooses a first step. False with *message on failure.
  virtual bool Restart(const T& t, const VectorX<T>& x, std::string* message) = 0;

  /// Continues from the current point after a step landed on a known discontinuity of f
  /// (OdeSystem::NextDiscontinuity): f is re-evaluated from the right side of t. The
  /// default restarts (new first step, history discarded); explicit RK keep their step
  /// size. False with *message on failure.
  virtual bool Resume(std::string* message) { return Restart(t_, x_, message); }

  /// The current state was changed in place (OdeSystem::Project, through mutable_x()):
  /// f is re-evaluated at (t, x). Explicit RK keep their step size; the default restarts.
  virtual bool StateChanged(std::string* message) { return Restart(t_, x_, message); }

  /// Takes one accepted step from t() towards, never past, t_end (landing on it exactly).
  /// False with *message on failure; t(), x() then still hold the last good point.
  virtual bool Step(double t_end, std::string* message) = 0;

  /// Dense output at time value tau ∈ [t(), t_new()] (explicit RK tolerate slight
  /// extrapolation, CVODE clamps).
  virtual void Dense(double tau, VectorX<T>* x) = 0;

  /// The step end becomes the current point.
  virtual void Commit() {
    t_ = t_new_;
    x_.swap(x_new_);
  }

  const T& t() const { return t_; }
  const VectorX<T>& x() const { return x_; }
  /// The current state, for OdeSystem::Project; call StateChanged() after changing it.
  VectorX<T>* mutable_x() { return &x_; }
  const T& t_new() const { return t_new_; }
  const VectorX<T>& x_new() const { return x_new_; }

 protected:
  T t_ = T(0.0);
  T t_new_ = T(0.0);
  VectorX<T> x_;
  VectorX<T> x_new_;
};

/// Integrates with an already constructed stepper. `stats` is shared with the stepper,
/// which counts rejections and evaluations; the driver counts steps and events.
template <typename T>
IntegrationResult<T> RunDriver(OdeSystem<T>& system, Stepper<T>& stepper, IntegratorStats* stats,
                               const T& t0, const VectorX<T>& x0, double t_end,
                               const IntegratorOptions& options);

/// Dormand–Prince 5(4), Merson 4(5) and RK4 (options.method), explicit_rk_impl.h.
template <typename T>
std::unique_ptr<Stepper<T>> MakeExplicitRkStepper(OdeSystem<T>& system,
                                                  const IntegratorOptions& options,
                                                  IntegratorStats* stats);

/// SUNDIALS CVODE, cvode_stepper.cc.
std::unique_ptr<Stepper<double>> MakeCvodeStepper(OdeSystem<double>& system,
                                                  const IntegratorOptions& options,
                                                  IntegratorStats* stats);

#define SEPSIM_DECLARE_STEPPER(T)                                                              \
  extern template IntegrationResult<T> RunDriver<T>(OdeSystem<T>&, Stepper<T>&, IntegratorStats*, \
                                                    const T&, const VectorX<T>&, double,          \
                                                    const IntegratorOptions&);                    \
  extern template std::unique_ptr<Stepper<T>> MakeExplicitRkStepper<T>(                           \
      OdeSystem<T>&, const IntegratorOptions&, IntegratorStats*);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_STEPPER)
#undef SEPSIM_DECLARE_STEPPER

}  // namespace sepsim::sim::internal
