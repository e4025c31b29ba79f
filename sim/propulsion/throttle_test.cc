// Throttle schedule and rate limit: the first paper's "orbiter thrust throttled at 35 %
// per sec. to 10 %" (Figure 14, three-element study).
#include "sim/propulsion/throttle.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/rk4_util.h"

namespace sepsim::sim {
namespace {

using testing::CentralDiff;
using testing::Rk4Step;
using testing::Seeded;

constexpr double kRate = 0.35;  // [1/s]
constexpr double kTau = 0.02;   // [s] follower time constant

template <typename T>
ThrottleSchedule<T> StepTo10Percent() {
  ThrottleSchedule<T> s;
  s.initial_level = T(1.0);
  s.start_time = T(0.0);
  s.command.x = {0.0};
  s.command.y = {T(0.1)};
  s.rate_limit = T(kRate);
  s.time_constant = T(kTau);
  return s;
}

// Integrates the level from t0 to t_end with RK4 of step h.
template <typename T>
T IntegrateLevel(const ThrottleSchedule<T>& s, double t0, double t_end, double h) {
  using V = Eigen::Matrix<T, 1, 1>;
  auto f = [&s](const T& t, const V& x) {
    V d;
    d[0] = s.LevelRate(t, T(x[0]));
    return d;
  };
  V x;
  x[0] = s.initial_level;
  const int n = static_cast<int>(std::lround((t_end - t0) / h));
  for (int i = 0; i < n; ++i) x = Rk4Step(f, T(t0 + i * h), x, h);
  return x[0];
}

TEST(Throttle, CommandBeforeAndAfterStart) {
  ThrottleSchedule<double> s;
  s.initial_level = 1.0;
  s.start_time = 10.0;
  s.command.x = {0.0, 2.0};
  s.command.y = {0.6, 0.2};
  EXPECT_EQ(ValidateThrottleSchedule(s), "");
  EXPECT_DOUBLE_EQ(s.Command(9.0), 1.0);
  EXPECT_DOUBLE_EQ(s.Command(11.0), 0.4);
  EXPECT_DOUBLE_EQ(s.Command(20.0), 0.2);
  EXPECT_EQ(s.StateSize(), 1);
}

// 100 % → 10 % at 35 %/s. Closed form of the rate-limited follower: the level ramps at
// −r until it is r τ_f above the command, at t1 = (0.9 − r τ_f)/r, then decays as
// 0.1 + r τ_f exp(−(t − t1)/τ_f). The tangent of that tail at t1 reaches 10 % at
// t1 + τ_f = 0.9/r = 2.571 s: the ramp time of a pure rate limit.
// Tolerance 1e-7: RK4 with h = 1e-4 s is exact on the ramp (linear) and 5th-order
// accurate on the exponential (h/τ_f = 0.005: ~1e-13); the step containing the corner t1
// (continuous rate, jump in its derivative r/τ_f = 17.5 /s²) costs O(h² r/τ_f) ≈ 2e-7
// at worst; in practice much less.
TEST(Throttle, RateLimitedRampFrom100To10PercentAt35PercentPerSecond) {
  const ThrottleSchedule<double> s = StepTo10Percent<double>();
  EXPECT_EQ(ValidateThrottleSchedule(s), "");
  const double t1 = (0.9 - kRate * kTau) / kRate;
  EXPECT_NEAR(t1 + kTau, 2.5714285714285714, 1e-15);
  EXPECT_NEAR(0.9 / kRate, 2.571, 5e-4);
  const double h = 1e-4;
  for (double t : {0.5, 1.0, 2.0, 2.55, 2.56, 2.6, 2.7, 3.0, 4.0}) {
    const double expected =
        t <= t1 ? 1.0 - kRate * t : 0.1 + kRate * kTau * std::exp(-(t - t1) / kTau);
    const double level = IntegrateLevel(s, 0.0, t, h);
    EXPECT_NEAR(level, expected, 2e-7) << "t = " << t;
  }
  // The rate is exactly −r on the ramp.
  EXPECT_DOUBLE_EQ(s.LevelRate(1.0, 0.65), -kRate);
}

// A command ramp slower than the rate limit (−0.18 /s) is followed with the lag of a
// first-order system: τ − c = 0.18 τ_f (1 − exp(−t/τ_f)); the clamp never acts.
TEST(Throttle, SlowCommandRampIsFollowedWithFirstOrderLag) {
  ThrottleSchedule<double> s = StepTo10Percent<double>();
  s.command.x = {0.0, 5.0};
  s.command.y = {1.0, 0.1};
  for (double t : {0.01, 0.1, 2.0, 4.5}) {
    const double expected = (1.0 - 0.18 * t) + 0.18 * kTau * (1.0 - std::exp(-t / kTau));
    EXPECT_NEAR(IntegrateLevel(s, 0.0, t, 1e-4), expected, 1e-10) << "t = " << t;
  }
}

TEST(Throttle, PositionLimitsHold) {
  ThrottleSchedule<double> s = StepTo10Percent<double>();
  s.command.y = {1.2};  // above the maximum: level held at 1
  EXPECT_EQ(s.LevelRate(1.0, 1.0), 0.0);
  s.command.y = {-0.2};  // below the minimum: held at 0
  EXPECT_EQ(s.LevelRate(1.0, 0.0), 0.0);
  EXPECT_LT(s.LevelRate(1.0, 0.5), 0.0);
}

// Derivatives through the integration: on the ramp τ = 1 − r t, so ∂τ/∂r = −t and
// ∂τ/∂τ_f = 0; on the tail ∂τ/∂r = exp(−(t − t1)/τ_f)(τ_f − 0.9/r).
TEST(Throttle, JetDerivativesThroughTheIntegration) {
  ThrottleSchedule<Jet8> s = StepTo10Percent<Jet8>();
  s.rate_limit = Seeded(kRate, 0);
  s.time_constant = Seeded(kTau, 2);
  const Jet8 on_ramp = IntegrateLevel(s, 0.0, 1.5, 1e-4);
  EXPECT_NEAR(on_ramp.a, 1.0 - kRate * 1.5, 1e-12);
  EXPECT_NEAR(on_ramp.v[0], -1.5, 1e-9);
  EXPECT_NEAR(on_ramp.v[2], 0.0, 1e-9);
  const double t = 2.6, t1 = (0.9 - kRate * kTau) / kRate;
  const Jet8 tail = IntegrateLevel(s, 0.0, t, 1e-4);
  const double e = std::exp(-(t - t1) / kTau);
  // In the step containing the corner t1 the sensitivity equation's coefficient jumps
  // from 0 to −1/τ_f: an O(h/τ_f) = 5e-3 relative error, i.e. ≲ 1.1e-3 here.
  EXPECT_NEAR(tail.v[0], e * (kTau - 0.9 / kRate), 1.1e-3);
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isfinite(tail.v[i]));
}

// The start time's derivative flows through the table's argument t − t_s. With a command
// continuous at t_s (a slow ramp from the initial level) the level is
// c(t − t_s) + 0.18 τ_f (1 − exp(−(t − t_s)/τ_f)), so ∂τ/∂t_s = 0.18 (1 − exp(…)).
// (A command *step* at t_s carries its t_s-sensitivity only when the integrator treats t_s
// as an event — the Dirac term of a jump in the right-hand side; see WIRING.md.)
TEST(Throttle, StartTimeDerivativeOfARampCommand) {
  ThrottleSchedule<Jet8> s = StepTo10Percent<Jet8>();
  s.command.x = {0.0, 5.0};
  s.command.y = {Jet8(1.0), Jet8(0.1)};
  s.start_time = Seeded(0.5, 1);
  const Jet8 level = IntegrateLevel(s, 0.0, 2.5, 1e-4);
  EXPECT_NEAR(level.a, 1.0 - 0.18 * 2.0 + 0.18 * kTau * (1.0 - std::exp(-2.0 / kTau)), 1e-10);
  EXPECT_NEAR(level.v[1], 0.18 * (1.0 - std::exp(-2.0 / kTau)), 1e-9);
}

TEST(Throttle, RateDerivativesFiniteAtSaturationAndCentralAwayFromIt) {
  const ThrottleSchedule<double> sd = StepTo10Percent<double>();
  ThrottleSchedule<Jet8> s = StepTo10Percent<Jet8>();
  s.time_constant = Seeded(kTau, 1);
  // Exactly at the corner (c − τ)/τ_f = −r, on the rate limit, at the position limits.
  for (double level : {0.1 + kRate * kTau, 0.5, 1.0, 0.0, 0.1}) {
    const Jet8 rate = s.LevelRate(Jet8(1.0), Seeded(level, 0));
    EXPECT_TRUE(IsFiniteScalar(rate)) << level;
  }
  // In the linear zone: ∂τ̇/∂τ = −1/τ_f and ∂τ̇/∂τ_f = −(c − τ)/τ_f², vs central differences.
  const double level = 0.105;
  const Jet8 rate = s.LevelRate(Jet8(1.0), Seeded(level, 0));
  EXPECT_NEAR(rate.v[0],
              CentralDiff([&](double x) { return sd.LevelRate(1.0, x); }, level, 1e-7), 1e-5);
  auto with_tau = [&](double tau) {
    ThrottleSchedule<double> c = sd;
    c.time_constant = tau;
    return c.LevelRate(1.0, level);
  };
  EXPECT_NEAR(rate.v[1], CentralDiff(with_tau, kTau, 1e-8), 1e-4);
  EXPECT_NEAR(rate.v[0], -1.0 / kTau, 1e-9);
}

}  // namespace
}  // namespace sepsim::sim
