// The core's performance penalty: ΔV_loss = (v_ref − v_core)·v̂_ref against an undisturbed
// reference (a copy of the core flown beside the cluster without the auxiliaries' loads).
// Checked against the rocket equation by hand, and its Jet derivatives against central
// differences and the hand derivatives.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/scenario.h"
#include "io/scenario_parameters.h"
#include "optimize/gradient.h"
#include "optimize/summary_figures.h"
#include "sim/dynamics/simulate.h"

namespace sepsim {
namespace {

constexpr double kG0 = 9.80665;

// A core burning its own propellant (200 kN, Isp 300 s, 10 t full with 4 t of propellant)
// carries an inert 5 t auxiliary on a fixed joint along its axis until t_r = 5 s, then
// flies free; vacuum, no gravity, 10 s. Every force is along the common axis, so nothing
// rotates and the motion is the rocket equation's.
std::string RocketScenario(const std::string& extra = "performance: {core: core}\n") {
  return R"(
name: rocket
stop_time: 10 s
earth: {shape: flat}
gravity: {g0: 0}
atmosphere: {model: none}
integrator: {rtol: 1e-11, atol: 1e-11}
output: {interval: 0.5 s}
bodies:
  core:
    mass: 10000 kg
    cg: [10 m, 0 m, 0 m]
    inertia: {xx: 2e4 kg*m^2, yy: 3e5 kg*m^2, zz: 3e5 kg*m^2}
    tanks: [{name: main, capacity: 4000 kg}]
    empty:
      cg: [10 m, 0 m, 0 m]
      inertia: {xx: 1.2e4 kg*m^2, yy: 1.8e5 kg*m^2, zz: 1.8e5 kg*m^2}
    engines:
      - {position: [20 m, 0 m, 0 m], direction: [1, 0, 0], vacuum_thrust: 200 kN, isp: 300 s, tank: main}
    initial: {altitude: 1000 m, velocity_ned: [100 m/s, 0 m/s, 0 m/s]}
  aux:
    mass: 5000 kg
    cg: [5 m, 0 m, 0 m]
    inertia: {xx: 1e4 kg*m^2, yy: 1e5 kg*m^2, zz: 1e5 kg*m^2}
joints:
  - name: fitting
    parent: core
    child: aux
    parent_point: [0 m, 0 m, 0 m]
    child_point: [10 m, 0 m, 0 m]
    phases:
      - {type: fixed, until: [{time: 5 s}]}
      - {type: free}
)" + extra;
}

struct RocketHand {
  double c = kG0 * 300.0, mdot = 200e3 / (kG0 * 300.0), m0 = 10000.0, ma = 5000.0, tr = 5.0, tf = 10.0;
  double m(double t) const { return m0 - mdot * t; }
  // While attached the pair accelerates at T/(m + m_a), the reference at T/m; after the
  // release both at T/m. ΔV_loss = c [ln(m0/m1) − ln((m0 + m_a)/(m1 + m_a))], m1 = m(t_r).
  double Loss() const { return c * (std::log(m0 / m(tr)) - std::log((m0 + ma) / (m(tr) + ma))); }
  double dLoss_dma() const { return c * (1.0 / (m(tr) + ma) - 1.0 / (m0 + ma)); }
  double dLoss_dtr() const { return c * mdot * (1.0 / m(tr) - 1.0 / (m(tr) + ma)); }
  // m1 = m0 − T t_r / c: through the thrust only m1 moves (dm1/dT = −t_r/c); through the
  // full mass (the same propellant) both m0 and m1.
  double dLoss_dT() const { return tr * (1.0 / m(tr) - 1.0 / (m(tr) + ma)); }
  double dLoss_dm0() const {
    return c * (1.0 / m0 - 1.0 / m(tr) - 1.0 / (m0 + ma) + 1.0 / (m(tr) + ma));
  }
};

double Channel(const sim::SimulationResult<double>& r, const std::string& name, int row) {
  for (size_t c = 0; c < r.trajectory.channels.size(); ++c)
    if (r.trajectory.channels[c].name == name) return r.trajectory.samples[row][c];
  ADD_FAILURE() << "no channel " << name;
  return NAN;
}

// The loss, the reference's speed and the core's speed against the rocket equation.
// Tolerance 1e-8 of the loss (34 m/s): the integration at rtol 1e-11 and the release at
// the time condition (a known discontinuity the integrator lands on) agree to ≈ 1e-10; a
// reference that carried the auxiliary (loss 0), or one without its own propellant flow,
// is off by the whole loss or ≥ 1 %.
TEST(PerformancePenalty, DeltaVLossEqualsTheRocketEquation) {
  const sim::Problem p = io::LoadScenarioFromString(RocketScenario(), "rocket.yaml");
  const sim::SimulationResult<double> r = sim::Simulate(sim::BuildModel(p, sim::Parameters<double>()));
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const int last = static_cast<int>(r.trajectory.samples.size()) - 1;
  ASSERT_DOUBLE_EQ(r.trajectory.samples[last][0], 10.0);
  const RocketHand h;
  const double loss = Channel(r, "core.delta_v_loss", last);
  EXPECT_NEAR(loss, h.Loss(), 1e-8 * h.Loss());
  EXPECT_GT(h.Loss(), 30.0);  // a sizeable loss, not a rounding residue
  // The reference flies the rocket equation alone; the core the same less the loss.
  const double v_ref = Channel(r, "core_undisturbed.vx", last);
  EXPECT_NEAR(v_ref, 100.0 + h.c * std::log(h.m0 / h.m(h.tf)), 1e-8 * v_ref);
  EXPECT_NEAR(Channel(r, "core.vx", last), v_ref - h.Loss(), 1e-8 * v_ref);
  EXPECT_NEAR(Channel(r, "core_undisturbed.mass", last), h.m(h.tf), 1e-6);
  // At the start nothing is lost yet.
  EXPECT_EQ(Channel(r, "core.delta_v_loss", 0), 0.0);
}

// Derivatives of final.core.delta_v_loss w.r.t. the auxiliary's mass, the release time,
// the core's thrust and its mass: Jet8 against central differences (relative step 1e-6;
// the loss is smooth in each) and against the hand derivatives of the rocket equation.
// Tolerances: 1e-6 of each entry against central differences (their integration noise at
// rtol 1e-11 is ≈ 1e-11/1e-6 = 1e-5 of f per unit step, here ≈ 1e-7 of each entry on these
// smooth runs), 1e-7 against the hand values (the integration's own error); a derivative
// that missed the reference's thrust or mass terms is off by O(1).
TEST(PerformancePenalty, JetDerivativesMatchCentralDifferencesAndTheHandDerivatives) {
  const sim::Problem p = io::LoadScenarioFromString(RocketScenario(), "rocket.yaml");
  const std::vector<std::string> paths = {"bodies.aux.mass", "joints.fitting.phases[0].until[0].threshold",
                                          "bodies.core.engines[0].vacuum_thrust", "bodies.core.mass"};
  const auto f = optimize::SummaryFigureFunction(p, {"final.core.delta_v_loss {m/s}"});
  const optimize::GradientDriver driver(p, paths, f, "performance penalty");
  const Eigen::VectorXd x = driver.Nominal();
  const optimize::GradientResult jet = driver.Evaluate(x);
  optimize::GradientOptions cd;
  cd.method = optimize::DerivativeMethod::kCentralDifference;
  const optimize::GradientResult num = driver.Evaluate(x, cd);
  const RocketHand h;
  EXPECT_NEAR(jet.values[0], h.Loss(), 1e-8 * h.Loss());
  for (int j = 0; j < 4; ++j) {
    const double scale = std::abs(num.jacobian(0, j));
    ASSERT_GT(scale, 0.0) << paths[j];
    EXPECT_NEAR(jet.jacobian(0, j), num.jacobian(0, j), 1e-6 * scale) << paths[j];
  }
  EXPECT_NEAR(jet.jacobian(0, 0), h.dLoss_dma(), 1e-7 * std::abs(h.dLoss_dma()));
  EXPECT_NEAR(jet.jacobian(0, 1), h.dLoss_dtr(), 1e-7 * std::abs(h.dLoss_dtr()));
  // The core's inputs are the reference's: a reference that kept the nominal thrust and
  // mass would give the core's own derivative only (≈ 10× off for the thrust).
  EXPECT_NEAR(jet.jacobian(0, 2), h.dLoss_dT(), 1e-7 * std::abs(h.dLoss_dT()));
  EXPECT_NEAR(jet.jacobian(0, 3), h.dLoss_dm0(), 1e-7 * std::abs(h.dLoss_dm0()));
}

// A core input set as a parameter (a dispersion, a design variable) is the reference's too:
// with 250 kN and 11 t the loss is the rocket equation's at those values.
TEST(PerformancePenalty, TheCoresParametersAreTheReferences) {
  const sim::Problem p = io::LoadScenarioFromString(RocketScenario(), "rocket.yaml");
  sim::Parameters<double> P;
  P.Set("bodies.core.engines[0].vacuum_thrust", 250e3);
  P.Set("bodies.core.mass", 11000.0);
  const sim::SimulationResult<double> r = sim::Simulate(sim::BuildModel(p, P));
  ASSERT_TRUE(r.ok()) << r.integration.message;
  EXPECT_TRUE(P.Unused().empty());
  RocketHand h;
  h.mdot = 250e3 / h.c;
  h.m0 = 11000.0;
  const int last = static_cast<int>(r.trajectory.samples.size()) - 1;
  EXPECT_NEAR(Channel(r, "core.delta_v_loss", last), h.Loss(), 1e-8 * h.Loss());
  EXPECT_NEAR(Channel(r, "core_undisturbed.vx", last), 100.0 + h.c * std::log(h.m0 / h.m(h.tf)), 1e-6);
  // sepsim params lists the core's paths, not the reference's.
  const std::map<std::string, double> known = io::KnownParameters(p);
  EXPECT_EQ(known.count("bodies.core.mass"), 1u);
  for (const auto& [path, value] : known) EXPECT_EQ(path.find("_undisturbed"), std::string::npos) << path;
}

// Without the section nothing is added; a core that is not a body is refused at its line.
TEST(PerformancePenalty, SectionIsOptionalAndItsCoreMustBeABody) {
  const sim::Problem plain = io::LoadScenarioFromString(RocketScenario(""), "plain.yaml");
  const sim::Model<double> m = sim::BuildModel(plain, sim::Parameters<double>());
  EXPECT_EQ(m.bodies.size(), 2u);
  EXPECT_EQ(m.performance_core, -1);
  try {
    io::LoadScenarioFromString(RocketScenario("performance: {core: corr}\n"), "bad.yaml");
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("performance.core: no body 'corr'"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace sepsim
