// Instantiation of the multibody model, right-hand side, channels and driver for double
// (multibody_impl.h).
#include "sim/dynamics/multibody_impl.h"

namespace sepsim::sim {
SEPSIM_DEFINE_MULTIBODY(double)
}  // namespace sepsim::sim
