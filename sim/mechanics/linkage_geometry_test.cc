#include "sim/mechanics/linkage_geometry.h"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>

#include "sim/core/rotation.h"

namespace sepsim::mechanics {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Figure A-1 check geometry: L1 = 8, L2 = 18, LC = 10, LA = 20 (lengths in any unit).
LinkageGeometry<double> FigureA1() { return {18.0, 20.0, 10.0, -3.0, 1.5}; }
constexpr double kL1 = 8.0;

TEST(LinkageGeometry, FigureA1SatisfiesLoopClosureA2A3A4) {
  // Rounding in sums of terms of size ~20 and ~900 is ~1e-14 and ~1e-13;
  // 1e-12 is the required bound, with margin.
  for (int deg = 0; deg <= 30; ++deg) {
    const double theta = deg * kDeg;
    const LinkageSolution<double> s = SolveLinkage(theta, kL1, FigureA1());
    // θ = 0 is the change point where all pivots are collinear (8 + 20 = 10 + 18).
    EXPECT_EQ(s.status, deg == 0 ? LinkageStatus::kDeadPoint : LinkageStatus::kOk) << deg;
    const Vector3<double> res = LoopClosureResiduals(theta, kL1, s.beta, s.gamma, FigureA1());
    EXPECT_LT(res.cwiseAbs().maxCoeff(), 1e-12) << "theta = " << deg << " deg";
    // The pivot positions close the loop too: |Q2 − P2| = L2.
    EXPECT_NEAR((s.p_P1Q2_K - s.p_P1P2_K).norm(), 18.0, 1e-12);
    EXPECT_NEAR(s.p_P1Q1_K.norm(), kL1, 1e-12);
  }
}

TEST(LinkageGeometry, MatchesEqA6MinusRadicalAndEqA8) {
  // A-6 divides by sin θ: at θ ≥ 1° its cancellation costs < 2 digits, so 1e-12 rad.
  for (int deg = 1; deg <= 30; ++deg) {
    const double theta = deg * kDeg;
    const LinkageSolution<double> s = SolveLinkage(theta, kL1, FigureA1());
    EXPECT_NEAR(s.beta, BetaByEqA6(theta, kL1, FigureA1()), 1e-12) << deg;
    EXPECT_NEAR(std::cos(s.gamma), CosGammaByEqA8(theta, kL1, s.beta, FigureA1()), 1e-12);
    const LinkageSolution<double> p =
        SolveLinkage(theta, kL1, FigureA1(), LinkageBranch::kPlusRadical);
    EXPECT_NEAR(p.beta, BetaByEqA6(theta, kL1, FigureA1(), LinkageBranch::kPlusRadical), 1e-12);
  }
}

TEST(LinkageGeometry, BranchesBehaveAsFigureA1Describes) {
  // "Minus the radical gives the desired solution. Plus the radical is the solution for an
  // initially decreasing β and a rather limited β range."
  double minus_prev = -1.0, plus_prev = 1.0;
  for (int deg = 0; deg <= 30; ++deg) {
    const double theta = deg * kDeg;
    const double minus = SolveLinkage(theta, kL1, FigureA1()).beta;
    const double plus = SolveLinkage(theta, kL1, FigureA1(), LinkageBranch::kPlusRadical).beta;
    EXPECT_GT(minus, minus_prev);
    EXPECT_LT(plus, plus_prev);
    EXPECT_GT(plus, -5.0 * kDeg);  // computed range: 0 … −3.75° at θ = 30°
    minus_prev = minus;
    plus_prev = plus;
  }
  EXPECT_GT(minus_prev, 100.0 * kDeg);  // 111.3° at θ = 30°
}

TEST(LinkageGeometry, EqA6TendsToEqA7AsThetaTendsToZero) {
  // Two geometries: Figure A-1 (β(0) = 0, the change point) and one with L2 = 17
  // (β(0) = acos(0.78125) = 38.6°). Taylor: A6(θ) − A7 = β'(0) θ + O(θ²); β'(0) from the
  // Jet of SolveLinkage at θ = 0 (at the change point, the minus branch slope at 0⁺ is
  // extrapolated from small θ instead). Bound 10 θ²: β'' is O(1) here (|β''| < 5 by sampling);
  // A-6's cancellation error at θ = 1e-3 is ~ε/θ ≈ 2e-13, far below 10 θ² = 1e-5.
  LinkageGeometry<double> g17 = FigureA1();
  g17.l2 = 17.0;
  const double beta0_17 = BetaByEqA7(kL1, g17);
  EXPECT_NEAR(beta0_17, std::acos(0.78125), 1e-15);
  EXPECT_NEAR(SolveLinkage(0.0, kL1, g17).beta, beta0_17, 1e-15);
  EXPECT_EQ(SolveLinkage(0.0, kL1, g17).status, LinkageStatus::kOk);
  EXPECT_NEAR(BetaByEqA7(kL1, FigureA1()), 0.0, 1e-7);  // acos(1 − ε): √(2ε) ≈ 2e-8

  const Jet8 th0(0.0, 0);
  const LinkageGeometry<Jet8> g17j{Jet8(17.0), Jet8(20.0), Jet8(10.0), Jet8(-3.0), Jet8(1.5)};
  const double slope17 = SolveLinkage(th0, Jet8(kL1), g17j).beta.v[0];
  // One-sided slope at the change point, Richardson-extrapolated from β(h)/h (β(0) = 0);
  // its error is O(h²) ≈ 1e-6 at h = 1e-3. Hand value: ψ' = LA/(LA − LC) = 2 plus
  // α' = √(−f'(1)/2)/R(0) = √28800/80 = 3/√2, f(cos θ) = P² + Q² − R².
  auto beta_a1 = [&](double t) { return SolveLinkage(t, kL1, FigureA1()).beta; };
  const double slope_a1 = 2 * beta_a1(5e-4) / 5e-4 - beta_a1(1e-3) / 1e-3;
  EXPECT_NEAR(slope_a1, 2.0 + 3.0 / std::sqrt(2.0), 1e-5);
  for (double theta : {1e-2, 3e-3, 1e-3}) {
    EXPECT_NEAR(BetaByEqA6(theta, kL1, g17) - beta0_17, slope17 * theta, 10 * theta * theta);
    EXPECT_NEAR(BetaByEqA6(theta, kL1, FigureA1()), slope_a1 * theta, 10 * theta * theta);
  }
}

TEST(LinkageGeometry, LcZeroMatchesEqA9AndIsTheLimitOfTheSwingBar) {
  LinkageGeometry<double> g = FigureA1();
  g.lc = 0.0;
  g.l2 = 15.0;  // triangle 8, 15, 20
  for (int deg = 0; deg <= 30; deg += 5) {
    const double theta = deg * kDeg;
    const LinkageSolution<double> s = SolveLinkage(theta, kL1, g);
    ASSERT_EQ(s.status, LinkageStatus::kOk);
    EXPECT_NEAR(s.beta, BetaByEqA9(theta, kL1, g.l2, g.la), 1e-14);
    if (deg > 0) {
      EXPECT_NEAR(BetaByEqA6(theta, kL1, g), s.beta, 1e-12);  // general A-6 at LC = 0
    }
    // The general swing-bar path (LC > 0) is continuous into LC = 0: dβ/dLC is O(1), so
    // LC = 1e-9 moves β by ~1e-9; 1e-8 leaves a factor 10.
    LinkageGeometry<double> g_small = g;
    g_small.lc = 1e-9;
    EXPECT_NEAR(SolveLinkage(theta, kL1, g_small).beta, s.beta, 1e-8);
    EXPECT_LT(LoopClosureResiduals(theta, kL1, s.beta, s.gamma, g).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(LinkageGeometry, PivotPositionsAndXhiZhi) {
  // Simple hinge: LC = 0 and L1 fixed make L1, L2, LA a rigid triangle, so the auxiliary
  // mass centre is fixed in auxiliary axes relative to P1: XHI, ZHI independent of θ.
  LinkageGeometry<double> g = FigureA1();
  g.lc = 0.0;
  g.l2 = 15.0;
  const LinkageSolution<double> s0 = SolveLinkage(0.0, kL1, g);
  for (int deg = 0; deg <= 30; deg += 3) {
    const double theta = deg * kDeg;
    const LinkageSolution<double> s = SolveLinkage(theta, kL1, g);
    EXPECT_NEAR(s.xhi, s0.xhi, 1e-13);
    EXPECT_NEAR(s.zhi, s0.zhi, 1e-13);
    // p_P1Ao_K is (XHI, 0, −ZHI) rotated into K.
    const Vector3<double> p = RotY(theta) * Vector3<double>(s.xhi, 0.0, -s.zhi);
    EXPECT_LT((p - s.p_P1Ao_K).norm(), 1e-13);
    // Q1 sits at (x_q1, z_q1) from the mass centre in auxiliary axes.
    const Vector3<double> q1_A = RotY(theta).transpose() * (s.p_P1Q1_K - s.p_P1Ao_K);
    EXPECT_LT((q1_A - Vector3<double>(g.x_q1, 0.0, g.z_q1)).norm(), 1e-13);
    // Q2 is LA along auxiliary +x from Q1.
    const Vector3<double> q2_A = RotY(theta).transpose() * (s.p_P1Q2_K - s.p_P1Q1_K);
    EXPECT_LT((q2_A - Vector3<double>(g.la, 0.0, 0.0)).norm(), 1e-13);
  }
  // Hand value at θ = 0: cos β = (15² − 8² − 20²)/(2·8·20) = −0.746875 …
  const double cb = -239.0 / 320.0;
  EXPECT_NEAR(s0.xhi, kL1 * cb - g.x_q1, 1e-13);
  EXPECT_NEAR(s0.zhi, kL1 * std::sqrt(1 - cb * cb) + g.z_q1, 1e-13);
}

// Central differences of a double function; step 1e-6 on O(1)–O(10) arguments: truncation
// ~h²·|f'''| ≈ 1e-12, rounding ~ε|f|/h ≈ 1e-9 for |f| ~ 2 rad. Tolerance 1e-7.
double CentralDiff(const std::function<double(double)>& f, double x) {
  const double h = 1e-6;
  return (f(x + h) - f(x - h)) / (2 * h);
}

TEST(LinkageGeometry, JetDerivativesMatchCentralDifferences) {
  for (double deg : {0.0, 5.0, 17.0, 30.0}) {
    // At θ = 0 use L2 = 17 (the Figure A-1 point θ = 0 is a dead point).
    const double l2 = deg == 0.0 ? 17.0 : 18.0;
    const double theta = deg * kDeg;
    const LinkageGeometry<Jet8> gj{Jet8(l2, 2), Jet8(20.0, 3), Jet8(10.0, 4), Jet8(-3.0),
                                   Jet8(1.5)};
    const LinkageSolution<Jet8> s = SolveLinkage(Jet8(theta, 0), Jet8(kL1, 1), gj);
    auto g_of = [&](double dl2, double dla, double dlc) {
      return LinkageGeometry<double>{l2 + dl2, 20.0 + dla, 10.0 + dlc, -3.0, 1.5};
    };
    using Sol = LinkageSolution<double>;
    const std::function<Sol(double, double, double, double, double)> solve =
        [&](double th, double l1, double a, double b, double c) {
          return SolveLinkage(th, l1, g_of(a, b, c));
        };
    const double tol = 1e-7;
    EXPECT_NEAR(s.beta.v[0], CentralDiff([&](double x) { return solve(x, kL1, 0, 0, 0).beta; },
                                         theta), tol);
    EXPECT_NEAR(s.beta.v[1], CentralDiff([&](double x) { return solve(theta, x, 0, 0, 0).beta; },
                                         kL1), tol);
    EXPECT_NEAR(s.beta.v[2], CentralDiff([&](double x) { return solve(theta, kL1, x, 0, 0).beta; },
                                         0.0), tol);
    EXPECT_NEAR(s.beta.v[3], CentralDiff([&](double x) { return solve(theta, kL1, 0, x, 0).beta; },
                                         0.0), tol);
    EXPECT_NEAR(s.beta.v[4], CentralDiff([&](double x) { return solve(theta, kL1, 0, 0, x).beta; },
                                         0.0), tol);
    EXPECT_NEAR(s.gamma.v[0],
                CentralDiff([&](double x) { return solve(x, kL1, 0, 0, 0).gamma; }, theta), tol);
    EXPECT_NEAR(s.zhi.v[1],
                CentralDiff([&](double x) { return solve(theta, x, 0, 0, 0).zhi; }, kL1), tol);
    EXPECT_NEAR(s.xhi.v[0],
                CentralDiff([&](double x) { return solve(x, kL1, 0, 0, 0).xhi; }, theta), tol);
  }
}

TEST(LinkageGeometry, DerivativesAreFiniteAtTheDeadPoint) {
  const LinkageGeometry<Jet8> gj{Jet8(18.0, 2), Jet8(20.0, 3), Jet8(10.0, 4), Jet8(-3.0),
                                 Jet8(1.5)};
  const LinkageSolution<Jet8> s = SolveLinkage(Jet8(0.0, 0), Jet8(kL1, 1), gj);
  EXPECT_EQ(s.status, LinkageStatus::kDeadPoint);
  EXPECT_EQ(s.assembly_margin, 0.0);
  EXPECT_TRUE(IsFiniteScalar(s.beta));
  EXPECT_TRUE(IsFiniteScalar(s.gamma));
  EXPECT_TRUE(IsFiniteScalar(s.xhi));
  EXPECT_TRUE(IsFiniteScalar(s.zhi));
}

TEST(LinkageGeometry, RejectsParallelogramNoAssemblyDeadPointAndBadLengths) {
  // Parallelogram: LA = LC = 10, L1 = L2 = 8.
  LinkageGeometry<double> par{8.0, 10.0, 10.0, 0.0, 1.0};
  LinkageCheck c = CheckLinkageAssembly(par, 8.0, 0.0, 20 * kDeg);
  EXPECT_EQ(c.status, LinkageStatus::kParallelogram);
  EXPECT_NE(c.message.find("parallelogram"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("L1 = 8 m, L2 = 8 m, LA = 10 m, LC = 10 m"), std::string::npos)
      << c.message;
  EXPECT_NE(c.message.find("undetermined"), std::string::npos) << c.message;
  par.l2 = 9.0;
  EXPECT_NE(CheckLinkageAssembly(par, 8.0, 0.0, 0.0).message.find("impossible"),
            std::string::npos);

  // No assembly: L2 = 40 > L1 + LA + LC … the loop cannot close at θ = 0.
  LinkageGeometry<double> far = FigureA1();
  far.l2 = 40.0;
  c = CheckLinkageAssembly(far, kL1, 0.0, 30 * kDeg);
  EXPECT_EQ(c.status, LinkageStatus::kNoAssembly);
  EXPECT_NE(c.message.find("no assembly"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("L2 = 40 m"), std::string::npos) << c.message;
  EXPECT_NE(c.message.find("THETA = 0 deg"), std::string::npos) << c.message;

  // Assembles at θ = 0 but not by THETAR = 60°: found at the upper end of the range.
  LinkageGeometry<double> g17 = FigureA1();
  g17.l2 = 17.0;
  EXPECT_TRUE(CheckLinkageAssembly(g17, kL1, 0.0, 30 * kDeg).ok());
  c = CheckLinkageAssembly(g17, kL1, 0.0, 170 * kDeg);
  EXPECT_EQ(c.status, LinkageStatus::kNoAssembly);
  EXPECT_NE(c.message.find("THETA = 170 deg"), std::string::npos) << c.message;

  // The end-point test is exact: dense sampling agrees on a range of L2.
  for (double l2 : {12.0, 14.0, 17.0, 18.5, 21.0, 25.0}) {
    LinkageGeometry<double> g = FigureA1();
    g.l2 = l2;
    bool all = true;
    for (int i = 0; i <= 600; ++i) {
      const LinkageStatus s = SolveLinkage(i * 0.1 * kDeg, kL1, g).status;
      all = all && (s == LinkageStatus::kOk);
    }
    EXPECT_EQ(CheckLinkageAssembly(g, kL1, 0.0, 60 * kDeg).ok(), all) << "L2 = " << l2;
  }

  // Figure A-1 at θ = 0 is a dead point: rejected with its own message.
  c = CheckLinkageAssembly(FigureA1(), kL1, 0.0, 30 * kDeg);
  EXPECT_EQ(c.status, LinkageStatus::kDeadPoint);
  EXPECT_NE(c.message.find("dead point"), std::string::npos) << c.message;
  EXPECT_TRUE(CheckLinkageAssembly(FigureA1(), kL1, 1 * kDeg, 30 * kDeg).ok());

  // Lengths.
  c = CheckLinkageAssembly(FigureA1(), 0.0, 0.0, 0.0);
  EXPECT_EQ(c.status, LinkageStatus::kInvalidLength);
  EXPECT_NE(c.message.find("L1 = 0 m"), std::string::npos) << c.message;
  EXPECT_EQ(SolveLinkage(0.1, -1.0, FigureA1()).status, LinkageStatus::kInvalidLength);
}

}  // namespace
}  // namespace sepsim::mechanics
