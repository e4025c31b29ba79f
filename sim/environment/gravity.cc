#include "sim/environment/gravity.h"
#include "sim/core/default_scalars.h"

#include <cmath>

namespace sepsim::sim {
namespace {

// Legendre polynomials P2..P4 of u and their derivatives dPn/du.
template <typename T>
struct Legendre {
  T p2, p3, p4;
  T dp2, dp3, dp4;
};

template <typename T>
Legendre<T> LegendreP2ToP4(const T& u) {
  const T u2 = u * u;
  Legendre<T> l;
  l.p2 = 0.5 * (3.0 * u2 - 1.0);
  l.p3 = 0.5 * u * (5.0 * u2 - 3.0);
  l.p4 = 0.125 * ((35.0 * u2 - 30.0) * u2 + 3.0);
  l.dp2 = 3.0 * u;
  l.dp3 = 0.5 * (15.0 * u2 - 3.0);
  l.dp4 = 0.5 * u * (35.0 * u2 - 15.0);
  return l;
}

}  // namespace

ZonalGravityParams NescJ2Gravity() { return ZonalGravityParams{}; }

ZonalGravityParams Egm96ZonalGravity() {
  ZonalGravityParams params;
  params.j2 = 1.0826266836e-3;
  params.j3 = -2.5326564853e-6;
  params.j4 = -1.6196215914e-6;
  return params;
}

template <typename T>
Vector3<T> ConstantGravity(double g0, const Vector3<double>& down_unit) {
  return (g0 * down_unit).cast<T>();
}

template <typename T>
Vector3<T> InverseSquareGravity(const Vector3<T>& p_EP, double mu) {
  using std::sqrt;
  const T r2 = p_EP.squaredNorm();
  if (ValueOf(r2) <= 0.0) return Vector3<T>::Zero();
  const T r = sqrt(r2);
  const T k = -mu / (r2 * r);
  return k * p_EP;
}

template <typename T>
Vector3<T> ZonalGravity(const Vector3<T>& p_EP, const ZonalGravityParams& params) {
  using std::sqrt;
  const T r2 = p_EP.squaredNorm();
  if (ValueOf(r2) <= 0.0) return Vector3<T>::Zero();
  const T r = sqrt(r2);
  const T u = p_EP[2] / r;
  const T s = params.radius / r;  // a / r
  const T s2 = s * s;
  const Legendre<T> l = LegendreP2ToP4(u);
  const T j2s = params.j2 * s2;
  const T j3s = params.j3 * s2 * s;
  const T j4s = params.j4 * s2 * s2;
  // g = μ/r² [c_r r̂ + c_z ẑ] (gradient of U, file comment of gravity.h).
  const T c_r = -1.0 + j2s * (3.0 * l.p2 + u * l.dp2) + j3s * (4.0 * l.p3 + u * l.dp3) +
                j4s * (5.0 * l.p4 + u * l.dp4);
  const T c_z = -(j2s * l.dp2 + j3s * l.dp3 + j4s * l.dp4);
  const T k = params.mu / r2;
  Vector3<T> g = (k * c_r / r) * p_EP;
  g[2] += k * c_z;
  return g;
}

template <typename T>
T ZonalPotential(const Vector3<T>& p_EP, const ZonalGravityParams& params) {
  using std::sqrt;
  const T r2 = p_EP.squaredNorm();
  if (ValueOf(r2) <= 0.0) return T(0.0);
  const T r = sqrt(r2);
  const T u = p_EP[2] / r;
  const T s = params.radius / r;
  const Legendre<T> l = LegendreP2ToP4(u);
  const T sum = s * s * (params.j2 * l.p2 + s * (params.j3 * l.p3 + s * params.j4 * l.p4));
  return params.mu / r * (1.0 - sum);
}

template <typename T>
T CentrifugalReliefGravity(const T& altitude, const T& speed, const T& flight_path_angle,
                           const CentrifugalReliefGravityParams& params) {
  using std::cos;
  const T r = params.radius + altitude;
  const T ratio = params.radius / r;
  const T v_horizontal = speed * cos(flight_path_angle);
  return params.g0 * ratio * ratio - v_horizontal * v_horizontal / r;
}

#define SEPSIM_GRAVITY_INSTANTIATE(T)                                                \
  template Vector3<T> ConstantGravity<T>(double, const Vector3<double>&);            \
  template Vector3<T> InverseSquareGravity<T>(const Vector3<T>&, double);            \
  template Vector3<T> ZonalGravity<T>(const Vector3<T>&, const ZonalGravityParams&); \
  template T ZonalPotential<T>(const Vector3<T>&, const ZonalGravityParams&);        \
  template T CentrifugalReliefGravity<T>(const T&, const T&, const T&,               \
                                         const CentrifugalReliefGravityParams&);

SEPSIM_FOR_EACH_SCALAR(SEPSIM_GRAVITY_INSTANTIATE)
#undef SEPSIM_GRAVITY_INSTANTIATE

}  // namespace sepsim::sim
