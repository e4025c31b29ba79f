// Event location, direction filtering, actions, several events per step, event-time
// derivatives (implicit-function theorem) and the trajectory after an event.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim/integrators/integrator.h"
#include "testing/integrator_systems.h"

namespace sepsim::sim {
namespace {

using testing::Ballistic;
using testing::FallTime;

constexpr double kG = 9.81;

VectorX<double> State(double h, double v) {
  VectorX<double> x(2);
  x << h, v;
  return x;
}

const IntegratorMethod kExplicit[] = {IntegratorMethod::kDopri5, IntegratorMethod::kMerson,
                                      IntegratorMethod::kRk4};

IntegratorOptions Options(IntegratorMethod m) {
  IntegratorOptions o;
  o.method = m;
  o.fixed_step = 0.07;
  o.rtol = o.atol = 1e-10;
  o.event_tolerance = 1e-10;
  return o;
}

TEST(Events, FallingBodyHitsGroundAtTheAnalyticTime) {
  // h(t) is quadratic: every method and dense output here is exact for it, so the only
  // error left is the root finder's: |t_e − t_hit| ≤ event_tolerance.
  const double t_hit = FallTime(100.0, 5.0, kG);
  for (IntegratorMethod m : kExplicit) {
    Ballistic<double> sys;
    sys.AddEvent("ground", 0.0, EventDirection::kFalling);
    const IntegrationResult<double> r =
        Integrate<double>(sys, 0.0, State(100.0, 5.0), 20.0, Options(m));
    ASSERT_EQ(r.status, IntegrationStatus::kStoppedByEvent) << r.message;
    ASSERT_EQ(r.events.size(), 1u);
    EXPECT_EQ(r.events[0].name, "ground");
    EXPECT_EQ(r.events[0].index, 0);
    EXPECT_NEAR(r.events[0].time, t_hit, 1e-10) << IntegratorMethodName(m);
    EXPECT_EQ(r.t_final, r.events[0].time);
    EXPECT_NEAR(r.x_final[0], 0.0, 1e-9);
    EXPECT_NEAR(r.x_final[1], 5.0 - kG * t_hit, 1e-9);
    EXPECT_EQ(r.stats.events, 1);
    // Output: before and after the event, the last two records, at the event time.
    ASSERT_GE(sys.rec.t.size(), 2u);
    EXPECT_EQ(sys.rec.t[sys.rec.t.size() - 1], r.events[0].time);
    EXPECT_EQ(sys.rec.t[sys.rec.t.size() - 2], r.events[0].time);
    for (size_t i = 1; i + 1 < sys.rec.t.size(); ++i) EXPECT_GT(sys.rec.t[i], sys.rec.t[i - 1]);
  }
}

TEST(Events, LocatedToTheRequestedTolerance) {
  // A coarse tolerance is honoured (the Newton step then improves it further).
  const double t_hit = FallTime(100.0, 5.0, kG);
  for (double tol : {1e-3, 1e-6, 1e-12}) {
    Ballistic<double> sys;
    sys.AddEvent("ground", 0.0, EventDirection::kFalling);
    IntegratorOptions o = Options(IntegratorMethod::kDopri5);
    o.event_tolerance = tol;
    const IntegrationResult<double> r = Integrate<double>(sys, 0.0, State(100.0, 5.0), 20.0, o);
    ASSERT_EQ(r.events.size(), 1u);
    EXPECT_NEAR(r.events[0].time, t_hit, std::max(tol, 1e-13));
  }
}

TEST(Events, NonPolynomialTrajectory) {
  // Oscillator x = cos t crossing 0.3 downwards at acos(0.3): combines integration and
  // location error (rtol 1e-10 → ~1e-9 in time).
  struct Osc : testing::Oscillator<double> {
    std::vector<EventSpec> specs{{"x=0.3", EventDirection::kFalling}};
    const std::vector<EventSpec>& Events() const override { return specs; }
    void EventFunctions(const double& t, const VectorX<double>& x, VectorX<double>* g) override {
      (*g)[0] = x[0] - 0.3;
    }
  };
  for (IntegratorMethod m : {IntegratorMethod::kDopri5, IntegratorMethod::kMerson}) {
    Osc sys;
    const IntegrationResult<double> r =
        Integrate<double>(sys, 0.0, State(1.0, 0.0), 10.0, Options(m));
    ASSERT_EQ(r.events.size(), 1u);
    EXPECT_NEAR(r.events[0].time, std::acos(0.3), 1e-8) << IntegratorMethodName(m);
  }
}

TEST(Events, DirectionFiltering) {
  // Thrown up from 0 at 20 m/s: h = 10 is crossed rising at t1 and falling at t2.
  const double s = std::sqrt(400.0 - 2.0 * kG * 10.0);
  const double t1 = (20.0 - s) / kG, t2 = (20.0 + s) / kG;
  struct Case {
    EventDirection dir;
    std::vector<double> times;
  };
  for (const Case& c : {Case{EventDirection::kRising, {t1}}, Case{EventDirection::kFalling, {t2}},
                        Case{EventDirection::kEither, {t1, t2}}}) {
    Ballistic<double> sys;
    sys.AddEvent("h=10", 10.0, c.dir);
    sys.action = EventAction::kContinue;
    const IntegrationResult<double> r =
        Integrate<double>(sys, 0.0, State(0.0, 20.0), 4.0, Options(IntegratorMethod::kDopri5));
    ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd);
    ASSERT_EQ(r.events.size(), c.times.size());
    for (size_t i = 0; i < c.times.size(); ++i) EXPECT_NEAR(r.events[i].time, c.times[i], 1e-10);
  }
}

TEST(Events, TerminalVersusContinue) {
  for (EventAction action : {EventAction::kStop, EventAction::kContinue, EventAction::kRestart}) {
    Ballistic<double> sys;
    sys.AddEvent("h=50", 50.0, EventDirection::kFalling);
    sys.action = action;
    const IntegrationResult<double> r =
        Integrate<double>(sys, 0.0, State(100.0, 0.0), 4.0, Options(IntegratorMethod::kDopri5));
    ASSERT_EQ(r.events.size(), 1u);
    if (action == EventAction::kStop) {
      EXPECT_EQ(r.status, IntegrationStatus::kStoppedByEvent);
      EXPECT_NEAR(r.t_final, FallTime(100.0, 0.0, kG, 50.0), 1e-10);
    } else {
      EXPECT_EQ(r.status, IntegrationStatus::kReachedEnd);
      EXPECT_EQ(r.t_final, 4.0);
      EXPECT_NEAR(r.x_final[0], 100.0 - 0.5 * kG * 16.0, 1e-9);
      EXPECT_NEAR(r.x_final[1], -kG * 4.0, 1e-9);
    }
  }
}

TEST(Events, TwoEventsInOneStepEarliestFirst) {
  // h is quadratic, so DOPRI5's error estimate is ~0 and steps grow tenfold: with a
  // 1 s first step, levels 60 and 59 (0.05 s apart) fall into one step. Declared in
  // the "wrong" order to check that the earliest is handled first.
  Ballistic<double> sys;
  sys.AddEvent("h=59", 59.0, EventDirection::kFalling);
  sys.AddEvent("h=60", 60.0, EventDirection::kFalling);
  sys.action = EventAction::kContinue;
  IntegratorOptions o = Options(IntegratorMethod::kDopri5);
  o.initial_step = 1.0;
  o.output_interval = 0.0;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, State(100.0, 0.0), 5.0, o);
  ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd);
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].name, "h=60");
  EXPECT_EQ(r.events[1].name, "h=59");
  EXPECT_NEAR(r.events[0].time, FallTime(100.0, 0.0, kG, 60.0), 1e-10);
  EXPECT_NEAR(r.events[1].time, FallTime(100.0, 0.0, kG, 59.0), 1e-10);
  EXPECT_LT(r.stats.steps, 8);  // one step crossed both levels
}

TEST(Events, SimultaneousEventsAreAllRecordedAndHandled) {
  // Two events on the same level (and a third on another) cross at the same instant.
  // Each must be located, recorded and handled once, at that instant, whichever is found
  // first: after the first is handled, the second's function is already past its root at
  // the restart, so it would show no sign change later. Time tolerance: the event
  // location tolerance (1e-10 s).
  for (EventAction action : {EventAction::kContinue, EventAction::kRestart}) {
    Ballistic<double> sys;
    sys.AddEvent("a", 50.0, EventDirection::kFalling);
    sys.AddEvent("b", 50.0, EventDirection::kFalling);
    sys.AddEvent("c", 50.0, EventDirection::kEither);
    sys.AddEvent("later", 20.0, EventDirection::kFalling);
    sys.action = action;
    const IntegrationResult<double> r =
        Integrate<double>(sys, 0.0, State(100.0, 0.0), 5.0, Options(IntegratorMethod::kDopri5));
    ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd) << r.message;
    ASSERT_EQ(r.events.size(), 4u);
    const double t50 = FallTime(100.0, 0.0, kG, 50.0);
    std::vector<std::string> names;
    for (int k = 0; k < 3; ++k) {
      names.push_back(r.events[k].name);
      EXPECT_NEAR(r.events[k].time, t50, 1e-10) << r.events[k].name;
      EXPECT_EQ(r.events[k].time, r.events[0].time);  // one instant, not three
    }
    std::sort(names.begin(), names.end());
    EXPECT_EQ(names, (std::vector<std::string>{"a", "b", "c"}));
    EXPECT_EQ(r.events[3].name, "later");
    EXPECT_NEAR(r.events[3].time, FallTime(100.0, 0.0, kG, 20.0), 1e-10);
    EXPECT_EQ(sys.handled.size(), 4u);
    EXPECT_EQ(r.stats.events, 4);
  }
  // A stopping event among simultaneous ones ends the run at that instant.
  Ballistic<double> sys;
  sys.AddEvent("a", 50.0, EventDirection::kFalling);
  sys.AddEvent("b", 50.0, EventDirection::kFalling);
  sys.action = EventAction::kStop;
  const IntegrationResult<double> r =
      Integrate<double>(sys, 0.0, State(100.0, 0.0), 4.0, Options(IntegratorMethod::kDopri5));
  EXPECT_EQ(r.status, IntegrationStatus::kStoppedByEvent);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_NEAR(r.t_final, FallTime(100.0, 0.0, kG, 50.0), 1e-10);
}

TEST(Events, BounceContinuesCorrectlyAndIsNotRedetected) {
  // Drop from 20 m, restitution 0.8, kContinue: impacts at t1 and t1 + 2·0.8·v1/g, and
  // the state at the end follows the analytic arc. The restart starts exactly on the
  // root (h ≈ 0), which must not fire again.
  const double h0 = 20.0, e = 0.8;
  const double t1 = FallTime(h0, 0.0, kG);
  const double v1 = kG * t1;  // impact speed
  const double t2 = t1 + 2.0 * e * v1 / kG;
  const double t_end = t2 + 0.5;
  const double v2 = e * e * v1;
  for (IntegratorMethod m : kExplicit) {
    Ballistic<double> sys;
    sys.AddEvent("ground", 0.0, EventDirection::kFalling);
    sys.action = EventAction::kContinue;
    sys.restitution = e;
    const IntegrationResult<double> r =
        Integrate<double>(sys, 0.0, State(h0, 0.0), t_end, Options(m));
    ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd) << r.message;
    ASSERT_EQ(r.events.size(), 2u) << IntegratorMethodName(m);
    EXPECT_NEAR(r.events[0].time, t1, 1e-10);
    EXPECT_NEAR(r.events[1].time, t2, 1e-9);
    EXPECT_NEAR(r.x_final[0], v2 * 0.5 - 0.5 * kG * 0.25, 1e-8);
    EXPECT_NEAR(r.x_final[1], v2 - kG * 0.5, 1e-8);
    for (size_t i = 1; i < sys.rec.t.size(); ++i) EXPECT_GE(sys.rec.t[i], sys.rec.t[i - 1]);
  }
}

TEST(Events, EventTimeDerivativesMatchAnalyticAndCentralDifferences) {
  // Parameters: h0 (slot 0), v0 (slot 1) through the initial state, g (slot 2) through
  // the dynamics. t_hit = (v0 + s)/g with s = √(v0² + 2 g h0):
  //   ∂t/∂h0 = 1/s,  ∂t/∂v0 = (1 + v0/s)/g,  ∂t/∂g = h0/(s g) − (v0 + s)/g².
  const double h0 = 100.0, v0 = 5.0;
  const double s = std::sqrt(v0 * v0 + 2.0 * kG * h0);
  const double dt_dh0 = 1.0 / s, dt_dv0 = (1.0 + v0 / s) / kG;
  const double dt_dg = h0 / (s * kG) - (v0 + s) / (kG * kG);
  for (IntegratorMethod m : kExplicit) {
    Ballistic<Jet8> sys(Jet8(kG, 2));
    sys.AddEvent("ground", 0.0, EventDirection::kFalling);
    VectorX<Jet8> x0(2);
    x0 << Jet8(h0, 0), Jet8(v0, 1);
    const IntegrationResult<Jet8> r = Integrate<Jet8>(sys, Jet8(0.0), x0, 20.0, Options(m));
    ASSERT_EQ(r.status, IntegrationStatus::kStoppedByEvent);
    // The Newton step makes the derivatives exact up to the located-time error times
    // ∂²t/∂p∂t-type terms: 1e-9 relative.
    EXPECT_NEAR(r.t_final.v[0], dt_dh0, 1e-9 * std::abs(dt_dh0)) << IntegratorMethodName(m);
    EXPECT_NEAR(r.t_final.v[1], dt_dv0, 1e-9 * std::abs(dt_dv0));
    EXPECT_NEAR(r.t_final.v[2], dt_dg, 1e-9 * std::abs(dt_dg));
    // At the event the height is 0 for all parameters: its derivative vanishes; the
    // velocity's is d(v0 − g t)/dp.
    EXPECT_NEAR(r.x_final[0].v[1], 0.0, 1e-9);
    EXPECT_NEAR(r.x_final[1].v[1], 1.0 - kG * dt_dv0, 1e-9);

    // Central differences of the double run in v0 (ε = 1e-3: h is quadratic so the
    // difference quotient is exact up to roundoff/located-time errors ~1e-10/ε).
    const double eps = 1e-3;
    double t_pm[2];
    for (int k = 0; k < 2; ++k) {
      Ballistic<double> sd;
      sd.AddEvent("ground", 0.0, EventDirection::kFalling);
      IntegratorOptions o = Options(m);
      o.event_tolerance = 1e-13;
      t_pm[k] = Integrate<double>(sd, 0.0, State(h0, v0 + (k ? -eps : eps)), 20.0, o).t_final;
    }
    EXPECT_NEAR(r.t_final.v[1], (t_pm[0] - t_pm[1]) / (2 * eps), 1e-7);
  }
}

TEST(Events, DerivativesCarriedThroughAnEventIntoTheNextArc) {
  // Bounce with Jet parameters: the second impact time depends on v1 = √(2 g h0):
  // t2 = (1 + 2e)·√(2 h0 / g), so ∂t2/∂h0 = (1 + 2e)/√(2 g h0).
  const double h0 = 20.0, e = 0.8;
  Ballistic<Jet8> sys;
  sys.AddEvent("ground", 0.0, EventDirection::kFalling);
  sys.action = EventAction::kContinue;
  sys.restitution = e;
  VectorX<Jet8> x0(2);
  x0 << Jet8(h0, 0), Jet8(0.0, 1);
  const double t2 = (1.0 + 2.0 * e) * std::sqrt(2.0 * h0 / kG);
  IntegratorOptions o = Options(IntegratorMethod::kDopri5);
  const IntegrationResult<Jet8> r = Integrate<Jet8>(sys, Jet8(0.0), x0, t2 + 0.1, o);
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_NEAR(r.events[1].time, t2, 1e-9);
  // Time advances from t_e by double steps, so t_final = t_e2(p) + const carries ∂t2/∂h0.
  EXPECT_NEAR(r.t_final.v[0], (1.0 + 2.0 * e) / std::sqrt(2.0 * kG * h0), 1e-8);
}

TEST(Events, JetRunFindsTheSameEventsWithTheSameSteps) {
  Ballistic<double> sd;
  Ballistic<Jet8> sj(Jet8(kG, 2));
  sd.AddEvent("ground", 0.0, EventDirection::kFalling);
  sj.AddEvent("ground", 0.0, EventDirection::kFalling);
  sd.action = sj.action = EventAction::kContinue;
  sd.restitution = sj.restitution = 0.7;
  IntegratorOptions o = Options(IntegratorMethod::kDopri5);
  VectorX<Jet8> x0(2);
  x0 << Jet8(30.0, 0), Jet8(2.0, 1);
  const IntegrationResult<double> rd = Integrate<double>(sd, 0.0, State(30.0, 2.0), 10.0, o);
  const IntegrationResult<Jet8> rj = Integrate<Jet8>(sj, Jet8(0.0), x0, 10.0, o);
  ASSERT_EQ(rd.events.size(), rj.events.size());
  EXPECT_GE(rd.events.size(), 3u);
  EXPECT_EQ(rd.stats.steps, rj.stats.steps);
  EXPECT_EQ(rd.stats.rejected, rj.stats.rejected);
  EXPECT_EQ(rd.stats.evaluations, rj.stats.evaluations);
  for (size_t i = 0; i < rd.events.size(); ++i)
    EXPECT_NEAR(rd.events[i].time, rj.events[i].time, 1e-13);
  ASSERT_EQ(sd.rec.t.size(), sj.rec.t.size());
}

}  // namespace
}  // namespace sepsim::sim

namespace sepsim::sim {
namespace {

/// Kepler orbit with the event y = 0 falling (apoapsis passage, at half the period when
/// starting from periapsis, where y = 0 too: that start must not fire).
template <typename T>
struct KeplerApoapsis : testing::Kepler<T> {
  std::vector<EventSpec> specs{{"apoapsis", EventDirection::kFalling}};
  const std::vector<EventSpec>& Events() const override { return specs; }
  void EventFunctions(const T& t, const VectorX<T>& x, VectorX<T>* g) override { (*g)[0] = x[1]; }
};

TEST(Events, ImplicitFunctionDerivativeOnANonPolynomialTrajectory) {
  // Start at periapsis r0 = 0.5 with speed v0 (Jet slot 0). a = 1/(2/r0 − v0²),
  // t_apo = π a^{3/2}, so ∂t_apo/∂v0 = 1.5 π √a · 2 v0 a².
  const double r0 = 0.5, v0 = std::sqrt(3.0);
  const double a = 1.0 / (2.0 / r0 - v0 * v0);
  const double t_apo = M_PI * std::pow(a, 1.5);
  const double dt_dv0 = 1.5 * M_PI * std::sqrt(a) * 2.0 * v0 * a * a;
  for (IntegratorMethod m : {IntegratorMethod::kDopri5, IntegratorMethod::kMerson}) {
    KeplerApoapsis<Jet8> sys;
    VectorX<Jet8> x0(4);
    x0 << Jet8(r0), Jet8(0.0), Jet8(0.0), Jet8(v0, 0);
    IntegratorOptions o;
    o.method = m;
    o.rtol = 1e-12;
    o.atol = 1e-14;
    o.event_tolerance = 1e-12;
    const IntegrationResult<Jet8> r = Integrate<Jet8>(sys, Jet8(0.0), x0, 10.0, o);
    ASSERT_EQ(r.status, IntegrationStatus::kStoppedByEvent) << r.message;
    ASSERT_EQ(r.events.size(), 1u);
    // Integration error at rtol 1e-12 over half an orbit: ~1e-10 in time, ~1e-8
    // relative in the derivative (the variational equations ride on the same steps).
    EXPECT_NEAR(r.t_final.a, t_apo, 1e-9) << IntegratorMethodName(m);
    EXPECT_NEAR(r.t_final.v[0], dt_dv0, 1e-7 * dt_dv0) << IntegratorMethodName(m);
    // At the event y = 0 for every v0: ∂y/∂v0 = 0 (the Newton step makes it so).
    EXPECT_NEAR(r.x_final[1].v[0], 0.0, 1e-8);
  }
}

/// Ballistic body that switches its event set at the first event ("release"), adding
/// "ground" — the system's events change in number across a kRestart.
struct TwoPhase : Ballistic<double> {
  TwoPhase() { AddEvent("release", 50.0, EventDirection::kFalling); }
  EventAction HandleEvent(int k, const double& t, VectorX<double>* x) override {
    handled.push_back(t);
    if (specs.size() == 1) {
      AddEvent("ground", 0.0, EventDirection::kFalling);
      (*x)[1] -= 10.0;  // a separation impulse
      return EventAction::kRestart;
    }
    return EventAction::kStop;
  }
};

TEST(Events, EventSetMayChangeAtARestart) {
  TwoPhase sys;
  IntegratorOptions o = Options(IntegratorMethod::kDopri5);
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, State(100.0, 0.0), 20.0, o);
  ASSERT_EQ(r.status, IntegrationStatus::kStoppedByEvent) << r.message;
  ASSERT_EQ(r.events.size(), 2u);
  EXPECT_EQ(r.events[0].name, "release");
  EXPECT_EQ(r.events[1].name, "ground");
  EXPECT_EQ(r.events[1].index, 1);
  const double t1 = FallTime(100.0, 0.0, kG, 50.0);
  const double v1 = -kG * t1 - 10.0;
  EXPECT_NEAR(r.events[0].time, t1, 1e-10);
  EXPECT_NEAR(r.events[1].time, t1 + FallTime(50.0, v1, kG), 1e-9);
}

TEST(Events, OutputsBeforeAndAfterTheEventAndNoDuplicateOutputTime) {
  // Event exactly at an output time: h = 100 − g t²/2 reaches 100 − g/2 at t = 1.
  // The output at t = 1 must appear only as the before/after pair.
  Ballistic<double> sys;
  sys.AddEvent("h1", 100.0 - 0.5 * kG, EventDirection::kFalling);
  sys.action = EventAction::kContinue;
  sys.restitution = 0.5;  // the "after" record differs: v → −v/2 (back down at t = 2)
  IntegratorOptions o = Options(IntegratorMethod::kDopri5);
  o.output_interval = 0.25;
  const IntegrationResult<double> r = Integrate<double>(sys, 0.0, State(100.0, 0.0), 1.9, o);
  ASSERT_EQ(r.events.size(), 1u);
  EXPECT_NEAR(r.events[0].time, 1.0, 1e-10);
  // 0, 0.25, 0.5, 0.75, (1 before, 1 after), 1.25, 1.5, 1.75, 1.9.
  ASSERT_EQ(sys.rec.t.size(), 10u);
  EXPECT_EQ(sys.rec.t[4], sys.rec.t[5]);
  EXPECT_NEAR(sys.rec.x[4][1], -kG, 1e-9);
  EXPECT_NEAR(sys.rec.x[5][1], 0.5 * kG, 1e-9);
  for (size_t i = 1; i < sys.rec.t.size(); ++i) {
    if (i != 5) {
      EXPECT_GT(sys.rec.t[i], sys.rec.t[i - 1]) << i;
    }
  }
  EXPECT_EQ(sys.rec.t.back(), 1.9);
}

TEST(Events, StartingOnTheEventSurfaceDoesNotFire) {
  Ballistic<double> sys;
  sys.AddEvent("ground", 0.0, EventDirection::kEither);
  const IntegrationResult<double> r =
      Integrate<double>(sys, 0.0, State(0.0, 10.0), 1.0, Options(IntegratorMethod::kDopri5));
  EXPECT_EQ(r.status, IntegrationStatus::kReachedEnd);
  EXPECT_TRUE(r.events.empty());
}

}  // namespace
}  // namespace sepsim::sim
