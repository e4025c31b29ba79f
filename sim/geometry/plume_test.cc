#include "sim/geometry/plume.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/core/rotation.h"
#include "testing/geometry_util.h"

namespace sepsim::sim {
namespace {

using testing::A3;
using Vec3 = Vector3<double>;
constexpr double kDeg = M_PI / 180.0;

PlumeProblem Underexpanded() {
  PlumeProblem p;
  p.name = "main";
  p.exit_B = A3(-10, 0, 0);
  p.direction_B = A3(-1, 0, 0);
  p.exit_radius = 1.0;
  p.length = 60.0;
  p.boundary.model = PlumeBoundaryProblem::Model::kPrandtlMeyer;
  p.boundary.exit_mach = 4.0;
  p.boundary.exit_pressure = 10000.0;  // Pa
  p.boundary.gamma = 1.4;
  return p;
}

// ν(M) against the Prandtl–Meyer table of NACA Report 1135 (γ = 1.4): 26.380°, 49.757°,
// 65.785° at M = 2, 3, 4 (the table's 3 decimals: tolerance 5e-4°).
TEST(PlumeTest, PrandtlMeyerFunctionAgainstNacaTable) {
  EXPECT_NEAR(PrandtlMeyerAngle(2.0, 1.4) / kDeg, 26.380, 5e-4);
  EXPECT_NEAR(PrandtlMeyerAngle(3.0, 1.4) / kDeg, 49.757, 5e-4);
  EXPECT_NEAR(PrandtlMeyerAngle(4.0, 1.4) / kDeg, 65.785, 5e-4);
  EXPECT_EQ(PrandtlMeyerAngle(1.0, 1.4), 0.0);
}

// The boundary angle against the hand formula (1)–(3) of plume.h, M_e = 4, γ = 1.4,
// p_e = 10 kPa, worked by hand at four ambient pressures:
//   p_e/p_a = 2:   1 + 0.2 M_j² = 4.2 · 2^(2/7) = 5.11984 → M_j = 4.53864, θ = 6.4716°
//   p_e/p_a = 10:  4.2 · 10^(2/7) = 8.10904 → M_j = 5.96193, θ = 18.9070°
//   p_e/p_a = 100: → M_j = 8.56034, θ = 32.0082°
//   p_e/p_a = 1:   M_j = M_e, θ = θ_n (the jet leaves parallel to the lip)
// Tolerance 1e-3° (the hand values' last digit).
TEST(PlumeTest, BoundaryAngleAgainstHandFormula) {
  PlumeProblem p = Underexpanded();
  EXPECT_NEAR(ExpandedJetMach(4.0, 1.4, 2.0), 4.53864, 1e-5);
  EXPECT_NEAR(PlumeHalfAngle(p, 5000.0) / kDeg, 6.4716, 1e-3);
  EXPECT_NEAR(PlumeHalfAngle(p, 1000.0) / kDeg, 18.9070, 1e-3);
  EXPECT_NEAR(PlumeHalfAngle(p, 100.0) / kDeg, 32.0082, 1e-3);
  EXPECT_NEAR(PlumeHalfAngle(p, 10000.0), 0.0, 1e-14);
  p.boundary.nozzle_half_angle = 15 * kDeg;  // a conical nozzle adds its wall angle
  EXPECT_NEAR(PlumeHalfAngle(p, 10000.0) / kDeg, 15.0, 1e-12);
  EXPECT_NEAR(PlumeHalfAngle(p, 1000.0) / kDeg, 33.9070, 1e-3);
  // Vacuum: ν_max − ν(4) = (√6 − 1) 90° − 65.7848° = 64.6693°; capped at 80° only above.
  p.boundary.nozzle_half_angle = 0.0;
  EXPECT_NEAR(PlumeHalfAngle(p, 0.0) / kDeg, 64.6693, 1e-3);
  p.boundary.max_half_angle = 40 * kDeg;
  EXPECT_NEAR(PlumeHalfAngle(p, 0.0) / kDeg, 40.0, 1e-12);
  EXPECT_NEAR(PlumeHalfAngle(p, 1000.0) / kDeg, 18.9070, 1e-3);
  // Overexpanded (p_a > p_e): the formula turns inward; the plume stays the exit cylinder.
  EXPECT_EQ(PlumeHalfAngle(p, 20000.0), 0.0);
  // The boundary widens monotonically as the vehicle climbs.
  p.boundary.max_half_angle = 80 * kDeg;
  double last = -1.0;
  for (double pa = 9000.0; pa > 1.0; pa *= 0.5) {
    const double th = PlumeHalfAngle(p, pa);
    EXPECT_GT(th, last);
    last = th;
  }
  // The fixed cone ignores the pressure.
  PlumeProblem fixed = p;
  fixed.boundary.model = PlumeBoundaryProblem::Model::kFixedCone;
  fixed.half_angle = 15 * kDeg;
  EXPECT_EQ(PlumeHalfAngle(fixed, 100.0), 15 * kDeg);
}

// dθ/dp_a by Jet against central differences. Step 1e-3 · p_a: θ is smooth in p_a with
// |θ'''| h² / 6 relative ≲ 1e-7; tolerance 1e-6 relative.
TEST(PlumeTest, BoundaryAngleJetMatchesCentralDifferences) {
  const PlumeProblem p = Underexpanded();
  for (double pa : {8000.0, 1000.0, 50.0}) {
    const Jet8 th = PlumeHalfAngle(p, Jet8(pa, 0));
    const double h = 1e-3 * pa;
    const double cd = (PlumeHalfAngle(p, pa + h) - PlumeHalfAngle(p, pa - h)) / (2 * h);
    EXPECT_NEAR(th.v[0], cd, 1e-6 * std::abs(cd)) << pa;
    EXPECT_LT(th.v[0], 0.0);  // higher pressure, narrower plume
  }
}

TEST(PlumeTest, BoundaryValidation) {
  PlumeBoundaryProblem b = Underexpanded().boundary;
  EXPECT_EQ(ValidatePlumeBoundary(b), "");
  b.exit_mach = 0.9;
  EXPECT_NE(ValidatePlumeBoundary(b).find("exit Mach"), std::string::npos);
  b = Underexpanded().boundary;
  b.gamma = 1.0;
  EXPECT_NE(ValidatePlumeBoundary(b).find("gamma"), std::string::npos);
  b = Underexpanded().boundary;
  b.max_half_angle = 90 * kDeg;
  EXPECT_NE(ValidatePlumeBoundary(b).find("maximum"), std::string::npos);
}

// An engine's plume turns with its gimbal about the gimbal point: gimbal point (−8, 0, 0),
// exit 2 m aft of it, pitch δ = 5°: the exit moves to g + Ry(δ)(−2, 0, 0) =
// (−8 − 2 cos δ, 0, 2 sin δ) and the axis to Ry(δ)(−1, 0, 0) = (−cos δ, 0, sin δ).
TEST(PlumeTest, EnginePlumeTurnsWithTheGimbal) {
  PlumeProblem p = Underexpanded();
  p.engine = 0;
  const double d = 5 * kDeg;
  const PlumeShape<double> s = PlumeShapeAt(p, 1000.0, Vec3(-8, 0, 0), d, 0.0);
  EXPECT_NEAR((s.exit_B - Vec3(-8 - 2 * std::cos(d), 0, 2 * std::sin(d))).norm(), 0.0, 1e-14);
  EXPECT_NEAR((s.direction_B - Vec3(-std::cos(d), 0, std::sin(d))).norm(), 0.0, 1e-15);
  p.engine = -1;  // a plume of no engine stays put
  const PlumeShape<double> f = PlumeShapeAt(p, 1000.0, Vec3(-8, 0, 0), d, 0.0);
  EXPECT_NEAR((f.exit_B - Vec3(-10, 0, 0)).norm(), 0.0, 0.0);
}

// The clearance of a sphere to the growing plume is that of the fixed cone with the
// boundary's angle (hand: distance to the side line (ρ − r_e − s tan θ) cos θ − radius).
TEST(PlumeTest, ClearanceToGrowingPlumeAgainstHand) {
  const PlumeProblem p = Underexpanded();
  const Outline ball = testing::MakeOutline({testing::SphereP(A3(0, 0, 0), 1.0)});
  BodyPose<double> firing, other;
  other.p_WB = Vec3(-30, 0, 12);  // 20 m downstream of the exit, 12 m off the axis
  for (double pa : {5000.0, 1000.0}) {
    const PlumeShape<double> s = PlumeShapeAt(p, pa, Vec3(Vec3::Zero()), 0.0, 0.0);
    const double th = s.half_angle;
    const double hand = (12.0 - 1.0 - 20.0 * std::tan(th)) * std::cos(th) - 1.0;
    EXPECT_NEAR(PlumeClearance(ball, other, s, firing).distance, hand, 1e-9) << pa;  // GJK gap
  }
}

// Jet derivatives of the plume clearance with respect to p_a (through the half-angle),
// the gimbal pitch (through exit and axis) and the other body's position, against
// central differences. Steps: 1e-3 p_a, 1e-6 rad, 1e-6 m; the values converge to ≤ 1e-12
// m, so the quotients carry ≤ 1e-6 from the solver; tolerance 1e-5 relative to the
// slope's scale (1 m per unit).
TEST(PlumeTest, ClearanceJetMatchesCentralDifferences) {
  PlumeProblem p = Underexpanded();
  p.engine = 0;
  const Outline body = testing::MakeOutline(
      {testing::CapsuleP(A3(-6, 0, 0), A3(6, 0, 0), 1.5)});
  const Vec3 g(-8, 0, 0);
  auto value = [&](double pa, double pitch, double z) {
    BodyPose<double> firing, other;
    other.p_WB = Vec3(-35, 1.0, z);
    other.R_WB = RotY(0.1);
    return PlumeClearance(body, other, PlumeShapeAt(p, pa, g, pitch, 0.0), firing).distance;
  };
  const double pa = 1500.0, pitch = 0.03, z = 14.0;
  BodyPose<Jet8> firing, other;
  other.p_WB = Vector3<Jet8>(Jet8(-35.0), Jet8(1.0), Jet8(z, 2));
  other.R_WB = RotY(Jet8(0.1));
  const Vector3<Jet8> gj = g.cast<Jet8>();
  const Jet8 c = PlumeClearance(body, other, PlumeShapeAt(p, Jet8(pa, 0), gj, Jet8(pitch, 1), Jet8(0.0)),
                                firing).distance;
  EXPECT_NEAR(c.a, value(pa, pitch, z), 1e-12);
  const double hp = 1e-3 * pa, ha = 1e-6, hz = 1e-6;
  const double d_pa = (value(pa + hp, pitch, z) - value(pa - hp, pitch, z)) / (2 * hp);
  const double d_pitch = (value(pa, pitch + ha, z) - value(pa, pitch - ha, z)) / (2 * ha);
  const double d_z = (value(pa, pitch, z + hz) - value(pa, pitch, z - hz)) / (2 * hz);
  EXPECT_NEAR(c.v[0] * pa, d_pa * pa, 1e-5);
  EXPECT_NEAR(c.v[1], d_pitch, 1e-5);
  EXPECT_NEAR(c.v[2], d_z, 1e-5);
  EXPECT_GT(std::abs(c.v[0] * pa), 1e-2);  // the half-angle matters here
  EXPECT_GT(std::abs(c.v[1]), 1e-1);      // and so does the gimbal
}

}  // namespace
}  // namespace sepsim::sim
