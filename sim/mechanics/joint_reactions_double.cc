// Instantiation of the joint solver for double (one translation unit per scalar type).
#include "sim/mechanics/joint_reactions_impl.h"

namespace sepsim::sim {
SEPSIM_DEFINE_JOINT_REACTIONS(double)
}  // namespace sepsim::sim
