#include "sim/core/rotation.h"

#include <gtest/gtest.h>

namespace sepsim {
namespace {

TEST(Rotation, Euler321RoundTrip) {
  const double roll = 0.3, pitch = -0.7, yaw = 2.1;
  const Matrix3<double> R = RotationFromEuler321(roll, pitch, yaw);
  const Vector3<double> e = Euler321FromRotation(R);
  EXPECT_NEAR(e[0], roll, 1e-14);
  EXPECT_NEAR(e[1], pitch, 1e-14);
  EXPECT_NEAR(e[2], yaw, 1e-14);
}

TEST(Rotation, QuaternionRateIsHalfQuaternionProduct) {
  // q̇ = ½ q ⊗ (0, ω): compare against Eigen's quaternion product.
  const Quaternion<double> q = Quaternion<double>(0.9, 0.1, -0.3, 0.2).normalized();
  const Vector3<double> w(0.4, -1.2, 0.7);
  const Quaternion<double> p = q * Quaternion<double>(0.0, w.x(), w.y(), w.z());
  const Vector4<double> qd = QuaternionRate(Vector4<double>(q.w(), q.x(), q.y(), q.z()), w);
  EXPECT_NEAR(qd[0], 0.5 * p.w(), 1e-15);
  EXPECT_NEAR(qd[1], 0.5 * p.x(), 1e-15);
  EXPECT_NEAR(qd[2], 0.5 * p.y(), 1e-15);
  EXPECT_NEAR(qd[3], 0.5 * p.z(), 1e-15);
}

TEST(Scalar, SafeNormHasFiniteDerivativeAtZero) {
  Vector3<Jet8> v(Jet8(0.0, 0), Jet8(0.0, 1), Jet8(0.0, 2));
  const Jet8 n = SafeNorm(v);
  EXPECT_TRUE(IsFiniteScalar(n));
  EXPECT_EQ(n.a, 0.0);
}

}  // namespace
}  // namespace sepsim
