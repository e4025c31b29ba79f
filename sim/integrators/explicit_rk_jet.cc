// Explicit instantiation of the explicit Runge–Kutta stepper and the driver for the
// Jet types of the scalar list.
#include "sim/integrators/driver_impl.h"
#include "sim/core/default_scalars.h"
#include "sim/integrators/explicit_rk_impl.h"

namespace sepsim::sim::internal {

SEPSIM_FOR_EACH_JET_SCALAR(SEPSIM_DEFINE_EXPLICIT_RK)
#undef SEPSIM_DEFINE_EXPLICIT_RK

}  // namespace sepsim::sim::internal
