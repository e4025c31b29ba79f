// The acceleration-limit throttle (control law acceleration_limit, sim/control/
// acceleration_limit.h) through the full simulation (BuildModel → MultibodySystem → DOPRI5):
// a constant-Isp stage in vacuum without gravity that reaches the limit as its propellant
// burns, against the closed-form solution of the limited flight; Tsiolkovsky over the whole
// burn; Jet8 derivatives w.r.t. the Isp, the propellant load and a_max against central
// differences; the sensed acceleration excludes gravity and includes joint reactions.
//
// The closed form. Full thrust until the limit engages: m = m0 − β t, β = T/(g0 Isp), level
// u = 1, up to t_e where T/m = a_max, i.e. m(t_e) = γ = T/a_max. Then, with the sensed
// acceleration T u/m, the command is c = u·a_max/(T u/m) = m/γ (< 1: below the maximum
// level) and the level follows it (time constant τ_f, far inside the rate limit):
//   ṁ = −β u,   u̇ = (m/γ − u)/τ_f,
// linear with constant coefficients: eigenvalues λ² + λ/τ_f + k/τ_f = 0, k = β/γ =
// a_max/(g0 Isp); from m(t_e) = γ, u(t_e) = 1. The slow root λ_s = −k(1 + kτ_f + 2(kτ_f)² …)
// is the limited flight, the fast one λ_f ≈ −1/τ_f the follower's transient (gone within
// ≈ 20 τ_f). On the slow mode the acceleration is T u/m = −λ_s g0 Isp: the limit times
// −λ_s/k ≈ 1 + kτ_f — the follower lags the falling command by τ_f, so the acceleration sits
// the fraction kτ_f above the limit (2e-4 here; 1.3e-4 for the paper's 3 g at Isp 453 s),
// and m = m(t_e)·exp(−a (t − t_e)/(g0 Isp)) with that a.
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
// Ours: a stage that starts at 2 g0 and reaches a 3 g0 limit halfway through its burn.
constexpr double kFull = 1.0e4, kCapacity = 6.0e3, kThrust = 2.0e5, kIsp = 300.0;
constexpr double kAmax = 3.0 * kG0;
constexpr double kTauF = 0.02;  // the throttle follower's default time constant [s]

int ChannelIndex(const sim::Trajectory<double>& tr, const std::string& name) {
  for (size_t c = 0; c < tr.channels.size(); ++c)
    if (tr.channels[c].name == name) return static_cast<int>(c);
  ADD_FAILURE() << "no channel " << name;
  return 0;
}

// The stage, at rest, thrust along body x through the CG; a zero-thrust thruster fired at
// the depletion makes the burnout time a Jet (its trigger's time).
Problem StageProblem(double propellant = kCapacity) {
  Problem p = testing::VacuumProblem();
  sim::BodyProblem b = testing::PlainBody("stage", kFull, 2.0e4, 5.0e4, 5.0e4);
  sim::TankProblem t;
  t.name = "main";
  t.capacity = kCapacity;
  t.propellant = propellant;
  b.tanks.push_back(t);
  b.empty.cg_reference = b.cg_reference;
  b.empty.Ixx = 1.0e4, b.empty.Iyy = 2.0e4, b.empty.Izz = 2.0e4;
  sim::EngineProblem e;
  e.position_reference = testing::RefFromBody(-5.0, 0.0, 0.0);
  e.vacuum_thrust = kThrust;
  e.isp = kIsp;
  e.tanks = {"main"};
  b.engines.push_back(e);
  sim::ThrusterProblem marker;
  marker.thrust.breakpoints = {0.0, 1.0};
  marker.thrust.values = {0.0, 0.0};
  marker.fire_event = "main.depleted";
  b.thrusters.push_back(marker);
  p.bodies.push_back(b);
  sim::ControllerProblem c;
  c.name = "limit";
  c.body = "stage";
  c.law = sim::ControllerProblem::Law::kAccelerationLimit;
  c.effector = sim::ControllerProblem::Effector::kThrottle;
  c.acceleration_limit = kAmax;
  p.controllers.push_back(c);
  p.stop_time = 110.0;
  p.output.interval = 1.0;
  return p;
}

// The closed form of the file comment: mass [kg] and level [-] at time t [s].
struct Limited {
  double m0, beta, gamma, k, t_e, lam_s, lam_f, A_s, A_f;
  Limited(double m0_, double thrust, double isp, double a_max, double tau_f) : m0(m0_) {
    beta = thrust / (kG0 * isp);
    gamma = thrust / a_max;
    k = beta / gamma;
    t_e = (m0 - gamma) / beta;
    const double root = std::sqrt(1.0 / (tau_f * tau_f) - 4.0 * k / tau_f);
    lam_s = 0.5 * (-1.0 / tau_f + root);
    lam_f = 0.5 * (-1.0 / tau_f - root);
    // m(t_e) = γ, ṁ(t_e) = −β: A_s + A_f = γ, λ_s A_s + λ_f A_f = −β.
    A_s = (-beta - lam_f * gamma) / (lam_s - lam_f);
    A_f = gamma - A_s;
  }
  double Mass(double t) const {
    if (t <= t_e) return m0 - beta * t;
    const double s = t - t_e;
    return A_s * std::exp(lam_s * s) + A_f * std::exp(lam_f * s);
  }
  double Level(double t) const {
    if (t <= t_e) return 1.0;
    const double s = t - t_e;
    return -(lam_s * A_s * std::exp(lam_s * s) + lam_f * A_f * std::exp(lam_f * s)) / beta;
  }
  /// Time [s] the mass reaches m_end (after t_e), by Newton on Mass.
  double TimeOfMass(double m_end) const {
    double t = t_e + std::log(gamma / m_end) / k;
    for (int i = 0; i < 20; ++i) t -= (Mass(t) - m_end) / (-beta * Level(t));
    return t;
  }
};

// Tolerances. DOPRI5 at rtol = atol = 1e-11 (VacuumProblem) on a smooth linear system: the
// mass and level are held to ~1e-11 per step; over the ≈ 2,000 steps the global error stays
// below 1e-9 relative (measured: printed). The follower's fast mode is stiff-ish (λ_f ≈
// −50/s, the step ≈ 0.05 s is at its stability limit), which costs steps, not accuracy. The
// engagement t_e is a kink of the right-hand side (the command meets the maximum level): the
// step control meets it, no event is needed, and the errors stay inside the same bound.
TEST(AccelerationLimit, LimitedBurnMatchesClosedFormAndTsiolkovsky) {
  const Problem p = StageProblem();
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  sim::MultibodySystem<double> sys(m);
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  // The limit engages (located: the kink of the command), then the tank runs dry.
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].name, "limit.engaged");
  EXPECT_EQ(r.events[1].name, "main.depleted");
  const Limited cf(kFull, kThrust, kIsp, kAmax, kTauF);
  EXPECT_NEAR(r.events[0].time, cf.t_e, 1e-9 * cf.t_e);
  const auto& burnout = r.events[1];
  const double m_empty = kFull - kCapacity;
  const double t_b = cf.TimeOfMass(m_empty);
  const double excess = -cf.lam_s / cf.k - 1.0;  // a/a_max − 1 on the slow mode
  std::printf("engaged %.9f s (closed form %.9f), burnout %.9f s (closed form %.9f), "
              "k tau_f %.3e, excess %.6e\n", r.events[0].time, cf.t_e, burnout.time, t_b,
              cf.k * kTauF, excess);
  EXPECT_NEAR(burnout.time, t_b, 1e-9 * t_b);
  // The excess is kτ_f to first order: the tolerance is the follower's lag.
  EXPECT_NEAR(excess, cf.k * kTauF, 3.0 * std::pow(cf.k * kTauF, 2));

  const auto& tr = sys.trajectory();
  const int im = ChannelIndex(tr, "stage.mass"), iu = ChannelIndex(tr, "stage.throttle");
  const int ia = ChannelIndex(tr, "limit.sensed_acceleration");
  const int ic = ChannelIndex(tr, "limit.throttle_command");
  const int iv = ChannelIndex(tr, "stage.vx");
  double worst_m = 0.0, worst_u = 0.0, worst_exp = 0.0, worst_a = 0.0, peak = 0.0;
  int limited = 0;
  for (const auto& row : tr.samples) {
    const double t = row[0];
    if (t > burnout.time - 1e-9) break;
    const double mass = row[im], u = row[iu], a = row[ia];
    worst_m = std::max(worst_m, std::abs(mass - cf.Mass(t)) / cf.Mass(t));
    worst_u = std::max(worst_u, std::abs(u - cf.Level(t)));
    // The sensed acceleration is T u/m (vacuum, no gravity), whatever the phase.
    EXPECT_NEAR(a, kThrust * u / mass, 1e-12 * a);
    peak = std::max(peak, a / kAmax - 1.0);
    if (t < cf.t_e) {
      EXPECT_EQ(u, 1.0) << t;           // held at the maximum level
      EXPECT_EQ(row[ic], 1.0) << t;     // the command asks for no less
      EXPECT_LT(a, kAmax) << t;
      continue;
    }
    if (t < cf.t_e + 20.0 * kTauF) continue;  // the follower's transient, e^-20 after
    ++limited;
    // At the limit: a = a_max (1 + excess), to the integration error.
    worst_a = std::max(worst_a, std::abs(a / kAmax - 1.0 - excess));
    // m = m(t_e) exp(−a (t − t_e)/(g0 Isp)): with a of the slow mode the fast mode's
    // amplitude A_f/γ ≈ (kτ_f)² is left; with a = a_max the lag adds k·excess·(t − t_e).
    const double a_slow = kAmax * (1.0 + excess);
    const double m_exp = cf.gamma * std::exp(-a_slow * (t - cf.t_e) / (kG0 * kIsp));
    worst_exp = std::max(worst_exp, std::abs(mass - m_exp) / mass);
    const double m_amax = cf.gamma * std::exp(-kAmax * (t - cf.t_e) / (kG0 * kIsp));
    EXPECT_NEAR(mass, m_amax, (cf.k * excess * (t - cf.t_e) + 2.0 * std::abs(cf.A_f) / cf.gamma) * mass)
        << t;
  }
  std::printf("limited samples %d: max rel. error mass %.2e, level %.2e, a/a_max %.2e, "
              "exp form %.2e; peak a/a_max - 1 = %.6e\n",
              limited, worst_m, worst_u, worst_a, worst_exp, peak);
  EXPECT_GT(limited, 40);
  EXPECT_LT(worst_m, 1e-9);
  EXPECT_LT(worst_u, 1e-8);
  EXPECT_LT(worst_a, 1e-8);
  EXPECT_LT(worst_exp, 2.0 * std::abs(cf.A_f) / cf.gamma + 1e-9);
  // Never above the limit by more than the lag.
  EXPECT_LE(peak, excess + 1e-9);
  // Δv over the whole burn (full and limited thrust alike): Tsiolkovsky with the
  // propellant used, to the integration error.
  const double v = r.x_final[3];
  const double dv = kIsp * kG0 * std::log(kFull / m_empty);
  std::printf("dv %.9f m/s, Tsiolkovsky %.9f m/s, rel. error %.2e\n", v, dv, std::abs(v - dv) / dv);
  EXPECT_NEAR(v, dv, 1e-9 * dv);
  EXPECT_NEAR(tr.samples.back()[iv], dv, 1e-9 * dv);
}

// d/d(Isp, propellant, a_max) of the burnout time, and of the mass and velocity at t = 90 s
// (inside the limited phase), Jet8 against central differences of the simulation (step
// h = 1e-4 of the value: truncation ~1e-8 relative, integration noise ~1e-11/1e-4) and
// against central differences of the closed form.
TEST(AccelerationLimit, JetDerivativesMatchCentralDifferences) {
  const double P0 = 5.5e3;  // below capacity, so that ± h stays valid
  const std::string isp_path = "bodies.stage.engines[0].isp";
  const std::string prop_path = "bodies.stage.tanks[0].propellant";
  const std::string amax_path = "control.limit.a_max";
  const double t_probe = 90.0;
  struct Figures {
    double t_b, m, v;
  };
  auto figures_of = [&](const sim::Trajectory<double>& tr, double t_b) {
    Figures f{t_b, 0.0, 0.0};
    for (const auto& row : tr.samples)
      if (row[0] == t_probe) f = {t_b, row[ChannelIndex(tr, "stage.mass")], row[ChannelIndex(tr, "stage.vx")]};
    return f;
  };
  auto run = [&](const std::string& path, double value) {
    Parameters<double> P;
    P.Set(path, value);
    const sim::Model<double> m = sim::BuildModel(StageProblem(P0), P);
    sim::MultibodySystem<double> sys(m);
    const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
    EXPECT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
    EXPECT_TRUE(sys.data().triggers[0].fired);
    return figures_of(sys.trajectory(), sys.data().triggers[0].time);
  };
  Parameters<Jet8> PJ;
  const double nominal[3] = {kIsp, P0, kAmax};
  const std::string paths[3] = {isp_path, prop_path, amax_path};
  for (int i = 0; i < 3; ++i) {
    Jet8 x(nominal[i]);
    x.v[i] = 1.0;
    PJ.Set(paths[i], x);
  }
  const sim::Model<Jet8> mj = sim::BuildModel(StageProblem(P0), PJ);
  EXPECT_TRUE(PJ.Unused().empty());
  sim::MultibodySystem<Jet8> sj(mj);
  const auto rj = sim::Integrate(sj, mj.start_time, mj.x0, mj.stop_time, mj.integrator);
  ASSERT_NE(rj.status, sim::IntegrationStatus::kFailed) << rj.message;
  ASSERT_TRUE(sj.data().triggers[0].fired);
  const Jet8 t_b = sj.data().triggers[0].time;
  Jet8 m90(0.0), v90(0.0);
  {
    const auto& tr = sj.trajectory();
    int im = -1, iv = -1, iq = -1, ia = -1;
    for (size_t c = 0; c < tr.channels.size(); ++c) {
      if (tr.channels[c].name == "stage.mass") im = static_cast<int>(c);
      if (tr.channels[c].name == "stage.vx") iv = static_cast<int>(c);
      if (tr.channels[c].name == "stage.mass_flow") iq = static_cast<int>(c);
      if (tr.channels[c].name == "limit.sensed_acceleration") ia = static_cast<int>(c);
    }
    ASSERT_GE(std::min({im, iv, iq, ia}), 0);
    // A sample after an event is at a time that carries the event time's derivatives
    // (t = t_e + (90 s − t_e)): at the fixed time, x' − ẋ t' (ṁ = −mass flow, v̇ = a_s).
    for (const auto& row : tr.samples) {
      if (row[0].a != t_probe) continue;
      m90 = row[im], v90 = row[iv];
      m90.v += row[iq].a * row[0].v;
      v90.v -= row[ia].a * row[0].v;
    }
    ASSERT_GT(m90.a, 0.0);
  }
  // The closed form's figures at (Isp, propellant, a_max).
  auto closed = [&](double isp, double prop, double a_max) {
    const Limited cf(kFull - kCapacity + prop, kThrust, isp, a_max, kTauF);
    const double m = cf.Mass(t_probe);
    return Figures{cf.TimeOfMass(kFull - kCapacity), m, kG0 * isp * std::log(cf.m0 / m)};
  };
  for (int i = 0; i < 3; ++i) {
    const double h = 1e-4 * nominal[i];
    const Figures fp = run(paths[i], nominal[i] + h), fm = run(paths[i], nominal[i] - h);
    double q[3] = {kIsp, P0, kAmax};
    q[i] += h;
    const Figures cp = closed(q[0], q[1], q[2]);
    q[i] -= 2.0 * h;
    const Figures cm = closed(q[0], q[1], q[2]);
    const double jet[3] = {t_b.v[i], m90.v[i], v90.v[i]};
    const double fd[3] = {(fp.t_b - fm.t_b) / (2 * h), (fp.m - fm.m) / (2 * h), (fp.v - fm.v) / (2 * h)};
    const double ex[3] = {(cp.t_b - cm.t_b) / (2 * h), (cp.m - cm.m) / (2 * h), (cp.v - cm.v) / (2 * h)};
    const char* what[3] = {"t_b", "m(90 s)", "v(90 s)"};
    for (int f = 0; f < 3; ++f) {
      std::printf("d %s / d %s: Jet %.10e, central %.10e, closed form %.10e\n", what[f],
                  paths[i].c_str(), jet[f], fd[f], ex[f]);
      const double scale = std::max(std::abs(fd[f]), 1e-12);
      EXPECT_NEAR(jet[f], fd[f], 1e-6 * scale) << what[f] << " " << paths[i];
      EXPECT_NEAR(jet[f], ex[f], 1e-6 * scale) << what[f] << " " << paths[i];
    }
  }
}

// What is sensed: (a) under gravity, the specific force T u/m, not the total acceleration
// (flat Earth, g = g0, the stage climbing vertically: it engages at T/m = a_max, where the
// total acceleration is a_max − g0); (b) a stage held by a fixed joint to a passive body
// ahead of it on the thrust line: the stack's acceleration T u/(m + m_passive), so it
// engages at m + m_passive = T/a_max. Both then follow the closed form with that mass.
TEST(AccelerationLimit, SensesSpecificForceAndJointReactions) {
  {
    Problem p = StageProblem();
    p.gravity.g0 = kG0;
    p.bodies[0].initial.euler = {0.0, M_PI / 2, 0.0};  // nose up: thrust along −z (up)
    p.stop_time = 80.0;
    const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
    sim::MultibodySystem<double> sys(m);
    const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
    ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
    const Limited cf(kFull, kThrust, kIsp, kAmax, kTauF);
    const double mass = r.x_final[m.tanks[0].state] + kFull - kCapacity;
    std::printf("gravity: m(80 s) %.9f kg, closed form %.9f kg\n", mass, cf.Mass(80.0));
    EXPECT_NEAR(mass, cf.Mass(80.0), 1e-9 * mass);
  }
  {
    Problem p = StageProblem();
    const double m_passive = 1.5e3;
    p.bodies.push_back(testing::PlainBody("payload", m_passive, 1.0e3, 2.0e3, 2.0e3));
    sim::JointProblem j;
    j.name = "mount";
    j.parent = "stage";
    j.child = "payload";
    j.parent_point = testing::RefFromBody(5.0, 0.0, 0.0);
    j.child_point = testing::RefFromBody(-5.0, 0.0, 0.0);
    sim::JointPhaseProblem fixed;
    fixed.type = sim::JointType::kFixed;
    j.phases = {fixed};
    p.joints.push_back(j);
    p.stop_time = 80.0;
    const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
    sim::MultibodySystem<double> sys(m);
    const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
    ASSERT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
    const Limited cf(kFull + m_passive, kThrust, kIsp, kAmax, kTauF);
    const double stack = r.x_final[m.tanks[0].state] + kFull - kCapacity + m_passive;
    const auto& tr = sys.trajectory();
    const double a = tr.samples.back()[ChannelIndex(tr, "limit.sensed_acceleration")];
    std::printf("joint: stack m(80 s) %.9f kg, closed form %.9f kg; a %.9f m/s^2 (limit %.9f)\n",
                stack, cf.Mass(80.0), a, kAmax);
    EXPECT_GT(80.0, cf.t_e + 1.0);
    EXPECT_NEAR(stack, cf.Mass(80.0), 1e-9 * stack);
    EXPECT_NEAR(a, kAmax * (-cf.lam_s / cf.k), 1e-8 * kAmax);
  }
}

}  // namespace
}  // namespace sepsim
