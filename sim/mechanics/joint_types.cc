#include <string>

#include "sim/mechanics/mechanism.h"

namespace sepsim::sim {

const char* JointTypeName(JointType type) {
  switch (type) {
    case JointType::kFree: return "free";
    case JointType::kFixed: return "fixed";
    case JointType::kRevolute: return "revolute";
    case JointType::kSpherical: return "spherical";
    case JointType::kPrismatic: return "prismatic";
    case JointType::kPlanar: return "planar";
    case JointType::kDistance: return "distance";
    case JointType::kLinkage: return "linkage";
  }
  return "unknown";
}

bool ParseJointType(const std::string& name, JointType* type) {
  for (JointType t : {JointType::kFree, JointType::kFixed, JointType::kRevolute,
                      JointType::kSpherical, JointType::kPrismatic, JointType::kPlanar,
                      JointType::kDistance, JointType::kLinkage}) {
    if (name == JointTypeName(t)) {
      *type = t;
      return true;
    }
  }
  return false;
}

}  // namespace sepsim::sim
