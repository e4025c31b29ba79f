// Self-checks that make the minimal-coordinate references trustworthy on their own:
// closed forms, conservation/work balances, Newton–Euler consistency of the reported
// reactions, hand statics, and limits that connect the models.
//
// Numbers: the first paper's staging case (Table 3) in SI — core 485,397 lb,
// Iyy 10.02e6 slug ft²; auxiliary 94,860 lb, Iyy 4.92e6 slug ft²; two nozzles of
// 400,400 lbf. Pivot positions are not in the paper; ours are plausible placeholders.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "tests/reference/planar_pinned_pair.h"

namespace sepsim::reference {
namespace {

constexpr double kLb = 0.45359237, kSlugFt2 = 1.3558179483, kLbf = 4.4482216152605;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

PinnedPairModel StagingHinge(CoreAttitude attitude) {
  PinnedPairModel m;
  m.core = {485397.0 * kLb, 10.02e6 * kSlugFt2};
  m.aux = {94860.0 * kLb, 4.92e6 * kSlugFt2};
  // Aft of and above the core CG (auxiliary on top). A larger offset makes the free core
  // pitch so much that θ runs negative and never reaches θR.
  m.p_CoP_C = Vector2(-12.0, -1.0);
  m.p_AoH_A = Vector2(-15.0, 2.5);   // aft of and below (towards the core) the aux CG
  m.thrust = 2.0 * 400400.0 * kLbf;
  m.core_attitude = attitude;
  m.release_angle = 10.0 * kDeg;  // the paper's staging release angle
  return m;
}

PinnedPairModel StagingLinkage(CoreAttitude attitude, double l1dd) {
  PinnedPairModel m = StagingHinge(attitude);
  m.linkage = ActuatedLinkage{3.0, 0.0, l1dd, 8.0, 6.0, Vector2(-15.0, -0.5)};
  m.release_angle = 20.0 * kDeg;
  return m;
}

// Largest |KE − KE0 − W| over a run, relative to the largest |W|.
double EnergyDefect(const PairRun& run) {
  double worst = 0.0, scale = 0.0;
  const double ke0 = run.samples.front().kinetic_energy;
  for (const PairSample& s : run.samples) {
    const double w = s.thrust_work + s.actuator_work;
    worst = std::max(worst, std::abs(s.kinetic_energy - ke0 - w));
    scale = std::max(scale, std::abs(s.thrust_work) + std::abs(s.actuator_work));
  }
  return worst / scale;
}

TEST(PinnedPairReference, HeldCoreMatchesTheOneEquationFormAndItsEnergyIntegral) {
  const PinnedPairModel m = StagingHinge(CoreAttitude::kHeld);
  const PairRun run = SimulatePinnedPair(m, {}, 4.0, 1e-3);
  ASSERT_TRUE(std::isfinite(run.release_time));
  int checked = 0;
  for (const PairSample& s : run.samples) {
    if (!s.attached) continue;
    // Step 7 (4×4 Lagrange, solved numerically) vs step 8 (closed form): same equation,
    // so only rounding of the 3×3 solve separates them (~1e-16 relative).
    EXPECT_NEAR(s.theta_ddot, HeldHingeThetaDdot(m, s.theta), 1e-12);
    // Energy integral: RK4 at h = 1e-3 s with ω ≈ 0.8 rad/s: error ~ (ωh)⁴ ω t ≈ 1e-12.
    EXPECT_NEAR(s.theta_dot, HeldHingeRateFromRest(m, s.theta), 1e-10);
    ++checked;
  }
  EXPECT_GT(checked, 100);
  EXPECT_NEAR(run.samples[0].theta_ddot,
              HeldHingeOmegaSquared(m) * std::sin(HeldHingeDelta(m)), 1e-14);
}

TEST(PinnedPairReference, SmallAngleLinearisationMatchesCosh) {
  // Hinge almost on the auxiliary axis: δ = 1e-3 rad. θ ≈ δ (cosh ωt − 1) while
  // φ = θ + δ ≤ 0.02: dropping φ³/6 from sin φ changes φ̈ by ≤ φ²/6 ≈ 7e-5 relative, and
  // the response error accumulates to about that relative size; bound 2e-4.
  PinnedPairModel m = StagingHinge(CoreAttitude::kHeld);
  m.p_AoH_A = Vector2(-15.0, 15.0 * std::tan(1e-3));
  m.release_angle = 0.019;
  const PairRun run = SimulatePinnedPair(m, {}, 20.0, 1e-3);
  const double w = std::sqrt(HeldHingeOmegaSquared(m)), d = HeldHingeDelta(m);
  ASSERT_NEAR(d, 1e-3, 1e-15);
  int checked = 0;
  for (const PairSample& s : run.samples) {
    if (!s.attached || s.t == 0.0) continue;
    const double lin = d * (std::cosh(w * s.t) - 1.0);
    EXPECT_NEAR(s.theta / lin, 1.0, 2e-4) << "t = " << s.t;
    ++checked;
  }
  EXPECT_GT(checked, 1000);
}

TEST(PinnedPairReference, WorkOfThrustEqualsKineticEnergyChangeThroughRelease) {
  // RK4 error is O(h⁴): halving h must shrink the defect ~16×; both runs must be tiny.
  for (CoreAttitude att : {CoreAttitude::kFree, CoreAttitude::kHeld}) {
    const PinnedPairModel m = StagingHinge(att);
    // The free core pitches too (θ first dips below 0), so it releases later: 6 s.
    const PairRun r1 = SimulatePinnedPair(m, {}, 6.0, 2e-2);
    const PairRun r2 = SimulatePinnedPair(m, {}, 6.0, 1e-2);
    ASSERT_TRUE(std::isfinite(r1.release_time));
    const double d1 = EnergyDefect(r1), d2 = EnergyDefect(r2);
    EXPECT_LT(d2, 1e-9);
    // Ratio 16 in theory; > 8 leaves room for the partial step at the release.
    if (d2 > 1e-14) {
      EXPECT_GT(d1 / d2, 8.0) << d1 << " " << d2;
    }
    std::printf("hinge (%s core): energy defect %.2e (h = 2e-2 s), %.2e (h = 1e-2 s)\n",
                att == CoreAttitude::kFree ? "free" : "held", d1, d2);
  }
}

TEST(PinnedPairReference, MomentumChangesOnlyByTheThrustImpulse) {
  for (CoreAttitude att : {CoreAttitude::kFree, CoreAttitude::kHeld}) {
    const PinnedPairModel m = StagingHinge(att);
    const PairRun run = SimulatePinnedPair(m, {}, 6.0, 1e-2);
    ASSERT_TRUE(std::isfinite(run.release_time));
    const PairSample& s0 = run.samples.front();
    // Scales: the largest impulse and angular momentum of the run (both start at zero).
    double pscale = 0.0, hscale = 0.0;
    for (const PairSample& s : run.samples) {
      pscale = std::max(pscale, s.thrust_impulse.norm());
      hscale = std::max({hscale, std::abs(s.angular_momentum), std::abs(s.external_angular_impulse)});
    }
    double pworst = 0.0, hworst = 0.0;
    for (const PairSample& s : run.samples) {
      pworst = std::max(pworst, (s.momentum - s0.momentum - s.thrust_impulse).norm() / pscale);
      hworst = std::max(hworst, std::abs(s.angular_momentum - s0.angular_momentum -
                                         s.external_angular_impulse) / hscale);
    }
    // Momenta are linear in the velocities but not in the angles, so RK4 keeps the balances
    // only to its truncation error, measured to fall 16× per halving of h (≈ 1e-11 here).
    EXPECT_LT(pworst, 1e-10);
    EXPECT_LT(hworst, 1e-10);
    std::printf("hinge (%s core): momentum defect %.2e, angular momentum defect %.2e\n",
                att == CoreAttitude::kFree ? "free" : "held", pworst, hworst);
  }
}

TEST(PinnedPairReference, NoExternalForceConservesEverythingAcrossRelease) {
  PinnedPairModel m = StagingHinge(CoreAttitude::kFree);
  m.thrust = 0.0;
  PairInitialState x0;
  x0.v_c = Vector2(100.0, 3.0);
  x0.theta_dot = 20.0 * kDeg;  // the paper's release rate, here as an initial rate
  x0.w_c = -1.0 * kDeg;
  const PairRun run = SimulatePinnedPair(m, x0, 3.0, 1e-2);
  ASSERT_TRUE(std::isfinite(run.release_time));
  const PairSample& s0 = run.samples.front();
  for (const PairSample& s : run.samples) {
    // RK4 truncation at h = 1e-2 s, rates ≤ 0.35 rad/s: ≲ 1e-12 relative.
    EXPECT_LT((s.momentum - s0.momentum).norm() / s0.momentum.norm(), 1e-11);
    EXPECT_NEAR(s.angular_momentum / s0.angular_momentum, 1.0, 1e-11);
    EXPECT_NEAR(s.kinetic_energy / s0.kinetic_energy, 1.0, 1e-11);
  }
}

TEST(PinnedPairReference, ReactionsSatisfyNewtonEulerOfBothBodies) {
  // F_P = Ma a_a is the definition; the core's translation and both bodies' rotation
  // equations are independent checks of the Lagrange equations. Rounding only: 1e-9
  // relative to the thrust (forces) and to thrust × 20 m (moments).
  for (const PinnedPairModel& m : {StagingHinge(CoreAttitude::kFree),
                                   StagingHinge(CoreAttitude::kHeld),
                                   StagingLinkage(CoreAttitude::kFree, 0.4)}) {
    const PairRun run = SimulatePinnedPair(m, {}, 5.0, 1e-2);
    for (const PairSample& s : run.samples) {
      if (!s.attached) continue;
      const Vector2 e(std::cos(s.phi_c), -std::sin(s.phi_c));
      const Vector2 core = m.core.mass * s.a_c - (m.thrust * e - s.f_joint);
      EXPECT_LT(core.norm(), 1e-9 * m.thrust);
      auto cross = [](const Vector2& a, const Vector2& b) { return a[1] * b[0] - a[0] * b[1]; };
      const double mc = m.core.inertia * s.alpha_c -
                        (cross(s.r_p - s.r_c, -s.f_joint) + s.core_torque);
      const double ma = m.aux.inertia * s.alpha_a - cross(s.r_p - s.r_a, s.f_joint);
      EXPECT_LT(std::abs(mc), 2e-8 * m.thrust);
      EXPECT_LT(std::abs(ma), 2e-8 * m.thrust);
      // Core-axes reaction is the inertial one rotated by −φc.
      EXPECT_NEAR(s.f_joint_C.norm(), s.f_joint.norm(), 1e-9 * m.thrust);
    }
  }
}

TEST(PinnedPairReference, ReportedAccelerationsAreDerivativesOfReportedVelocities) {
  // Central differences of samples h = 1e-3 s apart: error h²/6 |jerk| ≲ 1e-6 m/s² here
  // (jerk ~ accelerations × ω², ω ~ 1 rad/s); 1e-5 leaves a factor 10.
  const PinnedPairModel m = StagingLinkage(CoreAttitude::kFree, 0.4);
  const PairRun run = SimulatePinnedPair(m, {}, 1.0, 1e-3);
  for (size_t i = 1; i + 1 < run.samples.size(); i += 50) {
    const PairSample &a = run.samples[i - 1], &s = run.samples[i], &b = run.samples[i + 1];
    if (!a.attached || !b.attached || b.t - a.t < 1.5e-3) continue;
    const double dt = b.t - a.t;
    EXPECT_LT(((b.v_a - a.v_a) / dt - s.a_a).norm(), 1e-5) << s.t;
    EXPECT_LT(((b.v_c - a.v_c) / dt - s.a_c).norm(), 1e-5) << s.t;
    EXPECT_NEAR((b.w_a - a.w_a) / dt, s.alpha_a, 1e-6);
    EXPECT_NEAR((b.theta_dot - a.theta_dot) / dt, s.theta_ddot, 1e-6);
  }
}

TEST(PinnedPairReference, FreeCoreTendsToHeldCoreAsCoreInertiaGrows) {
  // The core pitch excursion, and with it θ_free − θ_held, scales like 1/Ic.
  auto theta_gap = [](double scale) {
    PinnedPairModel free = StagingHinge(CoreAttitude::kFree);
    free.core.inertia *= scale;
    const PairRun a = SimulatePinnedPair(free, {}, 1.0, 1e-2);
    const PairRun b = SimulatePinnedPair(StagingHinge(CoreAttitude::kHeld), {}, 1.0, 1e-2);
    return std::abs(a.samples.back().theta - b.samples.back().theta);
  };
  const double g1 = theta_gap(1e2), g2 = theta_gap(1e3);
  EXPECT_GT(g1, 0.0);
  EXPECT_NEAR(g1 / g2, 10.0, 0.5);  // 5 %: the O(1/Ic²) remainder is 100× smaller
}

TEST(PinnedPairReference, ReleaseIsLocatedAndAuxiliaryIsBallisticAfterwards) {
  const PinnedPairModel m = StagingHinge(CoreAttitude::kFree);
  const PairRun run = SimulatePinnedPair(m, {}, 6.0, 1e-2);
  ASSERT_TRUE(std::isfinite(run.release_time));
  const PairSample* rel = nullptr;
  for (const PairSample& s : run.samples)
    if (s.attached && s.t == run.release_time) rel = &s;
  ASSERT_NE(rel, nullptr);
  EXPECT_NEAR(rel->theta, m.release_angle, 1e-13);  // secant to |g| ≤ 1e-14
  EXPECT_GT(rel->theta_dot, 0.0);
  const PairSample& last = run.samples.back();
  EXPECT_FALSE(last.attached);
  // After release the auxiliary keeps its velocity and rate (integrated: exact to rounding).
  EXPECT_LT((last.v_a - rel->v_a).norm(), 1e-12 * rel->v_a.norm());
  EXPECT_NEAR(last.w_a, rel->w_a, 1e-15);
  // The core keeps its pitch rate w and thrusts along e(φ) = (cos φ, −sin φ):
  // Δv = F/(Mc w) (sin φ − sin φ0, cos φ − cos φ0). RK4 at h = 1e-2 s, w ~ 0.1 rad/s:
  // (wh)⁴ ~ 1e-12 relative; 1e-9 leaves margin for the cancellation in the differences.
  EXPECT_NEAR(last.w_c, rel->w_c, 1e-15);
  ASSERT_GT(std::abs(rel->w_c), 1e-3);
  EXPECT_NEAR(last.phi_c, rel->phi_c + rel->w_c * (last.t - rel->t), 1e-12);
  const double k = m.thrust / (m.core.mass * rel->w_c);
  const Vector2 dv(k * (std::sin(last.phi_c) - std::sin(rel->phi_c)),
                   k * (std::cos(last.phi_c) - std::cos(rel->phi_c)));
  EXPECT_LT((last.v_c - rel->v_c - dv).norm(), 1e-9 * dv.norm());
  std::printf("simple hinge, free core: release at t = %.6f s, theta_dot = %.4f deg/s\n",
              run.release_time, rel->theta_dot / kDeg);
}

TEST(PinnedPairReference, LinkageWithConstantL1IsTheSimpleHingeAtItsPivot) {
  // L1DD = 0, L1D = 0: the L1, L2, LA triangle is rigid, i.e. a simple hinge at P with
  // p_AoH_A = q1 − (X, −Z). Same equations, different arithmetic: rounding, 1e-11 rad.
  const PinnedPairModel lk = StagingLinkage(CoreAttitude::kFree, 0.0);
  PinnedPairModel hinge = StagingHinge(CoreAttitude::kFree);
  hinge.p_AoH_A = AttachmentAt(lk, 0.0).a;
  hinge.release_angle = lk.release_angle;
  const PairRun a = SimulatePinnedPair(lk, {}, 4.0, 1e-2);
  const PairRun b = SimulatePinnedPair(hinge, {}, 4.0, 1e-2);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_NEAR(a.release_time, b.release_time, 1e-11);
  for (size_t i = 0; i < a.samples.size(); ++i) {
    EXPECT_NEAR(a.samples[i].theta, b.samples[i].theta, 1e-11);
    EXPECT_LT((a.samples[i].f_joint - b.samples[i].f_joint).norm(), 1e-8 * lk.thrust);
  }
}

TEST(PinnedPairReference, LinkageStaticLoadsMatchHandStatics) {
  // Put P on the auxiliary x axis (a_z = 0), aft of the CG, with the core attitude held:
  // θ = 0 is an equilibrium, the auxiliary accelerates with the cluster,
  // F_P = Ma F/M (1, 0), and the force balance along z and x of the triangle gives
  //   T1 = −(Ma F/M) L1/LA (tension),  T2 = +(Ma F/M) L2/LA (compression).
  PinnedPairModel m = StagingLinkage(CoreAttitude::kHeld, 0.0);
  const double l1 = 3.0, l2 = 8.0, la = 6.0;
  const double X = (l2 * l2 - l1 * l1 - la * la) / (2 * la), Z = std::sqrt(l1 * l1 - X * X);
  m.linkage->p_AoQ1_A = Vector2(-15.0, -Z);
  const PairRun run = SimulatePinnedPair(m, {}, 2.0, 1e-2);
  const double f = m.aux.mass * m.thrust / (m.core.mass + m.aux.mass);
  for (const PairSample& s : run.samples) {
    // Equilibrium is kept to rounding (it is unstable, but 2 s at ω ≈ 0.8 rad/s only
    // amplifies rounding ~5×).
    EXPECT_NEAR(s.theta, 0.0, 1e-12);
    EXPECT_NEAR(s.t1, -f * l1 / la, 1e-9 * f);
    EXPECT_NEAR(s.t2, f * l2 / la, 1e-9 * f);
  }
}

TEST(PinnedPairReference, ActuatedLinkageWorkBalanceIncludesTheActuator) {
  // KE change = thrust work + ∫ T1 L̇1 dt: exercises the rheonomic terms (ȧ, ä, Coriolis)
  // and the sign of T1. RK4 convergence as in the hinge test.
  for (CoreAttitude att : {CoreAttitude::kFree, CoreAttitude::kHeld}) {
    const PinnedPairModel m = StagingLinkage(att, 0.4);
    const PairRun r1 = SimulatePinnedPair(m, {}, 4.0, 2e-2);
    const PairRun r2 = SimulatePinnedPair(m, {}, 4.0, 1e-2);
    ASSERT_TRUE(std::isfinite(r2.release_time));
    double act = 0.0;
    for (const PairSample& s : r2.samples) act = std::max(act, std::abs(s.actuator_work));
    EXPECT_GT(act, 0.0);
    const double d1 = EnergyDefect(r1), d2 = EnergyDefect(r2);
    EXPECT_LT(d2, 1e-9);
    if (d2 > 1e-14) {
      EXPECT_GT(d1 / d2, 8.0) << d1 << " " << d2;
    }
    // The actuator's own share is resolved as well: dropping it breaks the balance.
    const PairSample& end = r2.samples.back();
    const double ke = end.kinetic_energy - r2.samples.front().kinetic_energy;
    EXPECT_GT(std::abs(ke - end.thrust_work), 1e3 * d2 * std::abs(end.thrust_work));
    std::printf("linkage (%s core): release t = %.4f s, L1 = %.4f m, actuator work %.4g J\n",
                att == CoreAttitude::kFree ? "free" : "held", r2.release_time,
                AttachmentAt(m, r2.release_time).l1, end.actuator_work);
  }
}

}  // namespace
}  // namespace sepsim::reference
