// The schur part of the joint solver for the Jet types (joint_schur_impl.h).
#include "sim/mechanics/joint_schur_impl.h"

namespace sepsim::sim {
SEPSIM_FOR_EACH_JET_SCALAR(SEPSIM_DEFINE_JOINT_SCHUR)
}  // namespace sepsim::sim
