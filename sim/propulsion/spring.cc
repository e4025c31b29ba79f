#include "sim/propulsion/spring.h"
#include "sim/core/default_scalars.h"

namespace sepsim::sim {
namespace {

template <typename T>
T HeldCompression(const SpringModel<T>& spring, const T& compression) {
  return ValueOf(compression) > ValueOf(spring.stroke) ? spring.stroke : compression;
}

}  // namespace

template <typename T>
T SpringForce(const SpringModel<T>& spring, const T& compression) {
  if (ValueOf(compression) <= 0.0) return T(0.0);
  const T d = HeldCompression(spring, compression);
  if (spring.kind == SpringModel<T>::Kind::kLinear) return spring.preload + spring.stiffness * d;
  return spring.force.Evaluate(d);
}

template <typename T>
T SpringEnergy(const SpringModel<T>& spring, const T& compression) {
  if (ValueOf(compression) <= 0.0) return T(0.0);
  const T d = HeldCompression(spring, compression);
  if (spring.kind == SpringModel<T>::Kind::kLinear)
    return spring.preload * d + 0.5 * spring.stiffness * d * d;
  return spring.force.Integral(d) - spring.force.Integral(T(0.0));
}

template <typename T>
SpringLoads<T> EvaluateSpring(const SpringModel<T>& spring, const Vector3<T>& p_WAo,
                              const Matrix3<T>& R_WA, const Vector3<T>& p_WBo,
                              const Matrix3<T>& R_WB) {
  SpringLoads<T> out;
  const Vector3<T> p_WSa = p_WAo + R_WA * spring.p_AoSa_A;
  const Vector3<T> p_WSb = p_WBo + R_WB * spring.p_BoSb_B;
  const Vector3<T> d_W = p_WSb - p_WSa;
  const T length = SafeNorm(d_W);
  if (ValueOf(length) <= 0.0) return out;
  out.compression = spring.free_length - length;
  out.force = SpringForce(spring, out.compression);
  if (ValueOf(out.force) == 0.0 && ValueOf(out.compression) <= 0.0) return out;
  const Vector3<T> u_W = d_W / length;
  out.F_B_W = out.force * u_W;
  out.M_A_A = spring.p_AoSa_A.cross(Vector3<T>(R_WA.transpose() * (-out.F_B_W)));
  out.M_B_B = spring.p_BoSb_B.cross(Vector3<T>(R_WB.transpose() * out.F_B_W));
  return out;
}

template <typename T>
std::string ValidateSpring(const SpringModel<T>& spring) {
  if (!(ValueOf(spring.free_length) > 0.0)) return "spring free length must be > 0";
  if (ValueOf(spring.stroke) < 0.0) return "spring stroke must be >= 0";
  if (spring.kind == SpringModel<T>::Kind::kLinear) {
    if (ValueOf(spring.stiffness) < 0.0) return "spring stiffness must be >= 0";
    if (ValueOf(spring.preload) < 0.0) return "spring preload must be >= 0";
    return "";
  }
  const std::string e = ValidatePiecewiseLinear(spring.force);
  return e.empty() ? "" : "spring force table: " + e;
}

#define SEPSIM_INSTANTIATE_SPRING(T)                                                     \
  template T SpringForce(const SpringModel<T>&, const T&);                               \
  template T SpringEnergy(const SpringModel<T>&, const T&);                              \
  template SpringLoads<T> EvaluateSpring(const SpringModel<T>&, const Vector3<T>&,       \
                                         const Matrix3<T>&, const Vector3<T>&,           \
                                         const Matrix3<T>&);                             \
  template std::string ValidateSpring(const SpringModel<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_INSTANTIATE_SPRING)
#undef SEPSIM_INSTANTIATE_SPRING

}  // namespace sepsim::sim
