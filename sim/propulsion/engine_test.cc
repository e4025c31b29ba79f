// Engines, cutoff transients, thrusters and the piecewise-linear function they share.
#include "sim/propulsion/engine.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/rk4_util.h"
#include "sim/environment/atmosphere.h"
#include "sim/propulsion/piecewise_linear.h"
#include "sim/propulsion/thruster.h"

namespace sepsim::sim {
namespace {

using testing::CentralDiff;
using testing::Seeded;

constexpr double kLbf = 4.4482216152605;  // [N]
constexpr double kFt = 0.3048;            // [m]

// ---------------------------------------------------------------- piecewise linear

PiecewiseLinear<double> Table(Extrapolation policy) {
  PiecewiseLinear<double> f;
  f.x = {0.0, 1.0, 3.0, 4.0};
  f.y = {0.0, 2.0, -2.0, 5.0};
  f.out_of_range = policy;
  return f;
}

TEST(PiecewiseLinear, ExactAtNodesLinearBetween) {
  const PiecewiseLinear<double> f = Table(Extrapolation::kHold);
  EXPECT_EQ(ValidatePiecewiseLinear(f), "");
  for (size_t i = 0; i < f.x.size(); ++i) EXPECT_DOUBLE_EQ(f.Evaluate(f.x[i]), f.y[i]);
  EXPECT_DOUBLE_EQ(f.Evaluate(2.0), 0.0);
  EXPECT_DOUBLE_EQ(f.Evaluate(3.5), 1.5);
  EXPECT_DOUBLE_EQ(f.Slope(2.0), -2.0);
  EXPECT_DOUBLE_EQ(f.Evaluate(-1.0), 0.0);  // held
  EXPECT_DOUBLE_EQ(f.Evaluate(9.0), 5.0);   // held
  EXPECT_DOUBLE_EQ(Table(Extrapolation::kZero).Evaluate(9.0), 0.0);
  EXPECT_DOUBLE_EQ(Table(Extrapolation::kZero).Evaluate(4.0), 5.0);
}

TEST(PiecewiseLinear, IntegralIsExact) {
  // Segments: [0,1] 1, [1,3] 0, [3,4] 1.5 → total 2.5; hold adds 5 per unit beyond 4.
  const PiecewiseLinear<double> f = Table(Extrapolation::kHold);
  EXPECT_NEAR(f.Integral(4.0), 2.5, 1e-15);
  EXPECT_NEAR(f.Integral(2.0), 1.0 + 1.0, 1e-15);  // 1 + ∫_1^2 (2 − 2(x−1)) = 1 + 1
  EXPECT_NEAR(f.Integral(5.0), 7.5, 1e-14);
  EXPECT_NEAR(Table(Extrapolation::kZero).Integral(5.0), 2.5, 1e-15);
  // Against a composite Simpson rule whose panels (2h = 0.002) end on every breakpoint,
  // so it is exact on each linear piece: only round-off (≈ n ε |y|) remains.
  double simpson = 0.0;
  const int n = 4000;
  const double h = 4.0 / n;
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    simpson += w * f.Evaluate(i * h);
  }
  simpson *= h / 3.0;
  EXPECT_NEAR(f.Integral(4.0), simpson, 1e-12);
}

TEST(PiecewiseLinear, ValidationMessages) {
  PiecewiseLinear<double> f;
  EXPECT_NE(ValidatePiecewiseLinear(f), "");
  f.x = {0.0, 0.0};
  f.y = {1.0, 2.0};
  EXPECT_NE(ValidatePiecewiseLinear(f), "");
  f.x = {0.0, 1.0};
  f.y = {1.0};
  EXPECT_NE(ValidatePiecewiseLinear(f), "");
}

// ---------------------------------------------------------------- engines

// The staging core of Table 3: 400,400 lb per nozzle, two nozzles. The paper gives no exit
// area; A_e = 4.15 m² (2.3 m exit diameter, the size of a large hydrogen engine) is
// illustrative.
EngineModel<double> StagingCoreEngine() {
  EngineModel<double> e;
  e.p_CgE_B = Eigen::Vector3d(-30.0, 0.0, 0.0);
  e.vacuum_thrust = 400400.0 * kLbf;
  e.exit_area = 4.15;
  e.count = 2;
  return e;
}

// Back-pressure loss against a hand computation of the 1976 standard's pressure in an
// isothermal layer, P = P_b exp(−g0' M0 (H − H_b)/(R* T_b)) (Eq. 33b), with the base
// pressures P_b as printed in the standard's Table 4 and H = r0 Z/(r0 + Z) (Eq. 18).
// Tolerance 1e-6 relative: Table 4's P_b carry 7 significant digits (half a unit in the
// last is ≤ 4.5e-7 relative); the model chains P_b from P_0 itself.
TEST(Engine, BackPressureLossMatchesHandComputationWithUs1976) {
  struct Case {
    double altitude_ft, hb, tb, pb;
  };
  const Case cases[] = {
      {163000.0, 47000.0, 270.65, 110.9063},  // staging altitude (Table 3), 47–51 km layer
      {49000.0, 11000.0, 216.65, 22632.06},   // abort altitude (Table 3), 11–20 km layer
  };
  const double r0 = 6356766.0, g0 = 9.80665, m0 = 28.9644, rstar = 8314.32;
  for (const Case& c : cases) {
    const double z = c.altitude_ft * kFt;
    const double h = r0 * z / (r0 + z);
    const double p_hand = c.pb * std::exp(-g0 * m0 * (h - c.hb) / (rstar * c.tb));
    const double p = Us1976(z).pressure;
    EXPECT_NEAR(p / p_hand - 1.0, 0.0, 1e-6) << c.altitude_ft << " ft";

    const EngineModel<double> e = StagingCoreEngine();
    EngineInputs<double> in;
    in.ambient_pressure = p;
    in.throttle = 1.0;
    const double f = EngineThrust(e, in);
    const double loss_hand = p_hand * 4.15;  // [N] per nozzle
    EXPECT_NEAR(e.vacuum_thrust - f, loss_hand, 1e-6 * loss_hand) << c.altitude_ft << " ft";
    std::printf("  %.0f ft: p = %.4f Pa (hand %.4f), loss per nozzle %.1f N = %.3f %% of vacuum\n",
                c.altitude_ft, p, p_hand, e.vacuum_thrust - f,
                100.0 * (e.vacuum_thrust - f) / e.vacuum_thrust);
    // Throttled to 10 %: T_vac·0.1 − p A_e.
    in.throttle = 0.1;
    EXPECT_NEAR(EngineThrust(e, in), 0.1 * e.vacuum_thrust - p * 4.15, 1e-6);
  }
}

TEST(Engine, ThrustIsFlooredAtZeroWithFiniteDerivatives) {
  EngineModel<Jet8> e;
  e.vacuum_thrust = Jet8(1000.0);
  e.exit_area = Jet8(0.1);
  EngineInputs<Jet8> in;
  in.throttle = Seeded(0.05, 0);
  in.ambient_pressure = Seeded(101325.0, 1);  // 50 N − 10 kN < 0: floored
  const Jet8 f = EngineThrust(e, in);
  EXPECT_EQ(f.a, 0.0);
  EXPECT_TRUE(IsFiniteScalar(f));
  EXPECT_EQ(f.v[0], 0.0);
}

TEST(Engine, ForceAndMomentAboutTheCgWithGimbal) {
  const EngineModel<double> e = StagingCoreEngine();
  EngineInputs<double> in;
  in.gimbal_pitch = 0.05;
  const ThrustLoads<double> l = EvaluateEngine(e, in);
  const double f = 2.0 * e.vacuum_thrust;
  EXPECT_NEAR(l.F_B.x(), f * std::cos(0.05), 1e-6);
  EXPECT_NEAR(l.F_B.z(), -f * std::sin(0.05), 1e-6);
  EXPECT_NEAR(l.M_B.y(), -f * 30.0 * std::sin(0.05), 1e-4);  // aft engine: nose down
  EXPECT_NEAR(l.M_B.x(), 0.0, 1e-9);
  EXPECT_NEAR(l.M_B.z(), 0.0, 1e-9);
  in.gimbal_pitch = 0.0;
  in.gimbal_yaw = 0.05;
  const ThrustLoads<double> ly = EvaluateEngine(e, in);
  EXPECT_NEAR(ly.F_B.y(), f * std::sin(0.05), 1e-6);
  EXPECT_NEAR(ly.M_B.z(), -30.0 * f * std::sin(0.05), 1e-4);  // r × F, z = x_r F_y
}

TEST(Engine, JetDerivativesMatchCentralDifferences) {
  // Parameters: throttle, pressure, area, gimbal pitch, gimbal yaw, mount x, thrust.
  const double x0[7] = {0.8, 5000.0, 4.15, 0.03, -0.02, -30.0, 1.78e6};
  auto eval = [](const auto* p) {
    using S = std::decay_t<decltype(p[0])>;
    EngineModel<S> e;
    e.p_CgE_B = Vector3<S>(p[5], S(0.5), S(-1.0));
    e.d0_B = Vector3<S>(S(1.0), S(0.0), S(0.0));
    e.vacuum_thrust = p[6];
    e.exit_area = p[2];
    e.count = 2;
    EngineInputs<S> in;
    in.throttle = p[0];
    in.ambient_pressure = p[1];
    in.gimbal_pitch = p[3];
    in.gimbal_yaw = p[4];
    const ThrustLoads<S> l = EvaluateEngine(e, in);
    Eigen::Matrix<S, 6, 1> out;
    out << l.F_B, l.M_B;
    return out;
  };
  Jet8 xj[7];
  for (int i = 0; i < 7; ++i) xj[i] = Seeded(x0[i], i);
  const Eigen::Matrix<Jet8, 6, 1> yj = eval(xj);
  for (int i = 0; i < 7; ++i) {
    double xp[7], xm[7];
    for (int k = 0; k < 7; ++k) xp[k] = xm[k] = x0[k];
    const double h = 1e-6 * std::max(1.0, std::abs(x0[i]));
    xp[i] += h;
    xm[i] -= h;
    const Eigen::Matrix<double, 6, 1> cd = (eval(xp) - eval(xm)) / (2.0 * h);
    for (int r = 0; r < 6; ++r) {
      // Central differences of a smooth function: error ~ h² f''' plus round-off
      // ~ ε |y| / h; 1e-6 relative to the row's scale covers both.
      const double scale = std::max(1.0, std::abs(yj[r].a));
      EXPECT_NEAR(yj[r].v[i], cd[r], 1e-6 * scale) << "output " << r << " param " << i;
    }
  }
}

TEST(Engine, CutoffTransients) {
  CutoffModel<double> c;
  c.cutoff_time = 2.0;
  c.time_constant = 0.5;
  c.kind = CutoffModel<double>::Kind::kExponential;
  EXPECT_DOUBLE_EQ(CutoffFactor(c, 1.0), 1.0);
  EXPECT_NEAR(CutoffFactor(c, 2.5), std::exp(-1.0), 1e-15);
  c.kind = CutoffModel<double>::Kind::kLinear;
  EXPECT_NEAR(CutoffFactor(c, 2.25), 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(CutoffFactor(c, 3.0), 0.0);
  c.kind = CutoffModel<double>::Kind::kNone;
  EXPECT_DOUBLE_EQ(CutoffFactor(c, 9.0), 1.0);

  // Derivative with respect to the cutoff time (an event time carries derivatives):
  // d/dt_c exp(−(t − t_c)/τ) = m/τ; linear: 1/t_tail.
  CutoffModel<Jet8> cj;
  cj.kind = CutoffModel<Jet8>::Kind::kExponential;
  cj.cutoff_time = Seeded(2.0, 0);
  cj.time_constant = Jet8(0.5);
  const Jet8 m = CutoffFactor(cj, Jet8(2.3));
  EXPECT_NEAR(m.v[0], m.a / 0.5, 1e-14);
  cj.kind = CutoffModel<Jet8>::Kind::kLinear;
  EXPECT_NEAR(CutoffFactor(cj, Jet8(2.3)).v[0], 2.0, 1e-14);
  // After the tail-off and at the cutoff instant: finite.
  EXPECT_TRUE(IsFiniteScalar(CutoffFactor(cj, Jet8(9.0))));
  EXPECT_TRUE(IsFiniteScalar(CutoffFactor(cj, Jet8(2.0))));

  // Engine with the transient: thrust = m (T_vac τ − p A_e).
  EngineModel<double> e = StagingCoreEngine();
  e.cutoff = c;
  e.cutoff.kind = CutoffModel<double>::Kind::kExponential;
  EngineInputs<double> in;
  in.time = 2.5;
  in.ambient_pressure = 100.0;
  EXPECT_NEAR(EngineThrust(e, in), std::exp(-1.0) * (e.vacuum_thrust - 415.0), 1e-6);
}

TEST(Engine, Validation) {
  EngineModel<double> e = StagingCoreEngine();
  EXPECT_EQ(ValidateEngine(e), "");
  e.count = 0;
  EXPECT_NE(ValidateEngine(e), "");
  e = StagingCoreEngine();
  e.d0_B = Eigen::Vector3d(1.0, 1.0, 0.0);
  EXPECT_NE(ValidateEngine(e), "");
}

// ---------------------------------------------------------------- thrusters

ThrusterModel<double> NoseJet() {
  // Nose jet fired at release: pushes the core's nose down (+z), 50 kN for ~0.5 s.
  ThrusterModel<double> j;
  j.p_CgJ_B = Eigen::Vector3d(40.0, 0.0, 0.0);
  j.d_B = Eigen::Vector3d(0.0, 0.0, 1.0);
  j.thrust.x = {0.0, 0.05, 0.45, 0.5};
  j.thrust.y = {0.0, 5.0e4, 5.0e4, 0.0};
  j.thrust.out_of_range = Extrapolation::kZero;
  return j;
}

TEST(Thruster, TimeFunctionFiredAtAnEvent) {
  ThrusterModel<double> j = NoseJet();
  EXPECT_EQ(ThrusterThrust(j, 3.0), 0.0);  // not armed
  j.armed = true;
  j.fire_time = 3.0;
  EXPECT_EQ(ThrusterThrust(j, 2.9), 0.0);
  EXPECT_NEAR(ThrusterThrust(j, 3.025), 2.5e4, 1e-9);
  EXPECT_NEAR(ThrusterThrust(j, 3.2), 5.0e4, 1e-9);
  EXPECT_EQ(ThrusterThrust(j, 3.6), 0.0);
  const ThrustLoads<double> l = EvaluateThruster(j, 3.2);
  EXPECT_NEAR(l.F_B.z(), 5.0e4, 1e-9);
  EXPECT_NEAR(l.M_B.y(), -40.0 * 5.0e4, 1e-6);  // r × F: M_y = z F_x − x F_z
  // Impulse 0.025·5e4·2 + 0.4·5e4 = 22,500 N s, exact for the trapezoidal pulse.
  EXPECT_NEAR(ThrusterImpulse(j), 22500.0, 1e-9);
}

TEST(Thruster, FireTimeDerivative) {
  ThrusterModel<Jet8> j;
  const ThrusterModel<double> d = NoseJet();
  j.p_CgJ_B = d.p_CgJ_B.cast<Jet8>();
  j.d_B = d.d_B.cast<Jet8>();
  j.thrust.x = d.thrust.x;
  for (double y : d.thrust.y) j.thrust.y.push_back(Jet8(y));
  j.thrust.out_of_range = Extrapolation::kZero;
  j.armed = true;
  j.fire_time = Seeded(3.0, 0);
  // On the rising edge dF/dt_f = −Φ' = −1e6 N/s; on the plateau 0; outside 0 and finite.
  EXPECT_NEAR(ThrusterThrust(j, Jet8(3.02)).v[0], -1.0e6, 1e-6);
  EXPECT_NEAR(ThrusterThrust(j, Jet8(3.2)).v[0], 0.0, 1e-12);
  EXPECT_TRUE(IsFiniteScalar(ThrusterThrust(j, Jet8(3.0))));
  EXPECT_TRUE(IsFiniteScalar(ThrusterThrust(j, Jet8(9.0))));
}

}  // namespace
}  // namespace sepsim::sim
