// Explicit instantiation of clearance.h for T = Jet8.
#include "sim/geometry/clearance_impl.h"

namespace sepsim::sim {
SEPSIM_CLEARANCE_INSTANTIATE(::sepsim::Jet8)
}  // namespace sepsim::sim
