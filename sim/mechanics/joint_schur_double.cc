// The schur part of the joint solver for double (joint_schur_impl.h).
#include "sim/mechanics/joint_schur_impl.h"

namespace sepsim::sim {
SEPSIM_DEFINE_JOINT_SCHUR(double)
}  // namespace sepsim::sim
