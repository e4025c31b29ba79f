// Jet8 instantiation of the proximity increments (kept apart: Jet code compiles slowly).
#include "sim/aero/interference_impl.h"

namespace sepsim::sim {
SEPSIM_INTERFERENCE_INSTANTIATE(Jet8)
}  // namespace sepsim::sim
