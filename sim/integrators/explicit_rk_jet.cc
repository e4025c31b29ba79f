// Explicit instantiation of the explicit Runge–Kutta stepper and the driver for the
// Jet types of the scalar list.
#include "sim/integrators/driver_impl.h"
#include "sim/core/default_scalars.h"
#include "sim/integrators/explicit_rk_impl.h"

namespace sepsim::sim::internal {

#define SEPSIM_DEFINE_EXPLICIT_RK(T)                                                          \
  template class ExplicitRkStepper<T>;                                                       \
  template std::unique_ptr<Stepper<T>> MakeExplicitRkStepper<T>(                             \
      OdeSystem<T>&, const IntegratorOptions&, IntegratorStats*);                            \
  template IntegrationResult<T> RunDriver<T>(OdeSystem<T>&, Stepper<T>&, IntegratorStats*, \
                                             const T&, const VectorX<T>&, double,          \
                                             const IntegratorOptions&);
SEPSIM_FOR_EACH_JET_SCALAR(SEPSIM_DEFINE_EXPLICIT_RK)
#undef SEPSIM_DEFINE_EXPLICIT_RK

}  // namespace sepsim::sim::internal
