// DavemlModel::Evaluate for double (one translation unit per scalar type).
#include "sim/aero/daveml_eval_impl.h"

namespace sepsim::sim {

template struct DavemlWorkspace<double>;
template DavemlStatus DavemlModel::Evaluate(DavemlWorkspace<double>*) const;

}  // namespace sepsim::sim
