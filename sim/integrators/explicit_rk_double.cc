// Explicit instantiation for T = double of the explicit Runge–Kutta stepper and the
// driver (one translation unit per scalar type keeps each compile small).
#include "sim/integrators/driver_impl.h"
#include "sim/core/default_scalars.h"
#include "sim/integrators/explicit_rk_impl.h"

namespace sepsim::sim::internal {

SEPSIM_DEFINE_EXPLICIT_RK(double)
#undef SEPSIM_DEFINE_EXPLICIT_RK

}  // namespace sepsim::sim::internal
