// Attitude kinematics: unit quaternions, direction cosines, 3-2-1 Euler angles.
//
// Convention (Drake monogram): q_WB rotates vectors from frame B to frame W, so
// v_W = R_WB v_B with R_WB = q_WB.toRotationMatrix(). Body angular velocity w_WB_B
// (rad/s, expressed in B). Quaternion kinematics: q̇ = ½ q ⊗ (0, w_B).
// Euler angles are the aerospace 3-2-1 sequence (yaw ψ, pitch θ, roll φ) of B relative
// to a local frame L: R_LB = Rz(ψ) Ry(θ) Rx(φ).
#pragma once

#include <algorithm>
#include <cmath>

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"

namespace sepsim {

/// Time derivative of the quaternion (w, x, y, z) for body rate w_B: q̇ = ½ q ⊗ (0, w_B).
///
/// No norm-restoring term k(1 − |q|²)q. It leaves the unit-norm solution alone, but
/// an explicit Runge–Kutta method's stages leave the unit sphere by O(h²) and the term's
/// pull on them dominated DOPRI5's error estimate: ×1000 for a body turning at 20 deg/s
/// (h = 0.17 s), three times the steps of the cluster benchmark's free flight. The
/// attitude is read as q/|q| (RotationFromQuaternion), and NormalizeDriftedQuaternion
/// bounds the slow drift of |q| the integration error leaves.
template <typename T>
SEPSIM_FLATTEN Vector4<T> QuaternionRate(const Vector4<T>& q_wxyz, const Vector3<T>& w_B) {
  const T& w = q_wxyz[0];
  const T& x = q_wxyz[1];
  const T& y = q_wxyz[2];
  const T& z = q_wxyz[3];
  Vector4<T> qd;
  qd[0] = 0.5 * (-x * w_B[0] - y * w_B[1] - z * w_B[2]);
  qd[1] = 0.5 * (w * w_B[0] + y * w_B[2] - z * w_B[1]);
  qd[2] = 0.5 * (w * w_B[1] + z * w_B[0] - x * w_B[2]);
  qd[3] = 0.5 * (w * w_B[2] + x * w_B[1] - y * w_B[0]);
  return qd;
}

/// |1 − |q|| beyond which NormalizeDriftedQuaternion rescales: far above the drift of a
/// run (≈ 1e-9 per second of tumbling at rtol 1e-8), so it acts rarely (each time it does,
/// an explicit method re-evaluates f and CVODE restarts), and far below anything a reader
/// of q would notice. QuaternionNormTolerance(rtol) keeps it ~1000 steps' drift away at
/// loose tolerances.
constexpr double kQuaternionNormTolerance = 1e-6;
inline double QuaternionNormTolerance(double rtol) {
  return std::max(kQuaternionNormTolerance, 1e3 * rtol);
}

/// Rescales *q_wxyz to unit norm when |1 − |q|| > tolerance (always when tolerance is 0);
/// returns whether it did. The attitude q/|q| is unchanged; for a Jet the derivatives
/// become those of q/|q| (their radial part, which no attitude reads, is removed).
template <typename T>
bool NormalizeDriftedQuaternion(Vector4<T>* q_wxyz, double tolerance = kQuaternionNormTolerance) {
  const T norm = q_wxyz->norm();
  if (tolerance > 0.0 && std::abs(ValueOf(norm) - 1.0) <= tolerance) return false;
  *q_wxyz /= norm;
  return true;
}

/// Rotation matrix R_WB of the quaternion (w, x, y, z); the quaternion need not be unit
/// (it is normalised here, so small drift does not scale vectors).
///
/// For a Jet the value is the double function's (bit for bit) and the derivative
/// parts are the linear map dR = (∂R/∂q̂) dq̂ applied to all N directions at once, with
/// dq̂ = (dq − q̂ (q̂·dq)) / |q| the tangent of the normalisation. With D = 2 dq̂:
///   dR00 = −2(y D_y + z D_z),  dR01 = (y D_x + x D_y) − (z D_w + w D_z),  dR10 = … + …,
/// and likewise for the other pairs (R of q̂ = (w, x, y, z) below). The same derivatives
/// as Jet arithmetic through normalized().toRotationMatrix() (to rounding), in ≈ 60 % of its
/// instructions: Jet products (value, two N-wide scalings, a sum) become N-wide axpys with
/// double coefficients, and the normalisation's sqrt and four Jet divisions become one
/// projection (Rotation tests; ≈ 7 % of a Jet8 cluster run before).
template <typename T>
SEPSIM_FLATTEN Matrix3<T> RotationFromQuaternion(const Vector4<T>& q_wxyz) {
  if constexpr (IsJet<T>::value) {
    using Tangent = decltype(T().v);
    const Vector4<double> q0(q_wxyz[0].a, q_wxyz[1].a, q_wxyz[2].a, q_wxyz[3].a);
    if (!(q0.squaredNorm() > 0.0)) {  // no attitude: Eigen's normalized() keeps q = 0 (R = I)
      const Quaternion<T> q(q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3]);
      return q.normalized().toRotationMatrix();
    }
    const Matrix3<double> R0 = RotationFromQuaternion<double>(q0);
    const double inv_norm = 1.0 / q0.norm();
    const Vector4<double> u = q0 * inv_norm;  // q̂
    const Tangent radial = u[0] * q_wxyz[0].v + u[1] * q_wxyz[1].v + u[2] * q_wxyz[2].v +
                           u[3] * q_wxyz[3].v;  // q̂ · dq
    Tangent D[4];
    for (int i = 0; i < 4; ++i) D[i] = (2.0 * inv_norm) * (q_wxyz[i].v - u[i] * radial);
    const double w = u[0], x = u[1], y = u[2], z = u[3];
    const Tangent s01 = y * D[1] + x * D[2], t01 = z * D[0] + w * D[3];
    const Tangent s02 = z * D[1] + x * D[3], t02 = y * D[0] + w * D[2];
    const Tangent s12 = z * D[2] + y * D[3], t12 = x * D[0] + w * D[1];
    Matrix3<T> R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) R(r, c).a = R0(r, c);
    R(0, 0).v = -2.0 * (y * D[2] + z * D[3]);
    R(1, 1).v = -2.0 * (x * D[1] + z * D[3]);
    R(2, 2).v = -2.0 * (x * D[1] + y * D[2]);
    R(0, 1).v = s01 - t01;
    R(1, 0).v = s01 + t01;
    R(0, 2).v = s02 + t02;
    R(2, 0).v = s02 - t02;
    R(1, 2).v = s12 - t12;
    R(2, 1).v = s12 + t12;
    return R;
  } else {
    const Quaternion<T> q(q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3]);
    return q.normalized().toRotationMatrix();
  }
}

template <typename T>
Vector4<T> QuaternionFromRotation(const Matrix3<T>& R) {
  Quaternion<T> q(R);
  if (ValueOf(q.w()) < 0.0) q.coeffs() = -q.coeffs();
  return Vector4<T>(q.w(), q.x(), q.y(), q.z());
}

template <typename T>
Matrix3<T> RotX(const T& a) {
  using std::cos;
  using std::sin;
  Matrix3<T> R;
  R << T(1), T(0), T(0), T(0), cos(a), -sin(a), T(0), sin(a), cos(a);
  return R;
}
template <typename T>
Matrix3<T> RotY(const T& a) {
  using std::cos;
  using std::sin;
  Matrix3<T> R;
  R << cos(a), T(0), sin(a), T(0), T(1), T(0), -sin(a), T(0), cos(a);
  return R;
}
template <typename T>
Matrix3<T> RotZ(const T& a) {
  using std::cos;
  using std::sin;
  Matrix3<T> R;
  R << cos(a), -sin(a), T(0), sin(a), cos(a), T(0), T(0), T(0), T(1);
  return R;
}

/// R_LB from 3-2-1 Euler angles [rad].
template <typename T>
Matrix3<T> RotationFromEuler321(const T& roll, const T& pitch, const T& yaw) {
  return RotZ(yaw) * RotY(pitch) * RotX(roll);
}

/// 3-2-1 Euler angles (roll, pitch, yaw) [rad] of R_LB. Pitch in [−π/2, π/2].
template <typename T>
Vector3<T> Euler321FromRotation(const Matrix3<T>& R_LB) {
  using std::asin;
  using std::atan2;
  const T s = Clamp(T(-R_LB(2, 0)), -1.0, 1.0);
  return Vector3<T>(atan2(R_LB(2, 1), R_LB(2, 2)), asin(s), atan2(R_LB(1, 0), R_LB(0, 0)));
}

/// Skew-symmetric cross-product matrix [v×].
template <typename T>
Matrix3<T> Skew(const Vector3<T>& v) {
  Matrix3<T> S;
  S << T(0), -v[2], v[1], v[2], T(0), -v[0], -v[1], v[0], T(0);
  return S;
}

}  // namespace sepsim
