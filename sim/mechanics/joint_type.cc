#include "sim/mechanics/joint_type.h"

#include <stdexcept>

namespace sepsim::sim {

const std::vector<std::pair<std::string, JointType>>& JointTypeNames() {
  static const std::vector<std::pair<std::string, JointType>> names = {
      {"fixed", JointType::kFixed},        {"revolute", JointType::kRevolute},
      {"spherical", JointType::kSpherical}, {"prismatic", JointType::kPrismatic},
      {"planar", JointType::kPlanar},      {"distance", JointType::kDistance},
      {"linkage", JointType::kLinkage},    {"free", JointType::kFree},
  };
  return names;
}

const char* JointTypeName(JointType type) {
  for (const auto& [name, t] : JointTypeNames())
    if (t == type) return name.c_str();
  return "unknown";
}

bool ParseJointType(const std::string& name, JointType* type) {
  for (const auto& [n, t] : JointTypeNames())
    if (name == n) {
      *type = t;
      return true;
    }
  return false;
}

JointType JointTypeFromName(const std::string& name) {
  JointType type;
  if (ParseJointType(name, &type)) return type;
  std::string list;
  for (const auto& [n, t] : JointTypeNames()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown joint type '" + name + "' (choose " + list + ")");
}

}  // namespace sepsim::sim
