// Free-flight physics that needs no reference data: conservation laws of a torque-free
// body, and exact derivatives (Jet runs) against central differences.
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include <gtest/gtest.h>

#include "sim/core/rotation.h"
#include "sim/dynamics/simulate.h"

namespace sepsim {
namespace {

using sim::Parameters;
using sim::Problem;

// A body in vacuum with no gravity: torque-free rotation about an asymmetric inertia
// (the intermediate axis is unstable, so the motion is a real tumble).
Problem TorqueFreeTumbler() {
  Problem p;
  p.name = "torque_free";
  p.earth.shape = sim::EarthProblem::Shape::kFlat;
  p.gravity.model = sim::GravityProblem::Model::kConstant;
  p.gravity.g0 = 0.0;
  p.atmosphere.model = sim::AtmosphereProblem::Model::kNone;
  sim::BodyProblem b;
  b.name = "tumbler";
  b.mass = 100.0;
  b.Ixx = 10.0;
  b.Iyy = 20.0;
  b.Izz = 25.0;
  b.Ixz = 1.5;  // a product of inertia, as Table 3's Ixz
  b.initial.altitude = 1000.0;
  b.initial.rate_B = {0.05, 2.0, -0.05};  // [rad/s] near the (unstable) intermediate axis
  p.bodies.push_back(b);
  p.stop_time = 100.0;
  p.integrator.rtol = 1e-11;
  p.integrator.atol = 1e-11;
  p.output.interval = 1.0;
  return p;
}

TEST(TorqueFree, KeepsAngularMomentumEnergyAndUnitQuaternion) {
  const Problem p = TorqueFreeTumbler();
  const sim::Model<double> model = sim::BuildModel(p, Parameters<double>());
  sim::MultibodySystem<double> system(model);
  const auto r = sim::Integrate(system, model.start_time, model.x0, model.stop_time, model.integrator);
  ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  const Matrix3<double>& I = model.bodies[0].I_B;
  auto invariants = [&](const VectorX<double>& x, Vector3<double>* h_W, double* energy, double* qnorm) {
    const Vector4<double> q = x.segment<4>(6);
    const Vector3<double> w = x.segment<3>(10);
    *h_W = RotationFromQuaternion(q) * (I * w);
    *energy = 0.5 * w.dot(I * w);
    *qnorm = q.norm();
  };
  Vector3<double> h0, h1;
  double e0, e1, n0, n1;
  invariants(model.x0, &h0, &e0, &n0);
  invariants(r.x_final, &h1, &e1, &n1);
  // rtol 1e-11 per step over ~1e4 steps: drift a few 1e-9 relative; 1e-8 leaves margin.
  EXPECT_LT((h1 - h0).norm() / h0.norm(), 1e-8);
  EXPECT_LT(std::abs(e1 - e0) / e0, 1e-8);
  // No norm-restoring term (rotation.h); at rtol 1e-11 the norm drifts by ~1e-11 per
  // step and MultibodySystem::Project rescales beyond kQuaternionNormTolerance.
  EXPECT_NEAR(n1, 1.0, sepsim::kQuaternionNormTolerance);
  // It did tumble: spinning near the intermediate axis, the body flips over, so the pitch
  // rate q (initially +2 rad/s) changes sign during the run.
  const auto& tr = system.trajectory();
  int q_channel = -1;
  for (size_t c = 0; c < tr.channels.size(); ++c)
    if (tr.channels[c].name == "tumbler.q") q_channel = static_cast<int>(c);
  ASSERT_GE(q_channel, 0);
  double q_min = 1e9;
  for (const auto& row : tr.samples) q_min = std::min(q_min, row[q_channel]);
  EXPECT_LT(q_min, -1.0);
}

// A body turning steadily about a principal axis at 20 deg/s (an auxiliary after release,
// Table 3's rate) for 10 s, DOPRI5 at rtol = atol = 1e-8 (the cluster benchmark's setting).
// The exact attitude is a rotation by ωt about y. A norm-restoring term k(1 − |q|²)q
// (k = 1 s⁻¹) in the quaternion rate makes the error estimate ~1000 times the one of the
// rotation itself and the run take 61 steps; without it, 18. The bound of 30 steps fails
// if such a term, or anything else that is not the motion, sets the step size.
TEST(TorqueFree, SteadyTurnStepsAreSetByTheMotion) {
  Problem p = TorqueFreeTumbler();
  p.bodies[0].Ixz = 0.0;
  p.bodies[0].Izz = p.bodies[0].Iyy;
  constexpr double kRate = 20.0 * M_PI / 180.0;  // [rad/s]
  p.bodies[0].initial.rate_B = {0.0, kRate, 0.0};
  p.stop_time = 10.0;
  p.integrator.rtol = 1e-8;
  p.integrator.atol = 1e-8;
  p.output.interval = 10.0;
  const sim::Model<double> model = sim::BuildModel(p, Parameters<double>());
  sim::MultibodySystem<double> system(model);
  const auto r = sim::Integrate(system, model.start_time, model.x0, model.stop_time, model.integrator);
  ASSERT_EQ(r.status, sim::IntegrationStatus::kReachedEnd) << r.message;
  EXPECT_LE(r.stats.steps, 30);
  // Attitude error: ~1e-8 local error per step over ~20 steps; 1e-6 rad leaves margin and
  // still catches a wrong rate (0.1 % of ωt is 3.5e-3 rad).
  const Matrix3<double> R = RotationFromQuaternion(Vector4<double>(r.x_final.segment<4>(6)));
  const Matrix3<double> R_exact = RotationFromQuaternion(Vector4<double>(model.x0.segment<4>(6))) *
                                  RotY(kRate * p.stop_time);
  const Eigen::AngleAxisd error(R_exact.transpose() * R);
  EXPECT_LT(std::abs(error.angle()), 1e-6);
}

// A system that records, around MultibodySystem::Project, how far the attitude quaternion
// is off the unit sphere (before and after) and how often Project rescaled it.
class QuaternionNormProbe final : public sim::OdeSystem<double> {
 public:
  explicit QuaternionNormProbe(const sim::Model<double>& model) : system_(model) {}
  int StateSize() const override { return system_.StateSize(); }
  sim::RhsStatus Derivative(const double& t, const VectorX<double>& x, VectorX<double>* xdot) override {
    return system_.Derivative(t, x, xdot);
  }
  sim::RhsStatus Project(const double& t, VectorX<double>* x, bool* changed) override {
    const double before = std::abs(x->segment<4>(6).norm() - 1.0);
    const sim::RhsStatus s = system_.Project(t, x, changed);
    const double after = std::abs(x->segment<4>(6).norm() - 1.0);
    max_before = std::max(max_before, before);
    max_after = std::max(max_after, after);
    if (*changed) ++rescaled;
    return s;
  }
  double ErrorWeight(int i) const override { return system_.ErrorWeight(i); }
  std::string StateName(int i) const override { return system_.StateName(i); }

  double max_before = 0.0, max_after = 0.0;
  int rescaled = 0;

 private:
  sim::MultibodySystem<double> system_;
};

// A quaternion off the unit sphere by 1e-4 (far more drift than a run accumulates: at
// rtol 1e-9 a 2000 s tumble drifts by ~1e-8, so Project's rescaling is rare by design):
// the first step's Project rescales it, the integration continues from there (explicit RK
// re-evaluate f), |q| stays within the tolerance at every step end, and the motion is the
// one from the unit quaternion — the rescaling changes no attitude.
TEST(TorqueFree, DriftedQuaternionIsPutBackOnTheUnitSphere) {
  Problem p = TorqueFreeTumbler();
  p.stop_time = 20.0;
  p.integrator.rtol = 1e-10;
  p.integrator.atol = 1e-10;
  const sim::Model<double> model = sim::BuildModel(p, Parameters<double>());
  const double tolerance = QuaternionNormTolerance(p.integrator.rtol);
  ASSERT_EQ(tolerance, kQuaternionNormTolerance);
  VectorX<double> x0 = model.x0;
  x0.segment<4>(6) *= 1.0 + 1e-4;
  QuaternionNormProbe probe(model);
  const auto r = sim::Integrate(probe, model.start_time, x0, model.stop_time, model.integrator);
  ASSERT_EQ(r.status, sim::IntegrationStatus::kReachedEnd) << r.message;
  EXPECT_GT(probe.max_before, 0.9e-4);
  EXPECT_GE(probe.rescaled, 1);
  EXPECT_LE(probe.max_after, tolerance);
  QuaternionNormProbe reference(model);  // from the unit quaternion
  const auto r0 = sim::Integrate(reference, model.start_time, model.x0, model.stop_time,
                                 model.integrator);
  ASSERT_EQ(r0.status, sim::IntegrationStatus::kReachedEnd) << r0.message;
  // The same motion: the two runs differ by their own integration errors (rtol 1e-10 over
  // a 20 s tumble, ~1e-8); 1e-6 catches a rescaling that moved the attitude or the rates.
  const Matrix3<double> R = RotationFromQuaternion(Vector4<double>(r.x_final.segment<4>(6)));
  const Matrix3<double> R0 = RotationFromQuaternion(Vector4<double>(r0.x_final.segment<4>(6)));
  EXPECT_LT((R - R0).norm(), 1e-6);
  EXPECT_LT((r.x_final.segment<3>(10) - r0.x_final.segment<3>(10)).norm(), 1e-6);
}

// A draggy, damped tumbling brick over a flat Earth in an exponential atmosphere, with a
// lift coefficient so that mass, inertia, CG-free aero and initial conditions all matter.
Problem DampedBrick() {
  Problem p;
  p.name = "damped_brick";
  p.earth.shape = sim::EarthProblem::Shape::kFlat;
  p.gravity.model = sim::GravityProblem::Model::kConstant;
  p.atmosphere.model = sim::AtmosphereProblem::Model::kUs1976;
  sim::BodyProblem b;
  b.name = "brick";
  b.mass = 2.0;
  b.Ixx = 0.02;
  b.Iyy = 0.06;
  b.Izz = 0.07;
  b.Ixz = 0.003;
  b.aero.model = sim::AeroProblem::Model::kConstant;
  b.aero.reference_area = 0.05;
  b.aero.reference_span = 0.2;
  b.aero.reference_chord = 0.3;
  b.aero.CD = 0.8;
  b.aero.CL = 0.2;
  b.aero.Cm = 0.01;
  b.aero.Clp = -0.5;
  b.aero.Cmq = -2.0;
  b.aero.Cnr = -0.7;
  // Reference coordinates (station aft, WL up): 0.02 m ahead of and 0.01 m below the CG.
  b.aero.moment_reference_ref = std::array<double, 3>{-0.02, 0.0, -0.01};
  b.initial.altitude = 3000.0;
  b.initial.velocity_ned = {60.0, 5.0, -10.0};
  b.initial.euler = {0.1, 0.2, 0.3};
  b.initial.rate_B = {0.5, 1.0, 0.0};  // r = 0: derivatives at a zero rate must be finite
  p.bodies.push_back(b);
  p.stop_time = 5.0;
  p.integrator.rtol = 1e-12;
  p.integrator.atol = 1e-12;
  p.output.interval = 0.5;
  return p;
}

class Gradients : public ::testing::TestWithParam<const char*> {};

// With DOPRI5 the Jet run follows the double run's steps; a perturbed double run may
// choose other steps, so central differences carry integration noise ~rtol·|x|/h. At
// rtol 1e-13 and h ≈ 1e-4 of the value that is ~1e-7 relative; RK4 with a fixed step has
// no such noise (the Jet gives the exact derivative of the same discrete map).
TEST_P(Gradients, FinalStateMatchesCentralDifferences) {
  Problem p = DampedBrick();
  p.integrator.method = sim::IntegratorMethodFromName(GetParam());
  p.integrator.rtol = p.integrator.atol = 1e-13;
  p.integrator.fixed_step = 1e-3;
  p.stop_time = 2.0;  // long enough for aero and tumbling to couple, short of chaos
  const std::vector<std::string> paths = {
      "bodies.brick.mass",
      "bodies.brick.inertia.yy",
      "bodies.brick.inertia.xz",
      "bodies.brick.aero.coefficients.CD",
      "bodies.brick.aero.damping.Cmq",
      "bodies.brick.initial.velocity_ned[0]",
      "bodies.brick.initial.euler.pitch",
      "bodies.brick.initial.rates.r",
  };
  Parameters<double> known;
  sim::BuildModel(p, known);
  Parameters<Jet8> jp;
  for (size_t i = 0; i < paths.size(); ++i) {
    ASSERT_TRUE(known.Known().count(paths[i])) << paths[i];
    Jet8 j(known.Known().at(paths[i]));
    j.v[i] = 1.0;
    jp.Set(paths[i], j);
  }
  const sim::Model<Jet8> jm = sim::BuildModel(p, jp);
  EXPECT_TRUE(jp.Unused().empty());
  const sim::SimulationResult<Jet8> jr = sim::Simulate(jm);
  ASSERT_TRUE(jr.ok()) << jr.integration.message;
  const VectorX<Jet8>& xj = jr.integration.x_final;
  for (int k = 0; k < xj.size(); ++k) ASSERT_TRUE(IsFiniteScalar(xj[k])) << "state " << k;

  for (size_t i = 0; i < paths.size(); ++i) {
    const double v0 = known.Known().at(paths[i]);
    // Relative step (1e-5 of the value; 1e-5 absolute for a zero nominal): truncation error
    // ~1e-10 of the derivative even where it varies like 1/I.
    const double h = 1e-5 * (v0 != 0.0 ? std::abs(v0) : 1.0);
    auto final_state = [&](double v) {
      Parameters<double> dp;
      dp.Set(paths[i], v);
      return sim::Simulate(sim::BuildModel(p, dp)).integration.x_final;
    };
    const VectorX<double> fd = (final_state(v0 + h) - final_state(v0 - h)) / (2 * h);
    ASSERT_EQ(xj.size(), 13) << "one body: position, velocity, quaternion, rates";
    // Each quantity at its own scale: position [m], velocity [m/s], quaternion [-] and body
    // rates [rad/s] per unit of the input differ by orders of magnitude. Per block, 1e-6 of
    // the block's largest derivative (central differences with h = 1e-5 of the value have
    // truncation ~h² ≈ 1e-10 and integration noise ~rtol·|x|/h ≈ 1e-8 relative), plus a
    // floor for that noise on entries of a block whose derivatives are all near zero:
    // 1e-13·max|x_block|/h (rtol times the block's size, differenced over 2h).
    const VectorX<double> x0 = jr.integration.x_final.unaryExpr([](const Jet8& j) { return j.a; });
    const struct { const char* name; int first, size; } blocks[] = {
        {"position", 0, 3}, {"velocity", 3, 3}, {"quaternion", 6, 4}, {"rates", 10, 3}};
    for (const auto& b : blocks) {
      const double scale = fd.segment(b.first, b.size).cwiseAbs().maxCoeff();
      const double noise = 1e-13 * x0.segment(b.first, b.size).cwiseAbs().maxCoeff() / h;
      double worst = 0.0;
      for (int k = b.first; k < b.first + b.size; ++k) {
        EXPECT_NEAR(xj[k].v[i], fd[k], 1e-6 * scale + noise) << paths[i] << " " << b.name << " state " << k;
        worst = std::max(worst, std::abs(xj[k].v[i] - fd[k]) / (scale + noise));
      }
      std::printf("%-40s %-10s scale %9.3g  worst |jet - fd| / scale %.2g\n", paths[i].c_str(), b.name, scale, worst);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, Gradients, ::testing::Values("dopri5", "rk4"));

TEST(GradientsAtRest, NoNaNAtZeroVelocityAndRate) {
  // A body at rest with zero rates in an atmosphere: α, β, |v| and the damping terms are
  // all at their singular points.
  Problem p = DampedBrick();
  p.bodies[0].initial.velocity_ned = {0.0, 0.0, 0.0};
  p.bodies[0].initial.rate_B = {0.0, 0.0, 0.0};
  p.stop_time = 1.0;
  Parameters<Jet8> jp;
  jp.Set("bodies.brick.initial.velocity_ned[0]", Jet8(0.0, 0));
  jp.Set("bodies.brick.initial.velocity_ned[1]", Jet8(0.0, 1));
  jp.Set("bodies.brick.initial.rates.p", Jet8(0.0, 2));
  jp.Set("bodies.brick.aero.coefficients.CD", Jet8(0.8, 3));
  jp.Set("bodies.brick.mass", Jet8(2.0, 4));
  const sim::Model<Jet8> jm = sim::BuildModel(p, jp);
  const sim::SimulationResult<Jet8> jr = sim::Simulate(jm);
  ASSERT_TRUE(jr.ok()) << jr.integration.message;
  for (const auto& row : jr.trajectory.samples)
    for (size_t c = 0; c < row.size(); ++c)
      ASSERT_TRUE(IsFiniteScalar(row[c])) << jr.trajectory.channels[c].name << " at t = " << row[0].a;
}

}  // namespace
}  // namespace sepsim

namespace sepsim {
namespace {

// Vacuum drop under constant gravity onto the ground event: t_hit = sqrt(2 h / g).
sim::Problem VacuumDrop(double altitude) {
  sim::Problem p;
  p.name = "vacuum_drop";
  p.atmosphere.model = sim::AtmosphereProblem::Model::kNone;
  sim::BodyProblem b;
  b.name = "ball";
  b.initial.altitude = altitude;
  p.bodies.push_back(b);
  sim::EventProblem e;
  e.name = "ground";
  e.channel = "ball.altitude";
  e.threshold = 0.0;
  e.direction = sim::EventProblem::Direction::kFalling;
  p.events.push_back(e);
  p.stop_time = 100.0;
  return p;
}

TEST(Events, GroundImpactTimeAndItsDerivative) {
  const double h = 1000.0, g = 9.80665;
  const sim::Problem p = VacuumDrop(h);
  sim::Parameters<Jet8> jp;
  jp.Set("bodies.ball.initial.altitude", Jet8(h, 0));
  const sim::SimulationResult<Jet8> r = sim::Simulate(sim::BuildModel(p, jp));
  ASSERT_TRUE(r.ok()) << r.integration.message;
  ASSERT_EQ(r.integration.status, sim::IntegrationStatus::kStoppedByEvent);
  ASSERT_EQ(r.integration.events.size(), 1u);
  EXPECT_EQ(r.integration.events[0].name, "ground");
  // Located to the event tolerance (1e-10 s); the polynomial dense output is exact for
  // this quadratic, so only the root-finder's tolerance remains.
  EXPECT_NEAR(r.integration.t_final.a, std::sqrt(2 * h / g), 1e-9);
  // d t_hit / d h = 1 / sqrt(2 g h), analytic; the IFT step is exact here up to rounding.
  EXPECT_NEAR(r.integration.t_final.v[0], 1.0 / std::sqrt(2 * g * h), 1e-9);
  // Central differences of the double run agree (step 1 m; the function is smooth).
  auto t_hit = [&](double alt) {
    return sim::Simulate(sim::BuildModel(VacuumDrop(alt), sim::Parameters<double>())).integration.t_final;
  };
  EXPECT_NEAR(r.integration.t_final.v[0], (t_hit(h + 1.0) - t_hit(h - 1.0)) / 2.0, 1e-8);
  // The last sample is at the event, at altitude 0.
  const auto& last = r.trajectory.samples.back();
  EXPECT_NEAR(last[0].a, r.integration.t_final.a, 1e-12);
}

TEST(Failures, NonFiniteStateStopsWithTimeBodyAndQuantity) {
  sim::Problem p = VacuumDrop(1000.0);
  p.events.clear();
  p.bodies[0].mass = 0.0;  // the loader rejects this; built directly it makes F/m = NaN
  p.bodies[0].aero.model = sim::AeroProblem::Model::kConstant;
  p.bodies[0].aero.reference_area = 1.0;
  p.bodies[0].aero.CD = 1.0;
  p.atmosphere.model = sim::AtmosphereProblem::Model::kUs1976;
  p.bodies[0].initial.velocity_ned = {100.0, 0.0, 0.0};
  const sim::SimulationResult<double> r = sim::Simulate(sim::BuildModel(p, sim::Parameters<double>()));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.integration.message.find("t = "), std::string::npos) << r.integration.message;
  EXPECT_NE(r.integration.message.find("ball."), std::string::npos) << r.integration.message;
  // The output written so far is kept (at least the initial sample).
  EXPECT_GE(r.trajectory.samples.size(), 1u);
}

}  // namespace
}  // namespace sepsim
