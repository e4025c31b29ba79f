// The rows part of the joint solver for the Jet types (joint_rows_impl.h).
#include "sim/mechanics/joint_rows_impl.h"

namespace sepsim::sim {
SEPSIM_DEFINE_JOINT_ROWS(Jet8)
SEPSIM_DEFINE_JOINT_ROWS_JET_GEOMETRY(Jet8)
}  // namespace sepsim::sim
