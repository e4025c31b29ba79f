// Instantiation of the joint solver for Jet8 (one translation unit per scalar type).
#include "sim/mechanics/joint_reactions_impl.h"

namespace sepsim::sim {
SEPSIM_DEFINE_JOINT_REACTIONS(Jet8)
}  // namespace sepsim::sim
