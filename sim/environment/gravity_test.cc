#include "sim/environment/gravity.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sim/environment/earth.h"
#include "testing/environment_util.h"

namespace sepsim::sim {
namespace {

constexpr double kFt = 0.3048;  // [m/ft]

std::vector<Vector3<double>> SamplePoints() {
  return {Vector3<double>(6378137.0 + 9144.0, 0.0, 0.0), Vector3<double>(4.1e6, -3.3e6, 3.6e6),
          Vector3<double>(-1.0e6, 2.0e6, -6.2e6), Vector3<double>(0.0, 0.0, 6.4e6),  // north pole
          Vector3<double>(7.0e6, 1.0e6, -0.5e6)};
}

// NESC TM-2015-218675 explicit J2 form (CASES.md), transcribed independently.
Vector3<double> NescJ2(const Vector3<double>& p, double mu, double re, double j2) {
  const double r2 = p.squaredNorm();
  const double r = std::sqrt(r2);
  const double z2 = p.z() * p.z();
  const double k = -mu / (r2 * r);
  const double c = 3.0 * j2 * re * re / (2.0 * r2 * r2);
  return Vector3<double>(k * p.x() * (1.0 - c * (5.0 * z2 - r2)),
                         k * p.y() * (1.0 - c * (5.0 * z2 - r2)),
                         k * p.z() * (1.0 - c * (5.0 * z2 - 3.0 * r2)));
}

// The same formula rearranged: agreement to round-off (|g| ≈ 10 m/s², a few ulp: 1e-14
// relative).
TEST(GravityTest, J2MatchesNescExplicitForm) {
  const ZonalGravityParams params = NescJ2Gravity();
  for (const Vector3<double>& p : SamplePoints()) {
    const Vector3<double> g = ZonalGravity(p, params);
    const Vector3<double> ref = NescJ2(p, params.mu, params.radius, params.j2);
    EXPECT_LT((g - ref).norm(), 1e-14 * ref.norm()) << p.transpose();
  }
}

// Independent evaluation: the perturbing potential of one harmonic,
//   R_n = −μ/r Jn (a/r)^n Pn(sin φ_c)   (Pn from std::legendre, not the library's),
// differentiated by a fourth-order central difference with step 10 m. R_n is at most
// ~7e4 m²/s², so round-off is ~ε·7e4/10 m ≈ 1.5e-15 m/s²; truncation δ⁴ f⁽⁵⁾/30 ≈ 1e-20.
// Tolerance: 1e-9 of the harmonic's own acceleration (≥ 1e-5 m/s² for J3, J4) — far
// below any term's size, so a wrong coefficient in any term would fail.
double PerturbingPotential(const Vector3<double>& p, double mu, double a, int n, double jn) {
  const double r = p.norm();
  return -mu / r * jn * std::pow(a / r, n) * std::legendre(n, p.z() / r);
}

Vector3<double> NumericalGradient(const Vector3<double>& p, double mu, double a, int n, double jn) {
  const double d = 10.0;  // [m]
  Vector3<double> grad;
  for (int i = 0; i < 3; ++i) {
    auto at = [&](double s) {
      Vector3<double> q = p;
      q[i] += s;
      return PerturbingPotential(q, mu, a, n, jn);
    };
    grad[i] = (8.0 * (at(d) - at(-d)) - (at(2 * d) - at(-2 * d))) / (12.0 * d);
  }
  return grad;
}

TEST(GravityTest, EachZonalHarmonicMatchesNumericalGradientOfPotential) {
  const ZonalGravityParams egm = Egm96ZonalGravity();
  const double jn[5] = {0, 0, egm.j2, egm.j3, egm.j4};
  double worst[5] = {0, 0, 0, 0, 0};
  for (int n = 2; n <= 4; ++n) {
    ZonalGravityParams only = egm;
    only.j2 = n == 2 ? egm.j2 : 0.0;
    only.j3 = n == 3 ? egm.j3 : 0.0;
    only.j4 = n == 4 ? egm.j4 : 0.0;
    for (const Vector3<double>& p : SamplePoints()) {
      const Vector3<double> g_n = ZonalGravity(p, only) - InverseSquareGravity(p, egm.mu);
      const Vector3<double> ref = NumericalGradient(p, egm.mu, egm.radius, n, jn[n]);
      EXPECT_LT((g_n - ref).norm(), 1e-9 * ref.norm()) << "J" << n << " at " << p.transpose();
      worst[n] = std::max(worst[n], (g_n - ref).norm() / ref.norm());
    }
  }
  std::printf("  zonal vs numerical gradient, max rel. err: J2 %.1e, J3 %.1e, J4 %.1e\n", worst[2],
              worst[3], worst[4]);
  // All three together, and the potential the library exposes (same tolerance, relative
  // to μ/r, the potential's size).
  for (const Vector3<double>& p : SamplePoints()) {
    Vector3<double> ref = InverseSquareGravity(p, egm.mu);
    double u_ref = egm.mu / p.norm();
    for (int n = 2; n <= 4; ++n) {
      ref += NumericalGradient(p, egm.mu, egm.radius, n, jn[n]);
      u_ref += PerturbingPotential(p, egm.mu, egm.radius, n, jn[n]);
    }
    EXPECT_LT((ZonalGravity(p, egm) - ref).norm(), 1e-12 * ref.norm());
    EXPECT_NEAR(ZonalPotential(p, egm), u_ref, 1e-14 * u_ref);
  }
}

// NESC case 1 at t = 0 (CASES.md): gravitation along local down at the equator, 30000 ft,
// is 32.10653595 ft/s² with the NESC constants. The reference has 10 significant digits:
// tolerance half a unit of the last, 5e-9 ft/s².
TEST(GravityTest, NescLocalGravityAtEquator30000Ft) {
  const EarthParams earth = Wgs84Earth();
  const Vector3<double> p = EcefFromGeodetic(0.0, 0.0, 30000.0 * kFt, earth);
  const Vector3<double> g = ZonalGravity(p, NescJ2Gravity());
  const Matrix3<double> R_EN = RotationEcefFromNed(0.0, 0.0);
  const double g_down = (R_EN.transpose() * g)[2];
  EXPECT_NEAR(g_down / kFt, 32.10653595, 5e-9);
  std::printf("  NESC local gravity: %.11f ft/s^2 (reference 32.10653595)\n", g_down / kFt);
}

TEST(GravityTest, InverseSquareAndConstant) {
  const double mu = 3.986004418e14;
  const Vector3<double> p(3.0e6, -4.0e6, 5.0e6);
  const Vector3<double> g = InverseSquareGravity(p, mu);
  EXPECT_NEAR(g.norm(), mu / p.squaredNorm(), 1e-15 * g.norm());
  EXPECT_LT((g.normalized() + p.normalized()).norm(), 1e-15);
  const Vector3<double> g0 = ConstantGravity<double>(9.80665, Vector3<double>::UnitZ());
  EXPECT_EQ(g0, Vector3<double>(0, 0, 9.80665));
  const Vector3<Jet8> g0j = ConstantGravity<Jet8>(9.80665, Vector3<double>::UnitZ());
  EXPECT_EQ(g0j[2].a, 9.80665);
  EXPECT_TRUE(g0j[2].v.isZero());
}

Eigen::Matrix3d Jacobian(const Vector3<Jet8>& v) {
  Eigen::Matrix3d J;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) J(i, j) = v[i].v[j];
  return J;
}

Vector3<Jet8> Seeded(const Vector3<double>& p) {
  return Vector3<Jet8>(Jet8(p[0], 0), Jet8(p[1], 1), Jet8(p[2], 2));
}

// Gravity gradient vs central differences, step 10 m: truncation (δ/r)² ≈ 2e-12,
// round-off ε|g|/δ ≈ 2e-16 against entries of ~1e-6 1/s² (~2e-10 relative). Tolerance
// 1e-7 of the Jacobian's norm. The gradient of point-mass gravity is also symmetric and
// trace-free (Laplace), which checks it exactly.
TEST(GravityTest, JetGradientMatchesCentralDifferences) {
  const ZonalGravityParams egm = Egm96ZonalGravity();
  for (const Vector3<double>& p : SamplePoints()) {
    const Eigen::Matrix3d J = Jacobian(ZonalGravity(Seeded(p), egm));
    Eigen::Matrix3d fd;
    for (int j = 0; j < 3; ++j) {
      Vector3<double> dp = Vector3<double>::Zero();
      dp[j] = 10.0;
      fd.col(j) = (ZonalGravity(Vector3<double>(p + dp), egm) -
                   ZonalGravity(Vector3<double>(p - dp), egm)) /
                  20.0;
    }
    EXPECT_LT((J - fd).norm(), 1e-7 * J.norm()) << p.transpose();
    // Gravity is a gradient field (symmetric Jacobian) and harmonic outside the masses.
    EXPECT_LT((J - J.transpose()).norm(), 1e-12 * J.norm());
    EXPECT_LT(std::abs(J.trace()), 1e-12 * J.norm());
  }
}

// Zero position (singular): value 0 and derivatives finite (zero), not NaN; on the pole
// the zonal formula has no singularity.
TEST(GravityTest, NoNanDerivativesAtSingularPoints) {
  const Vector3<Jet8> zero = Seeded(Vector3<double>::Zero());
  for (const Jet8& c : ZonalGravity(zero, Egm96ZonalGravity())) EXPECT_TRUE(IsFiniteScalar(c));
  for (const Jet8& c : InverseSquareGravity(zero, 3.986e14)) EXPECT_TRUE(IsFiniteScalar(c));
  EXPECT_TRUE(IsFiniteScalar(ZonalPotential(zero, Egm96ZonalGravity())));
  const Vector3<Jet8> pole = Seeded(Vector3<double>(0.0, 0.0, -6.36e6));
  for (const Jet8& c : ZonalGravity(pole, Egm96ZonalGravity())) EXPECT_TRUE(IsFiniteScalar(c));
}

// Appendix B, Eq. B-3. Checks: g0 at h = 0 and V = 0; the inverse-square law with
// μ = g0 R0²; zero at circular orbital speed; the paper's own figure, "the contribution of
// 7,937 fps at 11.5 degree is approximately 2.9 ft/sec²" at 150,000 ft (a two-digit
// figure: ±0.05 ft/s²).
TEST(GravityTest, CentrifugalReliefAppendixB) {
  const CentrifugalReliefGravityParams params;
  EXPECT_NEAR(params.g0, 32.169 * kFt, 1e-15);
  EXPECT_DOUBLE_EQ(CentrifugalReliefGravity(0.0, 0.0, 0.0, params), params.g0);
  const double h = 150000.0 * kFt;
  const double r = params.radius + h;
  const double mu = params.g0 * params.radius * params.radius;
  EXPECT_NEAR(CentrifugalReliefGravity(h, 0.0, 0.3, params), mu / (r * r), 1e-14);
  const double v_circular = std::sqrt(mu / r);
  EXPECT_NEAR(CentrifugalReliefGravity(h, v_circular, 0.0, params), 0.0, 1e-14);
  const double relief = CentrifugalReliefGravity(h, 0.0, 0.0, params) -
                        CentrifugalReliefGravity(h, 7937.0 * kFt, 11.5 * M_PI / 180.0, params);
  EXPECT_NEAR(relief / kFt, 2.9, 0.05);
  // Jet derivatives in (h, V, γ) vs central differences (smooth; steps 1 m, 1e-3 m/s,
  // 1e-6 rad; tolerance 1e-6 relative to each partial, as in the atmosphere tests).
  const double x[3] = {h, 2400.0, 0.2};
  const double steps[3] = {1.0, 1e-3, 1e-6};
  const Jet8 gj = CentrifugalReliefGravity(Jet8(x[0], 0), Jet8(x[1], 1), Jet8(x[2], 2), params);
  for (int j = 0; j < 3; ++j) {
    double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]};
    xp[j] += steps[j];
    xm[j] -= steps[j];
    const double fd = (CentrifugalReliefGravity(xp[0], xp[1], xp[2], params) -
                       CentrifugalReliefGravity(xm[0], xm[1], xm[2], params)) /
                      (2.0 * steps[j]);
    EXPECT_NEAR(gj.v[j], fd, 1e-6 * std::abs(fd)) << j;
  }
}

}  // namespace
}  // namespace sepsim::sim
