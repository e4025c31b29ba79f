// clearance.h for T = double, and the plume outline.
#include <cmath>
#include <stdexcept>

#include "sim/geometry/clearance_impl.h"

namespace sepsim::sim {

Outline PlumeOutline(const PlumeProblem& plume) {
  const std::string label = "plume '" + plume.name + "'";
  const Vector3<double> dir(plume.direction_B[0], plume.direction_B[1], plume.direction_B[2]);
  if (!(dir.norm() > 0.0)) throw std::invalid_argument(label + ": zero flow direction");
  if (!(plume.length > 0.0)) throw std::invalid_argument(label + ": length must be > 0");
  if (!(plume.half_angle >= 0.0 && plume.half_angle < 0.5 * M_PI))
    throw std::invalid_argument(label + ": half-angle must be in [0, 90°)");
  if (!(plume.exit_radius >= 0.0)) throw std::invalid_argument(label + ": exit radius < 0");
  PrimitiveProblem p;
  p.kind = PrimitiveProblem::Kind::kFrustum;
  p.name = plume.name;
  p.end0_B = plume.exit_B;
  const Vector3<double> far = Vector3<double>(plume.exit_B[0], plume.exit_B[1], plume.exit_B[2]) +
                              plume.length * dir.normalized();
  p.end1_B = {far[0], far[1], far[2]};
  p.radius0 = plume.exit_radius;
  p.radius1 = plume.exit_radius + plume.length * std::tan(plume.half_angle);
  Outline outline;
  outline.primitives.push_back(CompilePrimitive(p));
  return outline;
}

SEPSIM_CLEARANCE_INSTANTIATE(double)

}  // namespace sepsim::sim
