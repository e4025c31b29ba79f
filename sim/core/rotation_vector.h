// Rotation vectors: an attitude as the angle of one turn times its axis (the attitude error
// of the three-axis law). Conventions as in sim/core/rotation.h.
#pragma once

#include <cmath>

#include "sim/core/eigen_types.h"
#include "sim/core/rotation.h"
#include "sim/core/scalar.h"

namespace sepsim {

/// Rotation vector θ = φ n [rad] of R_LB (B turned by φ ∈ [0, π] about the unit axis n;
/// its components are the same in L and in B axes, the axis being fixed by the rotation).
/// With the unit quaternion (w, v) of R_LB, w ≥ 0: θ = 2 atan2(|v|, w) v/|v|. For a turn
/// about one axis it is that turn's angle; to first order in the angles it equals the 3-2-1
/// Euler angles, but it has no singularity at ±90° pitch: it is smooth, derivatives
/// included, everywhere but at φ = π, where n and −n describe the same attitude.
/// Below |v|² = 1e-8 the factor 2 atan2(|v|, w)/|v| is its series 2/w (1 − x²/3), x = |v|/w
/// (truncation ≤ x⁴/5 ≈ 2e-17 relative), so a Jet has finite derivatives at θ = 0.
template <typename T>
Vector3<T> RotationVectorFromRotation(const Matrix3<T>& R_LB) {
  using std::atan2;
  using std::sqrt;
  const Vector4<T> q = QuaternionFromRotation(R_LB);  // w ≥ 0
  const Vector3<T> v(q[1], q[2], q[3]);
  const T s2 = v.squaredNorm();
  if (ValueOf(s2) < 1e-8) {
    const T w = q[0];
    return v * T(2.0 / w * (1.0 - s2 / (3.0 * w * w)));
  }
  const T n = sqrt(s2);
  return v * T(2.0 * atan2(n, q[0]) / n);
}

}  // namespace sepsim
