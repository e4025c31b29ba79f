// Definitions of the multibody model, right-hand side, channels and driver; included by one
// .cc per scalar group (multibody_double.cc, multibody_jet.cc: the Jet code compiles beside
// the double code).
#pragma once

#include "sim/dynamics/build_model_impl.h"
#include "sim/dynamics/channels_impl.h"
#include "sim/dynamics/multibody_system_impl.h"
#include "sim/dynamics/simulate_impl.h"

#define SEPSIM_DEFINE_MULTIBODY(T)                                                            \
  template struct Model<T>;                                                                   \
  template Model<T> BuildModel(const Problem&, const Parameters<T>&);                         \
  template class MultibodySystem<T>;                                                          \
  template RhsStatus EvaluateBody(const Model<T>&, int, const T&, const VectorX<T>&, Data<T>*); \
  template RhsStatus EvaluateAccelerations(const Model<T>&, const T&, const VectorX<T>&,      \
                                           Data<T>*, bool);                                   \
  template std::vector<Channel> ModelChannels(const Model<T>&);                               \
  template void ComputeChannels(const Model<T>&, const T&, const VectorX<T>&, Data<T>*, T*);  \
  template SimulationResult<T> Simulate(const Model<T>&);
