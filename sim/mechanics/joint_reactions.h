// Joint reactions: solve for the constraint multipliers λ and add M⁻¹ Gᵀ λ to the bodies'
// accelerations (Data::bodies[b].a_W, alpha_B). Called by the equations of motion after
// the unconstrained accelerations are known (sim/dynamics/multibody_system.h, step 6).
#pragma once

#include "sim/dynamics/model.h"
#include "sim/integrators/ode_system.h"

namespace sepsim::sim {

template <typename T>
RhsStatus ApplyJointReactions(const Model<T>& model, const T& t, const VectorX<T>& x, Data<T>* data) {
  // No joint types yet: a model with joints cannot be built (BuildModel adds none).
  return RhsStatus{false, "joints are not implemented yet"};
}

}  // namespace sepsim::sim
