// DavemlModel::Evaluate for the Jet types of the scalar list (double: daveml_eval_double.cc).
#include "sim/aero/daveml_eval_impl.h"
#include "sim/core/default_scalars.h"

namespace sepsim::sim {

SEPSIM_FOR_EACH_JET_SCALAR(SEPSIM_DEFINE_DAVEML_EVAL)
#undef SEPSIM_DEFINE_DAVEML_EVAL

}  // namespace sepsim::sim
