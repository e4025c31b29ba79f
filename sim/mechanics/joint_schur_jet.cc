// The schur part of the joint solver for the Jet types (joint_schur_impl.h).
#include "sim/mechanics/joint_schur_impl.h"

namespace sepsim::sim {
SEPSIM_DEFINE_JOINT_SCHUR(Jet8)
}  // namespace sepsim::sim
