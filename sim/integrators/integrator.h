// Integrators of sepsim: Dormand–Prince 5(4) with dense output (default),
// Runge–Kutta–Merson 4(5) (the first paper's DIFEQ), fixed-step classical RK4, and
// SUNDIALS CVODE (BDF/Adams; double only).
//
// All integrate an OdeSystem<T> from t0 to t_end, call Output at every multiple of the
// output interval, locate events on the dense output to `event_tolerance` in time, and
// report failures (non-finite state, step-size underflow, too many steps) with time and
// reason instead of crashing; the output written so far stays valid.
//
// Contract details (implemented in driver_impl.h, explicit_rk_impl.h, cvode_stepper.cc):
// * Step control, error norms and event location read only the values of Jets, so a Jet
//   run takes exactly the steps of the double run; step sizes are double, time is T
//   (t_{n+1} = t_n + h keeps the derivatives an event gave to t).
// * Output(t0), Output at t0 + k·output_interval from dense output (steps do pass output
//   times), Output before and after every handled event, Output at the end; increasing
//   times, the only repeated time being an event's before/after pair.
// * Events fire on a sign change, from a nonzero value, in the EventSpec direction,
//   between step ends; the earliest of a step is located to event_tolerance (Illinois)
//   and given its derivatives by one Newton step on the Jet event function. Every other
//   event whose function has crossed by that time happens at the same instant: each is
//   recorded and handled there, the located one first, then in index order (a stopping
//   one ends the run; they share the located event's time and its derivatives). A fired
//   event is disarmed until its function is seen nonzero at a step end. A restart
//   (kContinue or kRestart) discards FSAL/multistep history and chooses a new first step.
// * Adaptive methods land on the system's known discontinuities in time
//   (OdeSystem::NextDiscontinuity: table knots of time schedules) and resume with f from
//   the right side; fixed-step runs keep their uniform grid.
// * Finiteness is checked on values (derivative parts are not checked); the failure
//   message names the component through OdeSystem::StateName and the time.
#pragma once

#include <string>
#include <vector>

#include "sim/core/default_scalars.h"
#include "sim/core/scalar.h"
#include "sim/integrators/integrator_method.h"
#include "sim/integrators/ode_system.h"

namespace sepsim::sim {

/// Norm of the weighted local error e_i·w_i / (atol + rtol·max(|x_i|, |x_i,new|)) over the
/// components with ErrorWeight w_i > 0: root mean square (Hairer's DOPRI5, the default) or
/// maximum. A step is accepted when the norm is ≤ 1.
enum class ErrorNorm { kRms, kMax };

/// Step-size controller of the adaptive explicit methods (Hairer–Nørsett–Wanner I, II.4
/// and Hairer–Wanner II, IV.2): kPi is Hairer's DOPRI5 controller
/// h_new = h·safety·err^−(α−0.75β)·err_old^β with α = 1/5, β = 0.04; kStandard is β = 0.
enum class StepControl { kPi, kStandard };

/// CVODE linear multistep method: BDF with Newton iteration and a dense direct linear
/// solver (difference-quotient Jacobian; stiff problems), or Adams–Moulton with
/// fixed-point (functional) iteration (non-stiff).
enum class CvodeMethod { kBdfNewton, kAdamsFunctional };

struct IntegratorOptions {
  IntegratorMethod method = IntegratorMethod::kDopri5;
  double rtol = 1e-8;             ///< [-] relative tolerance (adaptive methods)
  double atol = 1e-8;             ///< [state units] absolute tolerance
  double initial_step = 0.0;      ///< [s] 0: chosen automatically
  double max_step = 0.0;          ///< [s] 0: unlimited (output times come from dense output)
  double min_step = 1e-12;        ///< [s] below this the run fails with "step size underflow"
  double fixed_step = 1e-3;       ///< [s] step of RK4 (and DOPRI5/Merson if !adaptive)
  long max_steps = 1000000;       ///< the run fails beyond this many steps
  double output_interval = 0.1;   ///< [s] Output() at t0 + k·interval; 0: every step
  double event_tolerance = 1e-10; ///< [s] event times located to this
  ErrorNorm error_norm = ErrorNorm::kRms;        ///< adaptive explicit methods
  StepControl step_control = StepControl::kPi;   ///< adaptive explicit methods
  /// false: DOPRI5 and Merson take steps of fixed_step like RK4 (error estimate ignored);
  /// for convergence studies and step-for-step comparisons.
  bool adaptive = true;
  CvodeMethod cvode_method = CvodeMethod::kBdfNewton;
  int cvode_max_order = 0;        ///< 0: CVODE's default (5 for BDF, 12 for Adams)
};

/// Statistics and outcome of a run.
struct IntegratorStats {
  long steps = 0;        ///< accepted steps
  long rejected = 0;     ///< rejected steps
  long evaluations = 0;  ///< right-hand-side evaluations
  long events = 0;       ///< events located
};

enum class IntegrationStatus { kReachedEnd, kStoppedByEvent, kFailed };

struct EventRecord {
  int index = -1;      ///< index into the system's Events() at the time it fired
  std::string name;
  double time = 0.0;   ///< [s] value of the event time
};

template <typename T>
struct IntegrationResult {
  IntegrationStatus status = IntegrationStatus::kReachedEnd;
  std::string message;           ///< why it failed (time, quantity), empty otherwise
  T t_final = T(0.0);            ///< [s] time reached (carries derivatives after an event)
  VectorX<T> x_final;            ///< state at t_final
  std::vector<EventRecord> events;
  IntegratorStats stats;
};

/// Integrate `system` from (t0, x0) to t_end.
/// @tparam T double or Jet8 (kCvode: double only; asking for it with Jet8 fails cleanly).
template <typename T>
IntegrationResult<T> Integrate(OdeSystem<T>& system, const T& t0, const VectorX<T>& x0,
                               double t_end, const IntegratorOptions& options);

#define SEPSIM_DECLARE_INTEGRATE(T)                                                     \
  extern template IntegrationResult<T> Integrate<T>(OdeSystem<T>&, const T&, const VectorX<T>&, \
                                                    double, const IntegratorOptions&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_INTEGRATE)
#undef SEPSIM_DECLARE_INTEGRATE

}  // namespace sepsim::sim
