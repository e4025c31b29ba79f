// Integrators of sepsim: Dormand–Prince 5(4) with dense output (default),
// Runge–Kutta–Merson 4(5) (the first paper's DIFEQ), fixed-step classical RK4, and
// SUNDIALS CVODE (BDF/Adams; double only).
//
// All integrate an OdeSystem<T> from t0 to t_end, call Output at every multiple of the
// output interval, locate events on the dense output to `event_tolerance` in time, and
// report failures (non-finite state, step-size underflow, too many steps) with time and
// reason instead of crashing; the output written so far stays valid.
#pragma once

#include <string>
#include <vector>

#include "sim/core/scalar.h"
#include "sim/integrators/ode_system.h"

namespace sepsim::sim {

enum class IntegratorMethod { kDopri5, kMerson, kRk4, kCvode };

/// Parse "dopri5", "merson", "rk4", "cvode"; returns false for anything else.
bool ParseIntegratorMethod(const std::string& name, IntegratorMethod* method);
std::string IntegratorMethodName(IntegratorMethod method);

struct IntegratorOptions {
  IntegratorMethod method = IntegratorMethod::kDopri5;
  double rtol = 1e-8;             ///< [-] relative tolerance (adaptive methods)
  double atol = 1e-8;             ///< [state units] absolute tolerance
  double initial_step = 0.0;      ///< [s] 0: chosen automatically
  double max_step = 0.0;          ///< [s] 0: unlimited (but never past an output time)
  double min_step = 1e-12;        ///< [s] below this the run fails with "step size underflow"
  double fixed_step = 1e-3;       ///< [s] step of RK4
  long max_steps = 1000000;       ///< the run fails beyond this many steps
  double output_interval = 0.1;   ///< [s] Output() at t0 + k·interval; 0: every step
  double event_tolerance = 1e-10; ///< [s] event times located to this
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

extern template IntegrationResult<double> Integrate<double>(OdeSystem<double>&, const double&,
                                                            const VectorX<double>&, double,
                                                            const IntegratorOptions&);
extern template IntegrationResult<Jet8> Integrate<Jet8>(OdeSystem<Jet8>&, const Jet8&,
                                                        const VectorX<Jet8>&, double,
                                                        const IntegratorOptions&);

}  // namespace sepsim::sim
