// DavemlModel::Evaluate for double (one translation unit per scalar type).
#include "sim/aero/daveml_eval_impl.h"
#include "sim/core/default_scalars.h"

namespace sepsim::sim {

SEPSIM_DEFINE_DAVEML_EVAL(double)
#undef SEPSIM_DEFINE_DAVEML_EVAL

}  // namespace sepsim::sim
