// The maximal-coordinate joint solver: row formulas against finite differences of the
// constraint functions along a motion, static loads by hand, momentum through a release,
// drift over a 20 s attached run, events and channels through MultibodySystem.
#include <cmath>
#include <random>

#include <Eigen/LU>

#include <gtest/gtest.h>

#include "sim/core/rotation.h"
#include "sim/dynamics/simulate.h"
#include "sim/dynamics/joints.h"
#include "testing/cluster_system.h"

namespace sepsim {
namespace {

using sim::JointType;
using testing::Hinge;
using testing::PlainBody;
using testing::RefFromBody;

constexpr double kDeg = M_PI / 180.0;

// ---------------------------------------------------------------------------------------
// Rows: after the solve, every row obeys c̈ + 2α ċ + β² c = 0 (c̈ by central differences of
// ċ along the motion with the solved accelerations). This checks G, the bias terms, the
// rheonomic L̈ term, the Schur solve and a += M⁻¹Gᵀλ together, for every joint type.

Vector4<double> QuatExp(const Vector3<double>& phi) {
  const double a = phi.norm();
  if (a < 1e-300) return Vector4<double>(1, 0, 0, 0);
  const Vector3<double> u = phi / a;
  return Vector4<double>(std::cos(a / 2), std::sin(a / 2) * u[0], std::sin(a / 2) * u[1],
                         std::sin(a / 2) * u[2]);
}
Vector4<double> QuatMul(const Vector4<double>& p, const Vector4<double>& q) {
  const Quaternion<double> a(p[0], p[1], p[2], p[3]), b(q[0], q[1], q[2], q[3]);
  const Quaternion<double> c = a * b;
  return Vector4<double>(c.w(), c.x(), c.y(), c.z());
}

sim::Model<double> TwoBodyModel(JointType type, int n_children = 1) {
  sim::Model<double> m;
  auto body = [](const std::string& name, double mass, Vector3<double> I, double ixz) {
    sim::BodyModel<double> b;
    b.name = name;
    b.mass = mass;
    b.I_B << I[0], 0, -ixz, 0, I[1], 0, -ixz, 0, I[2];
    b.I_inv_B = b.I_B.inverse();
    return b;
  };
  m.bodies.push_back(body("core", 2.2e5, {1.9e5, 1.36e7, 1.36e7}, 3.4e4));
  for (int c = 0; c < n_children; ++c) {
    m.bodies.push_back(body("aux" + std::to_string(c), 4.3e4 * (1 + c), {2.6e5, 6.7e6, 6.6e6}, 2.0e5));
    sim::JointModel<double> j;
    j.name = "j" + std::to_string(c);
    j.parent = 0;
    j.child = c + 1;
    j.R_PJp = RotX(0.3 + 2.0 * c);
    j.p_PoJp_P = Vector3<double>(-20.0, 0.4, -3.0);
    j.p_CoJc_C = Vector3<double>(-15.0, 0.1, 2.5);
    j.l1.l0 = 3.0;
    j.l1.ld0 = 0.2;
    j.l1.knot_times = {0.0, 0.5, 2.0};
    j.l1.knot_accel = {1.0, 3.0, -0.5};
    j.l2 = 6.0;
    j.la = 7.0;
    j.lc = 2.0;
    sim::JointPhase<double> ph;
    ph.type = type;
    j.phases = {ph};
    m.mechanism.joints.push_back(j);
  }
  m.mechanism.baumgarte_alpha = 3.0;
  m.mechanism.baumgarte_beta = 5.0;
  m.mechanism.Finalize();
  return m;
}

class RowTest : public ::testing::TestWithParam<JointType> {};

TEST_P(RowTest, SolvedAccelerationsObeyTheStabilisedConstraint) {
  const int nc = 2;  // two children: rows couple through the core
  sim::Model<double> m = TwoBodyModel(GetParam(), nc);
  sim::Data<double> data(m);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int nb = static_cast<int>(m.bodies.size());
  VectorX<double> x(13 * nb);
  for (int b = 0; b < nb; ++b) {
    const int o = 13 * b;
    x.segment<3>(o) = Vector3<double>(u(rng), u(rng), u(rng)) * 10.0;
    x.segment<3>(o + 3) = Vector3<double>(u(rng), u(rng), u(rng)) * 3.0;
    x.segment<4>(o + 6) = QuatExp(Vector3<double>(u(rng), u(rng), u(rng)));
    x.segment<3>(o + 10) = Vector3<double>(u(rng), u(rng), u(rng)) * 0.5;
  }
  Eigen::VectorXd a_free(6 * nb);
  for (int i = 0; i < a_free.size(); ++i) a_free[i] = u(rng);
  auto solve = [&](const double t, const VectorX<double>& xs, const Eigen::VectorXd& af) {
    for (int b = 0; b < nb; ++b) {
      data.bodies[b].a_W = af.segment<3>(6 * b);
      data.bodies[b].alpha_B = af.segment<3>(6 * b + 3);
      data.bodies[b].R_WB = RotationFromQuaternion(Vector4<double>(xs.segment<4>(13 * b + 6)));
    }
    const sim::RhsStatus s = sim::ApplyJointReactions(m, t, xs, &data);
    EXPECT_TRUE(s.ok) << s.message;
  };
  const double t = 0.7;
  solve(t, x, a_free);
  const int n = data.mechanism.num_rows;
  ASSERT_EQ(n, nc * sim::RowCount(GetParam()));
  std::vector<double> c(n), cdot(n);
  for (int r = 0; r < n; ++r) {
    c[r] = data.mechanism.rows[r].c;
    cdot[r] = data.mechanism.rows[r].cdot;
  }
  Eigen::VectorXd acc(6 * nb);
  for (int b = 0; b < nb; ++b) {
    acc.segment<3>(6 * b) = data.bodies[b].a_W;
    acc.segment<3>(6 * b + 3) = data.bodies[b].alpha_B;
  }
  // Second-order Taylor curve through x with the solved accelerations.
  auto along = [&](double tau) {
    VectorX<double> y = x;
    for (int b = 0; b < nb; ++b) {
      const int o = 13 * b;
      const Vector3<double> a = acc.segment<3>(6 * b), al = acc.segment<3>(6 * b + 3);
      const Vector3<double> w = x.segment<3>(o + 10);
      y.segment<3>(o) = x.segment<3>(o) + x.segment<3>(o + 3) * tau + 0.5 * a * tau * tau;
      y.segment<3>(o + 3) = x.segment<3>(o + 3) + a * tau;
      y.segment<4>(o + 6) = QuatMul(x.segment<4>(o + 6), QuatExp(w * tau + 0.5 * al * tau * tau));
      y.segment<3>(o + 10) = w + al * tau;
    }
    return y;
  };
  const double h = 1e-4;
  std::vector<double> cd_plus(n), cd_minus(n);
  solve(t + h, along(h), Eigen::VectorXd::Zero(6 * nb));
  for (int r = 0; r < n; ++r) cd_plus[r] = data.mechanism.rows[r].cdot;
  solve(t - h, along(-h), Eigen::VectorXd::Zero(6 * nb));
  for (int r = 0; r < n; ++r) cd_minus[r] = data.mechanism.rows[r].cdot;
  const double al = m.mechanism.baumgarte_alpha, be = m.mechanism.baumgarte_beta;
  for (int r = 0; r < n; ++r) {
    const double cddot = (cd_plus[r] - cd_minus[r]) / (2 * h);
    const double residual = cddot + 2 * al * cdot[r] + be * be * c[r];
    // Central difference error O(h²·|c⁗|) ~ 1e-8 · O(10) plus roundoff ε|ċ|/h ~ 1e-11:
    // 1e-6 relative to the size of the terms is a wide margin that a wrong term (O(1))
    // cannot hide in.
    const double scale = 1.0 + std::abs(cddot) + std::abs(2 * al * cdot[r]) + std::abs(be * be * c[r]);
    EXPECT_LT(std::abs(residual) / scale, 1e-6) << "row " << r << " c̈ " << cddot;
  }
}

INSTANTIATE_TEST_SUITE_P(AllTypes, RowTest,
                         ::testing::Values(JointType::kFixed, JointType::kRevolute,
                                           JointType::kSpherical, JointType::kPrismatic,
                                           JointType::kPlanar, JointType::kDistance,
                                           JointType::kLinkage),
                         [](const auto& info) { return std::string(sim::JointTypeName(info.param)); });

TEST(Rows, RedundantJointsAreReportedByName) {
  sim::Model<double> m = TwoBodyModel(JointType::kFixed, 1);
  m.mechanism.joints.push_back(m.mechanism.joints[0]);
  m.mechanism.joints[1].name = "again";
  m.mechanism.Finalize();
  sim::Data<double> data(m);
  VectorX<double> x = VectorX<double>::Zero(26);
  x[6] = x[19] = 1.0;
  for (auto& bd : data.bodies) bd.a_W.setZero(), bd.alpha_B.setZero(), bd.R_WB.setIdentity();
  const sim::RhsStatus s = sim::ApplyJointReactions(m, 0.0, x, &data);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("'again'"), std::string::npos) << s.message;
}

// ---------------------------------------------------------------------------------------
// Static loads: core + two identical auxiliaries at 12 and 6 o'clock on fixed joints under
// constant thrust through the core CG. By symmetry the cluster translates: a = F/M, each
// auxiliary needs F_j = m_a a along the core axis, and (no rotation) the joint moment about
// the auxiliary pivot is M_j = −r_{Ao→Q} × F_j.

struct StaticCase {
  sim::Problem problem;
  double thrust = 2 * 1.78e6;  // [N] two nozzles of 400,400 lbf (Table 3 staging)
};

StaticCase SymmetricCluster(const std::string& type) {
  StaticCase c;
  sim::Problem& p = c.problem;
  p = testing::VacuumProblem();
  p.bodies.push_back(PlainBody("core", 2.2e5, 5.8e5, 1.36e7, 1.36e7));
  p.bodies.push_back(PlainBody("aux1", 4.3e4, 2.6e5, 6.7e6, 6.6e6));
  p.bodies.push_back(PlainBody("aux2", 4.3e4, 2.6e5, 6.7e6, 6.6e6));
  for (int i = 0; i < 2; ++i) {
    sim::JointProblem j = Hinge("j" + std::to_string(i + 1), "core", "aux" + std::to_string(i + 1),
                                i * M_PI, testing::RolledCorePoint(i * M_PI, -18.0, -4.0),
                                RefFromBody(-12.0, 0.0, 3.5),
                                1e9);
    j.phases[0].type = sim::JointTypeFromName(type);
    j.phases[0].until.clear();
    j.phases.resize(1);
    p.joints.push_back(j);
  }
  p.stop_time = 5.0;
  p.output.interval = 0.5;
  return c;
}

TEST(StaticLoads, FixedJointsCarryTheAuxiliariesInertia) {
  const StaticCase sc = SymmetricCluster("fixed");
  const sim::Model<double> m = sim::BuildModel(sc.problem, sim::Parameters<double>());
  testing::ThrustedCluster<double> sys(m, {Vector3<double>(sc.thrust, 0, 0)});
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  const double M = 2.2e5 + 2 * 4.3e4;
  const double Fa = 4.3e4 * sc.thrust / M;
  ASSERT_GE(sys.joints.size(), 10u);
  for (size_t k = 0; k < sys.joints.size(); ++k) {
    for (int j = 0; j < 2; ++j) {
      const sim::JointState<double>& js = sys.joints[k][j];
      // Aux j axes = core rolled by j·180°; the pivot from the aux CG is (−12, 0, 3.5).
      const Vector3<double> F_C(Fa, 0, 0);
      const Vector3<double> M_C = -Vector3<double>(-12.0, 0.0, 3.5).cross(F_C);
      // Exact statics up to the integrator's error in the state (rtol 1e-11): 1e-9 relative.
      EXPECT_LT((js.F_C - F_C).norm(), 1e-9 * Fa) << "sample " << k << " joint " << j;
      EXPECT_LT((js.M_C - M_C).norm(), 1e-9 * M_C.norm()) << "sample " << k << " joint " << j;
      EXPECT_LT((js.F_P - F_C).norm(), 1e-9 * Fa);  // aux x = core x
    }
  }
}

// Linkage (LC = 0) with the core pivot P on the auxiliary's x axis through its CG: the
// inertial load has no moment about P, so nothing turns and the link loads are statics:
// F = m_a a x̂ = T1 u1 + T2 u2 (u_i from P to Q_i; compression +).
TEST(StaticLoads, LinkageLoadsMatchTheForceTriangle) {
  StaticCase sc = SymmetricCluster("linkage");
  for (sim::JointProblem& j : sc.problem.joints) {
    j.l1 = 5.0;
    j.l2 = 13.0;
    j.la = 10.0;
    j.lc = 0.0;
  }
  // With L1 = 5, L2 = 13, LA = 10, Eq. A-9 gives cos η = (L2² − L1² − LA²)/(2 L1 LA) = 0.44
  // (η = β − θ) and Q1 = P + L1 (cos η, 0, −sin η) in aux axes. P lies on the aux x axis
  // (aux z = 0 from the CG) when Q1 is at aux z = −L1 sin η.
  const double ceta = (13.0 * 13.0 - 25.0 - 100.0) / (2 * 5.0 * 10.0);
  const double seta = std::sqrt(1 - ceta * ceta);
  for (sim::JointProblem& j : sc.problem.joints) j.child_point = RefFromBody(-12.0, 0.0, -5.0 * seta);
  const sim::Model<double> m = sim::BuildModel(sc.problem, sim::Parameters<double>());
  testing::ThrustedCluster<double> sys(m, {Vector3<double>(sc.thrust, 0, 0)});
  sim::Data<double>& d = sys.data();
  ASSERT_TRUE(sys.Evaluate(m.start_time, m.x0).ok);
  const double M = 2.2e5 + 2 * 4.3e4;
  const double Fa = 4.3e4 * sc.thrust / M;
  // Unit vectors from P to Q1 and Q2 in aux axes.
  const Vector3<double> u1(ceta, 0, -seta);
  const Vector3<double> q2 = 5.0 * u1 + Vector3<double>(10.0, 0, 0);
  const Vector3<double> u2 = q2.normalized();
  Eigen::Matrix2d A;
  A << u1[0], u2[0], u1[2], u2[2];
  const Eigen::Vector2d T = A.inverse() * Eigen::Vector2d(Fa, 0.0);
  for (int j = 0; j < 2; ++j) {
    const sim::JointState<double>& js = d.mechanism.joints[j];
    // Exact assembly, one linear solve: 1e-9 relative covers rounding in a 5×5 Schur
    // complement whose entries differ by 1e4 (masses vs inertias).
    EXPECT_NEAR(js.t1, T[0], 1e-9 * Fa) << j;
    EXPECT_NEAR(js.t2, T[1], 1e-9 * Fa) << j;
    EXPECT_NEAR(js.theta_dot, 0.0, 1e-12);
    EXPECT_LT((js.F_C - Vector3<double>(Fa, 0, 0)).norm(), 1e-9 * Fa);
  }
  // And the auxiliary does not start to turn.
  EXPECT_LT(d.bodies[1].alpha_B.norm(), 1e-12);
}

// ---------------------------------------------------------------------------------------
// Through MultibodySystem (BuildModel, Simulate, channels, events): a torque-free cluster
// with two hinged auxiliaries started at 20 deg/s relative pitch rate, released at
// different angles. Linear and angular momentum of the whole system are conserved.

sim::Problem FreeCluster(int n_aux, double rtol) {
  sim::Problem p = testing::VacuumProblem();
  p.integrator.rtol = rtol;
  p.integrator.atol = rtol;
  p.bodies.push_back(PlainBody("core", 2.2e5, 5.8e5, 1.36e7, 1.36e7));
  p.bodies[0].Ixz = 3.4e4;
  p.bodies[0].initial.altitude = 50000.0;
  p.bodies[0].initial.velocity_ned = {2000.0, 0.0, -10.0};
  p.bodies[0].initial.rate_B = {0.01, 0.02, -0.005};
  for (int i = 0; i < n_aux; ++i) {
    const std::string name = "aux" + std::to_string(i + 1);
    p.bodies.push_back(PlainBody(name, 4.3e4 * (1.0 + 0.1 * i), 2.6e5, 6.7e6, 6.6e6));
    p.bodies.back().Ixz = 2.0e5;
    const double roll = 2.0 * M_PI * i / n_aux;
    sim::JointProblem j = Hinge(name + "_hinge", "core", name, roll,
                                testing::RolledCorePoint(roll, -18.0, -4.0), RefFromBody(-12.0, 0.0, 3.5),
                                (5.0 + 2.0 * i) * kDeg);
    j.theta_rate = 20.0 * kDeg;
    p.joints.push_back(j);
  }
  p.stop_time = 3.0;
  p.output.interval = 0.1;
  return p;
}

void Momentum(const sim::Model<double>& m, const VectorX<double>& x, Vector3<double>* P,
              Vector3<double>* H) {
  P->setZero();
  H->setZero();
  for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
    const int o = m.BodyOffset(b);
    const Vector3<double> p = x.segment<3>(o), v = x.segment<3>(o + 3), w = x.segment<3>(o + 10);
    const Matrix3<double> R = RotationFromQuaternion(Vector4<double>(x.segment<4>(o + 6)));
    *P += m.bodies[b].mass * v;
    *H += m.bodies[b].mass * p.cross(v) + R * (m.bodies[b].I_B * w);
  }
}

void CheckMomentumThroughReleases(sim::DriftControl drift) {
  sim::Problem p = FreeCluster(2, 1e-10);
  p.mechanism.drift = drift;
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  ASSERT_EQ(r.integration.events.size(), 2u);
  Vector3<double> P0, H0, P1, H1;
  Momentum(m, m.x0, &P0, &H0);
  Momentum(m, r.integration.x_final, &P1, &H1);
  // Joint forces are equal, opposite and collinear, so momentum is conserved exactly by the
  // equations; what remains is integration error: rtol 1e-10 on |v| ~ 2000 m/s and
  // |p| ~ 5e4 m over ~300 steps gives ~1e-9 relative; 1e-8 leaves a margin.
  EXPECT_LT((P1 - P0).norm() / P0.norm(), 1e-8);
  EXPECT_LT((H1 - H0).norm() / H0.norm(), 1e-8);
  // Angular momentum about the system CG (much smaller than about the origin): the
  // relative motion's share. Checked with the CG-relative sum at start and end.
  auto hcg = [&](const VectorX<double>& x) {
    Vector3<double> c = Vector3<double>::Zero(), vc = Vector3<double>::Zero();
    double M = 0;
    for (int b = 0; b < 3; ++b) {
      c += m.bodies[b].mass * x.segment<3>(13 * b);
      vc += m.bodies[b].mass * x.segment<3>(13 * b + 3);
      M += m.bodies[b].mass;
    }
    c /= M;
    vc /= M;
    Vector3<double> h = Vector3<double>::Zero();
    for (int b = 0; b < 3; ++b) {
      const Matrix3<double> R = RotationFromQuaternion(Vector4<double>(x.segment<4>(13 * b + 6)));
      h += m.bodies[b].mass * (x.segment<3>(13 * b) - c).cross(x.segment<3>(13 * b + 3) - vc) +
           R * (m.bodies[b].I_B * Vector3<double>(x.segment<3>(13 * b + 10)));
    }
    return h;
  };
  const Vector3<double> hc0 = hcg(m.x0), hc1 = hcg(r.integration.x_final);
  // Relative to the CG the state errors are not diluted by |p| ~ 5e4 m: 1e-6 relative.
  EXPECT_LT((hc1 - hc0).norm() / hc0.norm(), 1e-6) << hc0.transpose() << " / " << hc1.transpose();
}

TEST(Conservation, MomentumThroughReleases) { CheckMomentumThroughReleases(sim::DriftControl::kBaumgarte); }

// The projection's corrections are joint impulse pairs (linear and angular momentum kept
// by the velocity step, the centre of mass by the position step): the same bounds hold.
TEST(Conservation, MomentumThroughReleasesWithProjection) {
  CheckMomentumThroughReleases(sim::DriftControl::kProjection);
}

TEST(Events, EachAuxiliaryReleasesOnItsOwnAngleAndChannelsReportIt) {
  const sim::Problem p = FreeCluster(2, 1e-10);
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const auto& ch = r.trajectory.channels;
  auto col = [&](const std::string& name) {
    for (size_t c = 0; c < ch.size(); ++c)
      if (ch[c].name == name) return static_cast<int>(c);
    ADD_FAILURE() << "no channel " << name;
    return 0;
  };
  const int th1 = col("aux1_hinge.theta"), ph1 = col("aux1_hinge.phase");
  const int th2 = col("aux2_hinge.theta"), ph2 = col("aux2_hinge.phase");
  const int drift = col("aux1_hinge.drift_position");
  col("core.aux1.dtheta");
  col("aux1_hinge.force_parent_x");
  ASSERT_EQ(r.integration.events.size(), 2u);
  EXPECT_EQ(r.integration.events[0].name, "aux1_hinge.phase0.angle");
  EXPECT_EQ(r.integration.events[1].name, "aux2_hinge.phase0.angle");
  // At each release sample θ equals its THETAR (event located to 1e-12 s, θ̇ ~ 0.35 rad/s).
  bool saw1 = false, saw2 = false;
  for (size_t k = 1; k < r.trajectory.samples.size(); ++k) {
    const auto& a = r.trajectory.samples[k - 1];
    const auto& b = r.trajectory.samples[k];
    if (a[ph1] == 0 && b[ph1] == 1) {
      saw1 = true;
      EXPECT_NEAR(b[th1], 5.0 * kDeg, 1e-9);
      EXPECT_EQ(b[ph2], 0.0);  // the other is still attached
    }
    if (a[ph2] == 0 && b[ph2] == 1) {
      saw2 = true;
      EXPECT_NEAR(b[th2], 7.0 * kDeg, 1e-9);
    }
    if (b[ph1] == 0) {
      EXPECT_LT(b[drift], 1e-8);
    }
  }
  EXPECT_TRUE(saw1 && saw2);
}

// ---------------------------------------------------------------------------------------
// Drift: Table 3 staging masses (SI), two auxiliaries at 50 km and 2 km/s on revolute hinges
// turning at 20 deg/s, never released, 20 s, at the default-ish tolerance rtol 1e-9.

// Worst position [m] and angle [rad] drift of any joint over a run's output samples.
void WorstDrift(const sim::SimulationResult<double>& r, double* worst_pos, double* worst_ang) {
  const auto& ch = r.trajectory.channels;
  for (size_t c = 0; c < ch.size(); ++c) {
    for (const auto& s : r.trajectory.samples) {
      if (ch[c].name.find("drift_position") != std::string::npos) *worst_pos = std::max(*worst_pos, s[c]);
      if (ch[c].name.find("drift_angle") != std::string::npos) *worst_ang = std::max(*worst_ang, s[c]);
    }
  }
}

TEST(Drift, PositionErrorStaysBoundedOver20sAttached) {
  sim::Problem p = FreeCluster(2, 1e-9);
  p.mechanism.drift = sim::DriftControl::kBaumgarte;
  for (sim::JointProblem& j : p.joints) {
    j.phases[0].until[0].threshold = 1e3;  // never
    j.theta_rate = 2.0 * kDeg;
  }
  p.stop_time = 20.0;
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  double worst_pos = 0, worst_ang = 0;
  WorstDrift(r, &worst_pos, &worst_ang);
  std::printf("drift over 20 s: %.3g m, %.3g rad (%ld steps)\n", worst_pos, worst_ang,
              r.integration.stats.steps);
  // Local error per step ≤ rtol·|p| = 1e-9 · 5e4 m = 5e-5 m for each body's position (the
  // altitude dominates |p|); the two bodies' errors largely cancel in their difference and
  // Baumgarte (ω_n = 10 1/s) removes what is left within 0.1 s. 1e-5 m (and 1e-8 rad) is
  // an order of magnitude under the per-step tolerance of the positions themselves.
  EXPECT_LT(worst_pos, 1e-5);
  EXPECT_LT(worst_ang, 1e-8);
}

// The same run with drift control by projection: no Baumgarte terms; the state is put back
// on the joints after every step, so the drift seen at the output samples (dense output
// inside a step, before its projection) is one step's error, not an accumulation.
TEST(Drift, ProjectionHoldsTheJointsOver20sAttached) {
  sim::Problem p = FreeCluster(2, 1e-9);
  for (sim::JointProblem& j : p.joints) {
    j.phases[0].until[0].threshold = 1e3;  // never
    j.theta_rate = 2.0 * kDeg;
  }
  p.stop_time = 20.0;
  p.mechanism.drift = sim::DriftControl::kProjection;
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  EXPECT_EQ(m.mechanism.baumgarte_alpha, 0.0);
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  double worst_pos = 0, worst_ang = 0;
  WorstDrift(r, &worst_pos, &worst_ang);
  std::printf("drift over 20 s with projection: %.3g m, %.3g rad (%ld steps, %ld rhs)\n",
              worst_pos, worst_ang, r.integration.stats.steps, r.integration.stats.evaluations);
  EXPECT_LT(worst_pos, 1e-5);
  EXPECT_LT(worst_ang, 1e-8);
  // At the end (a step end, projected) the joints hold to the projection's own residual.
  sim::MultibodySystem<double> system(m);
  VectorX<double> xdot(m.StateSize());
  ASSERT_TRUE(system.Derivative(r.integration.t_final, r.integration.x_final, &xdot).ok);
  const sim::MechanismData<double>& md = system.data().mechanism;
  for (int i = 0; i < md.num_rows; ++i) {
    EXPECT_LT(std::abs(md.rows[i].c), 1e-10) << "row " << i;
    EXPECT_LT(std::abs(md.rows[i].cdot), 1e-9) << "row " << i;
  }
}

}  // namespace
}  // namespace sepsim
