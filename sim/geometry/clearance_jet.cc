// Explicit instantiation of clearance.h for the Jet types of the scalar list.
#include "sim/geometry/clearance_impl.h"
#include "sim/core/default_scalars.h"

namespace sepsim::sim {
SEPSIM_FOR_EACH_JET_SCALAR(SEPSIM_CLEARANCE_INSTANTIATE)
}  // namespace sepsim::sim
