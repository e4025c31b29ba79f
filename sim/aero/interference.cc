#include "sim/aero/interference_impl.h"

namespace sepsim::sim {
namespace {
const std::pair<const char*, PlacementCoordinate> kCoordinates[] = {
    {"dx_over_l", PlacementCoordinate::kDxOverL},   {"dz_over_l", PlacementCoordinate::kDzOverL},
    {"distance_over_l", PlacementCoordinate::kDistanceOverL},
    {"stagger", PlacementCoordinate::kStagger},     {"gap", PlacementCoordinate::kGap},
    {"dalpha", PlacementCoordinate::kDeltaAlpha},   {"alpha", PlacementCoordinate::kAlpha},
    {"droll", PlacementCoordinate::kDeltaRoll},     {"mach", PlacementCoordinate::kMach}};
const char* const kOutputs[6] = {"dCA", "dCY", "dCN", "dCl", "dCm", "dCn"};
}  // namespace

bool ParsePlacementCoordinate(const std::string& name, PlacementCoordinate* out) {
  for (const auto& [n, c] : kCoordinates)
    if (name == n) {
      *out = c;
      return true;
    }
  return false;
}

std::string PlacementCoordinateNames() {
  std::string s;
  for (const auto& [n, c] : kCoordinates) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

int InterferenceOutputIndex(const std::string& name) {
  for (int i = 0; i < 6; ++i)
    if (name == kOutputs[i]) return i;
  return -1;
}

SEPSIM_INTERFERENCE_INSTANTIATE(double)

}  // namespace sepsim::sim
