// DavemlModel::Evaluate for Jet8 (one translation unit per scalar type).
#include "sim/aero/daveml_eval_impl.h"

namespace sepsim::sim {

template struct DavemlWorkspace<Jet8>;
template DavemlStatus DavemlModel::Evaluate(DavemlWorkspace<Jet8>*) const;

}  // namespace sepsim::sim
