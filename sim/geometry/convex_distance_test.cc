#include "sim/geometry/convex_distance.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "testing/geometry_util.h"

namespace sepsim::sim {
namespace {

using testing::A3;
using Vec3 = Vector3<double>;

// Support function of the whole primitive (core ⊕ ball ρ) in W: h(u) = max_{x∈P} u·x.
double Support(const PosedPrimitive& p, const Vec3& u) {
  const Vec3 s = p.R_WB * SupportCore(*p.primitive, p.R_WB.transpose() * u) + p.p_WB;
  return u.dot(s) + p.primitive->core_radius * u.norm();
}

double PointSdf(const PosedPrimitive& p, const Vec3& x_W) {
  return SignedDistance(*p.primitive, Vec3(p.R_WB.transpose() * (x_W - p.p_WB)));
}

std::vector<Primitive> Shapes() {
  return {CompilePrimitive(testing::SphereP(A3(0, 0, 0), 0.8)),
          CompilePrimitive(testing::CapsuleP(A3(-1.5, 0, 0), A3(1.5, 0, 0), 0.6)),
          CompilePrimitive(testing::FrustumP(A3(-1, 0, 0), A3(1.5, 0, 0), 1.0, 0.2)),
          CompilePrimitive(testing::FrustumP(A3(-1, 0, 0), A3(1, 0, 0), 0.7, 0.7)),
          CompilePrimitive(testing::EllipsoidP(A3(0, 0, 0), A3(2, 1, 0.5))),
          CompilePrimitive(testing::BoxP(A3(0, 0, 0), A3(1.2, 0.8, 0.4))),
          CompilePrimitive(testing::BoxP(A3(0, 0, 0), A3(1, 1, 0.6), 0.3))};
}

// Every pair of kinds at random poses (separated, touching and overlapping), checked by
// certificates that do not use the algorithm:
// * duality: any unit u gives the lower bound −h_A(u) − h_B(−u) ≤ sd; at the reported n
//   the bound must equal the reported sd (n is optimal), to the solver tolerance;
// * witnesses: the reported points lie on the surfaces (point SDF ≈ 0), and when apart
//   their distance is sd (an upper bound attained);
// * overlap: translating B by −sd along n brings the pair to contact (sd ≈ 0 there);
// * symmetry: sd(A, B) = sd(B, A).
// Tolerances: GJK's certified gap 1e-10 m (sizes ~ 3 m) → 1e-9 m; EPA on curved cores
// 1e-7 × size (≈ 5 m) → 2e-6 m; both used when EPA ran.
TEST(ConvexDistanceTest, RandomPairsSatisfyCertificates) {
  const std::vector<Primitive> shapes = Shapes();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(-3.0, 3.0), ang(-M_PI, M_PI);
  int n_apart = 0, n_overlap = 0, n_epa = 0, max_iter = 0;
  double worst_gap = 0.0, worst_epa = 0.0;
  for (size_t i = 0; i < shapes.size(); ++i) {
    for (size_t j = 0; j < shapes.size(); ++j) {
      for (int trial = 0; trial < 40; ++trial) {
        PosedPrimitive a{&shapes[i], RotationFromEuler321(ang(rng), ang(rng) / 2, ang(rng)),
                         Vec3(pos(rng), pos(rng), pos(rng)) / 3.0};
        PosedPrimitive b{&shapes[j], RotationFromEuler321(ang(rng), ang(rng) / 2, ang(rng)),
                         Vec3(pos(rng), pos(rng), pos(rng))};
        const ConvexDistanceResult r = ConvexSignedDistance(a, b);
        ASSERT_TRUE(r.converged) << i << " " << j;
        max_iter = std::max(max_iter, r.iterations);
        const double tol = r.penetrating_cores ? 2e-6 : 1e-9;
        const Vec3& n = r.normal_W;
        EXPECT_NEAR(n.norm(), 1.0, 1e-12);
        const double lower = -Support(a, n) - Support(b, -n);
        EXPECT_NEAR(lower, r.distance, tol) << i << " " << j << " trial " << trial;
        const Vec3 pa = r.core_a_W + a.primitive->core_radius * n;
        const Vec3 pb = r.core_b_W - b.primitive->core_radius * n;
        EXPECT_NEAR(PointSdf(a, pa), 0.0, tol) << i << " " << j << " trial " << trial;
        EXPECT_NEAR(PointSdf(b, pb), 0.0, tol) << i << " " << j << " trial " << trial;
        const ConvexDistanceResult rev = ConvexSignedDistance(b, a);
        EXPECT_NEAR(rev.distance, r.distance, 2.0 * tol) << i << " " << j;
        if (r.distance > 0.0) {
          ++n_apart;
          EXPECT_NEAR((pb - pa).norm(), r.distance, tol);
          worst_gap = std::max(worst_gap, std::abs(lower - r.distance));
        } else {
          ++n_overlap;
          PosedPrimitive moved = b;
          moved.p_WB -= r.distance * n;
          const double touching = ConvexSignedDistance(a, moved).distance;
          EXPECT_NEAR(touching, 0.0, tol) << i << " " << j << " trial " << trial;
          if (r.penetrating_cores) {
            ++n_epa;
            worst_epa = std::max(worst_epa, std::abs(lower - r.distance));
          }
        }
      }
    }
  }
  std::printf("%d apart (worst duality gap %.1e m), %d overlapping, %d by EPA (worst %.1e m), "
              "max %d iterations\n", n_apart, worst_gap, n_overlap, n_epa, worst_epa, max_iter);
  EXPECT_GT(n_apart, 200);
  EXPECT_GT(n_epa, 100);
}

// The face of a (rounded) box against the rim of a tilted cylinder, the configuration of
// pairs (6, 3) / (6, 4) above where the sub-algorithm met a sliver simplex (all support
// points of the box on one flat face of M) and GJK stopped on "no progress" with a
// certified gap of 1.7e-6 m while claiming convergence. Analytic: the cylinder (radius
// r, half-length L, axis tilted by φ from z about y) has its lowest point at
// z_c − (L cos φ + r sin φ), inside the top face's footprint, so the distance to the top
// z = h of the box is that minus h, with normal +z. Tolerance 1e-9 m: GJK's certified
// gap 1e-10 m plus the round-off of the poses (1e-16 × 5 m).
TEST(ConvexDistanceTest, BoxFaceAgainstCylinderRimIsCertified) {
  const Primitive box = CompilePrimitive(testing::BoxP(A3(0, 0, 0), A3(1, 1, 0.6), 0.3));
  const Primitive cyl = CompilePrimitive(testing::FrustumP(A3(-1, 0, 0), A3(1, 0, 0), 0.7, 0.7));
  int n_cases = 0;
  for (double phi : {0.3, 0.5, 0.7, 1.0, 1.2}) {
    for (double yaw : {0.0, 0.4, 1.1, 2.0}) {
      for (double gap : {0.02, 0.06, 0.2, 0.5}) {
        // Cylinder axis from x rotated to (sin φ, 0, cos φ) about y, then yaw about z.
        const Matrix3<double> R = RotationFromEuler321(0.0, -(M_PI / 2 - phi), yaw);
        const double drop = 1.0 * std::cos(phi) + 0.7 * std::sin(phi);
        const Vec3 c(0.1, -0.05, 0.6 + gap + drop);
        PosedPrimitive a{&box, Matrix3<double>::Identity(), Vec3::Zero()};
        PosedPrimitive b{&cyl, R, c};
        const ConvexDistanceResult r = ConvexSignedDistance(a, b);
        EXPECT_TRUE(r.converged);
        EXPECT_FALSE(r.penetrating_cores);
        EXPECT_NEAR(r.distance, gap, 1e-9) << phi << " " << yaw << " " << gap;
        EXPECT_LE(r.gap, 1e-9);
        EXPECT_NEAR(r.normal_W.z(), 1.0, 1e-9) << phi << " " << yaw << " " << gap;
        const double lower = -Support(a, r.normal_W) - Support(b, -r.normal_W);
        EXPECT_NEAR(lower, r.distance, 1e-9) << phi << " " << yaw << " " << gap;
        ++n_cases;
      }
    }
  }
  EXPECT_EQ(n_cases, 80);
}

// The two poses of the random test where the old loop stopped on "no progress" with a
// certified gap of 1.7e-6 m and 4.8e-7 m (rounded box against the cylinder and the
// ellipsoid; quaternions (w, x, y, z) and positions printed to 17 digits). The duality
// bound at the reported normal must now meet the distance within GJK's 1e-10 m gap
// (tolerance 1e-9 m as in the random test).
TEST(ConvexDistanceTest, SliverSimplexRegression) {
  const std::vector<Primitive> shapes = Shapes();
  struct Case {
    int j;
    double qa[4], pa[3], qb[4], pb[3];
  };
  const Case cases[] = {
      {3,
       {-0.12500603969520846, 0.65283273711033263, -0.43104610011434935, 0.61023124057439204},
       {0.67436642943109482, 0.41310283461084357, -0.63198664331350141},
       {-0.088386129769424268, 0.21687588507231087, -0.3966638627967829, 0.88758690982326871},
       {-0.38653000254758485, -0.68829281474779647, 0.7225830160046085}},
      {4,
       {0.52744700181772575, 0.39286129833453737, -0.33301080227798918, 0.67569480248893687},
       {-0.56005814061427828, 0.80595242925887067, 0.089744694716980433},
       {0.53674201816985212, 0.10715985667089938, 0.71857079761643372, -0.42904636097059312},
       {0.24741801594347912, 2.1362643448655367, 2.4422476440767493}}};
  for (const Case& c : cases) {
    const Eigen::Quaterniond qa(c.qa[0], c.qa[1], c.qa[2], c.qa[3]);
    const Eigen::Quaterniond qb(c.qb[0], c.qb[1], c.qb[2], c.qb[3]);
    PosedPrimitive a{&shapes[6], qa.normalized().toRotationMatrix(), Vec3(c.pa[0], c.pa[1], c.pa[2])};
    PosedPrimitive b{&shapes[c.j], qb.normalized().toRotationMatrix(),
                     Vec3(c.pb[0], c.pb[1], c.pb[2])};
    const ConvexDistanceResult r = ConvexSignedDistance(a, b);
    EXPECT_TRUE(r.converged) << c.j;
    EXPECT_FALSE(r.penetrating_cores) << c.j;
    EXPECT_LE(r.gap, 1e-10) << c.j;
    const double lower = -Support(a, r.normal_W) - Support(b, -r.normal_W);
    EXPECT_NEAR(lower, r.distance, 1e-9) << c.j;
  }
}

// The LGBB case (problems/lgbb_bimese_mach3.yaml) at t ≈ 6.2 s: the booster's capsule deep
// in the orbiter's plume cone (a 244 m frustum), both about 30 km from W's origin. EPA's
// polytope lost consistency to round-off there and its faces multiplied (20,000 after 150
// iterations; the run never returned). Poses and primitives as dumped from that run. The
// answer must come back within the iteration caps, and it must be right: the dual bound at
// the reported normal equals the reported depth, and the penetration depth is bracketed by
// support values in the reported normal (tolerance: EPA's 1e-7 × size ≈ 2e-5 m, ×10).
TEST(ConvexDistanceTest, DeepPlumeOverlapFarFromOriginRegression) {
  PrimitiveProblem cap = testing::CapsuleP(A3(56.57088, 0, 0), A3(-15.3924, 0, 0), 3.6576);
  PrimitiveProblem cone =
      testing::FrustumP(A3(-39.65448, 0, 0), A3(-283.49448, 0, 0), 2.4384, 67.775131082404954);
  const Primitive capsule = CompilePrimitive(cap), plume = CompilePrimitive(cone);
  Matrix3<double> Ra, Rb;
  Ra << 0.75013969551043291, 8.0876663920494717e-16, -0.66127939421965587,
      1.4440283254865489e-16, -1, -1.0592260222966965e-15, -0.66127939421965587,
      6.9907686821099391e-16, -0.75013969551043291;
  Rb << 0.50159079435842002, -1.7770466437435151e-16, 0.8651050080856596,
      2.0712063778352419e-17, 1, 1.9340505752152399e-16, -0.8651050080856596,
      -7.9092086332714865e-17, 0.50159079435842002;
  const Vec3 pa(3405.4638636365262, 1.7875324437527074e-14, -30194.747202540588);
  const Vec3 pb(3474.5434808803411, 8.1393301005520366e-15, -30302.298967493763);
  for (const Vec3& shift : {Vec3(0, 0, 0), Vec3(-3400, 0, 30200)}) {
    const PosedPrimitive a{&capsule, Ra, pa + shift}, b{&plume, Rb, pb + shift};
    const ConvexDistanceResult r = ConvexSignedDistance(a, b);
    ConvexDistanceOptions o;
    EXPECT_LE(r.iterations, o.max_gjk_iterations + o.max_epa_iterations);
    EXPECT_TRUE(r.penetrating_cores);
    EXPECT_TRUE(r.converged);
    EXPECT_LT(r.distance, 0.0);
    const double size = capsule.bounding_radius + plume.bounding_radius;
    const double lower = -Support(a, r.normal_W) - Support(b, -r.normal_W);
    EXPECT_NEAR(lower, r.distance, 1e-6 * size);
    // The same pair near the origin must give the same answer (translation invariance).
    const ConvexDistanceResult near =
        ConvexSignedDistance({&capsule, Ra, pa - pb}, {&plume, Rb, Vec3::Zero()});
    EXPECT_NEAR(near.distance, r.distance, 1e-6 * size);
    EXPECT_LE((near.core_a_W + pb + shift - r.core_a_W).norm(), 1e-3 * size);
  }
}

}  // namespace
}  // namespace sepsim::sim
