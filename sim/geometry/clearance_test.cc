#include "sim/geometry/clearance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "testing/geometry_util.h"

namespace sepsim::sim {
namespace {

using testing::A3;
using Vec3 = Vector3<double>;
using Mat3 = Matrix3<double>;

// Cases whose cores are points, segments or boxes end GJK/EPA in finitely many steps:
// the value is exact to round-off of ~10 m lengths, 1e-12 m.
constexpr double kFinite = 1e-12;

BodyPose<double> At(const Vec3& p, const Mat3& R = Mat3::Identity()) {
  BodyPose<double> pose;
  pose.R_WB = R;
  pose.p_WB = p;
  return pose;
}

double C(const Outline& a, const Vec3& pa, const Outline& b, const Vec3& pb) {
  return OutlineClearance(a, At(pa), b, At(pb)).distance;
}

TEST(ClearanceTest, SphereSphere) {
  const Outline a = testing::MakeOutline({testing::SphereP(A3(0, 0, 0), 1.0)});
  const Outline b = testing::MakeOutline({testing::SphereP(A3(0, 0, 0), 2.0)});
  EXPECT_NEAR(C(a, Vec3::Zero(), b, Vec3(3, 4, 0)), 2.0, kFinite);
  EXPECT_NEAR(C(a, Vec3::Zero(), b, Vec3(0, 0, 2)), -1.0, kFinite);  // penetration
  const Clearance<double> c = OutlineClearance(a, At(Vec3::Zero()), b, At(Vec3(5, 0, 0)));
  EXPECT_NEAR((c.normal_W - Vec3::UnitX()).norm(), 0.0, kFinite);
  EXPECT_NEAR((c.point_a_W - Vec3(1, 0, 0)).norm(), 0.0, kFinite);
  EXPECT_NEAR((c.point_b_W - Vec3(3, 0, 0)).norm(), 0.0, kFinite);
}

// A non-finite pose (a run whose state blew up) makes every pair's distance NaN: the
// clearance is NaN and not converged, for the run to report, instead of a null witness
// dereferenced (the fuzzer's find: a scenario whose bodies' state became NaN).
TEST(ClearanceTest, NonFinitePoseGivesNaNNotACrash) {
  const Outline a = testing::MakeOutline({testing::SphereP(A3(0, 0, 0), 1.0)});
  const Outline b = testing::MakeOutline({testing::SphereP(A3(0, 0, 0), 2.0)});
  const Clearance<double> c = OutlineClearance(a, At(Vec3::Zero()), b, At(Vec3(std::nan(""), 0, 0)));
  EXPECT_TRUE(std::isnan(c.distance));
  EXPECT_FALSE(c.converged);
  EXPECT_EQ(c.primitive_a, -1);
}

TEST(ClearanceTest, CapsuleCapsuleParallelAndCrossing) {
  const Outline x = testing::MakeOutline({testing::CapsuleP(A3(-1, 0, 0), A3(1, 0, 0), 0.5)});
  const Outline y = testing::MakeOutline({testing::CapsuleP(A3(0, -1, 0), A3(0, 1, 0), 0.5)});
  EXPECT_NEAR(C(x, Vec3::Zero(), x, Vec3(0.5, 3, 0)), 2.0, kFinite);    // parallel, staggered
  EXPECT_NEAR(C(x, Vec3::Zero(), x, Vec3(0.5, 0.6, 0)), -0.4, kFinite);  // parallel overlap
  EXPECT_NEAR(C(x, Vec3::Zero(), x, Vec3(4, 0, 0)), 1.0, kFinite);      // end to end
  EXPECT_NEAR(C(x, Vec3::Zero(), y, Vec3(0, 0, 2)), 1.0, kFinite);      // crossing
  EXPECT_NEAR(C(x, Vec3::Zero(), y, Vec3(0, 0, 0.8)), -0.2, kFinite);   // crossing overlap
  // Cores intersect exactly (depth = r_a + r_b): EPA on two segments.
  EXPECT_NEAR(C(x, Vec3::Zero(), y, Vec3::Zero()), -1.0, 1e-9);
}

TEST(ClearanceTest, CapsuleBox) {
  const Outline box = testing::MakeOutline({testing::BoxP(A3(0, 0, 0), A3(1, 1, 1))});
  const Outline rod = testing::MakeOutline({testing::CapsuleP(A3(0, -5, 0), A3(0, 5, 0), 0.5)});
  const Outline diag = testing::MakeOutline({testing::CapsuleP(A3(2, 2, 2), A3(5, 5, 5), 0.5)});
  EXPECT_NEAR(C(box, Vec3::Zero(), rod, Vec3(3, 0, 0)), 1.5, kFinite);           // face
  EXPECT_NEAR(C(box, Vec3::Zero(), diag, Vec3::Zero()), std::sqrt(3.0) - 0.5, kFinite);  // corner
  EXPECT_NEAR(C(box, Vec3::Zero(), rod, Vec3(1.2, 0, 0)), -0.3, kFinite);        // into the face
  // Deep: box cores overlap by 0.5 (EPA on polytopes terminates exactly).
  EXPECT_NEAR(C(box, Vec3::Zero(), box, Vec3(1.5, 0.2, -0.1)), -0.5, 1e-9);
}

// A sphere of radius r at x against any primitive P: sd = SDF_P(x) − r, the point SDF
// being exact (primitive.h). This checks GJK on curved cores (frustum rims, ellipsoid) and
// EPA when x is inside P. Tolerances: GJK stops on a certified gap of 1e-10 m; EPA on a
// curved core on 1e-7 × size (≈ 1e-6 m here).
TEST(ClearanceTest, SphereAgainstEveryPrimitiveMatchesPointSdf) {
  const PrimitiveProblem prims[] = {
      testing::FrustumP(A3(0, 0, 0), A3(3, 0.2, 0), 1.0, 0.3),
      testing::EllipsoidP(A3(0.2, 0, 0), A3(3, 2, 1), A3(0.3, -0.2, 0.5)),
      testing::BoxP(A3(0, 0, 0), A3(1, 2, 1.5), 0.4, A3(0.1, 0.2, 0.3))};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-4.0, 4.0), near(-1.2, 1.2);
  const double r = 0.3;
  const Outline sphere = testing::MakeOutline({testing::SphereP(A3(0, 0, 0), r)});
  for (const PrimitiveProblem& pp : prims) {
    const Outline o = testing::MakeOutline({pp});
    int inside = 0;
    double max_out = 0.0, max_in = 0.0;
    for (int n = 0; n < 400; ++n) {
      const Vec3 x = n % 2 ? Vec3(u(rng), u(rng), u(rng)) : Vec3(near(rng), near(rng), near(rng));
      const double sdf = SignedDistance(o, x);
      const Clearance<double> c = OutlineClearance(o, At(Vec3::Zero()), sphere, At(x));
      const double tol = sdf < 0.0 ? 2e-6 : 1e-9;
      if (sdf < 0.0) ++inside;
      double& worst = sdf < 0.0 ? max_in : max_out;
      worst = std::max(worst, std::abs(c.distance - (sdf - r)));
      EXPECT_NEAR(c.distance, sdf - r, tol) << "kind " << static_cast<int>(pp.kind) << " x "
                                            << x.transpose();
      EXPECT_TRUE(c.converged);
    }
    EXPECT_GT(inside, 20);  // the penetration branch was exercised
    std::printf("kind %d: %d inside, max error outside %.2e m, inside (EPA) %.2e m\n",
                static_cast<int>(pp.kind), inside, max_out, max_in);
  }
}

TEST(ClearanceTest, EllipsoidEllipsoidPenetration) {
  // Two spheres given as ellipsoids (cores are volumes → EPA): centres 1 apart, radii 1.
  const Outline s = testing::MakeOutline({testing::EllipsoidP(A3(0, 0, 0), A3(1, 1, 1))});
  const double d = C(s, Vec3::Zero(), s, Vec3(0.6, 0.8, 0));
  EXPECT_NEAR(d, -1.0, 1e-6);  // EPA tolerance 1e-7 × size (2 m) plus facet error
  EXPECT_NEAR(C(s, Vec3::Zero(), s, Vec3(0, 0, 3)), 1.0, 1e-9);  // GJK gap 1e-10
}

TEST(ClearanceTest, PointClearanceToCone) {
  const Outline cone = testing::MakeOutline({testing::FrustumP(A3(0, 0, 0), A3(2, 0, 0), 1.0, 0.0)});
  BodyPose<double> a = At(Vec3(10, 0, 0), RotZ(M_PI / 2));  // point body, turned
  BodyPose<double> b = At(Vec3(10, 0, 0));                   // cone body
  // p_A = (2, −1, 0) in A → x_W = (10 + 1, 2, 0) → (1, 2, 0) in B: 3/√5 from the side.
  const Clearance<double> c = PointClearance(Vec3(2, -1, 0), a, cone, b);
  EXPECT_NEAR(c.distance, 3.0 / std::sqrt(5.0), 1e-13);
  EXPECT_EQ(c.primitive_b, 0);
  EXPECT_NEAR(c.distance, (c.point_a_W - c.point_b_W).norm(), 1e-13);
}

TEST(ClearanceTest, PlumeConeBoundary) {
  PlumeProblem plume;
  plume.name = "core_engine";
  plume.exit_B = A3(-20, 0, 0);
  plume.direction_B = A3(-2, 0, 0);  // normalised inside
  plume.exit_radius = 0.5;
  plume.half_angle = 10.0 * M_PI / 180.0;
  plume.length = 40.0;
  const Outline p = PlumeOutline(plume);
  ASSERT_EQ(p.primitives.size(), 1u);
  EXPECT_NEAR(p.primitives[0].r1, 0.5 + 40.0 * std::tan(plume.half_angle), 1e-14);
  // A 1 m sphere 10 m downstream of the exit, 5 m off the axis: distance to the side line
  // (ρ − r_e − s tan θ) cos θ, less 1 m.
  const Outline ball = testing::MakeOutline({testing::SphereP(A3(0, 0, 0), 1.0)});
  const double th = plume.half_angle;
  const double expected = (5.0 - 0.5 - 10.0 * std::tan(th)) * std::cos(th) - 1.0;
  EXPECT_NEAR(C(ball, Vec3(-30, 0, 5), p, Vec3::Zero()), expected, 1e-9);  // GJK gap 1e-10
  plume.length = 0.0;
  EXPECT_THROW(PlumeOutline(plume), std::invalid_argument);
}

TEST(ClearanceTest, UnionMinimumAndEmpty) {
  const Outline body = testing::MakeOutline({testing::CapsuleP(A3(-5, 0, 0), A3(5, 0, 0), 1.0),
                                             testing::BoxP(A3(-4, 0, -2), A3(1, 0.1, 1))});
  const Outline aux = testing::MakeOutline({testing::SphereP(A3(0, 0, 0), 0.5)});
  const Clearance<double> c = OutlineClearance(body, At(Vec3::Zero()), aux, At(Vec3(-4, 0, -4.5)));
  EXPECT_NEAR(c.distance, 1.0, kFinite);  // the fin box (top at z = −3) wins
  EXPECT_EQ(c.primitive_a, 1);
  EXPECT_TRUE(std::isinf(C(Outline{}, Vec3::Zero(), aux, Vec3::Zero())));
}

// Jet derivative of the clearance w.r.t. the six pose parameters of B against central
// differences. Step 1e-4 (m, rad): the value is converged to ≤ 1e-12 m (tightened GJK
// gap), so the difference quotient carries ≤ 1e-8 from the solver; truncation
// h² |c'''| / 6 with |c'''| ≲ 10 is ≈ 2e-8. Tolerance 1e-6.
TEST(ClearanceTest, JetDerivativeMatchesCentralDifferences) {
  const Outline a = testing::MakeOutline(
      {testing::CapsuleP(A3(-4, 0, 0), A3(4, 0, 0), 1.0),
       testing::FrustumP(A3(4, 0, 0), A3(6, 0, 0), 1.0, 0.2)});
  const Outline b = testing::MakeOutline(
      {testing::EllipsoidP(A3(0, 0, 0), A3(3, 1, 0.7)),
       testing::BoxP(A3(-2.5, 0, -0.8), A3(0.6, 0.05, 0.6), 0.02)});
  ClearanceOptions options;
  options.convex.distance_tolerance = 1e-13;
  const Mat3 Ra = RotationFromEuler321(0.05, 0.1, -0.02);
  const Vec3 pa(0.2, 0.1, 0.0);
  struct Case {
    Mat3 R;
    Vec3 p;
  };
  const Case cases[] = {{RotationFromEuler321(0.1, -0.15, 0.05), Vec3(1.0, 0.3, 2.9)},
                        {RotationFromEuler321(0.0, 0.3, 0.0), Vec3(5.5, 0.0, 1.9)},
                        {RotationFromEuler321(M_PI, 0.0, 0.0), Vec3(-1.0, 0.5, -3.0)},
                        {RotationFromEuler321(0.0, 0.0, 0.0), Vec3(0.0, 0.0, 1.5)}};  // overlap
  for (const Case& k : cases) {
    BodyPose<Jet8> pose_a;
    pose_a.R_WB = Ra.cast<Jet8>();
    pose_a.p_WB = pa.cast<Jet8>();
    const BodyPose<Jet8> pose_b = testing::PerturbedPose(k.R, k.p, testing::SeededZero6());
    const Clearance<Jet8> cj = OutlineClearance(a, pose_a, b, pose_b, options);
    const auto f = [&](std::array<double, 6> q) {
      return OutlineClearance(a, At(pa, Ra), b, testing::PerturbedPose(k.R, k.p, q), options)
          .distance;
    };
    const std::array<double, 6> fd = testing::CentralGradient6(f, 1e-4);
    const double value = f({});
    EXPECT_NEAR(cj.distance.a, value, 1e-12);
    const double tol = value < 0.0 ? 1e-4 : 1e-6;  // EPA values carry ≤ 1e-6 m noise
    for (int s = 0; s < 6; ++s)
      EXPECT_NEAR(cj.distance.v[s], fd[s], tol) << "case p " << k.p.transpose() << " slot " << s;
  }
}

// Two primitive pairs at exactly the same distance: c has a kink (±1 slopes along y).
// The derivative must be finite and be one of the one-sided slopes; the soft-min is
// smooth there (zero slope by symmetry) and sits exactly log(2)/k below c.
TEST(ClearanceTest, FiniteDerivativeWhereClosestPointsJump) {
  const Outline a = testing::MakeOutline({testing::SphereP(A3(0, 0, 0), 1.0)});
  const Outline b = testing::MakeOutline({testing::SphereP(A3(0, 5, 0), 1.0),
                                          testing::SphereP(A3(0, -5, 0), 1.0)});
  const BodyPose<Jet8> pose_b = testing::PerturbedPose(Mat3::Identity(), Vec3::Zero(),
                                                       testing::SeededZero6());
  const BodyPose<Jet8> pose_a;
  const Clearance<Jet8> c = OutlineClearance(a, pose_a, b, pose_b);
  EXPECT_NEAR(c.distance.a, 3.0, kFinite);
  EXPECT_TRUE(IsFiniteScalar(c.distance));
  const double h = 1e-6;
  auto f = [&](double y) { return C(a, Vec3::Zero(), b, Vec3(0, y, 0)); };
  const double forward = (f(h) - f(0)) / h, backward = (f(0) - f(-h)) / h;
  EXPECT_NEAR(forward, -1.0, 1e-6);  // exact pair values: only round-off / h ≈ 1e-10
  EXPECT_NEAR(backward, 1.0, 1e-6);
  EXPECT_TRUE(std::abs(c.distance.v[1] - forward) < 1e-9 ||
              std::abs(c.distance.v[1] - backward) < 1e-9);
  const double k = 20.0;
  const Jet8 soft = SoftMinClearance(a, pose_a, b, pose_b, k);
  EXPECT_TRUE(IsFiniteScalar(soft));
  EXPECT_NEAR(soft.a, 3.0 - std::log(2.0) / k, 1e-13);
  EXPECT_NEAR(soft.v[1], 0.0, 1e-12);
}

// Soft-min bounds c − log(N)/k ≤ c_k ≤ c (N = 4 pairs), and its Jet derivative against
// central differences (smooth: step 1e-5, tolerance 1e-7 from truncation k h² ~ 1e-8).
TEST(ClearanceTest, SoftMinBoundsAndDerivative) {
  const Outline a = testing::MakeOutline({testing::CapsuleP(A3(-4, 0, 0), A3(4, 0, 0), 1.0),
                                          testing::SphereP(A3(5, 0, 0), 1.2)});
  const Outline b = testing::MakeOutline({testing::CapsuleP(A3(-3, 0, 0), A3(3, 0, 0), 0.8),
                                          testing::BoxP(A3(0, 0, -1), A3(1, 0.2, 0.5))});
  const BodyPose<double> pa = At(Vec3::Zero());
  const BodyPose<double> pb = At(Vec3(1.0, 0.2, 3.5), RotationFromEuler321(0.1, 0.2, 0.3));
  const double c = OutlineClearance(a, pa, b, pb).distance;
  for (double k : {1.0, 10.0, 100.0, 1000.0}) {
    const double ck = SoftMinClearance(a, pa, b, pb, k);
    EXPECT_LE(ck, c + 1e-15);
    EXPECT_GE(ck, c - std::log(4.0) / k - 1e-15);
  }
  const double k = 5.0;
  const BodyPose<Jet8> pbj = testing::PerturbedPose(pb.R_WB, pb.p_WB, testing::SeededZero6());
  const Jet8 sj = SoftMinClearance(a, BodyPose<Jet8>(), b, pbj, k);
  const auto f = [&](std::array<double, 6> q) {
    return SoftMinClearance(a, pa, b, testing::PerturbedPose(pb.R_WB, pb.p_WB, q), k);
  };
  const std::array<double, 6> fd = testing::CentralGradient6(f, 1e-5);
  for (int s = 0; s < 6; ++s) EXPECT_NEAR(sj.v[s], fd[s], 1e-7) << "slot " << s;
}

}  // namespace
}  // namespace sepsim::sim
