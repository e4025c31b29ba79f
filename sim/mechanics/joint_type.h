// The joint types of a mechanism and their one name table (the scenario's `type:` words).
// Rows are the constraint rows of G each type adds (sim/mechanics/mechanism.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace sepsim::sim {

enum class JointType { kFree, kFixed, kRevolute, kSpherical, kPrismatic, kPlanar, kDistance, kLinkage };

/// Number of rows of G a joint of this type adds.
inline int RowCount(JointType type) {
  switch (type) {
    case JointType::kFree: return 0;
    case JointType::kFixed: return 6;
    case JointType::kRevolute: return 5;
    case JointType::kSpherical: return 3;
    case JointType::kPrismatic: return 5;
    case JointType::kPlanar: return 3;
    case JointType::kDistance: return 1;
    case JointType::kLinkage: return 5;
  }
  return 0;
}

/// True for the types with a link between the pivots (distance, linkage).
inline bool IsLinkType(JointType type) {
  return type == JointType::kDistance || type == JointType::kLinkage;
}

/// "free", "fixed", "revolute", …
const char* JointTypeName(JointType type);
/// The name table: every type with its name, in the order messages list them (free last).
const std::vector<std::pair<std::string, JointType>>& JointTypeNames();
/// The type named `name`; false for an unknown name.
bool ParseJointType(const std::string& name, JointType* type);
/// The type named `name`. @throws std::invalid_argument listing the names.
JointType JointTypeFromName(const std::string& name);

}  // namespace sepsim::sim
