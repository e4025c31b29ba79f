// The phases part of the joint solver for double (joint_phases_impl.h).
#include "sim/mechanics/joint_phases_impl.h"

namespace sepsim::sim {
SEPSIM_DEFINE_JOINT_PHASES(double)
}  // namespace sepsim::sim
