// Drift control by projection (ProjectOntoJoints; mechanism.drift: projection). From an
// assembled cluster pushed off its joints, one projection puts positions and velocities
// back on them, by the smallest correction in the bodies' kinetic-energy metric (checked
// against an independent dense solve of that minimisation), keeping the linear momentum
// and the centre of mass; for every joint type. Its Jet derivatives match central
// differences. Whole runs with projection: sim/mechanics/joint_solver_test.cc and
// tests/cluster_mechanics_test.cc.
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <gtest/gtest.h>

#include "sim/core/rotation.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/joints.h"
#include "testing/cluster_system.h"

namespace sepsim {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Core and two auxiliaries (at 12 and 4 o'clock: no symmetry to cancel reactions), each on
// a joint of the given type, assembled by BuildModel; the core moves and turns. Distance
// and linkage use the linkage geometry of joint_solver_test's static case (L1 = 5 m,
// L2 = 13 m, LA = 10 m, LC = 0) with a driven L1.
sim::Problem TypedCluster(const std::string& type) {
  sim::Problem p = testing::VacuumProblem();
  p.bodies.push_back(testing::PlainBody("core", 2.2e5, 5.8e5, 1.36e7, 1.36e7));
  p.bodies[0].Ixz = 3.4e4;
  p.bodies[0].initial.altitude = 50000.0;
  p.bodies[0].initial.velocity_ned = {2000.0, 0.0, -10.0};
  p.bodies[0].initial.rate_B = {0.01, 0.02, -0.005};
  const double ceta = (13.0 * 13.0 - 25.0 - 100.0) / (2 * 5.0 * 10.0);
  const double seta = std::sqrt(1 - ceta * ceta);
  for (int k = 0; k < 2; ++k) {
    const std::string name = "aux" + std::to_string(k + 1);
    const double roll = 2.0 * M_PI / 3.0 * k;
    p.bodies.push_back(testing::PlainBody(name, 4.3e4 * (1.0 + 0.2 * k), 2.6e5, 6.7e6, 6.6e6));
    p.bodies.back().Ixz = 2.0e5;
    sim::JointProblem j = testing::Hinge(
        name + "_joint", "core", name, roll, testing::RolledCorePoint(roll, -18.0, -4.0),
        testing::RefFromBody(-12.0, 0.0, type == "linkage" ? -5.0 * seta : 3.5), 1e9);
    j.phases[0].type = sim::JointTypeFromName(type);
    j.phases.resize(1);
    j.phases[0].until.clear();
    if (type != "fixed" && type != "prismatic") {
      j.theta = (5.0 + 3.0 * k) * kDeg;
      j.theta_rate = (20.0 - 5.0 * k) * kDeg;
    }
    j.l1 = 5.0;
    j.l1_rate = 0.3;
    j.l2 = 13.0;
    j.la = 10.0;
    j.lc = 0.0;
    j.l1dd_times = {0.0, 1.0};
    j.l1dd_values = {0.5, -0.2};
    p.joints.push_back(j);
  }
  return p;
}

/// The rows of every joint at (t, x): G (rows × 6·bodies, [a_W, alpha_B] per body), c, ċ.
struct Rows {
  Eigen::MatrixXd G;
  Eigen::VectorXd c, cdot;
};

Rows RowsAt(const sim::Model<double>& m, double t, const VectorX<double>& x) {
  sim::Data<double> data(m);
  const int nb = static_cast<int>(m.bodies.size());
  for (int b = 0; b < nb; ++b) {
    data.bodies[b].a_W.setZero();
    data.bodies[b].alpha_B.setZero();
    data.bodies[b].R_WB = RotationFromQuaternion(Vector4<double>(x.segment<4>(m.BodyOffset(b) + 6)));
  }
  const sim::RhsStatus s = sim::ApplyJointReactions(m, t, x, &data);
  EXPECT_TRUE(s.ok) << s.message;
  const sim::MechanismData<double>& md = data.mechanism;
  Rows r;
  r.G = Eigen::MatrixXd::Zero(md.num_rows, 6 * nb);
  r.c.resize(md.num_rows);
  r.cdot.resize(md.num_rows);
  for (int i = 0; i < md.num_rows; ++i) {
    for (int s = 0; s < 2; ++s) r.G.block<1, 6>(i, 6 * md.rows[i].body[s]) += md.rows[i].G[s].transpose();
    r.c[i] = md.rows[i].c;
    r.cdot[i] = md.rows[i].cdot;
  }
  return r;
}

/// Block-diagonal mass matrix diag(m I₃, I_B) per body.
Eigen::MatrixXd MassMatrix(const sim::Model<double>& m) {
  const int nb = static_cast<int>(m.bodies.size());
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(6 * nb, 6 * nb);
  for (int b = 0; b < nb; ++b) {
    M.block<3, 3>(6 * b, 6 * b) = m.bodies[b].mass * Matrix3<double>::Identity();
    M.block<3, 3>(6 * b + 3, 6 * b + 3) = m.bodies[b].I_B;
  }
  return M;
}

/// argmin ½ δᵀ M δ subject to G δ = −c, independently of the solver's Schur complement
/// and LDLᵀ: with δ = M^{-1/2} y it is the minimum-norm solution y of (G M^{-1/2}) y = −c,
/// from an SVD (a dense KKT solve would mix entries from 1 to 1e7 and lose digits).
Eigen::VectorXd SmallestCorrection(const Eigen::MatrixXd& M, const Eigen::MatrixXd& G,
                                   const Eigen::VectorXd& c) {
  const Eigen::MatrixXd W = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).operatorInverseSqrt();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(G * W, Eigen::ComputeThinU | Eigen::ComputeThinV);
  return W * svd.solve(-c);
}

/// The state pushed off the joints: positions by ~1e-5 m, attitudes by ~1e-6 rad,
/// velocities by ~1e-4 m/s, rates by ~1e-5 rad/s, times `scale` (fixed seed).
VectorX<double> Perturbation(const sim::Model<double>& m, double scale = 1.0) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VectorX<double> d = VectorX<double>::Zero(m.StateSize());
  for (int b = 0; b < static_cast<int>(m.bodies.size()); ++b) {
    const int o = m.BodyOffset(b);
    for (int i = 0; i < 3; ++i) d[o + i] = 1e-5 * u(rng);
    for (int i = 0; i < 3; ++i) d[o + 3 + i] = 1e-4 * u(rng);
    for (int i = 0; i < 4; ++i) d[o + 6 + i] = 0.5e-6 * u(rng);
    for (int i = 0; i < 3; ++i) d[o + 10 + i] = 1e-5 * u(rng);
  }
  return scale * d;
}

class ProjectionTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ProjectionTest, PutsTheStateBackOnTheJointsByTheSmallestCorrection) {
  const sim::Problem p = TypedCluster(GetParam());
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  const int nb = static_cast<int>(m.bodies.size());
  const double t = 0.0;  // x0 is assembled here (the driven links: L1(0), L̇1(0))
  const VectorX<double> x_off = m.x0 + Perturbation(m);
  const Rows before = RowsAt(m, t, x_off);
  ASSERT_GT(before.c.size(), 0);
  ASSERT_GT(before.c.lpNorm<Eigen::Infinity>(), 1e-7);  // the perturbation moved it off

  VectorX<double> x = x_off;
  sim::Data<double> data(m);
  bool changed = false;
  const sim::RhsStatus s = sim::ProjectOntoJoints(m, t, &x, &data, &changed);
  ASSERT_TRUE(s.ok) << s.message;
  EXPECT_TRUE(changed);

  // On the joints. Positions: one Gauss–Newton step from |c| ~ 1e-5 leaves the
  // second-order term |δ|²/ℓ with lever arms ℓ ~ 20 m, ~1e-11; 1e-10 (m or rad) bounds it.
  // Velocities: ċ is linear in them, exact up to rounding of |v| ~ 2000 m/s (~1e-12).
  const Rows after = RowsAt(m, t, x);
  EXPECT_LT(after.c.lpNorm<Eigen::Infinity>(), 1e-10) << "c before " << before.c.transpose();
  EXPECT_LT(after.cdot.lpNorm<Eigen::Infinity>(), 1e-9) << "ċ before " << before.cdot.transpose();

  // The position and attitude step is the smallest in the kinetic-energy metric: the
  // dense KKT solution at x_off (first order, as the step; δθ_B from the quaternions).
  const Eigen::MatrixXd M = MassMatrix(m);
  const Eigen::VectorXd d_ref = SmallestCorrection(M, before.G, before.c);
  Eigen::VectorXd d(6 * nb);
  for (int b = 0; b < nb; ++b) {
    const int o = m.BodyOffset(b);
    d.segment<3>(6 * b) = x.segment<3>(o) - x_off.segment<3>(o);
    const Vector4<double> q0 = x_off.segment<4>(o + 6), q1 = x.segment<4>(o + 6);
    const Quaternion<double> a(q0[0], q0[1], q0[2], q0[3]), c(q1[0], q1[1], q1[2], q1[3]);
    // q1 = q0 + ½ q0 ⊗ (0, δθ): δθ = 2 vec(q0⁻¹ ⊗ q1) / |q0|² (q0 is not unit here).
    const Quaternion<double> rel = a.conjugate() * c;
    d.segment<3>(6 * b + 3) = 2.0 * rel.vec() / a.squaredNorm();
  }
  // First-order agreement: the step and the reference differ by O(|δ|²) relative to |δ|
  // (~1e-5), plus the normalisation of q0 in R (|q0| − 1 ~ 1e-6): 1e-4 relative.
  std::printf("%s: |c| %.2e → %.2e, |ċ| %.2e → %.2e, step vs smallest %.2e relative\n",
              GetParam().c_str(), before.c.lpNorm<Eigen::Infinity>(),
              after.c.lpNorm<Eigen::Infinity>(), before.cdot.lpNorm<Eigen::Infinity>(),
              after.cdot.lpNorm<Eigen::Infinity>(), (d - d_ref).norm() / d_ref.norm());
  EXPECT_LT((d - d_ref).norm(), 1e-4 * d_ref.norm()) << "step " << d.transpose() << "\nref  "
                                                       << d_ref.transpose();

  // Made of joint reaction pairs: the linear momentum and the centre of mass are kept
  // (to rounding of m|v| ~ 1e8 kg m/s and m|p| ~ 1e10 kg m).
  Vector3<double> P0 = Vector3<double>::Zero(), P1 = P0, C0 = P0, C1 = P0;
  for (int b = 0; b < nb; ++b) {
    const int o = m.BodyOffset(b);
    P0 += m.bodies[b].mass * x_off.segment<3>(o + 3);
    P1 += m.bodies[b].mass * x.segment<3>(o + 3);
    C0 += m.bodies[b].mass * x_off.segment<3>(o);
    C1 += m.bodies[b].mass * x.segment<3>(o);
  }
  EXPECT_LT((P1 - P0).norm(), 1e-12 * P0.norm());
  EXPECT_LT((C1 - C0).norm(), 1e-13 * C0.norm());

  // A second projection finds nothing left to do (to the same bounds).
  VectorX<double> x2 = x;
  ASSERT_TRUE(sim::ProjectOntoJoints(m, t, &x2, &data, &changed).ok);
  EXPECT_LT((x2 - x).lpNorm<Eigen::Infinity>(), 1e-9);
}

INSTANTIATE_TEST_SUITE_P(AllTypes, ProjectionTest,
                         ::testing::Values("fixed", "revolute", "spherical", "prismatic", "planar",
                                           "distance", "linkage"));

TEST(Projection, ReleasedJointsAreLeftAlone) {
  sim::Problem p = TypedCluster("revolute");
  for (sim::JointProblem& j : p.joints) j.phases[0].type = sim::JointType::kFree;
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  VectorX<double> x = m.x0 + Perturbation(m);
  const VectorX<double> x_off = x;
  sim::Data<double> data(m);
  bool changed = true;
  ASSERT_TRUE(sim::ProjectOntoJoints(m, 0.0, &x, &data, &changed).ok);
  EXPECT_FALSE(changed);
  EXPECT_EQ(x, x_off);
}

// The default (auto): projection with the explicit methods, Baumgarte with CVODE.
TEST(Projection, IsTheDefaultWithExplicitIntegrators) {
  sim::Problem p = TypedCluster("revolute");
  EXPECT_EQ(p.mechanism.drift, sim::DriftControl::kAuto);
  for (const char* method : {"dopri5", "merson", "rk4"}) {
    p.integrator.method = sim::IntegratorMethodFromName(method);
    const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
    EXPECT_TRUE(m.mechanism.project) << method;
    EXPECT_EQ(m.mechanism.baumgarte_alpha, 0.0) << method;
  }
  p.integrator.method = sim::IntegratorMethod::kCvode;
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  EXPECT_FALSE(m.mechanism.project);
  EXPECT_EQ(m.mechanism.baumgarte_alpha, p.mechanism.stabilization);
  p.mechanism.drift = sim::DriftControl::kBaumgarte;
  p.integrator.method = sim::IntegratorMethod::kDopri5;
  EXPECT_FALSE(sim::BuildModel(p, sim::Parameters<double>()).mechanism.project);
}

TEST(Projection, NeedsAnExplicitIntegrator) {
  sim::Problem p = TypedCluster("revolute");
  p.mechanism.drift = sim::DriftControl::kProjection;
  p.integrator.method = sim::IntegratorMethod::kCvode;
  try {
    sim::BuildModel(p, sim::Parameters<double>());
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mechanism.drift: projection needs an explicit integrator"),
              std::string::npos)
        << e.what();
  }
}

// Derivatives of the projection's correction δ(p) = Π(x0(p) + offset) − x0(p) − offset
// with respect to eight model parameters (masses, inertias, joint points, hinge angle and
// rate: they move the assembled state, the rows and the metric), from one Jet projection,
// against central differences of the double projection. The cluster sits at the origin
// (|x| ~ 20 m, 20 m/s) and is pushed 100 times further than above (δ ~ 1e-3), so that the
// differences of δ are not lost in the rounding of the state.
VectorX<double> Correction(const sim::Problem& p, const sim::Parameters<double>& params,
                           const VectorX<double>& offset) {
  const sim::Model<double> m = sim::BuildModel(p, params);
  VectorX<double> x = m.x0 + offset;
  sim::Data<double> data(m);
  bool changed = false;
  EXPECT_TRUE(sim::ProjectOntoJoints(m, 0.3, &x, &data, &changed).ok);
  return x - m.x0 - offset;
}

TEST(Projection, JetDerivativesMatchCentralDifferences) {
  sim::Problem p = TypedCluster("revolute");
  p.bodies[0].initial.altitude = 0.0;
  p.bodies[0].initial.velocity_ned = {20.0, 0.0, -1.0};
  sim::Parameters<double> known;
  const sim::Model<double> m = sim::BuildModel(p, known);
  const VectorX<double> offset = Perturbation(m, 100.0);
  std::vector<std::pair<std::string, double>> seeds;
  for (const auto& [path, value] : known.Known())
    if (value != 0.0 && seeds.size() < static_cast<std::size_t>(kJetSize))
      seeds.push_back({path, value});
  ASSERT_EQ(seeds.size(), static_cast<std::size_t>(kJetSize));
  sim::Parameters<Jet8> jp;
  for (int k = 0; k < kJetSize; ++k) {
    Jet8 j(seeds[k].second);
    j.v[k] = 1.0;
    jp.Set(seeds[k].first, j);
  }
  const sim::Model<Jet8> jm = sim::BuildModel(p, jp);
  VectorX<Jet8> jx = jm.x0;
  for (int i = 0; i < jx.size(); ++i) jx[i] += offset[i];
  sim::Data<Jet8> jdata(jm);
  bool changed = false;
  ASSERT_TRUE(sim::ProjectOntoJoints(jm, Jet8(0.3), &jx, &jdata, &changed).ok);
  VectorX<Jet8> jd = jx - jm.x0;
  for (int i = 0; i < jd.size(); ++i) jd[i] -= offset[i];
  const VectorX<double> nominal = Correction(p, sim::Parameters<double>(), offset);
  ASSERT_GT(nominal.lpNorm<Eigen::Infinity>(), 1e-5);
  for (int i = 0; i < jd.size(); ++i) EXPECT_NEAR(jd[i].a, nominal[i], 1e-13) << i;
  int moved = 0;
  double worst = 0.0;  // largest |Jet − fd| / (scale of fd) over all entries, printed
  for (int k = 0; k < kJetSize; ++k) {
    const double pk = seeds[k].second, h = 1e-4 * std::max(std::abs(pk), 1.0);
    sim::Parameters<double> plus, minus;
    plus.Set(seeds[k].first, pk + h);
    minus.Set(seeds[k].first, pk - h);
    const VectorX<double> fd =
        (Correction(p, plus, offset) - Correction(p, minus, offset)) / (2.0 * h);
    // Central differences: truncation O(h²) ~ 1e-8 relative; rounding: δ is formed from
    // states of ~20 m, so ~1e-14 absolute per evaluation, 1e-14/h in fd — what limits the
    // agreement (the worst entry moves from 4e-7 to 9e-6 of the scale as h goes from 1e-3
    // to 1e-5 relative). The tolerance 1e-6 of the derivative's scale plus that rounding
    // is far below a wrong term.
    const double scale = fd.lpNorm<Eigen::Infinity>();
    if (scale > 1e-3 * nominal.lpNorm<Eigen::Infinity>() / std::max(std::abs(pk), 1.0)) ++moved;
    for (int i = 0; i < jd.size(); ++i) {
      EXPECT_NEAR(jd[i].v[k], fd[i], 1e-6 * scale + 1e-14 / h) << seeds[k].first << ", x[" << i << "]";
      if (scale > 0.0) worst = std::max(worst, std::abs(jd[i].v[k] - fd[i]) / scale);
    }
  }
  std::printf("correction derivatives: %d of 8 parameters move it; worst |Jet − fd| %.2e of scale\n",
              moved, worst);
  EXPECT_GE(moved, 4);
}

}  // namespace
}  // namespace sepsim
