#pragma once

#include <chrono>
#include <string>

#include "sim/dynamics/simulate.h"

namespace sepsim::sim {

template <typename T>
SimulationResult<T> Simulate(const Model<T>& model) {
  MultibodySystem<T> system(model);
  SimulationResult<T> result;
  const auto start = std::chrono::steady_clock::now();
  result.integration = Integrate(system, model.start_time, model.x0, model.stop_time, model.integrator);
  if (result.integration.status == IntegrationStatus::kFailed) {
    // The run's last accepted state: a linkage at its dead point, mass properties that are
    // not physical (multibody_system_impl.h).
    const std::string diagnosis =
        FailureDiagnosis(model, system.data(), result.integration.x_final);
    if (!diagnosis.empty() && result.integration.message.find(diagnosis) == std::string::npos)
      result.integration.message += "; " + diagnosis;
  }
  result.wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.trajectory = system.TakeTrajectory();
  return result;
}

}  // namespace sepsim::sim
