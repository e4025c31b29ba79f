// Instantiation of the multibody model, right-hand side, channels and driver for double
// (one translation unit per scalar type keeps Jet compile time and memory bounded).
#include "sim/dynamics/build_model_impl.h"
#include "sim/dynamics/channels_impl.h"
#include "sim/dynamics/multibody_system_impl.h"
#include "sim/dynamics/simulate_impl.h"

namespace sepsim::sim {

template struct Model<double>;
template Model<double> BuildModel(const Problem&, const Parameters<double>&);
template class MultibodySystem<double>;
template RhsStatus EvaluateBody(const Model<double>&, int, const double&, const VectorX<double>&, Data<double>*);
template RhsStatus EvaluateAccelerations(const Model<double>&, const double&, const VectorX<double>&, Data<double>*, bool);
template std::vector<Channel> ModelChannels(const Model<double>&);
template void ComputeChannels(const Model<double>&, const double&, const VectorX<double>&, Data<double>*, double*);
template SimulationResult<double> Simulate(const Model<double>&);

}  // namespace sepsim::sim
