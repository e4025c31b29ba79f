// Instantiation of the multibody model, right-hand side, channels and driver for Jet8
// (one translation unit per scalar type keeps Jet compile time and memory bounded).
#include "sim/dynamics/build_model_impl.h"
#include "sim/dynamics/channels_impl.h"
#include "sim/dynamics/multibody_system_impl.h"
#include "sim/dynamics/simulate_impl.h"

namespace sepsim::sim {

template struct Model<Jet8>;
template Model<Jet8> BuildModel(const Problem&, const Parameters<Jet8>&);
template class MultibodySystem<Jet8>;
template RhsStatus EvaluateBody(const Model<Jet8>&, int, const Jet8&, const VectorX<Jet8>&, Data<Jet8>*);
template RhsStatus EvaluateAccelerations(const Model<Jet8>&, const Jet8&, const VectorX<Jet8>&, Data<Jet8>*, bool);
template std::vector<Channel> ModelChannels(const Model<Jet8>&);
template void ComputeChannels(const Model<Jet8>&, const Jet8&, const VectorX<Jet8>&, Data<Jet8>*, Jet8*);
template SimulationResult<Jet8> Simulate(const Model<Jet8>&);

}  // namespace sepsim::sim
