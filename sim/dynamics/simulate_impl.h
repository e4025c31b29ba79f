#pragma once

#include <chrono>

#include "sim/dynamics/simulate.h"

namespace sepsim::sim {

template <typename T>
SimulationResult<T> Simulate(const Model<T>& model) {
  MultibodySystem<T> system(model);
  SimulationResult<T> result;
  const auto start = std::chrono::steady_clock::now();
  result.integration = Integrate(system, model.start_time, model.x0, model.stop_time, model.integrator);
  result.wall_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.trajectory = system.TakeTrajectory();
  return result;
}

}  // namespace sepsim::sim
