// The rows part of the joint solver for the Jet types (joint_rows_impl.h).
#include "sim/mechanics/joint_rows_impl.h"

namespace sepsim::sim {
SEPSIM_FOR_EACH_JET_SCALAR(SEPSIM_DEFINE_JOINT_ROWS)
SEPSIM_FOR_EACH_JET_SCALAR(SEPSIM_DEFINE_JOINT_ROWS_JET_GEOMETRY)
}  // namespace sepsim::sim
