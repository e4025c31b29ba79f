// Simulate<T>: integrate a Model from its start to its stop time (or a stop event),
// recording output channels, events and integrator statistics.
#pragma once

#include "sim/dynamics/model.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/integrators/integrator.h"

namespace sepsim::sim {

template <typename T>
struct SimulationResult {
  IntegrationResult<T> integration;  ///< status, message, final state, events, statistics
  Trajectory<T> trajectory;          ///< channels sampled at the output times and events
  double wall_time = 0.0;            ///< [s] wall-clock time of the integration
  bool ok() const { return integration.status != IntegrationStatus::kFailed; }
};

template <typename T>
SimulationResult<T> Simulate(const Model<T>& model);

#define SEPSIM_DECLARE_SIMULATE(T) extern template SimulationResult<T> Simulate(const Model<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_SIMULATE)

}  // namespace sepsim::sim
