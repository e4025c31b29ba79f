// Joints between bodies: the constant description (MechanismModel) and the workspace
// (MechanismData) of the maximal-coordinate constraint solver. See NOTES.md.
//
// (Placeholder shape agreed with the dynamics: the mechanics issue fills in the joint
// types, their rows of G(x, t) a = γ, release conditions and the Schur-complement solve.)
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sim/core/eigen_types.h"

namespace sepsim::sim {

template <typename T>
struct JointModel {
  std::string name;
  int parent = -1;  ///< body index
  int child = -1;   ///< body index
};

template <typename T>
struct MechanismModel {
  std::vector<JointModel<T>> joints;
};

template <typename T>
struct MechanismData {
  MechanismData() = default;
  MechanismData(const MechanismModel<T>& model, std::size_t num_bodies) {}
};

}  // namespace sepsim::sim
