#include "sim/mechanics/joint_type.h"

#include <stdexcept>

#include "sim/core/name_table.h"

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
    if (t == type) return name.c_str();  // the table's own string: lives as long as the program
  return "unknown";
}

bool ParseJointType(const std::string& name, JointType* type) {
  return ParseName(JointTypeNames(), name, type);
}

JointType JointTypeFromName(const std::string& name) {
  JointType type;
  if (ParseJointType(name, &type)) return type;
  throw std::invalid_argument("unknown joint type '" + name + "' (choose " + NameList(JointTypeNames()) +
                              ")");
}

}  // namespace sepsim::sim
