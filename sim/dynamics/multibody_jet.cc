// Instantiation of the multibody model, right-hand side, channels and driver for the Jet types
// (multibody_impl.h).
#include "sim/dynamics/multibody_impl.h"

namespace sepsim::sim {
SEPSIM_FOR_EACH_JET_SCALAR(SEPSIM_DEFINE_MULTIBODY)
}  // namespace sepsim::sim
