#include "sim/geometry/plume.h"

#include <cmath>
#include <limits>
#include <string>

#include "sim/core/default_scalars.h"
#include "sim/core/rotation.h"

namespace sepsim::sim {

template <typename T>
T PrandtlMeyerAngle(const T& mach, double gamma) {
  using std::atan;
  using std::sqrt;
  if (!(ValueOf(mach) > 1.0)) return T(0.0);
  const double a = std::sqrt((gamma + 1.0) / (gamma - 1.0));
  const T m2 = mach * mach - 1.0;
  return a * atan(sqrt(m2) / a) - atan(sqrt(m2));
}

template <typename T>
T ExpandedJetMach(double exit_mach, double gamma, const T& pressure_ratio) {
  using std::pow;
  using std::sqrt;
  const double k = 0.5 * (gamma - 1.0);
  const T total = (1.0 + k * exit_mach * exit_mach) * pow(pressure_ratio, (gamma - 1.0) / gamma);
  return sqrt((total - 1.0) / k);
}

template <typename T>
T PlumeHalfAngle(const PlumeProblem& plume, const T& ambient_pressure) {
  const PlumeBoundaryProblem& b = plume.boundary;
  if (b.model == PlumeBoundaryProblem::Model::kFixedCone) return T(plume.half_angle);
  const double g = b.gamma;
  T nu_jet;
  if (!(ValueOf(ambient_pressure) > 0.0)) {
    nu_jet = T((std::sqrt((g + 1.0) / (g - 1.0)) - 1.0) * 0.5 * M_PI);  // ν_max
  } else {
    const T ratio = b.exit_pressure / ambient_pressure;
    const T ratio_term = ExpandedJetMach(b.exit_mach, g, ratio);
    nu_jet = PrandtlMeyerAngle(ratio_term, g);
  }
  const T theta = nu_jet - PrandtlMeyerAngle(T(b.exit_mach), g) + b.nozzle_half_angle;
  if (!(ValueOf(theta) > 0.0)) return T(0.0);
  if (ValueOf(theta) > b.max_half_angle) return T(b.max_half_angle);
  return theta;
}

template <typename T>
PlumeShape<T> PlumeShapeAt(const PlumeProblem& plume, const T& ambient_pressure,
                           const Vector3<T>& gimbal_point_B, const T& gimbal_pitch,
                           const T& gimbal_yaw) {
  PlumeShape<T> s;
  const Vector3<T> exit0(T(plume.exit_B[0]), T(plume.exit_B[1]), T(plume.exit_B[2]));
  const Vector3<double> d(plume.direction_B[0], plume.direction_B[1], plume.direction_B[2]);
  const Vector3<T> dir0 = d.normalized().template cast<T>();
  if (plume.engine >= 0) {
    const Matrix3<T> G = RotZ(gimbal_yaw) * RotY(gimbal_pitch);
    s.exit_B = gimbal_point_B + G * (exit0 - gimbal_point_B);
    s.direction_B = G * dir0;
  } else {
    s.exit_B = exit0;
    s.direction_B = dir0;
  }
  s.half_angle = PlumeHalfAngle(plume, ambient_pressure);
  s.exit_radius = plume.exit_radius;
  s.length = plume.length;
  return s;
}

template <typename T>
Outline PlumeShapeOutline(const PlumeShape<T>& shape, const std::string& name) {
  PlumeProblem p;
  p.name = name;
  for (int i = 0; i < 3; ++i) {
    p.exit_B[i] = ValueOf(shape.exit_B[i]);
    p.direction_B[i] = ValueOf(shape.direction_B[i]);
  }
  p.exit_radius = shape.exit_radius;
  p.half_angle = ValueOf(shape.half_angle);
  p.length = shape.length;
  return PlumeOutline(p);
}

template <typename T>
Clearance<T> PlumeClearance(const Outline& other, const BodyPose<T>& pose_other,
                            const PlumeShape<T>& plume, const BodyPose<T>& pose_firing,
                            const ClearanceOptions& options) {
  const Outline cone = PlumeShapeOutline(plume, "plume");
  Clearance<T> c = OutlineClearance(other, pose_other, cone, pose_firing, options);
  if constexpr (!std::is_same_v<T, double>) {
    if (!std::isfinite(ValueOf(c.distance))) return c;
    // The witness on the plume, in the firing body's axes, as exit + s d + w.
    const Matrix3<double> R = ValuesOf(pose_firing.R_WB);
    const Vector3<double> b_B = R.transpose() * (c.point_b_W - ValuesOf(pose_firing.p_WB));
    const Vector3<double> e = ValuesOf(plume.exit_B);
    const Vector3<double> d = ValuesOf(plume.direction_B);
    const double s = (b_B - e).dot(d);
    const Vector3<double> w = b_B - e - s * d;
    const double r = plume.exit_radius + s * std::tan(ValueOf(plume.half_angle));
    using std::tan;
    const T r_T = plume.exit_radius + s * tan(plume.half_angle);
    const T scale = r > 0.0 ? T(r_T / r) : T(1.0);
    const Vector3<T> w_T = w.template cast<T>() - plume.direction_B * plume.direction_B.dot(w.template cast<T>());
    const Vector3<T> moved = plume.exit_B + s * plume.direction_B + scale * w_T;
    const Vector3<T> delta_W = R.template cast<T>() * (moved - b_B.template cast<T>());
    c.distance += c.normal_W.template cast<T>().dot(delta_W);
  }
  return c;
}

std::string ValidatePlumeBoundary(const PlumeBoundaryProblem& b) {
  if (b.model == PlumeBoundaryProblem::Model::kFixedCone) return "";
  if (!(b.exit_mach > 1.0)) return "exit Mach number must be > 1";
  if (!(b.exit_pressure > 0.0)) return "exit pressure must be > 0";
  if (!(b.gamma > 1.0)) return "gamma must be > 1";
  if (!(b.nozzle_half_angle >= 0.0 && b.nozzle_half_angle < 0.5 * M_PI))
    return "nozzle half-angle must be in [0, 90°)";
  if (!(b.max_half_angle > 0.0 && b.max_half_angle < 0.5 * M_PI))
    return "maximum half-angle must be in (0, 90°)";
  return "";
}

#define SEPSIM_INSTANTIATE_PLUME(T)                                                          \
  template T PrandtlMeyerAngle(const T&, double);                                            \
  template T ExpandedJetMach(double, double, const T&);                                      \
  template T PlumeHalfAngle(const PlumeProblem&, const T&);                                  \
  template PlumeShape<T> PlumeShapeAt(const PlumeProblem&, const T&, const Vector3<T>&,      \
                                      const T&, const T&);                                   \
  template Outline PlumeShapeOutline(const PlumeShape<T>&, const std::string&);              \
  template Clearance<T> PlumeClearance(const Outline&, const BodyPose<T>&,                   \
                                       const PlumeShape<T>&, const BodyPose<T>&,             \
                                       const ClearanceOptions&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_INSTANTIATE_PLUME)
#undef SEPSIM_INSTANTIATE_PLUME

}  // namespace sepsim::sim
