// SUNDIALS CVODE behind the Integrate contract: accuracy against the exact Kepler orbit
// and DOPRI5, dense output, events, failures, and the clean Jet refusal.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "sim/integrators/integrator.h"
#include "testing/integrator_systems.h"

namespace sepsim::sim {
namespace {

using testing::Ballistic;
using testing::Kepler;
using testing::KeplerExact;
using testing::KeplerStart;
using testing::MaxAbsDiff;

constexpr double kTwoPi = 6.283185307179586;
constexpr double kEcc = 0.5;
constexpr double kG = 9.81;

IntegratorOptions CvodeOptions(CvodeMethod m, double rtol) {
  IntegratorOptions o;
  o.method = IntegratorMethod::kCvode;
  o.cvode_method = m;
  o.rtol = rtol;
  o.atol = rtol;
  o.min_step = 0.0;
  o.output_interval = kTwoPi;
  return o;
}

TEST(Cvode, KeplerOrbitAt1e10AgreesWithExactAndDopri5) {
  // rtol 1e-10, atol 1e-12 (the state is O(1); a smaller atol keeps the near-zero
  // components from loosening the error test). Adams (the non-stiff method) meets the
  // 1e-7 bound with a 2× margin; BDF (order ≤ 5, meant for stiff problems) lands at
  // 1–3e-7 on this orbit depending on atol, so it gets 5e-7.
  Kepler<double> sd;
  IntegratorOptions od;
  od.rtol = 1e-10;
  od.atol = 1e-12;
  const IntegrationResult<double> rd = Integrate<double>(sd, 0.0, KeplerStart(kEcc), kTwoPi, od);
  ASSERT_EQ(rd.status, IntegrationStatus::kReachedEnd);
  for (CvodeMethod m : {CvodeMethod::kAdamsFunctional, CvodeMethod::kBdfNewton}) {
    Kepler<double> sys;
    IntegratorOptions o = CvodeOptions(m, 1e-10);
    o.atol = 1e-12;
    const IntegrationResult<double> r = Integrate<double>(sys, 0.0, KeplerStart(kEcc), kTwoPi, o);
    ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd) << r.message;
    EXPECT_EQ(r.t_final, kTwoPi);
    const double err = MaxAbsDiff(r.x_final, KeplerStart(kEcc)) / KeplerStart(kEcc).norm();
    const bool adams = m == CvodeMethod::kAdamsFunctional;
    std::printf(
        "  cvode %s rtol 1e-10: %ld steps, %ld rejected, %ld evaluations, rel. error %.3e\n",
        adams ? "Adams/fixed-point" : "BDF/Newton", r.stats.steps, r.stats.rejected,
        r.stats.evaluations, err);
    EXPECT_LT(err, adams ? 1e-7 : 5e-7);
    EXPECT_LT(MaxAbsDiff(r.x_final, rd.x_final), adams ? 2e-7 : 1e-6);
    EXPECT_GT(r.stats.evaluations, r.stats.steps);
  }
}

TEST(Cvode, DenseOutputBetweenSteps) {
  Kepler<double> sys;
  IntegratorOptions o = CvodeOptions(CvodeMethod::kAdamsFunctional, 1e-10);
  o.atol = 1e-12;
  o.output_interval = 0.01;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, KeplerStart(kEcc), kTwoPi, o);
  ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd);
  double worst = 0.0;
  for (size_t i = 0; i < sys.rec.t.size(); ++i) {
    const VectorX<double> x = Eigen::Map<const VectorX<double>>(sys.rec.x[i].data(), 4);
    worst = std::max(worst, MaxAbsDiff(x, KeplerExact(kEcc, sys.rec.t[i])));
  }
  EXPECT_EQ(sys.rec.t.size(), 630u);  // 0, 0.01, …, 6.28 and the end
  // Between steps the Nordsieck interpolant is as good as the solution at the steps
  // (global error ~5e-8 here): 2e-7.
  EXPECT_LT(worst, 2e-7);
}

TEST(Cvode, EventsAndBounce) {
  const double h0 = 20.0, e = 0.8;
  const double t1 = std::sqrt(2.0 * h0 / kG), t2 = (1.0 + 2.0 * e) * t1;
  for (CvodeMethod m : {CvodeMethod::kBdfNewton, CvodeMethod::kAdamsFunctional}) {
    Ballistic<double> sys;
    sys.AddEvent("ground", 0.0, EventDirection::kFalling);
    sys.action = EventAction::kContinue;
    sys.restitution = e;
    VectorX<double> x0(2);
    x0 << h0, 0.0;
    IntegratorOptions o = CvodeOptions(m, 1e-10);
    o.output_interval = 0.1;
    const IntegrationResult<double> r = Integrate<double>(sys, 0.0, x0, t2 + 0.5, o);
    ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd) << r.message;
    ASSERT_EQ(r.events.size(), 2u);
    // Polynomial solution, but CVODE's first steps are order 1–2 and its error control
    // is on x: 1e-8 s is what rtol 1e-10 buys.
    EXPECT_NEAR(r.events[0].time, t1, 1e-8);
    EXPECT_NEAR(r.events[1].time, t2, 1e-8);
    const double v2 = e * e * kG * t1;
    EXPECT_NEAR(r.x_final[0], v2 * 0.5 - 0.5 * kG * 0.25, 1e-7);
    for (size_t i = 1; i < sys.rec.t.size(); ++i) EXPECT_GE(sys.rec.t[i], sys.rec.t[i - 1]);
  }
}

TEST(Cvode, JetIsRefusedCleanly) {
  Kepler<Jet8> sys;
  VectorX<Jet8> x0(4);
  for (int i = 0; i < 4; ++i) x0[i] = Jet8(KeplerStart(kEcc)[i], i);
  IntegratorOptions o;
  o.method = IntegratorMethod::kCvode;
  const IntegrationResult<Jet8> r = Integrate<Jet8>(sys, Jet8(0.0), x0, 1.0, o);
  EXPECT_EQ(r.status, IntegrationStatus::kFailed);
  EXPECT_EQ(r.message, "CVODE is double-only");
  EXPECT_EQ(r.x_final.size(), 4);
}

TEST(Cvode, NanAtOneNamesTimeAndComponent) {
  testing::NanAtOne<double> sys(1, "vz_core");
  VectorX<double> x0(3);
  x0 << 0.0, 1.0, 0.0;
  const IntegrationResult<double> r =
      Integrate<double>(sys, 0.0, x0, 3.0, CvodeOptions(CvodeMethod::kBdfNewton, 1e-8));
  ASSERT_EQ(r.status, IntegrationStatus::kFailed);
  EXPECT_NE(r.message.find("non-finite derivative of vz_core at t = 1"), std::string::npos)
      << r.message;
  EXPECT_LT(r.t_final, 1.0);
}

TEST(Cvode, BlowUpFailsCleanly) {
  testing::BlowUp<double> sys;
  VectorX<double> x0(1);
  x0 << 1.0;
  IntegratorOptions o = CvodeOptions(CvodeMethod::kBdfNewton, 1e-6);
  o.min_step = 1e-12;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, x0, 2.0, o);
  ASSERT_EQ(r.status, IntegrationStatus::kFailed);
  std::printf("  cvode blow-up: %s\n", r.message.c_str());
  EXPECT_LT(r.t_final, 1.0);
  EXPECT_GT(r.t_final, 0.99);
}

TEST(Cvode, MaxStepsTriggers) {
  Kepler<double> sys;
  IntegratorOptions o = CvodeOptions(CvodeMethod::kBdfNewton, 1e-8);
  o.max_steps = 20;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, KeplerStart(kEcc), kTwoPi, o);
  ASSERT_EQ(r.status, IntegrationStatus::kFailed);
  EXPECT_NE(r.message.find("too many steps (20)"), std::string::npos) << r.message;
}

TEST(Cvode, RhsFailureMessageIsPropagated) {
  testing::FailingRhs<double> sys;
  VectorX<double> x0(1);
  x0 << 0.0;
  const IntegrationResult<double> r =
      Integrate<double>(sys, 0.0, x0, 1.0, CvodeOptions(CvodeMethod::kBdfNewton, 1e-8));
  ASSERT_EQ(r.status, IntegrationStatus::kFailed);
  // The system's message, and when (it fails from t = 0.5 s on; the failing evaluation
  // is at a stage time inside the step that passes 0.5 s).
  const std::string prefix = "atmosphere: altitude below model range at t = ";
  ASSERT_EQ(r.message.rfind(prefix, 0), 0u) << r.message;
  const double t_fail = std::stod(r.message.substr(prefix.size()));
  EXPECT_GE(t_fail, 0.5);
  EXPECT_LE(t_fail, 1.0);
}

}  // namespace
}  // namespace sepsim::sim
