#include "sim/geometry/primitive.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "testing/geometry_util.h"

namespace sepsim::sim {
namespace {

using testing::A3;
using Vec3 = Vector3<double>;

// Closed-form values are exact up to a few ulp of the lengths (≤ 10 m here): 1e-14 m.
constexpr double kExact = 1e-14;

double Sd(const PrimitiveProblem& p, const Vec3& x) {
  return SignedDistance(CompilePrimitive(p), x);
}

TEST(PrimitiveTest, CapsuleHandValues) {
  const PrimitiveProblem c = testing::CapsuleP(A3(0, 0, 0), A3(2, 0, 0), 0.5);
  EXPECT_NEAR(Sd(c, Vec3(1, 2, 0)), 1.5, kExact);                   // beside the side
  EXPECT_NEAR(Sd(c, Vec3(3, 0, 0)), 0.5, kExact);                   // beyond the cap
  EXPECT_NEAR(Sd(c, Vec3(3, 1, 0)), std::sqrt(2.0) - 0.5, kExact);  // off the end sphere
  EXPECT_NEAR(Sd(c, Vec3(1, 0.2, 0)), -0.3, kExact);                // inside
  EXPECT_NEAR(Sd(c, Vec3(1, 0, 0)), -0.5, kExact);                  // on the axis
}

TEST(PrimitiveTest, PointConeHandValues) {
  // Cone: base radius 1 at x = 0, apex at x = 2. Half-section side: ρ = 1 − s/2.
  const PrimitiveProblem cone = testing::FrustumP(A3(0, 0, 0), A3(2, 0, 0), 1.0, 0.0);
  EXPECT_NEAR(Sd(cone, Vec3(3, 0, 0)), 1.0, kExact);                 // beyond the apex
  EXPECT_NEAR(Sd(cone, Vec3(1, 2, 0)), 3.0 / std::sqrt(5.0), kExact);  // to the side line
  EXPECT_NEAR(Sd(cone, Vec3(1, 0, -2)), 3.0 / std::sqrt(5.0), kExact);  // axisymmetric
  EXPECT_NEAR(Sd(cone, Vec3(-1, 0.5, 0)), 1.0, kExact);              // below the base
  EXPECT_NEAR(Sd(cone, Vec3(-1, 2, 0)), std::sqrt(2.0), kExact);     // off the base rim
  EXPECT_NEAR(Sd(cone, Vec3(0.5, 0, 0)), -0.5, kExact);              // inside, nearest base
  EXPECT_NEAR(Sd(cone, Vec3(1.5, 0, 0)), -0.5 / std::sqrt(5.0), kExact);  // nearest side
  // Cylinder r = 1 between x = 0 and 4.
  const PrimitiveProblem cyl = testing::FrustumP(A3(0, 0, 0), A3(4, 0, 0), 1.0, 1.0);
  EXPECT_NEAR(Sd(cyl, Vec3(2, 0, 3)), 2.0, kExact);
  EXPECT_NEAR(Sd(cyl, Vec3(2, 0.5, 0)), -0.5, kExact);
}

TEST(PrimitiveTest, BoxHandValues) {
  const PrimitiveProblem box = testing::BoxP(A3(0, 0, 0), A3(1, 2, 3));
  EXPECT_NEAR(Sd(box, Vec3(2, 0, 0)), 1.0, kExact);
  EXPECT_NEAR(Sd(box, Vec3(2, 3, 0)), std::sqrt(2.0), kExact);
  EXPECT_NEAR(Sd(box, Vec3(0.5, 0, 0)), -0.5, kExact);
  const PrimitiveProblem rounded = testing::BoxP(A3(0, 0, 0), A3(1, 2, 3), 0.5);
  EXPECT_NEAR(Sd(rounded, Vec3(2, 3, 0)), std::sqrt(4.5) - 0.5, kExact);
  EXPECT_NEAR(Sd(rounded, Vec3(2, 0, 0)), 1.0, kExact);  // faces keep their place
  // Rotated 90° in yaw: the x half-extent now lies along y.
  const PrimitiveProblem turned = testing::BoxP(A3(1, 0, 0), A3(1, 2, 3), 0.0, A3(0, 0, M_PI / 2));
  EXPECT_NEAR(Sd(turned, Vec3(1, 3, 0)), 2.0, 1e-13);  // rotation matrix round-off
}

// Brute-force closest point of an ellipsoid surface (centre 0, axes along the body):
// a 200 × 400 grid of (latitude, longitude) and then six zooms by 10 around the best
// sample, 21 × 21 each. Final parameter step 2e-9 rad → the sample lies within ~1e-8 m
// of the true closest point on the surface, and the distance, stationary there, is off by
// O((1e-8)²/R) ≈ 1e-16 m; the global minimum's basin is resolved by the coarse grid.
double BruteEllipsoidDistance(const Vec3& e, const Vec3& p) {
  auto point = [&](double th, double ph) {
    return Vec3(e.x() * std::cos(th) * std::cos(ph), e.y() * std::cos(th) * std::sin(ph),
                e.z() * std::sin(th));
  };
  double best = std::numeric_limits<double>::infinity(), bt = 0.0, bp = 0.0;
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; j < 400; ++j) {
      const double th = -M_PI / 2 + M_PI * i / 200.0, ph = 2.0 * M_PI * j / 400.0;
      const double d = (point(th, ph) - p).norm();
      if (d < best) best = d, bt = th, bp = ph;
    }
  double step = M_PI / 200.0;
  for (int level = 0; level < 7; ++level) {
    const double ct = bt, cp = bp;
    for (int i = -10; i <= 10; ++i)
      for (int j = -10; j <= 10; ++j) {
        const double th = ct + step * i / 10.0, ph = cp + step * j / 10.0;
        const double d = (point(th, ph) - p).norm();
        if (d < best) best = d, bt = th, bp = ph;
      }
    step /= 10.0;
  }
  return best;
}

TEST(PrimitiveTest, EllipsoidAgainstBruteForceClosestPoint) {
  const Vec3 e(3.0, 2.0, 1.0);
  const Primitive el = CompilePrimitive(testing::EllipsoidP(A3(0, 0, 0), A3(3, 2, 1)));
  const Vec3 points[] = {
      Vec3(4, 3, 2),      Vec3(0.5, 0.3, 0.2),  // outside, inside
      Vec3(-5, 0.1, 0),   Vec3(0, 0, 3),        // near an axis, on the smallest axis
      Vec3(1.0, 0.5, 0),  // inside on the smallest axis' plane: Eberly's degenerate case
      Vec3(0.2, 0, 0),    Vec3(0, 0, 0),        // degenerate, and the centre
      Vec3(2.9, 0.1, 0.05), Vec3(-1, -1.5, 0.7)};
  for (const Vec3& p : points) {
    const SurfacePoint s = ClosestSurfacePoint(el, p);
    const double brute = BruteEllipsoidDistance(e, p);
    const bool inside = p.cwiseQuotient(e).squaredNorm() < 1.0;
    // Sampling error ≤ 1e-12 m (see above) plus round-off of the sums.
    EXPECT_NEAR(s.distance, inside ? -brute : brute, 1e-12) << p.transpose();
    // The closest point is on the surface to round-off, and p − c is along the normal.
    EXPECT_NEAR(s.point_B.cwiseQuotient(e).squaredNorm(), 1.0, 1e-14) << p.transpose();
    EXPECT_NEAR((p - s.point_B).cross(s.normal_B).norm(), 0.0, 1e-13) << p.transpose();
  }
}

TEST(PrimitiveTest, EllipsoidRotatedAndSphere) {
  // A sphere as an ellipsoid: exact value r − |p − c|.
  const Primitive sphere = CompilePrimitive(testing::EllipsoidP(A3(1, 2, 3), A3(2, 2, 2)));
  EXPECT_NEAR(SignedDistance(sphere, Vec3(1, 2, 8)), 3.0, kExact);
  EXPECT_NEAR(SignedDistance(sphere, Vec3(1, 2, 3)), -2.0, kExact);
  // Rotation by yaw 90°: the 3 m axis lies along body y.
  const Primitive el = CompilePrimitive(testing::EllipsoidP(A3(0, 0, 0), A3(3, 2, 1),
                                                            A3(0, 0, M_PI / 2)));
  EXPECT_NEAR(SignedDistance(el, Vec3(0, 5, 0)), 2.0, 1e-13);
  EXPECT_NEAR(SignedDistance(el, Vec3(5, 0, 0)), 3.0, 1e-13);
}

TEST(PrimitiveTest, UnionIsMinimumAndEmptyIsInfinite) {
  const Outline o = testing::MakeOutline({testing::SphereP(A3(0, 0, 0), 1.0),
                                          testing::SphereP(A3(5, 0, 0), 2.0)});
  int active = -1;
  EXPECT_NEAR(SignedDistance(o, Vec3(3.5, 0, 0), &active), -0.5, kExact);
  EXPECT_EQ(active, 1);
  EXPECT_TRUE(std::isinf(SignedDistance(Outline{}, Vec3(0, 0, 0), &active)));
  EXPECT_EQ(active, -1);
}

TEST(PrimitiveTest, CompileRejectsBadSizes) {
  EXPECT_THROW(CompilePrimitive(testing::CapsuleP(A3(0, 0, 0), A3(1, 0, 0), -1.0)),
               std::invalid_argument);
  EXPECT_THROW(CompilePrimitive(testing::FrustumP(A3(0, 0, 0), A3(0, 0, 0), 1.0, 1.0)),
               std::invalid_argument);
  EXPECT_THROW(CompilePrimitive(testing::EllipsoidP(A3(0, 0, 0), A3(1, 0, 1))),
               std::invalid_argument);
  EXPECT_THROW(CompilePrimitive(testing::BoxP(A3(0, 0, 0), A3(1, 1, 1), 1.5)),
               std::invalid_argument);
}

// Jet derivative of the point SDF vs central differences (step 1e-6 m). The SDFs are
// smooth away from the medial axis with curvature ≤ 1/(0.3 m) at these points, so the
// truncation error is ≤ h²/(0.3)² ≈ 1e-11 and round-off ≈ 1e-16/1e-6 = 1e-10: 1e-8.
TEST(PrimitiveTest, JetGradientMatchesCentralDifferences) {
  const PrimitiveProblem prims[] = {
      testing::CapsuleP(A3(0, 0, 0), A3(2, 0.5, 0), 0.5),
      testing::FrustumP(A3(0, 0, 0), A3(2, 0, 0.3), 1.0, 0.4),
      testing::EllipsoidP(A3(0.1, 0, 0), A3(3, 2, 1), A3(0.2, 0.3, 0.4)),
      testing::BoxP(A3(0, 0, 0), A3(1, 2, 1.5), 0.3, A3(0.1, -0.2, 0.3))};
  const Vec3 points[] = {Vec3(1.0, 2.2, 0.7), Vec3(0.6, 0.3, 0.1), Vec3(-3.1, 0.4, 1.9)};
  for (const PrimitiveProblem& pp : prims) {
    const Primitive p = CompilePrimitive(pp);
    for (const Vec3& x : points) {
      Vector3<Jet8> xj;
      for (int k = 0; k < 3; ++k) xj[k] = Jet8(x[k], k);
      const Jet8 d = SignedDistance(p, xj);
      EXPECT_NEAR(d.a, SignedDistance(p, x), kExact);
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-6;
        Vec3 xp = x, xm = x;
        xp[k] += h;
        xm[k] -= h;
        const double fd = (SignedDistance(p, xp) - SignedDistance(p, xm)) / (2.0 * h);
        EXPECT_NEAR(d.v[k], fd, 1e-8) << "kind " << static_cast<int>(pp.kind) << " at "
                                      << x.transpose() << " slot " << k;
      }
    }
  }
}

// On the surface and on a capsule's axis the closed forms are singular (a norm at 0);
// the envelope form must give a finite derivative of unit length (a normal).
TEST(PrimitiveTest, JetFiniteOnSurfaceAndAxis) {
  const Primitive capsule = CompilePrimitive(testing::CapsuleP(A3(0, 0, 0), A3(2, 0, 0), 0.5));
  const Primitive el = CompilePrimitive(testing::EllipsoidP(A3(0, 0, 0), A3(3, 2, 1)));
  const Vec3 cases[][1] = {{Vec3(1, 0, 0)}, {Vec3(1, 0.5, 0)}};
  for (const auto& c : cases) {
    Vector3<Jet8> xj;
    for (int k = 0; k < 3; ++k) xj[k] = Jet8(c[0][k], k);
    const Jet8 d = SignedDistance(capsule, xj);
    EXPECT_TRUE(IsFiniteScalar(d));
    EXPECT_NEAR(Vec3(d.v[0], d.v[1], d.v[2]).norm(), 1.0, 1e-15);
  }
  Vector3<Jet8> on;
  on << Jet8(3.0, 0), Jet8(0.0, 1), Jet8(0.0, 2);
  const Jet8 d = SignedDistance(el, on);
  EXPECT_TRUE(IsFiniteScalar(d));
  EXPECT_NEAR(d.a, 0.0, kExact);
  EXPECT_NEAR(d.v[0], 1.0, 1e-15);
}

}  // namespace
}  // namespace sepsim::sim
