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
/// [perf] No norm-restoring term k(1 − |q|²)q. It leaves the unit-norm solution alone, but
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
template <typename T>
SEPSIM_FLATTEN Matrix3<T> RotationFromQuaternion(const Vector4<T>& q_wxyz) {
  const Quaternion<T> q(q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3]);
  return q.normalized().toRotationMatrix();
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
