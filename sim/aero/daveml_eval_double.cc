// DavemlModel::Evaluate for double (one translation unit per scalar type).
#include "sim/aero/daveml_eval_impl.h"
#include "sim/core/default_scalars.h"

namespace sepsim::sim {

#define SEPSIM_DEFINE_DAVEML_EVAL(T)   \
  template struct DavemlWorkspace<T>; \
  template DavemlStatus DavemlModel::Evaluate(DavemlWorkspace<T>*) const;
SEPSIM_DEFINE_DAVEML_EVAL(double)
#undef SEPSIM_DEFINE_DAVEML_EVAL

}  // namespace sepsim::sim
