#include "sim/geometry/pilot_acceleration.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/core/rotation.h"

namespace sepsim::sim {
namespace {

using Vec3 = Vector3<double>;
using Mat3 = Matrix3<double>;

// Closed forms below are a few flops each: agreement to 1e-15 g (round-off of O(1) g).
constexpr double kTol = 1e-15;

TEST(PilotAccelerationTest, AtRestFeelsOneGUp) {
  const Vec3 g_W(0, 0, kStandardGravity);  // flat frame, z down
  const Vec3 f = PilotSpecificForce<double>(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), g_W,
                                            Mat3::Identity(), Vec3(5, 0, -1));
  EXPECT_NEAR((f - Vec3(0, 0, -1)).norm(), 0.0, kTol);
  // Rolled 90° right wing down: body y points down, so the 1 g is felt along −y_B.
  const Vec3 fr = PilotSpecificForce<double>(Vec3::Zero(), Vec3::Zero(), Vec3::Zero(), g_W,
                                             RotX(M_PI / 2), Vec3(5, 0, -1));
  EXPECT_NEAR((fr - Vec3(0, -1, 0)).norm(), 0.0, 1e-15);
}

// A body spinning at yaw rate ω with a station L ahead of the CG, in free fall (a = g):
// the only specific force is centripetal, −ω² L toward the CG; with an angular
// acceleration α the tangential term α L appears along +y.
TEST(PilotAccelerationTest, RotatingBodyCentripetalAndTangential) {
  const double w = 0.7, alpha = 0.3, L = 12.0;
  const Vec3 g_W(0.1, -0.2, 9.8);
  const Mat3 R = RotationFromEuler321(0.2, -0.1, 0.4);
  const Vec3 f = PilotSpecificForce<double>(g_W, Vec3(0, 0, alpha), Vec3(0, 0, w), g_W, R,
                                            Vec3(L, 0, 0));
  const Vec3 expected = Vec3(-w * w * L, alpha * L, 0.0) / kStandardGravity;
  EXPECT_NEAR((f - expected).norm(), 0.0, kTol);
}

TEST(PilotAccelerationTest, JetDerivativeOfCentripetalTerm) {
  const double w = 0.7, L = 12.0;
  Vector3<Jet8> rate(Jet8(0.0), Jet8(0.0), Jet8(w, 0));
  const Vector3<Jet8> zero = Vector3<Jet8>::Zero();
  const Vector3<Jet8> f = PilotSpecificForce<Jet8>(zero, zero, rate, zero,
                                                   Matrix3<Jet8>::Identity(), Vec3(L, 0, 0));
  EXPECT_NEAR(f[0].v[0], -2.0 * w * L / kStandardGravity, kTol);  // d(−ω²L/g0)/dω
  EXPECT_TRUE(IsFiniteScalar(f[1]) && IsFiniteScalar(f[2]));
}

}  // namespace
}  // namespace sepsim::sim
