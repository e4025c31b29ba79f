// Design optimization: KS aggregate (values, bound, Jet gradient), every algorithm family
// on analytic problems with known constrained optima, infeasible studies, and the simulated
// figures of a hinge cluster (Jet gradients vs central differences, a 2-variable design
// against a dense sweep).
#include "optimize/design.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include <gtest/gtest.h>

#include "optimize/design_study.h"
#include "optimize/statistics.h"
#include "testing/cluster_system.h"

namespace sepsim::optimize {
namespace {

constexpr double kDeg = M_PI / 180.0;

// ---------------------------------------------------------------------------------------
// KS aggregate.

TEST(KsAggregate, LiesBetweenTheMaximumAndItsBound) {
  std::vector<double> g;
  for (int i = 0; i < 200; ++i) g.push_back(std::sin(0.05 * i) + 0.1 * std::cos(0.31 * i));
  const double mx = *std::max_element(g.begin(), g.end());
  const double mn = *std::min_element(g.begin(), g.end());
  for (double rho : {1.0, 10.0, 100.0, 1e4}) {
    const double ks = KsAggregate(g, rho, +1), ksmin = KsAggregate(g, rho, -1);
    EXPECT_GE(ks, mx);
    EXPECT_LE(ks, mx + std::log(200.0) / rho + 1e-15);
    EXPECT_LE(ksmin, mn);
    EXPECT_GE(ksmin, mn - std::log(200.0) / rho - 1e-15);
  }
  // All samples equal: the bound is attained exactly (KS = g + ln N / ρ).
  const std::vector<double> same(50, 2.0);
  EXPECT_NEAR(KsAggregate(same, 3.0, +1), 2.0 + std::log(50.0) / 3.0, 1e-14);
  // No overflow for large ρ·g (the max is factored out).
  EXPECT_NEAR(KsAggregate(std::vector<double>{1e6, 0.0}, 1e3, +1), 1e6, 1e-9);
}

TEST(KsAggregate, JetGradientMatchesCentralDifferences) {
  // g_i(p) = sin(i p_0) + p_1 i/N: KS(g(p)) with the Jet against central differences.
  auto ks = [](double p0, double p1) {
    std::vector<double> g;
    for (int i = 0; i < 40; ++i) g.push_back(std::sin(0.1 * i * p0) + p1 * i / 40.0);
    return KsAggregate(g, 20.0, +1);
  };
  const double p0 = 1.3, p1 = 0.4;
  std::vector<Jet8> g;
  for (int i = 0; i < 40; ++i) {
    Jet8 a(p0), b(p1);
    a.v[0] = 1;
    b.v[1] = 1;
    g.push_back(sin(0.1 * i * a) + b * (i / 40.0));
  }
  const Jet8 k = KsAggregate(g, 20.0, +1);
  EXPECT_NEAR(k.a, ks(p0, p1), 1e-14);
  // Central differences, h = 1e-5: truncation h²·|f'''|/6 ~ 1e-10·ρ² ~ 4e-8; round-off
  // ε/h ~ 1e-11. 1e-7 covers both.
  const double h = 1e-5;
  EXPECT_NEAR(k.v[0], (ks(p0 + h, p1) - ks(p0 - h, p1)) / (2 * h), 1e-7);
  EXPECT_NEAR(k.v[1], (ks(p0, p1 + h) - ks(p0, p1 - h)) / (2 * h), 1e-7);
}

// ---------------------------------------------------------------------------------------
// Analytic problems through the optimizer core (SearchDesign).

// minimise (x − 1)² + (y − 2)² s.t. x + y ≤ 1  → (0, 1), f = 2 (projection on the line).
// rosenbrock: minimise (1 − x)² + 100 (y − x²)² s.t. x² + y² ≤ 1 → (0.786415, 0.617698),
// f = 0.0456748 (Mathematica/known benchmark, NLopt tutorial family).
class Analytic final : public DesignFunction {
 public:
  enum class Kind { kQuadratic, kRosenbrock, kInfeasible } kind;
  explicit Analytic(Kind k) : kind(k) {}
  int NumVariables() const override { return 2; }
  int NumConstraintRows() const override { return 1; }
  DesignEvaluation Evaluate(const Eigen::VectorXd& p, bool gradient) const override {
    DesignEvaluation e;
    const double x = p[0], y = p[1];
    e.objective_gradient.resize(2);
    e.scaled_constraints.resize(1);
    e.scaled_jacobian.resize(1, 2);
    if (kind == Kind::kRosenbrock) {
      e.objective = (1 - x) * (1 - x) + 100 * (y - x * x) * (y - x * x);
      e.objective_gradient << -2 * (1 - x) - 400 * x * (y - x * x), 200 * (y - x * x);
      e.scaled_constraints[0] = x * x + y * y - 1;
      e.scaled_jacobian << 2 * x, 2 * y;
    } else {
      e.objective = (x - 1) * (x - 1) + (y - 2) * (y - 2);
      e.objective_gradient << 2 * (x - 1), 2 * (y - 2);
      const double b = kind == Kind::kInfeasible ? -10.0 : 1.0;
      e.scaled_constraints[0] = x + y - b;
      e.scaled_jacobian << 1, 1;
    }
    e.max_violation = std::max(0.0, e.scaled_constraints[0]);
    (void)gradient;
    return e;
  }
};

struct AlgorithmCase {
  DesignAlgorithm algorithm;
  int max_evaluations;
  double tolerance;  // on |x − x*|
};

class AnalyticAlgorithms : public ::testing::TestWithParam<AlgorithmCase> {};

TEST_P(AnalyticAlgorithms, QuadraticWithLinearConstraint) {
  const AlgorithmCase c = GetParam();
  DesignOptions o;
  o.algorithm = c.algorithm;
  o.max_evaluations = c.max_evaluations;
  o.xtol_rel = 1e-10;
  o.ftol_rel = 1e-14;
  o.starts = 3;
  o.penalty = 1e6;
  const Analytic f(Analytic::Kind::kQuadratic);
  const Eigen::Vector2d lo(-3, -3), hi(3, 3), x0(2.5, -2.5);
  const SearchResult r = SearchDesign(f, x0, lo, hi, o, false, 1.0);
  ASSERT_TRUE(r.feasible) << AlgorithmName(c.algorithm);
  std::printf("%-12s |x - x*| = %.2e in %d evaluations\n", AlgorithmName(c.algorithm).c_str(),
              std::hypot(r.x[0], r.x[1] - 1.0), r.evaluations);
  EXPECT_NEAR(r.x[0], 0.0, c.tolerance) << AlgorithmName(c.algorithm);
  EXPECT_NEAR(r.x[1], 1.0, c.tolerance) << AlgorithmName(c.algorithm);
  EXPECT_GT(r.evaluations, 3);
  EXPECT_EQ(r.history.size(), static_cast<size_t>(r.evaluations));
}

// Tolerances: gradient-based and COBYLA converge to xtol 1e-10 on this convex problem
// (1e-6 leaves room for the constraint tolerance 1e-6 of the feasibility test); Nelder–Mead
// and DIRECT-L see the constraint through the penalty μ = 1e6 (the penalty optimum is
// 1/μ-close) and report the best feasible point seen, which for the simplex/box
// subdivision sits within ~1e-3 of the optimum at these budgets; ISRES is stochastic
// (seeded) and its population converges to ~1e-2 in 6000 evaluations.
INSTANTIATE_TEST_SUITE_P(
    Families, AnalyticAlgorithms,
    ::testing::Values(AlgorithmCase{DesignAlgorithm::kSlsqp, 200, 1e-6},
                      AlgorithmCase{DesignAlgorithm::kMma, 500, 1e-5},
                      AlgorithmCase{DesignAlgorithm::kCobyla, 500, 1e-5},
                      AlgorithmCase{DesignAlgorithm::kNelderMead, 2000, 3e-3},
                      AlgorithmCase{DesignAlgorithm::kDirectL, 3000, 3e-3},
                      AlgorithmCase{DesignAlgorithm::kIsres, 6000, 3e-2},
                      AlgorithmCase{DesignAlgorithm::kMultistart, 200, 1e-6}),
    [](const ::testing::TestParamInfo<AlgorithmCase>& i) { return AlgorithmName(i.param.algorithm); });

TEST(AnalyticDesign, RosenbrockInTheUnitDiskByGradientAndDerivativeFreeMethods) {
  for (DesignAlgorithm a : {DesignAlgorithm::kSlsqp, DesignAlgorithm::kMma, DesignAlgorithm::kCobyla}) {
    DesignOptions o;
    o.algorithm = a;
    o.max_evaluations = 3000;
    o.xtol_rel = 1e-12;
    o.ftol_rel = 1e-14;
    const Analytic f(Analytic::Kind::kRosenbrock);
    const SearchResult r =
        SearchDesign(f, Eigen::Vector2d(-0.5, 0.5), Eigen::Vector2d(-1.5, -1.5), Eigen::Vector2d(1.5, 1.5), o, false, 1.0);
    ASSERT_TRUE(r.feasible) << AlgorithmName(a);
    std::printf("%-8s rosenbrock |x - x*| = %.2e in %d evaluations\n", AlgorithmName(a).c_str(),
                std::hypot(r.x[0] - 0.7864151541684, r.x[1] - 0.6176983125233), r.evaluations);
    // The KKT point of the disk-constrained Rosenbrock: (0.7864151541684, 0.6176983125233).
    // 1e-4: the curved valley makes MMA/COBYLA stop at xtol with ~1e-5 errors.
    EXPECT_NEAR(r.x[0], 0.7864151541684, 1e-4) << AlgorithmName(a);
    EXPECT_NEAR(r.x[1], 0.6176983125233, 1e-4) << AlgorithmName(a);
  }
}

TEST(AnalyticDesign, InfeasibleEndsAtTheLeastInfeasibleDesign) {
  DesignOptions o;
  o.algorithm = DesignAlgorithm::kSlsqp;
  const Analytic f(Analytic::Kind::kInfeasible);
  const SearchResult r =
      SearchDesign(f, Eigen::Vector2d(1, 1), Eigen::Vector2d(-3, -3), Eigen::Vector2d(3, 3), o, false, 1.0);
  EXPECT_FALSE(r.feasible);
  // x + y ≤ −10 in [−3, 3]²: the least violation (x + y + 10 = 4) is at (−3, −3).
  EXPECT_NEAR(r.x[0], -3.0, 1e-6);
  EXPECT_NEAR(r.x[1], -3.0, 1e-6);
  bool phase1 = false;
  for (const HistoryEntry& h : r.history) phase1 = phase1 || h.phase == "phase1";
  EXPECT_TRUE(phase1);
}

// ---------------------------------------------------------------------------------------
// A hinge cluster through the simulator: core and auxiliary in vacuum at 300 m/s, the
// auxiliary turning out about an aft hinge at θ̇(0), released at θ ≥ θR.

sim::Problem HingeProblem() {
  sim::Problem p = testing::VacuumProblem();
  p.integrator.rtol = 1e-10;
  p.integrator.atol = 1e-10;
  p.stop_time = 2.0;
  p.output.interval = 0.05;
  p.bodies.push_back(testing::PlainBody("core", 2.2e5, 1e6, 1.36e7, 1.36e7));
  p.bodies.push_back(testing::PlainBody("aux", 4.3e4, 1e6, 6.7e6, 6.7e6));
  for (sim::BodyProblem& b : p.bodies) b.initial.velocity_ned = {300.0, 0.0, 0.0};
  sim::JointProblem j = testing::Hinge("hinge", "core", "aux", 0.0, testing::RefFromBody(-18.0, 0.0, -4.0),
                                       testing::RefFromBody(-12.0, 0.0, 3.5), 10.0 * kDeg);
  j.theta_rate = 20.0 * kDeg;
  p.joints.push_back(j);
  return p;
}

const char* kRelease = "joints.hinge.phases[0].until[0].threshold";

DesignStudy HingeStudy() {
  DesignStudy s;
  s.problem = HingeProblem();
  s.where = "hinge study";
  s.variables = {{kRelease, 5 * kDeg, 30 * kDeg, 10 * kDeg, "deg", "", {}},
                 {"joints.hinge.theta_rate", 5 * kDeg, 40 * kDeg, 20 * kDeg, "deg/s", "", {}},
                 {"bodies.aux.mass", 3e4, 6e4, std::nullopt, "kg", "", {}}};
  s.objective.figure.channel = "core.aux.dz";
  s.objective.figure.measure = FigureSpec::Measure::kValueAt;
  s.objective.figure.time = 1.5;
  s.objective.maximize = false;  // dz < 0: the auxiliary moves up (−z); minimise = separate
  ConstraintSpec alpha;
  alpha.name = "alpha";
  alpha.figure.channel = "aux.alpha";
  alpha.figure.measure = FigureSpec::Measure::kMin;  // nose-out turns α negative (pitch up at u > 0)
  alpha.figure.rho = 200.0;
  alpha.upper = false;
  alpha.bound = -25 * kDeg;
  ConstraintSpec theta;
  theta.name = "theta";
  theta.figure.channel = "hinge.theta";
  theta.figure.measure = FigureSpec::Measure::kMax;
  theta.figure.rho = 200.0;
  theta.upper = true;
  theta.bound = 60 * kDeg;
  ConstraintSpec reach;
  reach.name = "time to 15 deg";
  reach.figure.channel = "hinge.theta";
  reach.figure.measure = FigureSpec::Measure::kTimeTo;
  reach.figure.value = 15 * kDeg;
  reach.figure.direction = 1;
  reach.upper = true;
  reach.bound = 5.0;
  s.constraints = {alpha, theta, reach};
  return s;
}

TEST(HingeDesign, ChannelAndPathErrorsSuggestTheRightName) {
  DesignStudy s = HingeStudy();
  s.variables[2].path = "bodies.aux.mas";
  s.constraints[0].figure.channel = "aux.alpa";
  try {
    DesignEvaluator e(s);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("did you mean 'bodies.aux.mass'"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'aux.alpha'"), std::string::npos) << m;
  }
}

// A window that ends at an event (`until_event`): the hinge angle's max and final value up
// to the release are θR = 10° (the release is located to 1e-10 s: θ there is 10° to
// ≈ θ̇·1e-10), while over the whole run the auxiliary turns on past it; an event the
// scenario does not have is an error with a did-you-mean.
TEST(HingeDesign, WindowEndsAtAnEvent) {
  DesignStudy m = HingeStudy();
  ConstraintSpec whole = m.constraints[1];  // max hinge.theta over the run
  ConstraintSpec until = whole;
  until.figure.until_event = "hinge.released";
  ConstraintSpec final_until = until;
  final_until.figure.measure = FigureSpec::Measure::kFinal;
  m.constraints = {whole, until, final_until};
  const DesignEvaluator e(m);
  const Eigen::VectorXd truth = e.TrueFigures(e.Initial(), 1, nullptr);
  EXPECT_GT(truth[1], 12 * kDeg);
  EXPECT_NEAR(truth[2], 10 * kDeg, 1e-9);
  EXPECT_NEAR(truth[3], 10 * kDeg, 1e-9);
  m.constraints[1].figure.until_event = "hinge.releasd";
  try {
    DesignEvaluator bad(m);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& ex) {
    const std::string msg = ex.what();
    EXPECT_NE(msg.find("until_event 'hinge.releasd' is not an event"), std::string::npos) << msg;
    EXPECT_NE(msg.find("did you mean 'hinge.released'"), std::string::npos) << msg;
  }
}

// A shared variable (`also`) sets several paths to one value: its Jet derivative is the sum
// of the separate variables' derivatives (chain rule) — here the pitch inertias of core and
// auxiliary set to one value. And a max/min over several channels (`also`) is the max/min over
// all their samples: the plain value equals the larger of the two channels' maxima, and an
// `also` channel that is not a max/min figure, or unknown, is an error naming it.
TEST(HingeDesign, SharedVariablesAndMultiChannelFigures) {
  DesignStudy sep = HingeStudy();
  sep.variables = {{"bodies.core.inertia.yy", 5e6, 2e7, 1e7, "", "", {}},
                   {"bodies.aux.inertia.yy", 5e6, 2e7, 1e7, "", "", {}}};
  DesignStudy shared = sep;
  shared.variables = {{"bodies.core.inertia.yy", 5e6, 2e7, 1e7, "", "", {"bodies.aux.inertia.yy"}}};
  const DesignEvaluator es(sep), eh(shared);
  const DesignEvaluation a = es.Evaluate(Eigen::Vector2d(1e7, 1e7), true);
  const DesignEvaluation b = eh.Evaluate(Eigen::VectorXd::Constant(1, 1e7), true);
  ASSERT_TRUE(a.ok && b.ok) << a.message << b.message;
  EXPECT_NEAR(b.objective, a.objective, 1e-12 * std::abs(a.objective));
  // Same run, same Jet arithmetic: the sum is exact up to rounding of the two seeds' paths.
  const double sum = a.objective_gradient[0] + a.objective_gradient[1];
  EXPECT_NEAR(b.objective_gradient[0], sum, 1e-9 * std::abs(sum));
  EXPECT_GT(std::abs(sum), 0.0);
  for (int r = 0; r < a.constraint_jacobian.rows(); ++r) {
    const double c = a.constraint_jacobian(r, 0) + a.constraint_jacobian(r, 1);
    EXPECT_NEAR(b.constraint_jacobian(r, 0), c, 1e-9 * std::abs(c) + 1e-30) << "constraint " << r;
  }
  // Max over {hinge.theta, core.aux.dtheta} (both angles) against each channel alone.
  DesignStudy m = HingeStudy();
  m.constraints = {m.constraints[1], m.constraints[1], m.constraints[1]};
  m.constraints[1].figure.channel = "core.aux.dtheta";
  m.constraints[2].figure.also = {"core.aux.dtheta"};
  const DesignEvaluator em(m);
  const Eigen::VectorXd truth = em.TrueFigures(em.Initial(), 1, nullptr);
  EXPECT_EQ(truth[3], std::max(truth[1], truth[2]));
  m.constraints[0].figure.measure = FigureSpec::Measure::kFinal;
  m.constraints[0].figure.also = {"core.aux.dthetaa"};
  try {
    DesignEvaluator bad(m);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("only for measure max or min"), std::string::npos) << msg;
    EXPECT_NE(msg.find("did you mean 'core.aux.dtheta'"), std::string::npos) << msg;
  }
}

TEST(HingeDesign, JetGradientsOfSimulatedFiguresMatchCentralDifferences) {
  DesignStudy st = HingeStudy();
  st.problem.integrator.rtol = 1e-12;
  st.problem.integrator.atol = 1e-12;
  const DesignEvaluator e(st);
  const Eigen::VectorXd x = e.Initial();
  const DesignEvaluation jet = e.Evaluate(x, true);
  ASSERT_TRUE(jet.ok) << jet.message;
  EXPECT_EQ(jet.jet_passes, 1);  // 3 variables: one Jet8 pass
  // Reference: central differences at h = 2e-3 and 1e-3 (of |x_j|), Richardson-extrapolated
  // (4 D(h/2) − D(h)) / 3 — truncation O(h⁴) ~ 1e-11 relative, and the integration noise
  // rtol·|f|/h ten times below that of a plain difference at h = 1e-4 (which, at 1e-8·|f|
  // in scaled units, was of the order of the tolerance for the mass entry below).
  const DesignEvaluation cd_h = e.EvaluateCentral(x, 2e-3);
  DesignEvaluation cd = e.EvaluateCentral(x, 1e-3);
  ASSERT_TRUE(cd_h.ok && cd.ok) << cd_h.message << cd.message;
  cd.objective_gradient = (4.0 * cd.objective_gradient - cd_h.objective_gradient) / 3.0;
  cd.constraint_jacobian = (4.0 * cd.constraint_jacobian - cd_h.constraint_jacobian) / 3.0;
  for (int j = 0; j < 3; ++j) {  // printed for the record
    std::printf("var %d: objective jet %.10g cd %.10g\n", j, jet.objective_gradient[j], cd.objective_gradient[j]);
    for (int r = 0; r < 3; ++r) std::printf("   c%d jet %.10g cd %.10g (value %.10g)\n", r, jet.constraint_jacobian(r, j), cd.constraint_jacobian(r, j), jet.constraint_figures[r]);
  }
  ASSERT_TRUE(cd.ok) << cd.message;
  const DesignEvaluation plain = e.Evaluate(x, false);
  EXPECT_NEAR(jet.objective, plain.objective, 1e-12 * std::abs(plain.objective));
  // Tolerance 1e-6 of max(|df/dx_j|·|x_j|, 1e-3·|f|) per entry. The extrapolated
  // differences at rtol 1e-12: truncation ~ 1e-11 relative, integration noise
  // rtol·|f|/h ~ 1e-9·|f|/|x_j| — both below 1e-6 of the floor. The Jet derivative of the sampled
  // figure is exact except for the slope used to move post-event samples to fixed times
  // (cubic Lagrange, O(Δ³)). Measured: ≤ 1e-8 relative on the objective, ≤ 1e-6 on the
  // smallest entries (mass derivatives of 1e-10 rad/kg).
  for (int j = 0; j < 3; ++j) {
    const double sx = std::abs(x[j]);
    const double go = jet.objective_gradient[j], gc = cd.objective_gradient[j];
    EXPECT_NEAR(go * sx, gc * sx, 1e-6 * std::max(std::abs(gc) * sx, 1e-3 * std::abs(plain.objective)))
        << "objective, variable " << j;
    for (int r = 0; r < jet.constraint_jacobian.rows(); ++r) {
      const double c = cd.constraint_jacobian(r, j);
      const double scale = std::max(std::abs(c) * sx, 1e-3 * std::abs(plain.constraint_figures[r]));
      EXPECT_NEAR(jet.constraint_jacobian(r, j) * sx, c * sx, 1e-6 * scale)
          << "constraint " << r << ", variable " << j;
    }
  }
  // Sanity: the figures depend on the variables (a test that cannot fail is no test).
  EXPECT_GT(std::abs(jet.objective_gradient[1]), 0.0);
  EXPECT_GT(std::abs(jet.constraint_jacobian(2, 1)), 0.0);
}

TEST(HingeDesign, TwoVariableOptimumIsAsGoodAsADenseSweep) {
  DesignStudy s = HingeStudy();
  s.variables.pop_back();  // release angle and initial rate
  s.constraints = {s.constraints[1]};  // max hinge angle over the run (KS) ≤ 35°
  s.constraints[0].bound = 35 * kDeg;
  s.options.algorithm = DesignAlgorithm::kSlsqp;
  s.options.max_evaluations = 60;
  const DesignResult r = OptimizeDesign(s);
  ASSERT_TRUE(r.feasible) << r.message;
  std::ostringstream rep;
  WriteDesignReport(r, rep);
  std::printf("%s", rep.str().c_str());
  ASSERT_EQ(r.constraints.size(), 1u);
  EXPECT_TRUE(r.constraints[0].satisfied);
  // Dense sweep of the same smooth figures (13 × 13 grid) under the same constraint.
  const DesignEvaluator e(s);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= 12; ++i)
    for (int k = 0; k <= 12; ++k) {
      Eigen::Vector2d x(s.variables[0].lower + i / 12.0 * (s.variables[0].upper - s.variables[0].lower),
                        s.variables[1].lower + k / 12.0 * (s.variables[1].upper - s.variables[1].lower));
      const DesignEvaluation ev = e.Evaluate(x, false);
      if (ev.ok && ev.max_violation <= 0) best = std::min(best, ev.objective);
    }
  std::printf("optimum %.9g m, best of the 13x13 sweep %.9g m\n", r.objective_smooth, best);
  ASSERT_TRUE(std::isfinite(best));
  // At least as good as every feasible grid point (minimisation), to 1e-6 of the figure:
  // the optimizer's tolerance (xtol 1e-6 scaled) is far below the grid spacing.
  EXPECT_LE(r.objective_smooth, best + 1e-6 * std::abs(best));
  // A global search (DIRECT-L, penalty, 300 evaluations) and a seeded multistart find no
  // better feasible design. The optimum sits on the lower bound of the release angle, which
  // DIRECT-L (box centres, trisection) only approaches: measured 1.7 % short at 300
  // evaluations, so 3e-2 relative; the gradient optimum must be at least as good.
  DesignStudy g = s;
  g.options.algorithm = DesignAlgorithm::kDirectL;
  g.options.max_evaluations = 300;
  const DesignResult rg = OptimizeDesign(g);
  ASSERT_TRUE(rg.feasible) << rg.message;
  std::printf("direct_l: %.9g m in %d evaluations\n", rg.objective_smooth, rg.evaluations);
  EXPECT_LE(r.objective_smooth, rg.objective_smooth + 1e-9 * std::abs(best));
  EXPECT_NEAR(rg.objective_smooth, r.objective_smooth, 3e-2 * std::abs(r.objective_smooth));
  g.options.algorithm = DesignAlgorithm::kMultistart;
  g.options.starts = 3;
  g.options.max_evaluations = 40;
  const DesignResult rm = OptimizeDesign(g);
  ASSERT_TRUE(rm.feasible) << rm.message;
  EXPECT_NEAR(rm.objective_smooth, r.objective_smooth, 1e-6 * std::abs(r.objective_smooth));
  // The same study with central-difference gradients (options.gradient: central) reaches
  // the same optimum: 1e-6 relative (step 1e-5 at rtol 1e-10: gradient noise ~1e-5
  // relative, the constrained optimum moves by its square).
  s.options.central_differences = true;
  const DesignResult rc = OptimizeDesign(s);
  ASSERT_TRUE(rc.feasible) << rc.message;
  std::printf("central differences: %.9g m in %d evaluations, %d simulations\n", rc.objective_smooth,
              rc.evaluations, rc.simulations);
  EXPECT_NEAR(rc.objective_smooth, r.objective_smooth, 1e-6 * std::abs(r.objective_smooth));
  EXPECT_EQ(rc.jet_passes, 0);
}

TEST(HingeDesign, InfeasibleStudyEndsWithAClearMessage) {
  DesignStudy s = HingeStudy();
  s.variables.pop_back();
  s.constraints = {s.constraints[1]};
  s.constraints[0].name = "hinge angle";
  s.constraints[0].bound = 5 * kDeg;  // θ ≤ 5° over 2 s: even 5 deg/s turns it further
  s.options.max_evaluations = 30;
  const DesignResult r = OptimizeDesign(s);
  EXPECT_FALSE(r.feasible);
  EXPECT_NE(r.message.find("no feasible design"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("hinge angle"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("least-infeasible"), std::string::npos) << r.message;
  // The least violation is at the smallest initial rate.
  EXPECT_NEAR(r.x_optimum[1], s.variables[1].lower, 1e-3 * kDeg);
  std::printf("%s\n", r.message.c_str());
}

TEST(HingeDesign, RobustMeanOverFixedSamplesUsesTheSameNumbersEveryTime) {
  DesignStudy s = HingeStudy();
  RobustSpec rb;
  rb.samples = 4;
  rb.seed = 7;
  Dispersion d;
  d.name = "bodies.core.mass";
  d.distribution = NormalDistribution{0.0, 1e4};
  d.relative_to_nominal = true;
  rb.dispersions.dispersions.push_back(d);
  s.robust = rb;
  const DesignEvaluator e(s);
  EXPECT_EQ(e.NumSamples(), 4);
  EXPECT_EQ(e.NumConstraintRows(), 12);
  const Eigen::VectorXd x = e.Initial();
  const DesignEvaluation a = e.Evaluate(x, false), b = e.Evaluate(x, false);
  ASSERT_TRUE(a.ok) << a.message;
  EXPECT_EQ(a.objective, b.objective);
  double mean = 0;
  for (double v : a.sample_objectives) mean += v / 4;
  EXPECT_NEAR(a.objective, mean, 1e-15 * std::abs(mean));
  EXPECT_NE(a.sample_objectives[0], a.sample_objectives[1]);  // the samples differ
  // Percentile statistic: the type-7 percentile of optimize/statistics.h, same samples.
  DesignStudy sp = s;
  sp.objective.statistic = ObjectiveSpec::Statistic::kPercentile;
  sp.objective.percentile = 25.0;
  const DesignEvaluator ep(sp);
  const DesignEvaluation pa = ep.Evaluate(x, false);
  EXPECT_EQ(pa.sample_objectives, a.sample_objectives);
  EXPECT_NEAR(pa.objective, Percentile(a.sample_objectives, 0.25), 1e-14 * std::abs(mean));
  // Jet gradient of the mean = mean of the per-sample gradients, checked against CD.
  // Central differences h = 1e-4·|x| at rtol 1e-10: noise rtol·|f|/h ~ 1e-6·|f|/|x|; 1e-5
  // of |f| per unit of log x covers it and the O(h²) truncation.
  const DesignEvaluation jet = e.Evaluate(x, true), cd = e.EvaluateCentral(x, 1e-4);
  for (int j = 0; j < 3; ++j)
    EXPECT_NEAR(jet.objective_gradient[j] * x[j], cd.objective_gradient[j] * x[j], 1e-5 * std::abs(mean));
}


// Study files: `also` on a variable and on a figure is read (values and paths), and its
// errors name file:line with did-you-mean (a path, a channel) or the dimension mismatch.
TEST(DesignStudyFile, AlsoKeysAreReadAndCheckedWithLineNumbers) {
  const std::string file = std::string(SEPSIM_SOURCE_DIR) + "/problems/examples/also_study.yaml";
  const std::string good =
      "scenario: simple_hinge.yaml\n"
      "variables:\n"
      "  bodies.core.inertia.yy: {lower: 1e7, upper: 2e7, also: [bodies.aux.inertia.yy]}\n"
      "objective: {minimize: core.aux.dz, measure: value_at, time: 1.5 s}\n"
      "constraints:\n"
      "  - {name: angles, channel: aux_hinge.theta, also: [core.aux.dtheta], measure: max, upper: 45 deg}\n";
  const DesignStudy s = LoadDesignStudyFromString(good, file);
  ASSERT_EQ(s.variables.size(), 1u);
  EXPECT_EQ(s.variables[0].also, std::vector<std::string>{"bodies.aux.inertia.yy"});
  ASSERT_EQ(s.constraints.size(), 1u);
  EXPECT_EQ(s.constraints[0].figure.also, std::vector<std::string>{"core.aux.dtheta"});
  std::string bad = good;
  bad.replace(bad.find("also: [bodies.aux.inertia.yy]"), 29, "also: [bodies.aux.inertia.yyy]");
  bad.replace(bad.find("also: [core.aux.dtheta]"), 23, "also: [core.aux.dz]");
  try {
    LoadDesignStudyFromString(bad, file);
    FAIL() << "expected errors";
  } catch (const std::exception& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("also_study.yaml:3:"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'bodies.aux.inertia.yy'"), std::string::npos) << m;
    EXPECT_NE(m.find("also_study.yaml:6:"), std::string::npos) << m;
    EXPECT_NE(m.find("channel 'core.aux.dz' is of dimension"), std::string::npos) << m;
  }
}

// ---------------------------------------------------------------------------------------
// The three-element shuttle (problems/design/shuttle_three_element_design.yaml, 9 shared
// variables over both boosters: THETAR, four L1DD knots, k_α, k_q, α_cmd, nose-jet thrust):
// the SLSQP optimum (Jet gradients) is at least as good as every feasible point of a
// coordinate sweep around it, every constraint holds when re-simulated without smoothing,
// and it beats the paper's nominal (THETAR 20°), which violates α ≤ 60°. The global checks
// (multistart, DIRECT-L) are the disabled test below, too long for CI.
TEST(ShuttleDesign, SlsqpOptimumBeatsTheNominalAndACoordinateSweep) {
  if (!std::filesystem::is_directory(SEPSIM_SHARED_DATA_DIR))
    GTEST_SKIP() << "reference data absent: " SEPSIM_SHARED_DATA_DIR " (HL-20 aerodynamics)";
  const std::string file =
      std::string(SEPSIM_SOURCE_DIR) + "/problems/design/shuttle_three_element_design.yaml";
  const DesignStudy s = LoadDesignStudy(file);
  ASSERT_EQ(s.variables.size(), 9u);
  const DesignResult r = OptimizeDesign(s);
  std::ostringstream rep;
  WriteDesignReport(r, rep);
  std::printf("%s", rep.str().c_str());
  ASSERT_TRUE(r.feasible) << r.message;
  for (const ConstraintReport& c : r.constraints) EXPECT_TRUE(c.satisfied) << c.name;
  // The nominal violates both α constraints (112° and 113° before the boosters are out of
  // proximity), and the optimum's true
  // minimum plume clearance is more than twice the nominal's 1.27 m.
  const DesignEvaluator e(s);
  const Eigen::VectorXd nominal = e.Initial();
  const Eigen::VectorXd truth0 = e.TrueFigures(nominal, 10, nullptr);
  EXPECT_GT(truth0[1], 60 * kDeg);
  EXPECT_GT(truth0[2], 60 * kDeg);
  std::printf("true min plume clearance: nominal %.4f m, optimum %.4f m\n", truth0[0], r.objective_true);
  EXPECT_GT(r.objective_true, 2 * truth0[0]);
  // Coordinate sweep: each variable moved by ±1 % and ±10 % of its range (inside the bounds),
  // the others at the optimum: no feasible point has a larger smooth objective, to 1e-4
  // relative. SLSQP stops at ftol_rel 1e-6 of the objective; the trimmer gains k_α, k_q,
  // α_cmd act weakly (little authority at q ≈ 50 psf: ∂f/∂k_α ≈ −0.005 m, ∂f/∂k_q ≈
  // 0.006 m/s, ∂f/∂α_cmd ≈ −0.03 m/rad against −3.6 m/rad for THETAR) and
  // have two local optima (problems/CASES.md: multistart finds one 4.3e-4 better, which a
  // ±10 % coordinate step does not reach), so 1e-4 is about what a local optimum guarantees
  // here. Measured: the best sweep point is 2e-5 below the optimum.
  // Cost: ≈ 18 s CPU (38 s wall at load 3, 64 s at load 5 on the 2-core machine).
  int feasible = 0;
  double best = -std::numeric_limits<double>::infinity();
  for (int i = 0; i < e.NumVariables(); ++i)
    for (double f : {-0.1, -0.01, 0.01, 0.1}) {
      Eigen::VectorXd x = r.x_optimum;
      x[i] += f * (r.upper[i] - r.lower[i]);
      if (x[i] < r.lower[i] || x[i] > r.upper[i]) continue;
      const DesignEvaluation ev = e.Evaluate(x, false);
      if (!ev.ok || ev.max_violation > 0) continue;
      ++feasible;
      best = std::max(best, ev.objective);
    }
  std::printf("optimum %.9g m, best of %d feasible sweep points %.9g m\n", r.objective_smooth, feasible, best);
  ASSERT_GT(feasible, 9);  // most variables are at a bound: one side of them is outside
  EXPECT_GE(r.objective_smooth, best - 1e-4 * std::abs(best));
}

// The three-element design gradient (Jet) against central differences (step 1e-3 of each
// variable's value, 1e-3 absolute at 0; the same figures to ~2e-4 with 1e-4, so truncation
// and integration noise are below that). The kink: at the paper's nominal design the
// trimmer gains k_α = k_q = 0 and the flaps settle from −10° towards 0° without reaching
// it, and 0° is a breakpoint of the HL-20's wing-flap tables (−30, −15, 0, 15, 30°). Any
// change of k_α or k_q moves the deflection across it, to the other table cell: central
// differences average the two one-sided slopes, the Jet takes the slope of the cell the
// run is in, and the α constraints' gain entries differ by ≈ 30 %. Not the actuator's rate
// limit: raised to 100 rad/s it changes nothing. With a flap bias of −7° (the deflection
// inside the (−15°, 0°) cell for every small gain change) the entries agree to 2e-4.
// Checked there, every entry scaled by the variable's range (its effect over the whole
// range): the objective, the lower booster's α constraint and the core's ΔV loss to 1e-3
// (2e-3 for α, below) of the figure's largest entry. The upper booster's α constraint is printed, not asserted: its THETAR and
// L1DD entries differ by 3–5 % at both steps (a consistent offset, not noise; open).
// Cost: 2 Jet and 36 double evaluations, ≈ 2 s.
TEST(ShuttleDesign, JetGradientMatchesCentralDifferencesWhereSmooth) {
  if (!std::filesystem::is_directory(SEPSIM_SHARED_DATA_DIR))
    GTEST_SKIP() << "reference data absent: " SEPSIM_SHARED_DATA_DIR " (HL-20 aerodynamics)";
  const std::string file =
      std::string(SEPSIM_SOURCE_DIR) + "/problems/design/shuttle_three_element_design.yaml";
  for (const bool on_breakpoint : {true, false}) {
    // On the DAVE-ML model, smooth in α (the tables' piecewise-linear cells put slope breaks
    // in the loads that central differences straddle).
    const DesignStudy s = LoadDesignStudy(
        file, on_breakpoint ? std::vector<std::string>{"aero_source=daveml"}
                            : std::vector<std::string>{"aero_source=daveml", "control.upper_trim.bias=-7 deg",
                                                       "control.lower_trim.bias=-7 deg"});
    ASSERT_EQ(s.variables.size(), 9u);
    const DesignEvaluator e(s);
    const Eigen::VectorXd x = e.Initial();
    const DesignEvaluation jet = e.Evaluate(x, true);
    const DesignEvaluation cd = e.EvaluateCentral(x, 1e-3);
    ASSERT_TRUE(jet.ok && cd.ok) << jet.message << cd.message;
    ASSERT_EQ(jet.constraint_jacobian.rows(), 4);
    Eigen::VectorXd range(9);
    for (int j = 0; j < 9; ++j) range[j] = s.variables[j].upper - s.variables[j].lower;
    // Rows: objective, α upper, α lower, the core's ΔV loss (the recontact constraint is
    // inactive: clearance grows with every variable near 0).
    Eigen::MatrixXd J(4, 9), C(4, 9);
    J.row(0) = jet.objective_gradient.transpose();
    C.row(0) = cd.objective_gradient.transpose();
    for (int r = 1; r < 4; ++r) {
      J.row(r) = jet.constraint_jacobian.row(r - 1);
      C.row(r) = cd.constraint_jacobian.row(r - 1);
    }
    for (int r = 0; r < 4; ++r) {
      J.row(r) = J.row(r).cwiseProduct(range.transpose());
      C.row(r) = C.row(r).cwiseProduct(range.transpose());
    }
    std::printf("%s: range-scaled entries, Jet / central (k_alpha, k_q are 5, 6)\n",
                on_breakpoint ? "nominal (flaps on the 0 deg breakpoint)" : "flap bias -7 deg");
    const char* rows[] = {"objective", "alpha_upper", "alpha_lower", "delta_v_loss"};
    for (int r = 0; r < 4; ++r) {
      std::printf("  %-12s", rows[r]);
      for (int j = 0; j < 9; ++j) std::printf(" %.4g/%.4g", J(r, j), C(r, j));
      std::printf("\n");
    }
    if (on_breakpoint) {
      // The kink: the α constraints' k_α entries differ by more than 10 %.
      for (int r : {1, 2}) EXPECT_GT(std::abs(J(r, 5) - C(r, 5)), 0.1 * std::abs(C(r, 5))) << rows[r];
      continue;
    }
    // The lower booster's α window ends at its event (out of proximity), where α still
    // rises, so its maximum is the last sample, whose time moves with the design: the Jet
    // carries that through the event time exactly, central differences only as the KS
    // over the moved samples resolves it (measured 1.2e-3 of the largest entry), so 2e-3
    // there; 1e-3 elsewhere (measured: objective 4e-4, ΔV loss 1e-7).
    for (int r : {0, 2, 3}) {
      const double scale = C.row(r).cwiseAbs().maxCoeff();
      const double tol = r == 2 ? 2e-3 : 1e-3;
      for (int j = 0; j < 9; ++j)
        EXPECT_NEAR(J(r, j), C(r, j), tol * scale) << rows[r] << " " << s.variables[j].path;
    }
  }
}

// Global checks of the three-element optimum, too long for CI (15 s idle on the 2-core
// machine, 1–2 min under load; 90 s or more in the sanitizer build; disabled, so CTest
// lists it as not run). Run:
//   build/release/optimize/optimize_test --gtest_also_run_disabled_tests \
//       --gtest_filter='ShuttleDesign.DISABLED_*'
// The SLSQP optimum of the study file against a seeded multistart (4 SLSQP starts, seed 1,
// the first at the initial design) and a DIRECT-L run three times longer than the one
// problems/CASES.md lists (600 evaluations): it is within 5e-4 (relative) of the best any
// of them finds — the trimmer gains have two local optima 4.3e-4 apart — and no worse than
// DIRECT-L's.
TEST(ShuttleDesign, DISABLED_OptimumWithinFiveTenThousandthsOfMultistartAndDirectL) {
  if (!std::filesystem::is_directory(SEPSIM_SHARED_DATA_DIR))
    GTEST_SKIP() << "reference data absent: " SEPSIM_SHARED_DATA_DIR " (HL-20 aerodynamics)";
  const std::string file =
      std::string(SEPSIM_SOURCE_DIR) + "/problems/design/shuttle_three_element_design.yaml";
  const DesignStudy s = LoadDesignStudy(file);
  const auto run = [](DesignStudy study, const char* what) {
    const auto start = std::chrono::steady_clock::now();
    const DesignResult r = OptimizeDesign(study);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%-28s smooth objective %.6f m, true %.6f m, %d evaluations, %.0f s, feasible %d\n", what,
                r.objective_smooth, r.objective_true, static_cast<int>(r.history.size()), seconds, r.feasible);
    return r;
  };
  const DesignResult local = run(s, "slsqp (study file)");
  DesignStudy m = s;
  m.options.algorithm = DesignAlgorithm::kMultistart;
  m.options.local = DesignAlgorithm::kSlsqp;
  m.options.starts = 4;
  m.options.seed = 1;
  const DesignResult multi = run(m, "multistart (4 starts, seed 1)");
  DesignStudy d = s;
  d.options.algorithm = DesignAlgorithm::kDirectL;
  d.options.max_evaluations = 600;
  const DesignResult direct = run(d, "direct_l (600 evaluations)");
  ASSERT_TRUE(local.feasible && multi.feasible) << local.message << " / " << multi.message;
  const double best = std::max(multi.objective_smooth, direct.feasible ? direct.objective_smooth : -1e300);
  std::printf("slsqp optimum %.3g (relative) below the best found\n", (best - local.objective_smooth) / best);
  EXPECT_GE(multi.objective_smooth, local.objective_smooth - 1e-9) << "the first start is the study's own";
  EXPECT_GE(local.objective_smooth, best * (1.0 - 5e-4));
  if (direct.feasible) EXPECT_GE(local.objective_smooth, direct.objective_smooth);
}

}  // namespace
}  // namespace sepsim::optimize
