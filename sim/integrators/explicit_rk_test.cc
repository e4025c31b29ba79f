// Explicit Runge–Kutta methods: orders of convergence, adaptive accuracy, dense output,
// Jet/double step identity, output sequence and failures.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "sim/integrators/integrator.h"
#include "testing/integrator_systems.h"

namespace sepsim::sim {
namespace {

using testing::Kepler;
using testing::KeplerExact;
using testing::KeplerStart;
using testing::MaxAbsDiff;
using testing::Oscillator;

constexpr double kTwoPi = 6.283185307179586;
constexpr double kEcc = 0.5;

/// Max-norm end error after one Kepler period with N fixed steps.
double FixedStepError(IntegratorMethod method, int n_steps) {
  Kepler<double> sys;
  IntegratorOptions o;
  o.method = method;
  o.adaptive = false;
  o.fixed_step = kTwoPi / n_steps;
  o.output_interval = kTwoPi;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, KeplerStart(kEcc), kTwoPi, o);
  EXPECT_EQ(r.status, IntegrationStatus::kReachedEnd) << r.message;
  EXPECT_EQ(r.stats.steps, n_steps);
  return MaxAbsDiff(r.x_final, KeplerStart(kEcc));
}

/// Observed orders log2(e(N)/e(2N)) for N = n0, 2n0, …, 2^doublings·n0.
void CheckOrder(IntegratorMethod method, int n0, double order, int doublings = 3) {
  double e_prev = FixedStepError(method, n0);
  for (int n = 2 * n0; n <= (n0 << doublings); n *= 2) {
    const double e = FixedStepError(method, n);
    const double p = std::log2(e_prev / e);
    std::printf("  %s N = %5d  error %.3e  observed order %.3f\n",
                IntegratorMethodName(method).c_str(), n, e, p);
    // ±0.3: the error constants still drift by a few percent per halving at these N on
    // an e = 0.5 orbit (pre-asymptotic periapsis passage), far less than one order.
    EXPECT_NEAR(p, order, 0.3) << IntegratorMethodName(method) << " N = " << n;
    e_prev = e;
  }
}

// N from 200 (DOPRI5; at N = 3200 its error reaches roundoff, 1e-12) to 8 times that.
TEST(ExplicitRk, Dopri5IsFifthOrder) { CheckOrder(IntegratorMethod::kDopri5, 200, 5.0); }
// Merson's error constant settles later (3.74 from N = 400 to 800) and its error meets
// roundoff at N = 6400 (1e-11): N = 800, 1600, 3200.
TEST(ExplicitRk, MersonIsFourthOrder) { CheckOrder(IntegratorMethod::kMerson, 800, 4.0, 2); }
TEST(ExplicitRk, Rk4IsFourthOrder) { CheckOrder(IntegratorMethod::kRk4, 400, 4.0); }

IntegrationResult<double> AdaptiveKepler(IntegratorMethod method, double rtol, Kepler<double>* sys,
                                         double interval = kTwoPi) {
  IntegratorOptions o;
  o.method = method;
  o.rtol = rtol;
  o.atol = 1e-2 * rtol;  // state components are O(1); as the CVODE test
  o.output_interval = interval;
  return Integrate<double>(*sys, 0.0, KeplerStart(kEcc), kTwoPi, o);
}

TEST(ExplicitRk, AdaptiveKeplerOrbitAt1e10) {
  VectorX<double> end[2];
  int i = 0;
  for (IntegratorMethod m : {IntegratorMethod::kDopri5, IntegratorMethod::kMerson}) {
    Kepler<double> sys;
    const IntegrationResult<double> r = AdaptiveKepler(m, 1e-10, &sys);
    ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd) << r.message;
    EXPECT_EQ(r.t_final, kTwoPi);
    const double err = MaxAbsDiff(r.x_final, KeplerStart(kEcc)) / KeplerStart(kEcc).norm();
    std::printf("  %s rtol 1e-10: %ld steps, %ld rejected, %ld evaluations, rel. error %.3e\n",
                IntegratorMethodName(m).c_str(), r.stats.steps, r.stats.rejected,
                r.stats.evaluations, err);
    EXPECT_LT(err, 1e-7);  // the brief's bound; global error ~ 10-100 × rtol is typical
    end[i++] = r.x_final;
  }
  EXPECT_LT(MaxAbsDiff(end[0], end[1]), 2e-7);
}

TEST(ExplicitRk, ErrorScalesWithTolerance) {
  // Tolerance proportionality: DOPRI5's global error should fall roughly like rtol
  // (slope 1 ± 0.25 per decade over 1e-6 … 1e-10).
  double e_prev = 0.0;
  for (double rtol : {1e-6, 1e-7, 1e-8, 1e-9, 1e-10}) {
    Kepler<double> sys;
    const IntegrationResult<double> r = AdaptiveKepler(IntegratorMethod::kDopri5, rtol, &sys);
    const double e = MaxAbsDiff(r.x_final, KeplerStart(kEcc));
    if (e_prev > 0.0) {
      const double slope = std::log10(e_prev / e);
      std::printf("  dopri5 rtol %.0e: error %.3e, slope %.2f\n", rtol, e, slope);
      EXPECT_NEAR(slope, 1.0, 0.25);
    }
    e_prev = e;
  }
}

TEST(ExplicitRk, KeplerStateNormsAreKeptWithMaxNormAndStandardControl) {
  Kepler<double> sys;
  IntegratorOptions o;
  o.rtol = o.atol = 1e-10;
  o.error_norm = ErrorNorm::kMax;
  o.step_control = StepControl::kStandard;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, KeplerStart(kEcc), kTwoPi, o);
  ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd);
  EXPECT_LT(MaxAbsDiff(r.x_final, KeplerStart(kEcc)), 1e-7);
}

TEST(ExplicitRk, DenseOutputBetweenSteps) {
  // Outputs every 0.01 s (many per step) against the exact orbit. DOPRI5's continuous
  // extension is 4th order: at rtol 1e-10 its error stays within a few times the step
  // error. Merson and RK4 use cubic Hermite (3rd order): bound from the h⁴/384·|x⁗|
  // interpolation error at their step sizes.
  struct Case {
    IntegratorMethod method;
    bool adaptive;
    double rtol_or_step;
    double bound;
  };
  for (const Case& c : {Case{IntegratorMethod::kDopri5, true, 1e-10, 2e-8},
                        Case{IntegratorMethod::kMerson, true, 1e-10, 1e-6},
                        Case{IntegratorMethod::kRk4, false, 2e-3, 1e-7}}) {
    Kepler<double> sys;
    IntegratorOptions o;
    o.method = c.method;
    o.adaptive = c.adaptive;
    o.rtol = o.atol = c.rtol_or_step;
    o.fixed_step = c.rtol_or_step;
    o.output_interval = 0.01;
    const IntegrationResult<double> r = Integrate<double>(sys, 0.0, KeplerStart(kEcc), kTwoPi, o);
    ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd);
    double worst = 0.0;
    for (size_t i = 0; i < sys.rec.t.size(); ++i) {
      const VectorX<double> x = Eigen::Map<const VectorX<double>>(sys.rec.x[i].data(), 4);
      worst = std::max(worst, MaxAbsDiff(x, KeplerExact(kEcc, sys.rec.t[i])));
    }
    std::printf("  %s dense output: %zu outputs over %ld steps, worst error %.3e\n",
                IntegratorMethodName(c.method).c_str(), sys.rec.t.size(), r.stats.steps, worst);
    EXPECT_LT(worst, c.bound) << IntegratorMethodName(c.method);
  }
}

TEST(ExplicitRk, Dopri5DenseOutputIsFourthOrder) {
  // Fixed steps on the harmonic oscillator, outputs every half step: the odd outputs
  // are step midpoints, where the interpolant's own O(h⁵) local error dominates. Its
  // observed order must be ≥ 4 (minus 0.3 for pre-asymptotic drift).
  double e_prev = 0.0;
  for (int n : {50, 100, 200}) {
    Oscillator<double> sys;
    IntegratorOptions o;
    o.adaptive = false;
    o.fixed_step = 2.0 / n;
    o.output_interval = 0.5 * o.fixed_step;
    VectorX<double> x0(2);
    x0 << 1.0, 0.0;
    Integrate<double>(sys, 0.0, x0, 2.0, o);
    double worst = 0.0;
    for (size_t i = 1; i < sys.rec.t.size(); i += 2)
      worst = std::max(worst, std::abs(sys.rec.x[i][0] - std::cos(sys.rec.t[i])));
    if (e_prev > 0.0) {
      EXPECT_GT(std::log2(e_prev / worst), 3.7) << n;
    }
    e_prev = worst;
  }
}

TEST(ExplicitRk, OutputTimesAreMultiplesOfTheIntervalPlusStartAndEnd) {
  Oscillator<double> sys;
  IntegratorOptions o;
  o.output_interval = 0.25;
  VectorX<double> x0(2);
  x0 << 1.0, 0.0;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.5, x0, 3.1, o);
  ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd);
  // 0.5, 0.75, …, 3.0 (11 times) and the end 3.1.
  ASSERT_EQ(sys.rec.t.size(), 12u);
  for (int k = 0; k <= 10; ++k) EXPECT_NEAR(sys.rec.t[k], 0.5 + 0.25 * k, 1e-15);
  EXPECT_EQ(sys.rec.t.back(), 3.1);
  for (size_t i = 0; i < sys.rec.t.size(); ++i)
    EXPECT_NEAR(sys.rec.x[i][0], std::cos(sys.rec.t[i] - 0.5), 1e-7);
}

TEST(ExplicitRk, OutputEveryStepWhenIntervalIsZero) {
  Oscillator<double> sys;
  IntegratorOptions o;
  o.output_interval = 0.0;
  VectorX<double> x0(2);
  x0 << 1.0, 0.0;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, x0, 5.0, o);
  ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd);
  EXPECT_EQ(static_cast<long>(sys.rec.t.size()), r.stats.steps + 1);
  for (size_t i = 1; i < sys.rec.t.size(); ++i) EXPECT_GT(sys.rec.t[i], sys.rec.t[i - 1]);
  EXPECT_EQ(sys.rec.t.back(), 5.0);
}

TEST(ExplicitRk, Rk4LandsOnEndTime) {
  Oscillator<double> sys;
  IntegratorOptions o;
  o.method = IntegratorMethod::kRk4;
  o.fixed_step = 0.3;
  VectorX<double> x0(2);
  x0 << 1.0, 0.0;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, x0, 1.0, o);
  EXPECT_EQ(r.stats.steps, 4);  // 0.3, 0.3, 0.3, 0.1
  EXPECT_EQ(r.t_final, 1.0);
  EXPECT_EQ(r.stats.evaluations, 1 + 4 * 4);  // f(t0), then 3 stages + f(end) per step
}

TEST(ExplicitRk, ParseAndNameRoundTrip) {
  for (IntegratorMethod m : {IntegratorMethod::kDopri5, IntegratorMethod::kMerson,
                             IntegratorMethod::kRk4, IntegratorMethod::kCvode}) {
    IntegratorMethod parsed;
    ASSERT_TRUE(ParseIntegratorMethod(IntegratorMethodName(m), &parsed));
    EXPECT_EQ(parsed, m);
  }
  IntegratorMethod parsed;
  EXPECT_FALSE(ParseIntegratorMethod("euler", &parsed));
}

// ---------------------------------------------------------------- Jet runs

VectorX<Jet8> Seeded(const VectorX<double>& x) {
  VectorX<Jet8> xj(x.size());
  for (int i = 0; i < x.size(); ++i) xj[i] = Jet8(x[i], i);
  return xj;
}

TEST(ExplicitRk, JetRunTakesExactlyTheStepsOfTheDoubleRun) {
  for (IntegratorMethod m :
       {IntegratorMethod::kDopri5, IntegratorMethod::kMerson, IntegratorMethod::kRk4}) {
    IntegratorOptions o;
    o.method = m;
    o.rtol = o.atol = 1e-9;
    o.fixed_step = 1e-2;
    o.output_interval = 0.1;
    Kepler<double> sd;
    Kepler<Jet8> sj;
    const IntegrationResult<double> rd = Integrate<double>(sd, 0.0, KeplerStart(kEcc), kTwoPi, o);
    const IntegrationResult<Jet8> rj =
        Integrate<Jet8>(sj, Jet8(0.0), Seeded(KeplerStart(kEcc)), kTwoPi, o);
    ASSERT_EQ(rj.status, IntegrationStatus::kReachedEnd) << rj.message;
    EXPECT_EQ(rj.stats.steps, rd.stats.steps);
    EXPECT_EQ(rj.stats.rejected, rd.stats.rejected);
    EXPECT_EQ(rj.stats.evaluations, rd.stats.evaluations);
    ASSERT_EQ(sj.rec.t.size(), sd.rec.t.size());
    // The Kepler RHS is written so that Jet values are computed by the same double
    // operations: values agree to the bit.
    for (size_t i = 0; i < sd.rec.t.size(); ++i) {
      EXPECT_EQ(sj.rec.t[i], sd.rec.t[i]);
      for (int c = 0; c < 4; ++c) EXPECT_EQ(sj.rec.x[i][c], sd.rec.x[i][c]);
    }
    for (int c = 0; c < 4; ++c) EXPECT_EQ(rj.x_final[c].a, rd.x_final[c]);
  }
}

TEST(ExplicitRk, JetDerivativesOfTheFinalStateMatchCentralDifferences) {
  // d x(t) / d x0 by Jet against central differences of the double run, over the first
  // half orbit through periapsis (t = 2; over a full period the sensitivities reach 300
  // and the third derivatives spoil the difference quotient). Fixed steps, so both
  // differentiate the same discrete map; 1e-6 relative covers the O(ε²) truncation and
  // O(1e-16/ε) roundoff of ε = 1e-5.
  IntegratorOptions o;
  o.adaptive = false;
  o.fixed_step = kTwoPi / 2000;
  o.output_interval = kTwoPi;
  Kepler<Jet8> sj;
  const IntegrationResult<Jet8> rj =
      Integrate<Jet8>(sj, Jet8(0.0), Seeded(KeplerStart(kEcc)), 2.0, o);
  const double eps = 1e-5;
  for (int p = 0; p < 4; ++p) {
    VectorX<double> xp = KeplerStart(kEcc), xm = KeplerStart(kEcc);
    xp[p] += eps;
    xm[p] -= eps;
    Kepler<double> a, b;
    const VectorX<double> fd = (Integrate<double>(a, 0.0, xp, 2.0, o).x_final -
                                Integrate<double>(b, 0.0, xm, 2.0, o).x_final) /
                               (2.0 * eps);
    for (int c = 0; c < 4; ++c)
      EXPECT_NEAR(rj.x_final[c].v[p], fd[c], 1e-6 * std::max(1.0, std::abs(fd[c])))
          << "d x" << c << " / d x0_" << p;
  }
}

// ---------------------------------------------------------------- failures

TEST(ExplicitRk, NanAtOneNamesTimeAndComponent) {
  for (IntegratorMethod m :
       {IntegratorMethod::kDopri5, IntegratorMethod::kMerson, IntegratorMethod::kRk4}) {
    testing::NanAtOne<double> sys(1);
    IntegratorOptions o;
    o.method = m;
    o.fixed_step = 0.03;
    VectorX<double> x0(3);
    x0 << 0.0, 1.0, 0.0;
    const IntegrationResult<double> r = Integrate<double>(sys, 0.0, x0, 3.0, o);
    ASSERT_EQ(r.status, IntegrationStatus::kFailed);
    EXPECT_NE(r.message.find("non-finite derivative of x[1]"), std::string::npos) << r.message;
    const size_t at = r.message.find("t = ");
    ASSERT_NE(at, std::string::npos) << r.message;
    const double t_bad = std::stod(r.message.substr(at + 4));
    EXPECT_GE(t_bad, 1.0);
    EXPECT_LT(t_bad, 1.0 + 0.5);
    EXPECT_LT(r.t_final, 1.0);  // last good state
    EXPECT_TRUE(r.x_final.allFinite());
    EXPECT_NEAR(r.x_final[0], r.t_final, 1e-12);
  }
  testing::NanAtOne<Jet8> named(2, "mass_core");
  VectorX<Jet8> x0(3);
  x0 << Jet8(0.0), Jet8(1.0), Jet8(0.0);
  const IntegrationResult<Jet8> r = Integrate<Jet8>(named, Jet8(0.0), x0, 3.0, {});
  ASSERT_EQ(r.status, IntegrationStatus::kFailed);
  EXPECT_NE(r.message.find("mass_core"), std::string::npos) << r.message;
}

TEST(ExplicitRk, BlowUpTriggersStepSizeUnderflow) {
  for (IntegratorMethod m : {IntegratorMethod::kDopri5, IntegratorMethod::kMerson}) {
    testing::BlowUp<double> sys;
    IntegratorOptions o;
    o.method = m;
    o.rtol = o.atol = 1e-6;
    VectorX<double> x0(1);
    x0 << 1.0;
    const IntegrationResult<double> r = Integrate<double>(sys, 0.0, x0, 2.0, o);
    ASSERT_EQ(r.status, IntegrationStatus::kFailed);
    EXPECT_NE(r.message.find("step size underflow at t = "), std::string::npos) << r.message;
    // The run dies at the pole t = 1. An explicit step may jump just across it (the
    // huge |y_new| inflates the relative tolerance), so only closeness is checked.
    EXPECT_NEAR(r.t_final, 1.0, 1e-4);
    EXPECT_GT(std::abs(r.x_final[0]), 1e4);
  }
}

TEST(ExplicitRk, MaxStepsTriggers) {
  Oscillator<double> sys;
  IntegratorOptions o;
  o.method = IntegratorMethod::kRk4;
  o.fixed_step = 0.01;
  o.max_steps = 10;
  VectorX<double> x0(2);
  x0 << 1.0, 0.0;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, x0, 1.0, o);
  ASSERT_EQ(r.status, IntegrationStatus::kFailed);
  EXPECT_NE(r.message.find("too many steps (10) at t = 0.1"), std::string::npos) << r.message;
  EXPECT_NEAR(r.t_final, 0.1, 1e-15);
}

TEST(ExplicitRk, RhsFailureMessageIsPropagated) {
  testing::FailingRhs<double> sys;
  VectorX<double> x0(1);
  x0 << 0.0;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, x0, 1.0, {});
  ASSERT_EQ(r.status, IntegrationStatus::kFailed);
  // The system's message, and when (it fails from t = 0.5 s on; the failing evaluation
  // is at a stage time inside the step that passes 0.5 s).
  const std::string prefix = "atmosphere: altitude below model range at t = ";
  ASSERT_EQ(r.message.rfind(prefix, 0), 0u) << r.message;
  const double t_fail = std::stod(r.message.substr(prefix.size()));
  EXPECT_GE(t_fail, 0.5);
  EXPECT_LE(t_fail, 1.0);
  EXPECT_LT(r.t_final, 0.5);
}

TEST(ExplicitRk, BadInputsFailCleanly) {
  Oscillator<double> sys;
  VectorX<double> x0(3);
  x0 << 1.0, 0.0, 0.0;
  EXPECT_EQ(Integrate<double>(sys, 0.0, x0, 1.0, {}).status, IntegrationStatus::kFailed);
  VectorX<double> x1(2);
  x1 << std::nan(""), 0.0;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, x1, 1.0, {});
  EXPECT_EQ(r.status, IntegrationStatus::kFailed);
  EXPECT_NE(r.message.find("x[0]"), std::string::npos);
  x1 << 1.0, 0.0;
  EXPECT_EQ(Integrate<double>(sys, 1.0, x1, 0.0, {}).status, IntegrationStatus::kFailed);
  const IntegrationResult<double> same = Integrate<double>(sys, 1.0, x1, 1.0, {});
  EXPECT_EQ(same.status, IntegrationStatus::kReachedEnd);
  EXPECT_EQ(sys.rec.t.size(), 1u);  // output at t0 = t_end, once
}

// x1' = u(t) with u = 1 up to t = 1 (inclusive) and 0 after, x2' = x1: the exact solution
// is polynomial on each side of the jump (x1 = min(t, 1), x2 = t²/2, then 1/2 + (t − 1)),
// so DOPRI5 reproduces it to round-off on steps that do not straddle t = 1.
template <typename T>
class SwitchedSource : public OdeSystem<T> {
 public:
  explicit SwitchedSource(bool announce) : announce_(announce) {}
  int StateSize() const override { return 2; }
  RhsStatus Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) override {
    (*xdot)[0] = T(ValueOf(t) <= 1.0 ? 1.0 : 0.0);
    (*xdot)[1] = x[0];
    return {};
  }
  double NextDiscontinuity(double t) const override {
    return announce_ && t < 1.0 ? 1.0 : std::numeric_limits<double>::infinity();
  }

 private:
  bool announce_;
};

IntegrationResult<double> RunSwitched(bool announce, IntegratorMethod method) {
  SwitchedSource<double> sys(announce);
  IntegratorOptions o;
  o.method = method;
  o.rtol = o.atol = 1e-8;
  o.output_interval = 0.5;
  VectorX<double> x0(2);
  x0 << 0.0, 0.0;
  return Integrate<double>(sys, 0.0, x0, 2.0, o);
}

TEST(ExplicitRk, KnownDiscontinuityIsLandedOnAndCostsNoRejection) {
  const IntegrationResult<double> blind = RunSwitched(false, IntegratorMethod::kDopri5);
  const IntegrationResult<double> told = RunSwitched(true, IntegratorMethod::kDopri5);
  ASSERT_EQ(blind.status, IntegrationStatus::kReachedEnd) << blind.message;
  ASSERT_EQ(told.status, IntegrationStatus::kReachedEnd) << told.message;
  VectorX<double> exact(2);
  exact << 1.0, 1.5;
  const double e_blind = MaxAbsDiff(blind.x_final, exact), e_told = MaxAbsDiff(told.x_final, exact);
  std::printf("  blind: %ld steps, %ld rejected, %ld evaluations, error %.2e\n", blind.stats.steps,
              blind.stats.rejected, blind.stats.evaluations, e_blind);
  std::printf("  told:  %ld steps, %ld rejected, %ld evaluations, error %.2e\n", told.stats.steps,
              told.stats.rejected, told.stats.evaluations, e_told);
  // Stepping across the jump: the step is rejected until it is small enough that its
  // O(h) defect passes the 1e-8 tolerance.
  EXPECT_GT(blind.stats.rejected, 2);
  EXPECT_GT(e_blind, 1e-12);
  // Landing on it: both sides are polynomials of degree ≤ 2, integrated exactly; what is
  // left is round-off of a few dozen additions (1e-14).
  EXPECT_EQ(told.stats.rejected, 0);
  EXPECT_LT(e_told, 1e-14);
  EXPECT_LT(told.stats.evaluations, blind.stats.evaluations);
}

TEST(ExplicitRk, FixedStepRunsIgnoreKnownDiscontinuities) {
  SwitchedSource<double> sys(true);
  IntegratorOptions o;
  o.method = IntegratorMethod::kRk4;
  o.fixed_step = 0.3;  // 1.0 is not on the grid: the uniform grid is kept
  o.output_interval = 0.0;
  VectorX<double> x0(2);
  x0 << 0.0, 0.0;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, x0, 1.5, o);
  ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd) << r.message;
  EXPECT_EQ(r.stats.steps, 5);
}

// The projection hook (OdeSystem::Project): a rotation x' = (−y, x) whose state is put back
// on its circle of radius 1 after every accepted step. Each call is followed by one
// evaluation of f at the projected state (FSAL restarts from it), the step size is kept,
// and the run ends on the circle; a failing projection fails the run with its message.
template <typename T>
class ProjectedRotation : public OdeSystem<T> {
 public:
  int StateSize() const override { return 2; }
  RhsStatus Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) override {
    (*xdot)[0] = -x[1];
    (*xdot)[1] = x[0];
    return {};
  }
  RhsStatus Project(const T& t, VectorX<T>* x, bool* changed) override {
    *changed = project;
    if (!project) return {};
    ++calls;
    if (fail_at >= 0.0 && ValueOf(t) >= fail_at) return {false, "projection failed on purpose"};
    *x /= x->norm();
    return {};
  }
  bool project = true;
  double fail_at = -1.0;
  long calls = 0;
};

TEST(ExplicitRk, ProjectionAfterEveryStepCostsOneEvaluationAndEndsOnTheManifold) {
  IntegratorOptions o;
  o.rtol = o.atol = 1e-6;
  o.output_interval = 0.0;
  VectorX<double> x0(2);
  x0 << 1.0, 0.0;
  ProjectedRotation<double> plain, projected;
  plain.project = false;
  const IntegrationResult<double> a = Integrate<double>(plain, 0.0, x0, 20.0, o);
  const IntegrationResult<double> b = Integrate<double>(projected, 0.0, x0, 20.0, o);
  ASSERT_EQ(a.status, IntegrationStatus::kReachedEnd) << a.message;
  ASSERT_EQ(b.status, IntegrationStatus::kReachedEnd) << b.message;
  std::printf("  plain: %ld steps, |x| − 1 = %.2e; projected: %ld steps, %ld evaluations\n",
              a.stats.steps, a.x_final.norm() - 1.0, b.stats.steps, b.stats.evaluations);
  EXPECT_EQ(projected.calls, b.stats.steps);
  // DOPRI5 with FSAL: 6 evaluations per step tried, plus the start's (f and the first
  // step's choice), the same in both runs; the projection adds exactly one per step.
  EXPECT_EQ(b.stats.evaluations - 7 * b.stats.steps - 6 * b.stats.rejected,
            a.stats.evaluations - 6 * a.stats.steps - 6 * a.stats.rejected);
  // Without it the radius drifts by the accumulated error (~1e-6 over 20 s at rtol 1e-6);
  // with it the end state is on the circle to rounding.
  EXPECT_GT(std::abs(a.x_final.norm() - 1.0), 1e-9);
  EXPECT_LT(std::abs(b.x_final.norm() - 1.0), 4e-16);
  // The phase is the integration's, not the projection's: both runs agree with cos/sin(20)
  // to their tolerance.
  EXPECT_NEAR(b.x_final[0], std::cos(20.0), 1e-4);
  EXPECT_NEAR(b.x_final[1], std::sin(20.0), 1e-4);

  ProjectedRotation<double> failing;
  failing.fail_at = 3.0;
  const IntegrationResult<double> c = Integrate<double>(failing, 0.0, x0, 20.0, o);
  EXPECT_EQ(c.status, IntegrationStatus::kFailed);
  // The system's message and when: the first step end at or after t = 3 s.
  const std::string prefix = "projection failed on purpose at t = ";
  ASSERT_EQ(c.message.rfind(prefix, 0), 0u) << c.message;
  EXPECT_GE(std::stod(c.message.substr(prefix.size())), 3.0);
  EXPECT_LT(std::stod(c.message.substr(prefix.size())), 4.0) << c.message;
}

// A projection that steps across an event threshold must not hide the event: x' = 1 with
// the event x = 1 (rising); the projection moves x from 0.99 to 1.001 at a step end. The
// next step still sees the crossing (the event values are the step end's, before the
// projection) and locates it at its start.
class JumpAcrossThreshold : public OdeSystem<double> {
 public:
  JumpAcrossThreshold() { specs_.push_back({"x_reaches_1", EventDirection::kRising}); }
  int StateSize() const override { return 1; }
  RhsStatus Derivative(const double& t, const VectorX<double>& x, VectorX<double>* xdot) override {
    (*xdot)[0] = 1.0;
    return {};
  }
  const std::vector<EventSpec>& Events() const override { return specs_; }
  void EventFunctions(const double& t, const VectorX<double>& x, VectorX<double>* g) override {
    (*g)[0] = x[0] - 1.0;
  }
  EventAction HandleEvent(int k, const double& t, VectorX<double>* x) override {
    event_times.push_back(t);
    return EventAction::kContinue;
  }
  RhsStatus Project(const double& t, VectorX<double>* x, bool* changed) override {
    *changed = (*x)[0] > 0.98 && (*x)[0] < 1.0;
    if (*changed) (*x)[0] = 1.001;
    return {};
  }
  std::vector<double> event_times;

 private:
  std::vector<EventSpec> specs_;
};

TEST(ExplicitRk, AnEventTheProjectionStepsAcrossIsStillFound) {
  JumpAcrossThreshold sys;
  IntegratorOptions o;
  o.method = IntegratorMethod::kRk4;
  o.fixed_step = 0.33;  // step ends 0.33, 0.66, 0.99 (→ 1.001), 1.32, …
  o.output_interval = 0.0;
  VectorX<double> x0(1);
  x0 << 0.0;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, x0, 2.0, o);
  ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd) << r.message;
  ASSERT_EQ(sys.event_times.size(), 1u);
  EXPECT_NEAR(sys.event_times[0], 0.99, 1e-9);  // the start of the step after the jump
}

}  // namespace
}  // namespace sepsim::sim
