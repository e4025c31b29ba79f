// The phases part of the joint solver for the Jet types (joint_phases_impl.h).
#include "sim/mechanics/joint_phases_impl.h"

namespace sepsim::sim {
SEPSIM_FOR_EACH_JET_SCALAR(SEPSIM_DEFINE_JOINT_PHASES)
}  // namespace sepsim::sim
