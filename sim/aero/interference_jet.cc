// Jet8 instantiation of the proximity increments (kept apart: Jet code compiles slowly).
#include "sim/aero/interference_impl.h"
#include "sim/core/default_scalars.h"

namespace sepsim::sim {
SEPSIM_FOR_EACH_JET_SCALAR(SEPSIM_INTERFERENCE_INSTANTIATE)
}  // namespace sepsim::sim
