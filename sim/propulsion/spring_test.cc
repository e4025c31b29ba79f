// Springs between two bodies: force law, stored energy, and "a spring's work equals its
// energy" both as ∫F dδ and dynamically (kinetic energy of two free bodies it pushes apart).
#include "sim/propulsion/spring.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/rk4_util.h"
#include "sim/core/rotation.h"

namespace sepsim::sim {
namespace {

using testing::Rk4Step;
using testing::Seeded;

SpringModel<double> LinearSpring(double preload) {
  SpringModel<double> s;
  s.kind = SpringModel<double>::Kind::kLinear;
  s.free_length = 1.0;
  s.stroke = 0.3;
  s.stiffness = 2.0e5;  // [N/m]
  s.preload = preload;
  return s;
}

SpringModel<double> TableSpring() {
  // A stiffening ejector: F(δ) [N] over a 0.3 m stroke, zero at full extension.
  SpringModel<double> s;
  s.kind = SpringModel<double>::Kind::kTable;
  s.free_length = 1.0;
  s.stroke = 0.3;
  s.force.x = {0.0, 0.1, 0.2, 0.3};
  s.force.y = {0.0, 1.0e4, 3.0e4, 7.0e4};
  return s;
}

// ∫_0^δ F dδ by composite Simpson on n panels.
double SimpsonWork(const SpringModel<double>& s, double delta, int n) {
  const double h = delta / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    // Evaluate just inside (0, δ]: at δ = 0 exactly the preloaded force drops to zero.
    sum += w * SpringForce(s, std::max(i * h, 1e-300));
  }
  return sum * h / 3.0;
}

TEST(Spring, ForceLawAndEnergy) {
  const SpringModel<double> s = LinearSpring(1000.0);
  EXPECT_EQ(ValidateSpring(s), "");
  EXPECT_EQ(SpringForce(s, -0.1), 0.0);
  EXPECT_DOUBLE_EQ(SpringForce(s, 0.1), 1000.0 + 2.0e4);
  EXPECT_DOUBLE_EQ(SpringForce(s, 0.5), 1000.0 + 6.0e4);  // bottomed: held at the stroke
  EXPECT_DOUBLE_EQ(SpringEnergy(s, 0.2), 1000.0 * 0.2 + 0.5 * 2.0e5 * 0.04);
  const SpringModel<double> t = TableSpring();
  EXPECT_EQ(ValidateSpring(t), "");
  EXPECT_DOUBLE_EQ(SpringForce(t, 0.15), 2.0e4);
  // Table integral: 500 + 2000 + 5000 = 7500 J over the stroke.
  EXPECT_NEAR(SpringEnergy(t, 0.3), 7500.0, 1e-9);
}

// Work = energy: Simpson's rule is exact for the linear law (the preload jump at 0 is
// excluded by evaluating just inside) and for the table when panels end on breakpoints
// (n = 600 → 2h = 1e-3 divides 0.1); tolerances are round-off (n ε F δ ≈ 1e-9 J).
TEST(Spring, WorkEqualsEnergy) {
  for (double preload : {0.0, 1000.0}) {
    const SpringModel<double> s = LinearSpring(preload);
    for (double d : {0.05, 0.3})
      EXPECT_NEAR(SimpsonWork(s, d, 600), SpringEnergy(s, d), 1e-8) << preload << " " << d;
    EXPECT_NEAR(SpringEnergy(s, 0.3), preload * 0.3 + 0.5 * 2.0e5 * 0.09, 1e-9);
  }
  const SpringModel<double> t = TableSpring();
  EXPECT_NEAR(SimpsonWork(t, 0.3, 600), SpringEnergy(t, 0.3), 1e-8);
}

// Two free bodies (no gravity) with the spring compressed by the full stroke between
// them along x. After the spring has extended, momentum is zero and the kinetic energy
// equals the stored energy. RK4 h = 1e-5 s; the force has a kink at δ = 0 (linear law
// and table: F(0) = 0, so the rate of the state is continuous) and is smooth elsewhere:
// the error is O(h²) from the one step that crosses the kink, < 1e-6 relative.
TEST(Spring, TwoBodiesPushedApartGainTheStoredEnergy) {
  for (const SpringModel<double>& spring : {LinearSpring(0.0), TableSpring()}) {
    SpringModel<double> s = spring;
    s.p_AoSa_A = Eigen::Vector3d(-2.0, 0.0, 0.0);  // aft face of A
    s.p_BoSb_B = Eigen::Vector3d(3.0, 0.0, 0.0);   // forward face of B
    const double ma = 500.0, mb = 200.0;
    // x = (xA, xB, vA, vB); A ahead of B on the x axis, gap between faces 0.7 m.
    using V = Eigen::Vector4d;
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    auto f = [&](double, const V& x) {
      const SpringLoads<double> l = EvaluateSpring(s, Eigen::Vector3d(x[0], 0, 0), I,
                                                   Eigen::Vector3d(x[1], 0, 0), I);
      V d;
      d << x[2], x[3], -l.F_B_W.x() / ma, l.F_B_W.x() / mb;
      return d;
    };
    // A's aft face at −2 m, B's forward face 0.7 m = L0 − stroke behind it.
    V x(0.0, -2.0 - 0.7 - 3.0, 0.0, 0.0);
    const double e0 = SpringEnergy(s, 0.3);
    ASSERT_NEAR(EvaluateSpring(s, Eigen::Vector3d(x[0], 0, 0), I, Eigen::Vector3d(x[1], 0, 0), I)
                    .compression,
                0.3, 1e-12);
    const double h = 1e-5;
    for (int i = 0; i < 100000; ++i) x = Rk4Step(f, i * h, x, h);  // 1 s: long extended
    const double ke = 0.5 * ma * x[2] * x[2] + 0.5 * mb * x[3] * x[3];
    EXPECT_NEAR(ke / e0, 1.0, 1e-6);
    EXPECT_NEAR(ma * x[2] + mb * x[3], 0.0, 1e-9);
    std::printf("  stored %.3f J, kinetic after release %.6f J\n", e0, ke);
  }
}

// 3-D loads: equal and opposite forces on the two attachment points, along the line
// between them, so the pair's total moment about the origin vanishes.
TEST(Spring, LoadsAreAnActionReactionPairAlongTheLine) {
  SpringModel<double> s = LinearSpring(500.0);
  s.p_AoSa_A = Eigen::Vector3d(-1.0, 0.5, 0.2);
  s.p_BoSb_B = Eigen::Vector3d(2.0, -0.3, 0.4);
  const Eigen::Matrix3d R_WA = RotationFromEuler321(0.1, -0.2, 0.3);
  const Eigen::Matrix3d R_WB = RotationFromEuler321(-0.05, 0.15, 0.2);
  const Eigen::Vector3d p_WAo(0.0, 0.0, 0.0);
  const Eigen::Vector3d p_WSa = p_WAo + R_WA * s.p_AoSa_A;
  // Put B so that the attachment points are 0.8 m apart along (1, 2, −1)/√6.
  const Eigen::Vector3d u = Eigen::Vector3d(-1.0, 2.0, -1.0).normalized();
  const Eigen::Vector3d p_WBo = p_WSa + 0.8 * u - R_WB * s.p_BoSb_B;
  const SpringLoads<double> l = EvaluateSpring(s, p_WAo, R_WA, p_WBo, R_WB);
  EXPECT_NEAR(l.compression, 0.2, 1e-12);
  EXPECT_NEAR(l.force, 500.0 + 2.0e5 * 0.2, 1e-8);
  EXPECT_NEAR((l.F_B_W - l.force * u).norm(), 0.0, 1e-8);
  const Eigen::Vector3d total = p_WAo.cross(-l.F_B_W) + R_WA * l.M_A_A + p_WBo.cross(l.F_B_W) +
                                R_WB * l.M_B_B;
  EXPECT_NEAR(total.norm(), 0.0, 1e-6);
}

TEST(Spring, JetDerivativesAndCoincidentPoints) {
  // Derivative of the force on B with respect to B's x position and the stiffness,
  // vs central differences; the linear law makes the central difference exact up to
  // round-off of the norm.
  auto force_x = [](double xb, double k) {
    SpringModel<double> s = LinearSpring(100.0);
    s.stiffness = k;
    s.p_BoSb_B = Eigen::Vector3d(0.0, 0.1, 0.0);
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    return EvaluateSpring(s, Eigen::Vector3d(Eigen::Vector3d::Zero()), I, Eigen::Vector3d(xb, 0.0, 0.2), I)
        .F_B_W.x();
  };
  SpringModel<Jet8> s;
  s.free_length = Jet8(1.0);
  s.stroke = Jet8(0.3);
  s.stiffness = Seeded(2.0e5, 1);
  s.preload = Jet8(100.0);
  s.p_BoSb_B = Vector3<Jet8>(Jet8(0.0), Jet8(0.1), Jet8(0.0));
  const Matrix3<Jet8> I = Matrix3<Jet8>::Identity();
  const double xb = 0.75;
  const SpringLoads<Jet8> l = EvaluateSpring(
      s, Vector3<Jet8>::Zero().eval(), I, Vector3<Jet8>(Seeded(xb, 0), Jet8(0.0), Jet8(0.2)), I);
  EXPECT_NEAR(l.F_B_W.x().a, force_x(xb, 2.0e5), 1e-9);
  const double d_dx = (force_x(xb + 1e-6, 2.0e5) - force_x(xb - 1e-6, 2.0e5)) / 2e-6;
  const double d_dk = (force_x(xb, 2.0e5 + 1.0) - force_x(xb, 2.0e5 - 1.0)) / 2.0;
  EXPECT_NEAR(l.F_B_W.x().v[0], d_dx, 1e-4 * std::abs(d_dx));
  EXPECT_NEAR(l.F_B_W.x().v[1], d_dk, 1e-7 * std::abs(d_dk));
  // Coincident attachment points: zero loads, finite derivatives.
  SpringModel<Jet8> c = s;
  c.p_BoSb_B = Vector3<Jet8>::Zero();
  const SpringLoads<Jet8> z = EvaluateSpring(
      c, Vector3<Jet8>::Zero().eval(), I, Vector3<Jet8>(Seeded(0.0, 0), Jet8(0.0), Jet8(0.0)), I);
  EXPECT_EQ(z.force.a, 0.0);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(IsFiniteScalar(z.F_B_W[i]));
}

}  // namespace
}  // namespace sepsim::sim
