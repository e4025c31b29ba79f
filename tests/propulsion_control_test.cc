// Propulsion, springs and control through the full simulation (BuildModel → MultibodySystem
// → DOPRI5): closed forms for thrust, back pressure, offset thrust, the throttle ramp; a
// spring between two free bodies (momentum, energy); a closed attitude loop on a gimballed
// engine against a constant disturbing moment (steady state of the first paper's law); a
// thruster fired at a joint release (fire time and its Jet derivative).
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "sim/core/rotation.h"
#include "sim/dynamics/simulate.h"
#include "testing/cluster_system.h"

namespace sepsim {
namespace {

using sim::Parameters;
using sim::Problem;

int ChannelIndex(const sim::Trajectory<double>& tr, const std::string& name) {
  for (size_t c = 0; c < tr.channels.size(); ++c)
    if (tr.channels[c].name == name) return static_cast<int>(c);
  ADD_FAILURE() << "no channel " << name;
  return 0;
}

// One body, flat Earth, no gravity, no aerodynamics, at rest.
Problem RocketProblem(double altitude, sim::AtmosphereProblem::Model atmosphere) {
  Problem p = testing::VacuumProblem();
  p.atmosphere.model = atmosphere;
  sim::BodyProblem b = testing::PlainBody("rocket", 1.0e4, 2.0e4, 5.0e4, 5.0e4);
  b.initial.altitude = altitude;
  b.initial.position_W = {0.0, 0.0, -altitude};
  p.bodies.push_back(b);
  p.stop_time = 5.0;
  return p;
}

sim::EngineProblem AxialEngine(double thrust, double l, double dz) {
  sim::EngineProblem e;
  e.position_reference = testing::RefFromBody(-l, 0.0, dz);
  e.direction_B = {1.0, 0.0, 0.0};
  e.vacuum_thrust = thrust;
  return e;
}

// (a) v = T/m · t along body x (= W x at zero attitude), exactly: constant force.
TEST(PropulsionDynamics, AxialThrustInVacuumGivesVelocityTOverMT) {
  Problem p = RocketProblem(0.0, sim::AtmosphereProblem::Model::kNone);
  p.bodies[0].engines.push_back(AxialEngine(2.0e5, 5.0, 0.0));
  const auto r = sim::Simulate(sim::BuildModel(p, Parameters<double>()));
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const double v_expected = 2.0e5 / 1.0e4 * 5.0;
  // A constant acceleration is integrated exactly by a 5th-order method: roundoff only.
  EXPECT_NEAR(r.integration.x_final[3], v_expected, 1e-9 * v_expected);
  EXPECT_NEAR(r.integration.x_final[0], 0.5 * 20.0 * 25.0, 1e-9 * 250.0);
  EXPECT_NEAR(r.integration.x_final[5], 0.0, 1e-12);
  const auto& tr = r.trajectory;
  EXPECT_NEAR(tr.samples.back()[ChannelIndex(tr, "rocket.thrust")], 2.0e5, 1e-6);
}

// (a) back pressure: F = T_vac − p_a A_e with p_a of US 1976 at 10 km, by hand:
// geopotential H = r0 h/(r0 + h) (r0 = 6356.766 km), troposphere p = p0 ((T0 + L H)/T0)^(g0 M/(R* |L|))
// with p0 = 101325 Pa, T0 = 288.15 K, L = −6.5 K/km, g0 M / (R* |L|) = 9.80665 · 0.0289644 /
// (8.31432 · 0.0065) (U.S. Standard Atmosphere 1976, eq. 33a).
TEST(PropulsionDynamics, BackPressureLossAtTenKilometresMatchesHandComputation) {
  const double h = 10000.0;
  const double r0 = 6356766.0;
  const double H = r0 * h / (r0 + h);
  const double T0 = 288.15, L = -0.0065;
  const double exponent = 9.80665 * 0.0289644 / (8.31432 * 0.0065);
  const double p_hand = 101325.0 * std::pow((T0 + L * H) / T0, exponent);
  std::printf("US 1976 at 10 km by hand: %.4f Pa (tables: 26499.9 Pa)\n", p_hand);
  const double T_vac = 2.0e5, Ae = 1.5;
  Problem p = RocketProblem(h, sim::AtmosphereProblem::Model::kUs1976);
  p.bodies[0].engines.push_back(AxialEngine(T_vac, 5.0, 0.0));
  p.bodies[0].engines[0].exit_area = Ae;
  const auto r = sim::Simulate(sim::BuildModel(p, Parameters<double>()));
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const auto& tr = r.trajectory;
  const double F = T_vac - p_hand * Ae;
  // The hand formula and the implementation share the 1976 constants; 1e-9 relative covers
  // roundoff of the power law. The velocity is exact (constant force, flat: altitude fixed).
  EXPECT_NEAR(p_hand, 26499.9, 0.05);  // the 1976 table at 10 km (5 digits)
  EXPECT_NEAR(tr.samples.back()[ChannelIndex(tr, "rocket.thrust")], F, 1e-9 * T_vac);
  EXPECT_NEAR(r.integration.x_final[3], F / 1.0e4 * 5.0, 1e-9 * F / 1.0e4 * 5.0);
}

// (a) an engine dz below the CG axis (body +z) along +x: M = p × F = (0, dz T, 0), and with
// rotation about y only (diagonal inertia) ω × Iω = 0, so q = T dz / Iyy · t exactly.
TEST(PropulsionDynamics, OffsetEngineGivesPitchAccelerationTDzOverIyy) {
  const double T = 1.0e5, dz = 0.2, Iyy = 5.0e4;
  Problem p = RocketProblem(0.0, sim::AtmosphereProblem::Model::kNone);
  p.bodies[0].engines.push_back(AxialEngine(T, 5.0, dz));
  p.stop_time = 2.0;
  const auto r = sim::Simulate(sim::BuildModel(p, Parameters<double>()));
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const double q_expected = T * dz / Iyy * 2.0;
  EXPECT_NEAR(r.integration.x_final[11], q_expected, 1e-9 * q_expected);
  EXPECT_NEAR(r.integration.x_final[10], 0.0, 1e-12);
  EXPECT_NEAR(r.integration.x_final[12], 0.0, 1e-12);
}

// (b) 100 % → 10 % at 35 %/s from t_s = 1 s (first paper, Figure 14). Closed form of the
// rate-limited follower (throttle.h): τ = 1 − r (t − t_s) until t_1 = t_s + (0.9 − r τ_f)/r,
// then τ = 0.1 + r τ_f exp(−(t − t_1)/τ_f). The velocity is T_vac/m ∫τ dt.
TEST(PropulsionDynamics, ThrottleRampMatchesClosedFormThroughTheSimulation) {
  const double T_vac = 2.0e5, m = 1.0e4, r = 0.35, tf = 0.02, ts = 1.0;
  Problem p = RocketProblem(0.0, sim::AtmosphereProblem::Model::kNone);
  p.bodies[0].engines.push_back(AxialEngine(T_vac, 5.0, 0.0));
  sim::ThrottleScheduleProblem& th = p.bodies[0].throttle;
  th.enabled = true;
  th.initial_level = 1.0;
  th.start_time = ts;
  th.command.breakpoints = {0.0};
  th.command.values = {0.1};
  th.rate_limit = r;
  th.time_constant = tf;
  p.stop_time = 6.0;
  p.output.interval = 0.05;
  const auto res = sim::Simulate(sim::BuildModel(p, Parameters<double>()));
  ASSERT_TRUE(res.ok()) << res.integration.message;
  const double t1 = ts + (0.9 - r * tf) / r;
  auto level = [&](double t) {
    if (t <= ts) return 1.0;
    if (t <= t1) return 1.0 - r * (t - ts);
    return 0.1 + r * tf * std::exp(-(t - t1) / tf);
  };
  auto integral = [&](double t) {  // ∫_0^t τ
    double s = std::min(t, ts);
    if (t > ts) {
      const double u = std::min(t, t1) - ts;
      s += u - 0.5 * r * u * u;
    }
    if (t > t1) s += 0.1 * (t - t1) + r * tf * tf * (1.0 - std::exp(-(t - t1) / tf));
    return s;
  };
  const auto& tr = res.trajectory;
  const int c_tau = ChannelIndex(tr, "rocket.throttle"), c_vx = ChannelIndex(tr, "rocket.vx");
  double worst_tau = 0.0, worst_v = 0.0;
  for (const auto& row : tr.samples) {
    worst_tau = std::max(worst_tau, std::abs(row[c_tau] - level(row[0])));
    worst_v = std::max(worst_v, std::abs(row[c_vx] - T_vac / m * integral(row[0])));
  }
  std::printf("throttle ramp: worst |Δτ| %.3g, worst |Δv| %.3g m/s\n", worst_tau, worst_v);
  // The command step at t_s and the kink at t_1 are not located as events: the step
  // control crosses them with local errors near rtol (1e-11); 1e-7 leaves margin while a
  // wrong rate (e.g. 0.3/s) or time constant shows at 1e-2.
  EXPECT_LT(worst_tau, 1e-7);
  EXPECT_LT(worst_v, 1e-6 * T_vac / m * 6.0);
  EXPECT_NEAR(tr.samples.back()[c_tau], 0.1, 1e-9);
}

// (c) A preloaded linear spring between two free bodies, offset from the line of centres
// so that both also spin. Nothing else acts: linear momentum stays zero, and the energy
// the spring gives up (F_0 δ + ½ k δ²) is the kinetic energy gained, translation and
// rotation, at every sample. The full-extension point (force jumps from F_0 to 0) is a
// model event on the spring's compression channel, so the step ends exactly there.
TEST(SpringDynamics, MomentumConservedAndSpringEnergyBecomesKineticEnergy) {
  Problem p = testing::VacuumProblem();
  sim::BodyProblem a = testing::PlainBody("a", 500.0, 80.0, 120.0, 150.0);
  sim::BodyProblem b = testing::PlainBody("b", 300.0, 40.0, 60.0, 70.0);
  b.initial.position_W = {0.9, 0.05, 0.0};
  p.bodies = {a, b};
  sim::SpringProblem s;
  s.name = "ejector";
  s.body_a = "a";
  s.body_b = "b";
  s.point_a_reference = testing::RefFromBody(0.3, 0.0, 0.1);
  s.point_b_reference = testing::RefFromBody(-0.2, 0.05, 0.05);
  s.free_length = 0.8;
  s.stroke = 0.5;
  s.stiffness = 2.0e4;
  s.preload = 200.0;
  p.springs.push_back(s);
  sim::EventProblem e;
  e.name = "spring_out";
  e.channel = "ejector.compression";
  e.threshold = 0.0;
  e.direction = sim::EventProblem::Direction::kFalling;
  e.stop = false;
  p.events.push_back(e);
  p.stop_time = 1.0;
  p.output.interval = 0.01;
  const sim::Model<double> model = sim::BuildModel(p, Parameters<double>());
  sim::MultibodySystem<double> sys(model);
  const auto r = sim::Integrate(sys, model.start_time, model.x0, model.stop_time, model.integrator);
  ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  ASSERT_EQ(r.events.size(), 1u);
  const auto& tr = sys.trajectory();
  const int c_e = ChannelIndex(tr, "ejector.energy"), c_d = ChannelIndex(tr, "ejector.compression");
  const double d0 = tr.samples.front()[c_d];
  const double E0 = 200.0 * d0 + 0.5 * 2.0e4 * d0 * d0;
  EXPECT_NEAR(tr.samples.front()[c_e], E0, 1e-9 * E0);
  EXPECT_GT(d0, 0.1);  // really compressed at the start
  auto kinetic = [&](const VectorX<double>& x, Vector3<double>* P) {
    double K = 0.0;
    P->setZero();
    for (int i = 0; i < 2; ++i) {
      const int o = model.BodyOffset(i);
      const Vector3<double> v = x.segment<3>(o + 3), w = x.segment<3>(o + 10);
      K += 0.5 * model.bodies[i].mass * v.squaredNorm() + 0.5 * w.dot(model.bodies[i].I_B * w);
      *P += model.bodies[i].mass * v;
    }
    return K;
  };
  Vector3<double> P;
  const double K_end = kinetic(r.x_final, &P);
  std::printf("spring: E0 %.9f J, kinetic at end %.9f J, |P| %.3g N s\n", E0, K_end, P.norm());
  // Equal and opposite forces: momentum changes by roundoff only (sums of 1e3 N steps).
  EXPECT_LT(P.norm(), 1e-9 * std::sqrt(2.0 * 500.0 * E0));
  // rtol 1e-11 per step over ~100 steps; 1e-8 relative is ~100× the expected error, and a
  // missing moment (or a one-sided force) breaks the balance at the percent level.
  EXPECT_NEAR(K_end, E0, 1e-8 * E0);
  EXPECT_EQ(tr.samples.back()[c_e], 0.0);
  // Both bodies spin: the force does not pass through the CGs.
  EXPECT_GT(r.x_final.segment<3>(10).norm(), 1e-3);
  EXPECT_GT(r.x_final.segment<3>(23).norm(), 1e-3);
}

// (d) Closed loop. A gimballed engine (thrust T at l = 2 m aft, dz below the CG axis) pushes
// a body; the offset is a constant nose-up moment T dz. The first paper's law on the pitch
// axis, effector the gimbal with δ_g = −δ_pitch (gimbal_gain −1):
//   M_y = T (dz cos δ_g − l sin δ_g)  (p × F with p = (−l, 0, dz), F = T (cos δ_g, 0, −sin δ_g))
// Steady state of the loop (θ̇ = θ̈ = 0, δ̇ = 0, Ė = 0):
//   M_y = 0           ⇒  tan δ_g = dz / l,  δ_ss = −atan(dz / l)
//   Ė = e = −θ = 0    ⇒  θ_ss = 0                           (integral action, K_I > 0)
//   δ̇ = 0 ⇒ c = δ     ⇒  K_D K_I E_ss = δ_ss, E_ss = δ_ss / (K_D K_I)
// and without integral action (K_I = 0): c = −K_D θ = δ_ss ⇒ θ_ss = −δ_ss / K_D.
// Linearised with b = T l / I = 2 1/s², K_s = 5, K_D = 1, K_R = 1 s the characteristic
// polynomial is s³(s + K_s) + b K_s K_D (1 + K_R s)(s + K_I): K_I = 0.5 gives
// s⁴ + 5s³ + 10s² + 15s + 5 (Routh: 5, 7, 11.4, 5 > 0: stable, slowest root ≈ −0.4 1/s),
// K_I = 0 gives s³ + 5s² + 10s + 10 (roots ≈ −2.65, −1.17 ± 1.5i). The test checks
// stability with Eigen too, then runs the nonlinear loop for 80 s (≥ 30 slowest time
// constants: the transient is below 1e-10 of the steady values).
struct LoopCase {
  double ki;
  double theta_ss, delta_ss, integral_ss;
};

void RunPitchLoop(const LoopCase& lc) {
  const double T = 1.0e4, l = 2.0, dz = 0.1, I = 1.0e4, kd = 1.0, kr = 1.0, ks = 5.0;
  {
    const double b = T * l / I;
    Eigen::Matrix4d A;
    A << 0, 1, 0, 0, 0, 0, b, 0, -ks * kd, -ks * kd * kr, -ks, ks * kd * lc.ki, -1, -kr, 0, 0;
    const Eigen::Vector4cd ev = A.eigenvalues();
    for (int i = 0; i < 4; ++i)
      if (lc.ki > 0.0 || std::abs(ev[i]) > 1e-12) {
        EXPECT_LT(ev[i].real(), -0.1) << ev[i];
      }
  }
  Problem p = RocketProblem(0.0, sim::AtmosphereProblem::Model::kNone);
  p.bodies[0] = testing::PlainBody("core", 1.0e4, I, I, I);
  p.bodies[0].engines.push_back(AxialEngine(T, l, dz));
  p.bodies[0].engines[0].gimbal_gain = {-1.0, -1.0};
  sim::ControllerProblem c;
  c.name = "tvc";
  c.body = "core";
  c.law = sim::ControllerProblem::Law::kThreeAxis;
  c.effector = sim::ControllerProblem::Effector::kGimbal;
  for (sim::AxisGainsProblem& a : c.axes) {
    a.kd = kd;
    a.kr = kr;
    a.ki = lc.ki;
    a.servo_gain = ks;
    a.rate_limit = 0.5;
    a.min_deflection = -0.3;
    a.max_deflection = 0.3;
  }
  p.controllers.push_back(c);
  p.stop_time = 80.0;
  p.output.interval = 1.0;
  const sim::Model<double> model = sim::BuildModel(p, Parameters<double>());
  EXPECT_EQ(model.extra_state_size, 6);
  const auto r = sim::Simulate(model);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const auto& tr = r.trajectory;
  const auto& last = tr.samples.back();
  const double theta = last[ChannelIndex(tr, "core.pitch")];
  const double delta = last[ChannelIndex(tr, "tvc.delta_pitch")];
  const double E = last[ChannelIndex(tr, "tvc.integral_pitch")];
  std::printf("pitch loop K_I=%g: θ %.3e (%.3e), δ %.9f (%.9f), E %.9f (%.9f)\n", lc.ki, theta,
              lc.theta_ss, delta, lc.delta_ss, E, lc.integral_ss);
  // Transient below 1e-10 of the values (see above) and integration error ~1e-10: 1e-8 rad.
  EXPECT_NEAR(theta, lc.theta_ss, 1e-8);
  EXPECT_NEAR(delta, lc.delta_ss, 1e-8);
  if (lc.ki > 0.0) {
    EXPECT_NEAR(E, lc.integral_ss, 1e-7);
  }
  EXPECT_NEAR(last[ChannelIndex(tr, "core.q")], 0.0, 1e-8);
  EXPECT_EQ(last[ChannelIndex(tr, "tvc.active")], 1.0);
  // It moved: the disturbance pitched the body before the loop caught it.
  double theta_max = 0.0;
  for (const auto& row : tr.samples) theta_max = std::max(theta_max, std::abs(row[ChannelIndex(tr, "core.pitch")]));
  EXPECT_GT(theta_max, 1e-3);
}

// Gradients through the loop: d(pitch and gimbal deflection at 4 s)/d K_D by a Jet run vs
// central differences (no events: the final time carries no derivative).
TEST(ControlLoop, JetDerivativeThroughTheLoopMatchesCentralDifferences) {
  auto problem = [] {
    Problem p = RocketProblem(0.0, sim::AtmosphereProblem::Model::kNone);
    p.bodies[0] = testing::PlainBody("core", 1.0e4, 1.0e4, 1.0e4, 1.0e4);
    p.bodies[0].engines.push_back(AxialEngine(1.0e4, 2.0, 0.1));
    sim::ControllerProblem c;
    c.name = "tvc";
    c.body = "core";
    for (sim::AxisGainsProblem& a : c.axes) {
      a.kd = 1.0;
      a.kr = 1.0;
      a.ki = 0.5;
      a.servo_gain = 5.0;
      a.rate_limit = 0.5;
      a.min_deflection = -0.3;
      a.max_deflection = 0.3;
    }
    p.controllers.push_back(c);
    p.stop_time = 4.0;
    return p;
  };
  const int state = 13 + 1;  // δ_pitch: after the body's 13 states, δ_roll first
  Parameters<Jet8> P;
  Jet8 kd(1.0);
  kd.v[0] = 1.0;
  P.Set("control.tvc.pitch.kd", kd);
  const auto rj = sim::Simulate(sim::BuildModel(problem(), P));
  ASSERT_TRUE(rj.ok()) << rj.integration.message;
  auto run = [&](double k) {
    Parameters<double> Q;
    Q.Set("control.tvc.pitch.kd", k);
    return sim::Simulate(sim::BuildModel(problem(), Q)).integration.x_final;
  };
  const double eps = 1e-5;
  const VectorX<double> xp = run(1.0 + eps), xm = run(1.0 - eps);
  const double ddelta_fd = (xp[state] - xm[state]) / (2 * eps);
  const double dqy_fd = (xp[7 + 1] - xm[7 + 1]) / (2 * eps);  // quaternion y ~ pitch/2
  std::printf("d δ_pitch(4 s)/d K_D: Jet %.9f, central %.9f; d q_y: Jet %.9f, central %.9f\n",
              rj.integration.x_final[state].v[0], ddelta_fd, rj.integration.x_final[8].v[0], dqy_fd);
  EXPECT_EQ(rj.integration.t_final.v[0], 0.0);
  // Smooth loop (no saturation reached after the first instants, where the Jet takes the
  // active branch's derivative): central-difference truncation ~ε² and noise rtol/ε ~ 1e-6.
  EXPECT_GT(std::abs(ddelta_fd), 1e-4);
  EXPECT_NEAR(rj.integration.x_final[state].v[0], ddelta_fd, 1e-5 * std::abs(ddelta_fd) + 1e-8);
  EXPECT_NEAR(rj.integration.x_final[8].v[0], dqy_fd, 1e-5 * std::abs(dqy_fd) + 1e-8);
}

TEST(ControlLoop, ThreeAxisLawOnGimbalHoldsPitchAgainstConstantMomentWithIntegral) {
  const double delta_ss = -std::atan(0.1 / 2.0);
  RunPitchLoop({0.5, 0.0, delta_ss, delta_ss / (1.0 * 0.5)});
}

TEST(ControlLoop, ProportionalLawSettlesAtThetaMinusDeltaOverKd) {
  const double delta_ss = -std::atan(0.1 / 2.0);
  RunPitchLoop({0.0, -delta_ss / 1.0, delta_ss, 0.0});
}

// (e) A core and an auxiliary on an interlocking hinge released at θ ≥ θR; the auxiliary
// opens with an initial relative rate. A nose thruster on the auxiliary is fired by
// "hinge.released": zero before the release, Φ(t − t_release) after; the trigger time is
// the release time and carries its derivative d t_release / d θR.
Problem HingeWithThruster(double theta_r) {
  Problem p = testing::VacuumProblem();
  p.bodies.push_back(testing::PlainBody("core", 2.2e5, 1e6, 1.36e7, 1.36e7));
  p.bodies.push_back(testing::PlainBody("aux", 4.3e4, 1e6, 6.7e6, 6.7e6));
  p.joints.push_back(testing::Hinge("hinge", "core", "aux", 0.0,
                                    testing::RefFromBody(-18.0, 0.0, -4.0),
                                    testing::RefFromBody(-12.0, 0.0, 3.5), theta_r));
  p.joints[0].theta_rate = 0.2;
  sim::ThrusterProblem jet;
  jet.position_reference = testing::RefFromBody(15.0, 0.0, 0.0);
  jet.direction_B = {0.0, 0.0, -1.0};
  jet.thrust.breakpoints = {0.0, 0.05, 0.3, 0.35};
  jet.thrust.values = {0.0, 5.0e4, 5.0e4, 0.0};
  jet.fire_event = "hinge.released";
  p.bodies[1].thrusters.push_back(jet);
  p.stop_time = 1.5;
  p.output.interval = 0.01;
  return p;
}

TEST(EventTriggers, ThrusterFiresAtJointReleaseWithJetFireTime) {
  const double theta_r = 5.0 * M_PI / 180.0;
  auto fire_time = [&](double th) {
    const sim::Model<double> m = sim::BuildModel(HingeWithThruster(th), Parameters<double>());
    sim::MultibodySystem<double> sys(m);
    const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
    EXPECT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
    EXPECT_TRUE(sys.data().triggers[0].fired);
    return sys.data().triggers[0].time;
  };
  const sim::Model<double> m = sim::BuildModel(HingeWithThruster(theta_r), Parameters<double>());
  ASSERT_EQ(m.triggers.size(), 1u);
  ASSERT_EQ(sim::FindTrigger(m, "hinge.released"), 0);
  sim::MultibodySystem<double> sys(m);
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  ASSERT_EQ(r.events.size(), 1u);
  const double t_release = r.events[0].time;
  ASSERT_TRUE(sys.data().triggers[0].fired);
  EXPECT_EQ(sys.data().triggers[0].time, t_release);
  EXPECT_GT(t_release, 0.1);
  // The thrust channel is the table shifted to the release time (exact: same arithmetic).
  const auto& tr = sys.trajectory();
  const int c_f = ChannelIndex(tr, "aux.thruster_thrust");
  auto phi = [](double s) {
    if (s <= 0.0 || s >= 0.35) return 0.0;
    if (s < 0.05) return 5.0e4 * s / 0.05;
    if (s <= 0.3) return 5.0e4;
    return 5.0e4 * (0.35 - s) / 0.05;
  };
  int fired_samples = 0;
  for (size_t k = 0; k + 1 < tr.samples.size(); ++k) {
    const double t = tr.samples[k][0];
    if (std::abs(t - t_release) < 1e-9) continue;  // before/after handling
    EXPECT_NEAR(tr.samples[k][c_f], phi(t - t_release), 1e-6) << "t = " << t;
    if (tr.samples[k][c_f] > 0.0) ++fired_samples;
  }
  EXPECT_GT(fired_samples, 20);

  // Jet run: seed θR; the trigger time carries d t_release / d θR.
  Parameters<Jet8> P;
  Jet8 seed(theta_r);
  seed.v[0] = 1.0;
  P.Set("joints.hinge.phases[0].until[0].threshold", seed);
  const sim::Model<Jet8> mj = sim::BuildModel(HingeWithThruster(theta_r), P);
  EXPECT_TRUE(P.Unused().empty());
  sim::MultibodySystem<Jet8> sj(mj);
  const auto rj = sim::Integrate(sj, mj.start_time, mj.x0, mj.stop_time, mj.integrator);
  ASSERT_NE(rj.status, sim::IntegrationStatus::kFailed) << rj.message;
  const Jet8 tj = sj.data().triggers[0].time;
  const double eps = 1e-4;
  const double dt_fd = (fire_time(theta_r + eps) - fire_time(theta_r - eps)) / (2 * eps);
  std::printf("release at %.9f s; d t/d θR: Jet %.9f s/rad, central %.9f s/rad\n", tj.a, tj.v[0], dt_fd);
  EXPECT_NEAR(tj.a, t_release, 1e-10);
  // Central difference truncation ~ ε² t''' ~ 1e-8 · O(1), event location 1e-12 s / ε =
  // 1e-8: 1e-6 relative is a clear margin, and a fire time stored as a double gives 0.
  EXPECT_GT(std::abs(dt_fd), 0.1);
  EXPECT_NEAR(tj.v[0], dt_fd, 1e-6 * std::abs(dt_fd));

  // Downstream: the auxiliary's velocity at the stop time, pushed by the thruster whose
  // history starts at the (differentiated) fire time. After an event the run's time carries
  // d t_e/dθR (steps are double offsets from t_e), so the fixed-time sensitivity is
  // dx/dθR = x'(Jet) − ẋ · t_final'(Jet).
  VectorX<Jet8> xdot(mj.StateSize());
  ASSERT_TRUE(sj.Derivative(rj.t_final, rj.x_final, &xdot).ok);
  const int iv = mj.BodyOffset(1) + 5;  // aux v_W z
  const double dv_jet = rj.x_final[iv].v[0] - xdot[iv].a * rj.t_final.v[0];
  auto v_end = [&](double th) {
    const sim::Model<double> mm = sim::BuildModel(HingeWithThruster(th), Parameters<double>());
    sim::MultibodySystem<double> ss(mm);
    return sim::Integrate(ss, mm.start_time, mm.x0, mm.stop_time, mm.integrator).x_final[iv];
  };
  const double eps_v = 1e-3;
  const double dv_fd = (v_end(theta_r + eps_v) - v_end(theta_r - eps_v)) / (2 * eps_v);
  std::printf("d v_z(aux, 1.5 s)/d θR: Jet %.9f, central %.9f m/s/rad\n", dv_jet, dv_fd);
  // The thrust ramps (kinks of Φ) are landed on (known discontinuities) but move with the
  // release time, so the double runs' step sequences differ at ±ε: measured before the
  // landing existed, v_end carried ~1e-8 m/s of such noise (the quotient drifts as 1/ε below
  // ε = 1e-4: 0.38556 at 1e-5, 0.38468 at 1e-6), and the truncation is 4e-5 at ε = 1e-2.
  // At ε = 1e-3 both are ≤ 1e-5 m/s/rad: 1e-4 relative (4e-5 absolute) is the test.
  EXPECT_GT(std::abs(dv_fd), 1e-2);
  EXPECT_NEAR(dv_jet, dv_fd, 1e-4 * std::abs(dv_fd));
}

// A MultibodySystem seen by the integrator without its known discontinuities.
class BlindToDiscontinuities final : public sim::OdeSystem<double> {
 public:
  explicit BlindToDiscontinuities(sim::MultibodySystem<double>& s) : s_(s) {}
  int StateSize() const override { return s_.StateSize(); }
  sim::RhsStatus Derivative(const double& t, const VectorX<double>& x, VectorX<double>* f) override {
    return s_.Derivative(t, x, f);
  }
  const std::vector<sim::EventSpec>& Events() const override { return s_.Events(); }
  void EventFunctions(const double& t, const VectorX<double>& x, VectorX<double>* g) override {
    s_.EventFunctions(t, x, g);
  }
  sim::EventAction HandleEvent(int k, const double& t, VectorX<double>* x) override {
    return s_.HandleEvent(k, t, x);
  }
  void Output(const double& t, const VectorX<double>& x) override { s_.Output(t, x); }

 private:
  sim::MultibodySystem<double>& s_;
};

// The thruster's table knots become known discontinuities of the system once it fired
// (release time + 0, 0.05, 0.3, 0.35 s), each as the last time whose table time is still
// ≤ the knot (left side; the next double is past it), so the integrator lands on them.
TEST(EventTriggers, FiredThrusterKnotsAreKnownDiscontinuities) {
  const sim::Model<double> m = sim::BuildModel(HingeWithThruster(5.0 * M_PI / 180.0), Parameters<double>());
  sim::MultibodySystem<double> sys(m);
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(sys.NextDiscontinuity(0.0), inf);  // not fired yet: no schedule known
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  ASSERT_EQ(r.events.size(), 1u);
  const double t_f = sys.data().triggers[0].time;
  double t = t_f;
  for (const double knot : {0.05, 0.3, 0.35}) {
    const double next = sys.NextDiscontinuity(t);
    EXPECT_NEAR(next, t_f + knot, 4e-16 * (t_f + knot)) << "knot " << knot;
    EXPECT_LE(next - t_f, knot);
    EXPECT_GT(std::nextafter(next, inf) - t_f, knot);
    t = next;
  }
  EXPECT_EQ(sys.NextDiscontinuity(t), inf);
  // The same run with the knots hidden from the integrator steps across the thrust
  // ramps' kinks and rejects steps there; landing on them does not.
  sim::MultibodySystem<double> inner(m);
  BlindToDiscontinuities blind(inner);
  const auto rb = sim::Integrate<double>(blind, m.start_time, m.x0, m.stop_time, m.integrator);
  ASSERT_NE(rb.status, sim::IntegrationStatus::kFailed) << rb.message;
  std::printf("hinge + thruster: landing %ld steps, %ld rejected, %ld evaluations; "
              "blind %ld steps, %ld rejected, %ld evaluations\n", r.stats.steps,
              r.stats.rejected, r.stats.evaluations, rb.stats.steps, rb.stats.rejected,
              rb.stats.evaluations);
  EXPECT_LT(r.stats.rejected, rb.stats.rejected);
  EXPECT_LT(r.stats.evaluations, rb.stats.evaluations);
}

// A controller enabled at a release plus a delay stays frozen at its initial deflection
// until then, and the delayed trigger is located exactly.
TEST(EventTriggers, ControllerFrozenUntilReleasePlusDelay) {
  Problem p = HingeWithThruster(5.0 * M_PI / 180.0);
  p.bodies[1].thrusters.clear();
  sim::ControllerProblem c;
  c.name = "aux_ctl";
  c.body = "aux";
  c.law = sim::ControllerProblem::Law::kThreeAxis;
  c.effector = sim::ControllerProblem::Effector::kSurfaces;  // no surfaces: deflection only
  for (sim::AxisGainsProblem& a : c.axes) {
    a.kd = 1.0;
    a.kr = 0.5;
    a.initial_deflection = -0.1;
    a.min_deflection = -0.2;
    a.max_deflection = 0.2;
  }
  c.enable_event = "hinge.released";
  c.enable_delay = 0.25;
  p.controllers.push_back(c);
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  ASSERT_EQ(m.delayed_triggers.size(), 1u);
  sim::MultibodySystem<double> sys(m);
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  ASSERT_EQ(r.events.size(), 2u);  // release, then release + delay
  const double t_enable = r.events[0].time + 0.25;
  EXPECT_NEAR(r.events[1].time, t_enable, 1e-10);
  const auto& tr = sys.trajectory();
  const int c_d = ChannelIndex(tr, "aux_ctl.delta_pitch"), c_a = ChannelIndex(tr, "aux_ctl.active");
  for (const auto& row : tr.samples) {
    if (row[0] < t_enable - 1e-9) {
      EXPECT_EQ(row[c_d], -0.1) << row[0];
      EXPECT_EQ(row[c_a], 0.0);
    }
  }
  EXPECT_EQ(tr.samples.back()[c_a], 1.0);
  EXPECT_NE(tr.samples.back()[c_d], -0.1);
}

}  // namespace
}  // namespace sepsim
