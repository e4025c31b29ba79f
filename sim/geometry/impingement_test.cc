#include "sim/geometry/impingement.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sim/core/rotation.h"
#include "testing/geometry_util.h"

namespace sepsim::sim {
namespace {

using testing::A3;
using Vec3 = Vector3<double>;
constexpr double kDeg = M_PI / 180.0;

// A uniform jet: exit at the origin along +x, radius 2 m, no spreading, 50 m long.
PlumeShape<double> UniformJet(double half_angle = 0.0, double exit_radius = 2.0) {
  PlumeShape<double> s;
  s.exit_B = Vec3::Zero();
  s.direction_B = Vec3::UnitX();
  s.half_angle = half_angle;
  s.exit_radius = exit_radius;
  s.length = 50.0;
  return s;
}

BodyPose<double> At(const Vec3& p, const Matrix3<double>& R = Matrix3<double>::Identity()) {
  BodyPose<double> pose;
  pose.R_WB = R;
  pose.p_WB = p;
  return pose;
}

// A 20 m × 20 m plate, 2 cm thick, centred at c in its body's axes, normal along its x.
Outline Plate(const std::array<double, 3>& c = A3(0, 0, 0), double half_y = 10.0) {
  return testing::MakeOutline({testing::BoxP(c, A3(0.01, half_y, 10.0))});
}

// A plate normal to a uniform jet and larger than it takes the whole momentum flux:
// F = J = ṁ v_e (ṁ = 200 kg/s, v_e = 3000 m/s), along the jet; no moment about a CG on
// the axis (the rays are symmetric). Exact up to round-off: every ray hits with u·n = −1.
TEST(ImpingementTest, FlatPlateNormalToUniformJetTakesMdotVe) {
  const double mdot = 200.0, ve = 3000.0, J = mdot * ve;
  const ImpingementLoads<double> l =
      PlumeImpingement(UniformJet(), At(Vec3::Zero()), J, Plate(), At(Vec3(20, 0, 0)));
  EXPECT_EQ(l.rays_hit, 8 * 24);
  EXPECT_NEAR(l.F_B.x(), J, 1e-9 * J);
  EXPECT_NEAR(l.F_B.y(), 0.0, 1e-9 * J);
  EXPECT_NEAR(l.F_B.z(), 0.0, 1e-9 * J);
  EXPECT_NEAR(l.M_B.norm(), 0.0, 1e-9 * J);
  // Beyond the plume's length, or behind the nozzle: nothing.
  EXPECT_EQ(PlumeImpingement(UniformJet(), At(Vec3::Zero()), J, Plate(), At(Vec3(60, 0, 0))).rays_hit, 0);
  EXPECT_EQ(PlumeImpingement(UniformJet(), At(Vec3::Zero()), J, Plate(), At(Vec3(-20, 0, 0))).rays_hit, 0);
}

// The moment case: the plate's CG 3 m below the jet axis (z = +3, body z down) — the jet
// hits 3 m above the CG, M_y = r_z F_x = −3 m · J. A plate over half the jet (y > 0) takes
// J/2 (no ray lies on y = 0 with an even number of sectors).
TEST(ImpingementTest, OffsetJetGivesMomentAndHalfPlateHalfForce) {
  const double J = 1.0e6;
  const ImpingementLoads<double> l = PlumeImpingement(UniformJet(), At(Vec3::Zero()), J,
                                                      Plate(A3(0, 0, -3)), At(Vec3(20, 0, 3)));
  EXPECT_NEAR(l.F_B.x(), J, 1e-9 * J);
  EXPECT_NEAR(l.M_B.y(), -3.0 * J, 1e-9 * J);
  EXPECT_NEAR(l.M_B.x(), 0.0, 1e-9 * J);
  EXPECT_NEAR(l.M_B.z(), 0.0, 1e-9 * J);
  const ImpingementLoads<double> half = PlumeImpingement(UniformJet(), At(Vec3::Zero()), J,
                                                         Plate(A3(0, 5, 0), 5.0), At(Vec3(20, 0, 0)));
  EXPECT_EQ(half.rays_hit, 8 * 12);
  EXPECT_NEAR(half.F_B.x(), 0.5 * J, 1e-9 * J);
}

// A plate inclined by χ = 30° to the jet: each ray gives up its normal momentum,
// |F| = J cos χ, along the plate's normal (Newtonian, q cos² χ on the area A / cos χ).
TEST(ImpingementTest, InclinedPlateTakesTheNormalMomentum) {
  const double J = 1.0e6, chi = 30 * kDeg;
  const ImpingementLoads<double> l = PlumeImpingement(UniformJet(), At(Vec3::Zero()), J, Plate(),
                                                      At(Vec3(20, 0, 0), RotY(chi)));
  const Vec3 n_W = RotY(chi) * Vec3::UnitX();  // the plate's normal in W = its x axis
  EXPECT_NEAR(l.F_B.norm(), J * std::cos(chi), 1e-9 * J);
  EXPECT_NEAR(std::abs(l.F_B.normalized().dot(Vec3::UnitX())), 1.0, 1e-12);  // along its normal
  EXPECT_GT((RotY(chi) * l.F_B).dot(Vec3::UnitX()), 0.0);  // pushed downstream
  (void)n_W;
}

// A plate normal to a diverging plume (θ = 10°): the load is J times the area mean of
// cos β over the cross-section, ∫₀¹ 2a da / √(1 + a² tan² θ) = 2 (sec θ − 1) / tan² θ.
// The rays are a midpoint rule in a²: error ≈ |g''| / (24 rings²) ≈ 5e-7 relative;
// tolerance 2e-6 relative. The plume is 1 + 20 tan 10° = 4.5 m wide at the plate (10 m).
TEST(ImpingementTest, PlateNormalToDivergingPlumeAgainstHand) {
  const double J = 1.0e6, th = 10 * kDeg, t = std::tan(th);
  const double hand = J * 2.0 * (1.0 / std::cos(th) - 1.0) / (t * t);
  const ImpingementLoads<double> l =
      PlumeImpingement(UniformJet(th, 1.0), At(Vec3::Zero()), J, Plate(), At(Vec3(20, 0, 0)));
  EXPECT_EQ(l.rays_hit, 8 * 24);
  EXPECT_NEAR(l.F_B.x(), hand, 2e-6 * J);
  EXPECT_LT(l.F_B.x(), J);  // the radial momentum is not taken
}

// The analytic normals against the closest-point normals at surface points (points whose
// closest feature is a face or a rounded edge, not a frustum's rim, where the normal is
// not unique).
TEST(ImpingementTest, SurfaceNormalsMatchClosestPointNormals) {
  const Outline o = testing::MakeOutline(
      {testing::CapsuleP(A3(-3, 0, 0), A3(3, 0, 0), 1.0),
       testing::FrustumP(A3(0, 0, 0), A3(2, 0, 0), 1.0, 0.4),
       testing::EllipsoidP(A3(0, 0, 0), A3(3, 1, 0.7)),
       testing::BoxP(A3(0, 0, 0), A3(1, 2, 3), 0.3)});
  for (const Primitive& p : o.primitives)
    for (const Vec3& q : {Vec3(1.0, 3.0, 0.5), Vec3(0.5, -0.2, -1.3), Vec3(1.5, 1.0, 1.0)}) {
      const SurfacePoint sp = ClosestSurfacePoint(p, q);
      const Vec3 n = SurfaceNormal(p, Vec3(sp.point_B), sp.normal_B);
      EXPECT_NEAR((n - sp.normal_B).norm(), 0.0, 1e-9)
          << static_cast<int>(p.kind) << " " << q.transpose() << " n " << n.transpose() << " / "
          << sp.normal_B.transpose();
    }
}

// Jet derivatives of the load on a capsule crossing a diverging plume, with respect to
// the target's height, its pitch, the firing body's gimbal-like turn (the plume axis), the
// momentum flux and the half-angle, against central differences. Step 1e-6 (m, rad);
// the ray set does not change over ±1e-6 here (rays_hit checked), the load is smooth on
// it with |F''| ≲ J per m², so the quotient's truncation is ≲ 1e-12 J; the sphere tracing
// stops within 1e-6 m but the Jet hit point is the exact tangent-plane intersection, so the
// values differ from the exact ones by O(1e-6 · curvature) smoothly: tolerance 1e-5 J.
TEST(ImpingementTest, JetMatchesCentralDifferences) {
  const Outline capsule = testing::MakeOutline({testing::CapsuleP(A3(0, -3, 0), A3(0, 3, 0), 1.0)});
  auto eval = [&](auto z, auto pitch, auto turn, auto J, auto th) {
    using T = decltype(z);
    using std::cos;
    using std::sin;
    PlumeShape<T> s;
    s.exit_B = Vector3<T>::Zero();
    s.direction_B = Vector3<T>(cos(turn), T(0.0), sin(turn));
    s.half_angle = th;
    s.exit_radius = 1.5;
    s.length = 50.0;
    BodyPose<T> firing, target;
    target.p_WB = Vector3<T>(T(15.0), T(0.4), z);
    target.R_WB = RotY(pitch);
    return PlumeImpingement(s, firing, J, capsule, target);
  };
  const double z = 1.2, pitch = 0.2, turn = 0.05, J = 1.0e6, th = 15 * kDeg;
  const auto lj = eval(Jet8(z, 0), Jet8(pitch, 1), Jet8(turn, 2), Jet8(J, 3), Jet8(th, 4));
  const auto l0 = eval(z, pitch, turn, J, th);
  ASSERT_GT(l0.rays_hit, 20);
  ASSERT_LT(l0.rays_hit, 8 * 24);
  const double h = 1e-6;
  double args[5] = {z, pitch, turn, J, th};
  for (int k = 0; k < 5; ++k) {
    double up[5], dn[5];
    for (int i = 0; i < 5; ++i) up[i] = dn[i] = args[i];
    const double hk = k == 3 ? 1e-6 * J : h;
    up[k] += hk;
    dn[k] -= hk;
    const auto lu = eval(up[0], up[1], up[2], up[3], up[4]);
    const auto ld = eval(dn[0], dn[1], dn[2], dn[3], dn[4]);
    ASSERT_EQ(lu.rays_hit, l0.rays_hit);
    ASSERT_EQ(ld.rays_hit, l0.rays_hit);
    const double scale = k == 3 ? 1.0 : J;  // per unit J: 1; per m or rad: J
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(lj.F_B[i].v[k], (lu.F_B[i] - ld.F_B[i]) / (2 * hk), 1e-5 * scale) << k << " F" << i;
      EXPECT_NEAR(lj.M_B[i].v[k], (lu.M_B[i] - ld.M_B[i]) / (2 * hk), 1e-4 * scale) << k << " M" << i;
    }
    EXPECT_NEAR(lj.F_B[0].a, l0.F_B[0], 1e-9 * J);
  }
  EXPECT_GT(std::abs(lj.F_B[2].v[1]), 1e-2 * J);  // the pitch matters here
}

}  // namespace
}  // namespace sepsim::sim
