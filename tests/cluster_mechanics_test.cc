// Cluster mechanics against the independent minimal-coordinate references of
// tests/reference/planar_pinned_pair.h (hand-derived Lagrange equations, own RK4): the
// maximal-coordinate solver through BuildModel, the joint phases and the release event.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "testing/cluster_system.h"
#include "tests/reference/planar_pinned_pair.h"

namespace sepsim {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct PairCase {
  double Mc = 2.2e5, Ic = 1.36e7, Ma = 4.3e4, Ia = 6.7e6;  // [kg, kg m²] (Table 3 scale, SI)
  double F = 3.56e6;                                      // [N] core thrust
  Eigen::Vector2d c{-18.0, -4.0};  // core pivot from the core CG (x, z)
  Eigen::Vector2d a{-12.0, 3.5};   // hinge from the aux CG (x, z): aft, towards the core
  double theta_r = 10.0 * kDeg;
};

void CheckSimpleHinge(sim::DriftControl drift) {
  const PairCase pc;
  // Reference: free core, vacuum, thrust along core x through its CG.
  reference::PinnedPairModel ref;
  ref.core = {pc.Mc, pc.Ic};
  ref.aux = {pc.Ma, pc.Ia};
  ref.p_CoP_C = pc.c;
  ref.p_AoH_A = pc.a;
  ref.thrust = pc.F;
  ref.core_attitude = reference::CoreAttitude::kFree;
  ref.release_angle = pc.theta_r;
  const double h = 1e-3;
  const reference::PairRun rr = reference::SimulatePinnedPair(ref, reference::PairInitialState(), 3.0, h);
  ASSERT_TRUE(std::isfinite(rr.release_time));

  // Ours: the same pair as a Problem (aux at 12 o'clock, roll 0) with an interlocking hinge.
  sim::Problem p = testing::VacuumProblem();
  p.bodies.push_back(testing::PlainBody("core", pc.Mc, 1e6, pc.Ic, pc.Ic));
  p.bodies.push_back(testing::PlainBody("aux", pc.Ma, 1e6, pc.Ia, pc.Ia));
  p.joints.push_back(testing::Hinge("hinge", "core", "aux", 0.0,
                                    testing::RefFromBody(pc.c[0], 0.0, pc.c[1]),
                                    testing::RefFromBody(pc.a[0], 0.0, pc.a[1]), pc.theta_r));
  p.stop_time = 3.0;
  p.mechanism.drift = drift;
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  testing::ThrustedCluster<double> sys(m, {Vector3<double>(pc.F, 0, 0)});
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  ASSERT_EQ(sys.event_times.size(), 1u);

  // Release time: the reference locates θ = θR on its own RK4 step map (|g| ≤ 1e-14), we on
  // DOPRI5 dense output to 1e-12 s; both solutions are accurate to ~1e-11 in θ, and
  // θ̇ ≈ 0.4 rad/s turns that into ~1e-10 s.
  std::printf("release: ours %.12f s, reference %.12f s\n", sys.event_times[0], rr.release_time);
  EXPECT_NEAR(sys.event_times[0], rr.release_time, 1e-8);

  double worst_theta = 0, worst_rate = 0, worst_force = 0, f_scale = 0;
  int compared = 0;
  for (size_t k = 0; k < sys.times.size(); ++k) {
    const double t = sys.times[k];
    const reference::PairSample* s = nullptr;
    for (const reference::PairSample& q : rr.samples)
      if (std::abs(q.t - t) < 1e-9) s = &q;
    if (!s) continue;
    if (std::abs(t - rr.release_time) < 1e-6) continue;  // before/after handling: ambiguous
    ++compared;
    const sim::JointState<double>& js = sys.joints[k][0];
    worst_theta = std::max(worst_theta, std::abs(js.theta - s->theta));
    worst_rate = std::max(worst_rate, std::abs(js.theta_dot - s->theta_dot));
    if (s->attached) {
      const Eigen::Vector2d f(js.F_P[0], js.F_P[2]);
      worst_force = std::max(worst_force, (f - s->f_joint_C).norm());
      f_scale = std::max(f_scale, s->f_joint_C.norm());
      EXPECT_NEAR(js.F_P[1], 0.0, 1e-6 * f_scale);
    } else {
      EXPECT_EQ(js.phase, 1);
      EXPECT_EQ(js.F_P.norm(), 0.0);
    }
  }
  std::printf("compared %d samples: |Δθ| %.3g rad, |Δθ̇| %.3g rad/s, |ΔF| %.3g N of %.3g N\n",
              compared, worst_theta, worst_rate, worst_force, f_scale);
  EXPECT_GT(compared, 20);
  // Reference RK4 at h = 1e-3 s with ω ≈ 0.8 1/s: global error ~ (ωh)⁴ ~ 1e-13 relative;
  // ours DOPRI5 rtol 1e-11. 1e-8 rad, 1e-8 rad/s and 1e-7 relative in force are ~1000×
  // those, and a wrong term in either model shows at the percent level.
  EXPECT_LT(worst_theta, 1e-8);
  EXPECT_LT(worst_rate, 1e-8);
  EXPECT_LT(worst_force, 1e-7 * f_scale);
}

TEST(SimpleHinge, MatchesTheMinimalCoordinateReferenceThroughRelease) {
  CheckSimpleHinge(sim::DriftControl::kBaumgarte);
}
// Drift control by projection (no Baumgarte terms, the state put back on the hinge after
// every step): the same solution to the same bounds.
TEST(SimpleHinge, MatchesTheReferenceWithProjection) { CheckSimpleHinge(sim::DriftControl::kProjection); }

// The actuated linkage (LC = 0: both links from one core pivot P, L1 driven by a constant
// L1DD) against the reference's rheonomic Lagrange model: θ(t), θ̇(t), L1(t) and the link
// loads T1, T2 through release at θR.
void CheckActuatedLinkage(sim::DriftControl drift) {
  const PairCase pc;
  reference::ActuatedLinkage lk;
  lk.l1_0 = 2.4;      // [m] ≈ 8 ft, the proportions of Figure A-1 (L1 8, L2 18, LA 20 ft)
  lk.l1d_0 = 0.0;
  lk.l1dd = 2.0;      // [m/s²] the link extends and pushes the auxiliary's nose out
  lk.l2 = 5.5;
  lk.la = 6.1;
  lk.p_AoQ1_A = Eigen::Vector2d(-12.0, 3.5);
  reference::PinnedPairModel ref;
  ref.core = {pc.Mc, pc.Ic};
  ref.aux = {pc.Ma, pc.Ia};
  ref.p_CoP_C = pc.c;
  ref.linkage = lk;
  ref.thrust = pc.F;
  ref.core_attitude = reference::CoreAttitude::kFree;
  ref.release_angle = pc.theta_r;
  const reference::PairRun rr =
      reference::SimulatePinnedPair(ref, reference::PairInitialState(), 3.0, 1e-3);
  ASSERT_TRUE(std::isfinite(rr.release_time)) << "the reference never reaches θR";

  sim::Problem p = testing::VacuumProblem();
  p.bodies.push_back(testing::PlainBody("core", pc.Mc, 1e6, pc.Ic, pc.Ic));
  p.bodies.push_back(testing::PlainBody("aux", pc.Ma, 1e6, pc.Ia, pc.Ia));
  sim::JointProblem j = testing::Hinge("link", "core", "aux", 0.0,
                                       testing::RefFromBody(pc.c[0], 0.0, pc.c[1]),
                                       testing::RefFromBody(lk.p_AoQ1_A[0], 0.0, lk.p_AoQ1_A[1]),
                                       pc.theta_r);
  j.phases[0].type = sim::JointType::kLinkage;
  j.l1 = lk.l1_0;
  j.l1_rate = lk.l1d_0;
  j.l1dd_times = {0.0};
  j.l1dd_values = {lk.l1dd};
  j.l2 = lk.l2;
  j.la = lk.la;
  j.lc = 0.0;
  p.joints.push_back(j);
  p.stop_time = 3.0;
  p.mechanism.drift = drift;
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  testing::ThrustedCluster<double> sys(m, {Vector3<double>(pc.F, 0, 0)});
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  ASSERT_EQ(sys.event_times.size(), 1u);
  std::printf("linkage release: ours %.12f s, reference %.12f s\n", sys.event_times[0],
              rr.release_time);
  // As for the hinge: both solutions accurate to ~1e-11 in θ; 1e-8 s leaves a margin of 100.
  EXPECT_NEAR(sys.event_times[0], rr.release_time, 1e-8);

  double worst_theta = 0, worst_rate = 0, worst_l1 = 0, worst_t = 0, t_scale = 0;
  int compared = 0;
  for (size_t k = 0; k < sys.times.size(); ++k) {
    const double t = sys.times[k];
    const reference::PairSample* s = nullptr;
    for (const reference::PairSample& q : rr.samples)
      if (std::abs(q.t - t) < 1e-9) s = &q;
    if (!s || std::abs(t - rr.release_time) < 1e-6) continue;
    ++compared;
    const sim::JointState<double>& js = sys.joints[k][0];
    worst_theta = std::max(worst_theta, std::abs(js.theta - s->theta));
    worst_rate = std::max(worst_rate, std::abs(js.theta_dot - s->theta_dot));
    if (s->attached) {
      worst_l1 = std::max(worst_l1, std::abs(js.l1 - s->l1));
      worst_t = std::max({worst_t, std::abs(js.t1 - s->t1), std::abs(js.t2 - s->t2)});
      t_scale = std::max({t_scale, std::abs(s->t1), std::abs(s->t2)});
    }
  }
  std::printf("compared %d samples: |Δθ| %.3g rad, |Δθ̇| %.3g rad/s, |ΔL1| %.3g m, "
              "|ΔT| %.3g N of %.3g N\n", compared, worst_theta, worst_rate, worst_l1, worst_t, t_scale);
  EXPECT_GT(compared, 20);
  EXPECT_GT(t_scale, 1e4);  // the links carry real loads: the comparison can fail
  // Same budget as the hinge (RK4 at 1 ms vs DOPRI5 rtol 1e-11, ×1000 margin).
  EXPECT_LT(worst_theta, 1e-8);
  EXPECT_LT(worst_rate, 1e-8);
  EXPECT_LT(worst_l1, 1e-8);
  EXPECT_LT(worst_t, 1e-7 * t_scale);
}

TEST(ActuatedLinkage, MatchesTheMinimalCoordinateReferenceThroughRelease) {
  CheckActuatedLinkage(sim::DriftControl::kBaumgarte);
}
TEST(ActuatedLinkage, MatchesTheReferenceWithProjection) {
  CheckActuatedLinkage(sim::DriftControl::kProjection);
}

// Gradients through the release event: the release time and the relative state 2 s after
// release (auxiliary CG from the core CG in core axes, relative pitch) of the actuated
// linkage, with respect to THETAR, the L1DD knot, L1(0), both masses, the pitch inertias and
// the auxiliary's CG station, from one Jet8 run, against central differences.
//
// After an event the simulation time carries the event time's derivative (integrator.h):
// the Jet run's final state is the state at t_release(p) + (T − t_release(p0)), i.e. a fixed
// 2 s after release. The central differences reproduce exactly that: each perturbed run is
// integrated to its own release time plus the same 2 s.
sim::Problem LinkageGradientProblem(sim::DriftControl drift) {
  const PairCase pc;
  sim::Problem p = testing::VacuumProblem();
  p.mechanism.drift = drift;
  p.integrator.rtol = 1e-12;
  p.integrator.atol = 1e-12;
  p.integrator.event_tolerance = 1e-13;
  p.bodies.push_back(testing::PlainBody("core", pc.Mc, 1e6, pc.Ic, pc.Ic));
  p.bodies.push_back(testing::PlainBody("aux", pc.Ma, 1e6, pc.Ia, pc.Ia));
  sim::JointProblem j = testing::Hinge("link", "core", "aux", 0.0,
                                       testing::RefFromBody(pc.c[0], 0.0, pc.c[1]),
                                       testing::RefFromBody(-12.0, 0.0, 3.5), pc.theta_r);
  j.phases[0].type = sim::JointType::kLinkage;
  j.l1 = 2.4;
  j.l1dd_times = {0.0};
  j.l1dd_values = {2.0};
  j.l2 = 5.5;
  j.la = 6.1;
  p.joints.push_back(j);
  return p;
}

// Release time and (dx, dz, dθ) of the auxiliary relative to the core at `stop`.
template <typename T>
std::array<T, 4> ReleaseFigures(const sim::Problem& p, const sim::Parameters<T>& P, double stop) {
  sim::Problem q = p;
  q.stop_time = stop;
  const sim::Model<T> m = sim::BuildModel(q, P);
  testing::ThrustedCluster<T> sys(m, {Vector3<double>(PairCase().F, 0, 0)});
  const auto r = sim::Integrate(sys, m.start_time, m.x0, stop, m.integrator);
  EXPECT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  EXPECT_EQ(sys.event_times.size(), 1u);
  const int c = m.BodyOffset(0), a = m.BodyOffset(1);
  const Matrix3<T> R_c = RotationFromQuaternion(Vector4<T>(r.x_final.template segment<4>(c + 6)));
  const Matrix3<T> R_a = RotationFromQuaternion(Vector4<T>(r.x_final.template segment<4>(a + 6)));
  const Vector3<T> d = R_c.transpose() * Vector3<T>(r.x_final.template segment<3>(a) -
                                                    r.x_final.template segment<3>(c));
  const Matrix3<T> R_rel = R_c.transpose() * R_a;
  using std::atan2;
  const T dtheta = atan2(R_rel(0, 2), R_rel(0, 0));  // relative pitch about y
  return {sys.event_times.empty() ? T(NAN) : sys.event_times[0], d[0], d[2], dtheta};
}

void CheckLinkageGradients(sim::DriftControl drift) {
  const sim::Problem p = LinkageGradientProblem(drift);
  sim::Parameters<double> known;
  sim::BuildModel(p, known);
  const std::vector<std::string> paths = {
      "joints.link.phases[0].until[0].threshold", "joints.link.l1dd.values[0]",
      "joints.link.l1", "bodies.core.mass", "bodies.aux.mass", "bodies.aux.inertia.yy",
      "bodies.aux.cg[0]", "bodies.core.inertia.yy"};
  sim::Parameters<Jet8> jp;
  for (size_t i = 0; i < paths.size(); ++i) {
    ASSERT_TRUE(known.Known().count(paths[i])) << "not a parameter: " << paths[i];
    Jet8 v(known.Known().at(paths[i]));
    v.v[i] = 1.0;
    jp.Set(paths[i], v);
  }
  const double t_rel = ReleaseFigures(p, sim::Parameters<double>(), 4.0)[0];
  ASSERT_TRUE(std::isfinite(t_rel));
  const double after = 2.0;
  const std::array<Jet8, 4> jet = ReleaseFigures(p, jp, t_rel + after);
  EXPECT_NEAR(jet[0].a, t_rel, 1e-12);
  const char* names[4] = {"release time", "dx", "dz", "dtheta"};
  for (size_t i = 0; i < paths.size(); ++i) {
    const double v0 = known.Known().at(paths[i]);
    // Step 1e-5 relative (1e-5 absolute for the zero CG station): truncation ~h² f''' and
    // round-off ~rtol/h both stay well below 1e-6 relative at rtol 1e-12.
    const double h = v0 != 0.0 ? 1e-5 * std::abs(v0) : 1e-5;
    std::array<double, 4> plus{}, minus{};
    for (int sign : {+1, -1}) {
      sim::Parameters<double> dp;
      dp.Set(paths[i], v0 + sign * h);
      const double t_e = ReleaseFigures(p, dp, 4.0)[0];
      (sign > 0 ? plus : minus) = ReleaseFigures(p, dp, t_e + after);
    }
    for (int k = 0; k < 4; ++k) {
      const double fd = (plus[k] - minus[k]) / (2 * h);
      const double ad = jet[k].v[i];
      // 1e-6 relative (the bar) of the larger of the two; a floor of 1e-9 of the
      // figure per unit of the parameter lets zero derivatives compare.
      const double scale = std::max({std::abs(fd), std::abs(ad),
                                     1e-3 * std::abs(jet[k].a) / std::max(std::abs(v0), 1.0)});
      EXPECT_NEAR(ad, fd, 1e-6 * scale) << names[k] << " w.r.t. " << paths[i];
    }
  }
}

TEST(ActuatedLinkage, ReleaseTimeAndStateAfterReleaseGradientsMatchCentralDifferences) {
  CheckLinkageGradients(sim::DriftControl::kBaumgarte);
}
// The same derivatives through a projection after every step (ProjectOntoJoints in Jet).
TEST(ActuatedLinkage, GradientsThroughTheProjectionMatchCentralDifferences) {
  CheckLinkageGradients(sim::DriftControl::kProjection);
}

}  // namespace
}  // namespace sepsim
