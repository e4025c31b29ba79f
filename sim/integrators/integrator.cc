#include "sim/integrators/integrator.h"

#include <cmath>
#include <cstdio>
#include <type_traits>

#include "sim/core/default_scalars.h"
#include "sim/integrators/stepper.h"

namespace sepsim::sim {

namespace internal {

std::string FormatTime(double t) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.9g", t);
  return buf;
}

std::string RhsFailureMessage(const std::string& message, double t) {
  if (message.empty()) return "right-hand side failed at t = " + FormatTime(t) + " s";
  if (message.find(" at t = ") != std::string::npos) return message;
  return message + " at t = " + FormatTime(t) + " s";
}

}  // namespace internal

namespace {

/// Empty when the options and initial condition are usable, else why not.
template <typename T>
std::string Validate(OdeSystem<T>& system, const T& t0, const VectorX<T>& x0, double t_end,
                     const IntegratorOptions& o) {
  if (x0.size() != system.StateSize())
    return "initial state has " + std::to_string(x0.size()) + " components, the system " +
           std::to_string(system.StateSize());
  if (!std::isfinite(ValueOf(t0)) || !std::isfinite(t_end)) return "non-finite start or end time";
  if (t_end < ValueOf(t0)) return "end time before start time (backward integration unsupported)";
  const int bad = internal::FirstNonFinite(x0);
  if (bad >= 0)
    return "non-finite state " + system.StateName(bad) +
           " at t = " + internal::FormatTime(ValueOf(t0)) + " s";
  const bool fixed =
      o.method == IntegratorMethod::kRk4 || (!o.adaptive && o.method != IntegratorMethod::kCvode);
  if (fixed && !(o.fixed_step > 0.0)) return "invalid options: fixed_step must be > 0";
  if (!fixed && (!(o.rtol >= 0.0) || !(o.atol >= 0.0) || o.rtol + o.atol <= 0.0))
    return "invalid options: rtol, atol must be >= 0 and not both 0";
  if (!(o.output_interval >= 0.0)) return "invalid options: output_interval must be >= 0";
  if (!(o.event_tolerance > 0.0)) return "invalid options: event_tolerance must be > 0";
  if (!(o.min_step >= 0.0) || !(o.max_step >= 0.0)) return "invalid options: min/max step";
  return "";
}

}  // namespace

template <typename T>
IntegrationResult<T> Integrate(OdeSystem<T>& system, const T& t0, const VectorX<T>& x0,
                               double t_end, const IntegratorOptions& options) {
  IntegrationResult<T> failed;
  failed.status = IntegrationStatus::kFailed;
  failed.t_final = t0;
  failed.x_final = x0;
  failed.message = Validate(system, t0, x0, t_end, options);
  if (!failed.message.empty()) return failed;

  IntegratorStats stats;
  if (options.method == IntegratorMethod::kCvode) {
    if constexpr (std::is_same_v<T, double>) {
      std::unique_ptr<internal::Stepper<double>> stepper =
          internal::MakeCvodeStepper(system, options, &stats);
      return internal::RunDriver<double>(system, *stepper, &stats, t0, x0, t_end, options);
    } else {
      failed.message = "CVODE is double-only";
      return failed;
    }
  }
  std::unique_ptr<internal::Stepper<T>> stepper =
      internal::MakeExplicitRkStepper<T>(system, options, &stats);
  return internal::RunDriver<T>(system, *stepper, &stats, t0, x0, t_end, options);
}

#define SEPSIM_DEFINE_INTEGRATE(T)                                                      \
  template IntegrationResult<T> Integrate<T>(OdeSystem<T>&, const T&, const VectorX<T>&, double, \
                                             const IntegratorOptions&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DEFINE_INTEGRATE)
#undef SEPSIM_DEFINE_INTEGRATE

}  // namespace sepsim::sim
