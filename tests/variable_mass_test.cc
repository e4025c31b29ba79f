// Propellant tanks and variable mass through the full simulation (BuildModel →
// MultibodySystem → DOPRI5): Tsiolkovsky's Δv in vacuum without gravity, the burnout time
// P/ṁ, the CG and inertia interpolation against hand values, a cross-feed (the tank on one
// body, the engine on another, attached, then released), Jet8 derivatives of the final
// velocity and the burnout time through the depletion event against central differences.
// The scenario keys and their errors: io/scenario_propulsion_test.cc.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/dynamics/simulate.h"
#include "testing/cluster_system.h"

namespace sepsim {
namespace {

using sim::Parameters;
using sim::Problem;

constexpr double kG0 = 9.80665;

int ChannelIndex(const sim::Trajectory<double>& tr, const std::string& name) {
  for (size_t c = 0; c < tr.channels.size(); ++c)
    if (tr.channels[c].name == name) return static_cast<int>(c);
  ADD_FAILURE() << "no channel " << name;
  return 0;
}

// One stage in vacuum without gravity, at rest: full mass 1e4 kg of which 6e3 kg propellant,
// one engine on the axis through the CG (no moment), 2e5 N, Isp 300 s. A zero-thrust
// thruster fired at the depletion makes the burnout time a Jet (its trigger's time).
constexpr double kFull = 1.0e4, kCapacity = 6.0e3, kThrust = 2.0e5, kIsp = 300.0;

Problem StageProblem() {
  Problem p = testing::VacuumProblem();
  sim::BodyProblem b = testing::PlainBody("stage", kFull, 2.0e4, 5.0e4, 5.0e4);
  sim::TankProblem t;
  t.name = "main";
  t.capacity = kCapacity;
  t.propellant = kCapacity;
  b.tanks.push_back(t);
  b.empty.cg_reference = b.cg_reference;
  b.empty.Ixx = 1.0e4, b.empty.Iyy = 2.0e4, b.empty.Izz = 2.0e4;
  sim::EngineProblem e;
  e.position_reference = testing::RefFromBody(-5.0, 0.0, 0.0);
  e.direction_B = {1.0, 0.0, 0.0};
  e.vacuum_thrust = kThrust;
  e.isp = kIsp;
  e.tanks = {"main"};
  b.engines.push_back(e);
  sim::ThrusterProblem marker;  // fires at the depletion: its trigger time is t_b (Jet)
  marker.thrust.breakpoints = {0.0, 1.0};
  marker.thrust.values = {0.0, 0.0};
  marker.fire_event = "main.depleted";
  b.thrusters.push_back(marker);
  p.bodies.push_back(b);
  p.stop_time = 100.0;
  p.output.interval = 1.0;
  return p;
}

double BurnoutTime(double propellant, double isp) { return propellant * kG0 * isp / kThrust; }

// Tsiolkovsky and the burnout time. The velocity obeys v̇ = T / (m0 − ṁ t), a smooth
// function integrated by DOPRI5 at rtol = atol = 1e-11: the local error per step is held
// to ~1e-11 of |v| (≤ 3e3 m/s), and over the ~100 steps of the burn the global error is
// a few 1e-10 relative at most — inside 1e-9 (the measured error is printed). The end of
// the burn is an event located to event_tolerance = 1e-12 s, where the acceleration
// (≤ 50 m/s²) moves v by < 1e-10 m/s, and after it the acceleration is exactly zero. The
// burnout time: the tank's mass is linear in time (constant ṁ), integrated exactly up to
// rounding, so the event is where it crosses zero to the event tolerance.
TEST(VariableMass, TsiolkovskyDeltaVAndBurnoutTimeInVacuum) {
  const Problem p = StageProblem();
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  ASSERT_EQ(m.tanks.size(), 1u);
  sim::MultibodySystem<double> sys(m);
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_EQ(r.events[0].name, "main.depleted");
  const double t_b = BurnoutTime(kCapacity, kIsp);
  const double m0 = kFull, m1 = kFull - kCapacity;
  const double dv = kIsp * kG0 * std::log(m0 / m1);
  const double v = r.x_final[3];
  std::printf("burnout %.15f s (P/mdot %.15f s); dv %.12f m/s (Tsiolkovsky %.12f), rel. error %.2e\n",
              r.events[0].time, t_b, v, dv, std::abs(v - dv) / dv);
  EXPECT_NEAR(r.events[0].time, t_b, m.integrator.event_tolerance);
  EXPECT_NEAR(v, dv, 1e-9 * dv);
  EXPECT_NEAR(r.x_final[4], 0.0, 1e-12);
  EXPECT_NEAR(r.x_final[5], 0.0, 1e-12);
  // After the burnout: empty mass, no flow, no thrust, the tank exactly empty.
  const auto& tr = sys.trajectory();
  const auto& last = tr.samples.back();
  EXPECT_EQ(last[ChannelIndex(tr, "main.propellant")], 0.0);
  EXPECT_EQ(last[ChannelIndex(tr, "stage.mass")], m1);
  EXPECT_EQ(last[ChannelIndex(tr, "stage.mass_flow")], 0.0);
  EXPECT_EQ(last[ChannelIndex(tr, "stage.thrust")], 0.0);
  // During the burn: ṁ = T/(g0 Isp), mass = m0 − ṁ t (linear: exact to rounding).
  const double mdot = kThrust / (kG0 * kIsp);
  for (const auto& row : tr.samples) {
    if (row[0] > t_b - 1e-6) break;
    EXPECT_NEAR(row[ChannelIndex(tr, "stage.mass_flow")], mdot, 1e-12 * mdot);
    EXPECT_NEAR(row[ChannelIndex(tr, "stage.mass")], m0 - mdot * row[0], 1e-9);
  }
}

// CG and inertia from the propellant fraction, against hand values: full CG at station 0,
// empty CG at station 4 m (4 m aft); inertia full (2e4, 5e4, 5e4), empty (1e4, 2e4, 3e4)
// with Ixz full 1e3, empty 0. At f = 0.25 (1500 kg of 6000 kg left):
//   mass = 4000 + 1500 = 5500 kg; CG station = 4 + 0.25 (0 − 4) = 3 m, i.e. 3 m aft of
//   the full CG: body x −3 m; Ixx = 1e4 + 0.25·1e4 = 12500, Iyy = 2e4 + 0.25·3e4 = 27500,
//   Izz = 3e4 + 0.25·2e4 = 35000, Ixz = 0.25·1e3 = 250 (I_xz entry −250).
// The thrust acts 5 m aft of the full CG with a lateral component: its moment about the
// current CG has the arm 5 − 3 = 2 m.
TEST(VariableMass, MassCgAndInertiaInterpolatedInPropellantFraction) {
  Problem p = StageProblem();
  sim::BodyProblem& b = p.bodies[0];
  b.Ixz = 1.0e3;
  b.empty.cg_reference = {4.0, 0.0, 0.0};
  b.empty.Ixx = 1.0e4, b.empty.Iyy = 2.0e4, b.empty.Izz = 3.0e4, b.empty.Ixz = 0.0;
  b.engines[0].direction_B = {0.8, 0.0, 0.6};  // lateral part: a pitching moment
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  ASSERT_TRUE(m.bodies[0].mass_model.cg_moves);
  sim::Data<double> data(m);
  VectorX<double> x = m.x0;
  x[m.tanks[0].state] = 1500.0;
  ASSERT_TRUE(sim::EvaluateBody(m, 0, 0.0, x, &data).ok);
  const sim::BodyData<double>& bd = data.bodies[0];
  EXPECT_DOUBLE_EQ(bd.mass_now.mass, 5500.0);
  EXPECT_NEAR(bd.cg_shift_B[0], -3.0, 1e-15);
  EXPECT_EQ(bd.cg_shift_B[1], 0.0);
  EXPECT_EQ(bd.cg_shift_B[2], 0.0);
  Matrix3<double> I_hand;
  I_hand << 12500.0, 0.0, -250.0, 0.0, 27500.0, 0.0, -250.0, 0.0, 35000.0;
  EXPECT_LT((bd.I_B_now - I_hand).norm(), 1e-10);
  EXPECT_LT((bd.mass_now.I_inv_B * I_hand - Matrix3<double>::Identity()).norm(), 1e-14);
  // Engine at body x = −5 m from the full CG, force (0.8, 0, 0.6)·T: about the current CG
  // (body x −3 m) the arm is (−2, 0, 0), M = (−2, 0, 0) × (0.8, 0, 0.6) T = (0, 1.2 T, 0).
  EXPECT_NEAR(bd.propulsion.M_B[1], 1.2 * kThrust, 1e-9 * kThrust);
  EXPECT_NEAR(bd.propulsion.M_B[0], 0.0, 1e-9);
  EXPECT_NEAR(bd.propulsion.M_B[2], 0.0, 1e-9);
  // Full and empty ends.
  x[m.tanks[0].state] = kCapacity;
  sim::EvaluateBody(m, 0, 0.0, x, &data);
  EXPECT_DOUBLE_EQ(bd.mass_now.mass, kFull);
  EXPECT_EQ(bd.cg_shift_B.norm(), 0.0);
  x[m.tanks[0].state] = 0.0;
  sim::EvaluateBody(m, 0, 0.0, x, &data);
  EXPECT_DOUBLE_EQ(bd.mass_now.mass, kFull - kCapacity);
  EXPECT_NEAR(bd.cg_shift_B[0], -4.0, 1e-15);
  EXPECT_DOUBLE_EQ(bd.I_B_now(2, 2), 3.0e4);
  // The Newton–Euler step uses them: ω̇ = I⁻¹ M at zero rate, v̇ = F/m.
  VectorX<double> xdot(m.StateSize());
  sim::MultibodySystem<double> sys(m);
  x[m.tanks[0].state] = 1500.0;
  ASSERT_TRUE(sys.Derivative(0.0, x, &xdot).ok);
  EXPECT_NEAR(xdot[3], 0.8 * kThrust / 5500.0, 1e-12 * kThrust / 5500.0);
  const Vector3<double> alpha = I_hand.inverse() * Vector3<double>(0.0, 1.2 * kThrust, 0.0);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(xdot[10 + i], alpha[i], 1e-12 * alpha.norm());
  EXPECT_NEAR(xdot[m.tanks[0].state], -kThrust / (kG0 * kIsp), 1e-12);
}

// Cross-feed: the tank on body A (no engine), the engine on body B, A and B fixed together.
// While attached the stack is one rocket of mass m_A(t) + m_B: Tsiolkovsky with
// m0 = m_A,full + m_B, m1 = m_A,empty + m_B; A's mass falls, B's stays. Released at
// t_r before the burnout, the line is cut: B's engine starves at t_r, A keeps what is left.
Problem CrossFeedProblem(bool release, double t_release) {
  Problem p = testing::VacuumProblem();
  sim::BodyProblem a = testing::PlainBody("booster", 8.0e3, 2.0e4, 5.0e4, 5.0e4);
  sim::TankProblem t;
  t.name = "booster_main";
  t.capacity = 5.0e3;
  t.propellant = 5.0e3;
  a.tanks.push_back(t);
  a.empty.Ixx = 1.0e4, a.empty.Iyy = 3.0e4, a.empty.Izz = 3.0e4;
  a.empty.cg_reference = a.cg_reference;  // joints: the CG stays
  sim::BodyProblem b = testing::PlainBody("orbiter", 2.0e3, 5.0e3, 1.0e4, 1.0e4);
  // In line ahead of the booster (orbiter CG 10 m ahead on the x axis): the stack's CG stays
  // on the thrust line as the booster drains, so nothing rotates.
  b.initial.position_W = {10.0, 0.0, 0.0};
  sim::EngineProblem e;
  e.position_reference = testing::RefFromBody(-2.0, 0.0, 0.0);
  e.direction_B = {1.0, 0.0, 0.0};
  e.vacuum_thrust = 1.0e5;
  e.isp = 400.0;
  e.tanks = {"booster_main"};
  b.engines.push_back(e);
  p.bodies = {a, b};
  sim::JointProblem j;
  j.name = "attach";
  j.parent = "booster";
  j.child = "orbiter";
  j.parent_point = testing::RefFromBody(5.0, 0.0, 0.0);
  j.child_point = testing::RefFromBody(-5.0, 0.0, 0.0);
  sim::JointPhaseProblem fixed;
  fixed.type = sim::JointType::kFixed;
  if (release) {
    sim::JointConditionProblem c;
    c.kind = sim::JointConditionProblem::Kind::kTime;
    c.threshold = t_release;
    fixed.until.push_back(c);
    sim::JointPhaseProblem free;
    free.type = sim::JointType::kFree;
    j.phases = {fixed, free};
  } else {
    j.phases = {fixed};
  }
  p.joints.push_back(j);
  p.stop_time = 250.0;
  p.output.interval = 1.0;
  return p;
}

TEST(VariableMass, CrossFeedDrainsTheOtherBodysTankAndStopsAtRelease) {
  const double mdot = 1.0e5 / (kG0 * 400.0);
  const double t_b = 5.0e3 / mdot;  // ≈ 196 s
  {
    const sim::Model<double> m = sim::BuildModel(CrossFeedProblem(false, 0.0), Parameters<double>());
    ASSERT_EQ(m.bodies[1].engine_feeds.size(), 1u);
    ASSERT_EQ(m.bodies[1].engine_feeds[0][0].joints.size(), 1u);
    sim::MultibodySystem<double> sys(m);
    const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
    ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
    ASSERT_EQ(r.events.size(), 1u);
    EXPECT_EQ(r.events[0].name, "booster_main.depleted");
    EXPECT_NEAR(r.events[0].time, t_b, m.integrator.event_tolerance);
    const double dv = 400.0 * kG0 * std::log((8.0e3 + 2.0e3) / (3.0e3 + 2.0e3));
    for (int b = 0; b < 2; ++b) {
      const double v = r.x_final[m.BodyOffset(b) + 3];
      std::printf("cross-feed body %d: dv %.12f m/s, Tsiolkovsky %.12f, rel. error %.2e\n", b, v,
                  dv, std::abs(v - dv) / dv);
      // As the single stage (same smoothness and tolerances); the fixed joint is held by
      // projection, whose corrections keep momentum.
      EXPECT_NEAR(v, dv, 1e-9 * dv);
    }
    const auto& tr = sys.trajectory();
    const int ca = ChannelIndex(tr, "booster.mass"), cb = ChannelIndex(tr, "orbiter.mass_flow");
    const int cp = ChannelIndex(tr, "booster_main.propellant");
    const auto& mid = tr.samples[100];  // t = 100 s, attached and burning
    EXPECT_NEAR(mid[0], 100.0, 1e-12);
    EXPECT_NEAR(mid[ca], 8.0e3 - mdot * 100.0, 1e-8);
    EXPECT_NEAR(mid[cp], 5.0e3 - mdot * 100.0, 1e-8);
    EXPECT_NEAR(mid[cb], mdot, 1e-12 * mdot);
    EXPECT_EQ(tr.samples.back()[cp], 0.0);
    // The orbiter has no tank: no mass channel, its mass stays 2e3 kg.
    for (const auto& c : tr.channels) EXPECT_NE(c.name, "orbiter.mass");
  }
  {
    const double t_r = 50.0;
    const sim::Model<double> m = sim::BuildModel(CrossFeedProblem(true, t_r), Parameters<double>());
    sim::MultibodySystem<double> sys(m);
    const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
    ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
    ASSERT_EQ(r.events.size(), 1u);  // the release; the tank never runs dry
    const auto& tr = sys.trajectory();
    const auto& last = tr.samples.back();
    EXPECT_NEAR(last[ChannelIndex(tr, "booster_main.propellant")], 5.0e3 - mdot * t_r, 1e-6);
    EXPECT_EQ(last[ChannelIndex(tr, "orbiter.mass_flow")], 0.0);
    EXPECT_EQ(last[ChannelIndex(tr, "orbiter.thrust")], 0.0);
    // Both coast at the stack's velocity at the release.
    const double dv = 400.0 * kG0 * std::log(1.0e4 / (1.0e4 - mdot * t_r));
    EXPECT_NEAR(r.x_final[3], dv, 1e-9 * dv);
    EXPECT_NEAR(r.x_final[m.BodyOffset(1) + 3], dv, 1e-9 * dv);
  }
}

// Jet8: seed Isp and the propellant load; the final velocity (Tsiolkovsky) and the burnout
// time (the depletion event's time, carried by the trigger it fires) against central
// differences of double runs. Analytically, with m_e = m_full − capacity:
//   v = Isp g0 ln((m_e + P)/m_e),  t_b = P g0 Isp / T.
// The central differences (step 1e-4 relative) have truncation ε² f''' / 6 ~ 1e-9
// relative and rounding ~1e-11 / 1e-4 relative of the integration's ~1e-11 errors: 1e-6
// relative separates a right derivative from any wrong one (a derivative lost at the
// event would be off by O(1)).
TEST(VariableMass, JetDerivativesOfVelocityAndBurnoutTimeThroughDepletion) {
  // The propellant load's path: a load below capacity, so that both sides of the difference
  // are valid (P ≤ capacity).
  const double P0 = 5.0e3;
  auto problem = [&]() {
    Problem p = StageProblem();
    p.bodies[0].tanks[0].propellant = P0;
    return p;
  };
  const std::string isp_path = "bodies.stage.engines[0].isp";
  const std::string prop_path = "bodies.stage.tanks[0].propellant";
  auto run = [&](const std::string& path, double value, double* v, double* t_b) {
    Parameters<double> P;
    P.Set(path, value);
    const sim::Model<double> m = sim::BuildModel(problem(), P);
    sim::MultibodySystem<double> sys(m);
    const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
    ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
    ASSERT_TRUE(sys.data().triggers[0].fired);
    *v = r.x_final[3];
    *t_b = sys.data().triggers[0].time;
  };
  Parameters<Jet8> PJ;
  Jet8 isp(kIsp), prop(P0);
  isp.v[0] = 1.0;
  prop.v[1] = 1.0;
  PJ.Set(isp_path, isp);
  PJ.Set(prop_path, prop);
  const sim::Model<Jet8> mj = sim::BuildModel(problem(), PJ);
  EXPECT_TRUE(PJ.Unused().empty());
  sim::MultibodySystem<Jet8> sj(mj);
  const auto rj = sim::Integrate(sj, mj.start_time, mj.x0, mj.stop_time, mj.integrator);
  ASSERT_NE(rj.status, sim::IntegrationStatus::kFailed) << rj.message;
  ASSERT_TRUE(sj.data().triggers[0].fired);
  const Jet8 v = rj.x_final[3];
  const Jet8 t_b = sj.data().triggers[0].time;

  const double me = kFull - kCapacity;
  struct Case {
    const char* name;
    std::string path;
    double value;
    int slot;
    double dv_exact, dt_exact;
  };
  const Case cases[2] = {
      {"Isp", isp_path, kIsp, 0, kG0 * std::log((me + P0) / me), P0 * kG0 / kThrust},
      {"propellant", prop_path, P0, 1, kIsp * kG0 / (me + P0), kG0 * kIsp / kThrust}};
  for (const Case& c : cases) {
    const double h = 1e-4 * c.value;
    double vp, tp, vm, tm;
    run(c.path, c.value + h, &vp, &tp);
    run(c.path, c.value - h, &vm, &tm);
    const double dv_fd = (vp - vm) / (2 * h), dt_fd = (tp - tm) / (2 * h);
    std::printf("d/d%s: v Jet %.10e central %.10e exact %.10e; t_b Jet %.10e central %.10e exact %.10e\n",
                c.name, v.v[c.slot], dv_fd, c.dv_exact, t_b.v[c.slot], dt_fd, c.dt_exact);
    EXPECT_NEAR(v.v[c.slot], dv_fd, 1e-6 * std::abs(dv_fd)) << c.name;
    EXPECT_NEAR(t_b.v[c.slot], dt_fd, 1e-6 * std::abs(dt_fd)) << c.name;
    EXPECT_NEAR(v.v[c.slot], c.dv_exact, 1e-7 * std::abs(c.dv_exact)) << c.name;
    EXPECT_NEAR(t_b.v[c.slot], c.dt_exact, 1e-9 * std::abs(c.dt_exact)) << c.name;
  }
}

// Staging on depletion: the cross-feed stack whose joint ends on `booster_main.depleted`;
// the orbiter's engine then draws from its own tank (tank: [booster_main, orbiter_main]).
// A two-stage rocket: stage 1 is the stack, m0 = 8e3 + 3e3, m1 = 3e3 + 3e3 kg; stage 2 the
// orbiter alone from 3e3 to 1e3 kg, after which it coasts. The booster coasts from the
// staging at the stage-1 velocity. Tolerances as the single stage's (same smoothness, same
// integrator settings; each stage is one smooth burn between located events).
TEST(VariableMass, StagingOnDepletionReleasesTheJointAndTheOrbiterBurnsItsOwnTank) {
  Problem p = CrossFeedProblem(false, 0.0);
  sim::BodyProblem& orbiter = p.bodies[1];
  orbiter.mass = 3.0e3;
  sim::TankProblem t;
  t.name = "orbiter_main";
  t.capacity = 2.0e3;
  t.propellant = 2.0e3;
  orbiter.tanks.push_back(t);
  orbiter.empty.cg_reference = orbiter.cg_reference;
  orbiter.empty.Ixx = 2.0e3, orbiter.empty.Iyy = 4.0e3, orbiter.empty.Izz = 4.0e3;
  orbiter.engines[0].tanks = {"booster_main", "orbiter_main"};
  sim::ThrusterProblem marker;  // fires at the release: its trigger time is the staging
  marker.thrust.breakpoints = {0.0, 1.0};
  marker.thrust.values = {0.0, 0.0};
  marker.fire_event = "attach.released";
  orbiter.thrusters.push_back(marker);
  sim::JointConditionProblem c;
  c.kind = sim::JointConditionProblem::Kind::kEvent;
  c.event = "booster_main.depleted";
  p.joints[0].phases[0].until = {c};
  sim::JointPhaseProblem free;
  free.type = sim::JointType::kFree;
  p.joints[0].phases.push_back(free);
  p.stop_time = 300.0;
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  sim::MultibodySystem<double> sys(m);
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  const double mdot = 1.0e5 / (kG0 * 400.0);
  const double t1 = 5.0e3 / mdot, t2 = t1 + 2.0e3 / mdot;
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].name, "booster_main.depleted");
  EXPECT_EQ(r.events[1].name, "orbiter_main.depleted");
  EXPECT_NEAR(r.events[0].time, t1, m.integrator.event_tolerance);
  EXPECT_NEAR(r.events[1].time, t2, 2 * m.integrator.event_tolerance);
  ASSERT_TRUE(sys.data().triggers[0].fired);
  EXPECT_EQ(sys.data().triggers[0].time, r.events[0].time);  // released at the depletion
  EXPECT_EQ(sys.data().mechanism.joints[0].type, sim::JointType::kFree);
  const double c_e = 400.0 * kG0;
  const double v1 = c_e * std::log(11.0e3 / 6.0e3), v2 = v1 + c_e * std::log(3.0e3 / 1.0e3);
  std::printf("staging at %.9f s: booster %.9f m/s (%.9f), orbiter %.9f m/s (%.9f)\n",
              r.events[0].time, r.x_final[3], v1, r.x_final[m.BodyOffset(1) + 3], v2);
  EXPECT_NEAR(r.x_final[3], v1, 1e-9 * v1);
  EXPECT_NEAR(r.x_final[m.BodyOffset(1) + 3], v2, 1e-9 * v2);
  const auto& tr = sys.trajectory();
  EXPECT_EQ(tr.samples.back()[ChannelIndex(tr, "orbiter.mass")], 1.0e3);
  EXPECT_EQ(tr.samples.back()[ChannelIndex(tr, "booster.mass")], 3.0e3);
}

}  // namespace
}  // namespace sepsim
