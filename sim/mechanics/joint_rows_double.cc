// The rows part of the joint solver for double (joint_rows_impl.h).
#include "sim/mechanics/joint_rows_impl.h"

namespace sepsim::sim {
SEPSIM_DEFINE_JOINT_ROWS(double)
}  // namespace sepsim::sim
