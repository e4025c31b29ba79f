// The second paper's PD elevon law (Table 5): gains as published, step response against
// the closed-form second-order response of the linearised loop, saturation at −30°/+20°,
// the optional actuator state, and Jet derivatives.
#include "sim/control/pd_elevon_law.h"

#include <gtest/gtest.h>

#include <cmath>

#include "testing/rk4_util.h"

namespace sepsim::sim {
namespace {

using testing::CentralDiff;
using testing::Rk4Step;
using testing::Seeded;

constexpr double kDeg = M_PI / 180.0;
// Pure-inertia pitch plant θ̈ = (M_δ/I) δ with M_δ/I = −b (elevon trailing edge down
// positive: C_mδ < 0), α = θ (no flight-path change). b = 0.01 /s² is illustrative; with
// Table 5's gains it gives ω_n² = 15 b and 2ζω_n = K_q b.
constexpr double kB = 0.01;  // [1/s^2]

TEST(PdElevonLaw, TableFiveValues) {
  const PdElevonLaw<double> b = PdElevonLaw<double>::TableFiveBooster();
  const PdElevonLaw<double> o = PdElevonLaw<double>::TableFiveOrbiter();
  EXPECT_EQ(b.k_alpha, -15.0);
  EXPECT_EQ(b.k_q, 38.0);
  EXPECT_NEAR(b.alpha_cmd, 5.0 * kDeg, 1e-15);
  EXPECT_EQ(o.k_alpha, -15.0);
  EXPECT_EQ(o.k_q, 28.0);
  EXPECT_EQ(o.alpha_cmd, 0.0);
  for (const PdElevonLaw<double>* l : {&b, &o}) {
    EXPECT_NEAR(l->min_deflection, -30.0 * kDeg, 1e-15);
    EXPECT_NEAR(l->max_deflection, 20.0 * kDeg, 1e-15);
    EXPECT_EQ(l->bias, 0.0);
    EXPECT_EQ(l->StateSize(), 0);
    EXPECT_EQ(ValidatePdElevonLaw(*l), "");
  }
  // Gains are invariant under deg → rad: 1° of α error commands −15° ... of elevon,
  // 1 deg/s of q commands 38° (booster).
  PdElevonInputs<double> in;
  in.alpha = b.alpha_cmd + 0.1 * kDeg;
  EXPECT_NEAR(b.Command(in) / kDeg, 1.5, 1e-12);  // K_α (α_cmd − α) = −15 · (−0.1°)
  in.alpha = b.alpha_cmd;
  in.q = 0.1 * kDeg;
  EXPECT_NEAR(b.Command(in) / kDeg, 3.8, 1e-12);
}

// Sign analysis (pd_elevon_law.h): with Table 5's signs the loop θ̈ = −b δ is stable for
// δ = K_α(α_cmd − α) + K_q q, and the form K_α(α − α_cmd) + K_q q is unstable for
// either sign of M_δ. Characteristic polynomial s² + c1 s + c0: stable iff c1, c0 > 0.
TEST(PdElevonLaw, TableFiveSignsNeedTheCmdMinusAlphaJunction) {
  const double ka = -15.0, kq = 38.0;
  // This law, M_δ/I = −b:  θ̈ = −b(−K_α θ + K_q θ̇) → c1 = b K_q, c0 = −b K_α.
  EXPECT_GT(kB * kq, 0.0);
  EXPECT_GT(-kB * ka, 0.0);
  // Issue form, M_δ/I = ∓b: c1 = ±b K_q, c0 = ±b K_α — one of them negative either way.
  for (double sign : {1.0, -1.0}) EXPECT_TRUE(sign * kB * kq < 0.0 || sign * kB * ka < 0.0);
}

double ClosedFormSecondOrder(double t, double x0, double x_ss, double wn, double zeta) {
  const double wd = wn * std::sqrt(1.0 - zeta * zeta);
  return x_ss + (x0 - x_ss) * std::exp(-zeta * wn * t) *
                    (std::cos(wd * t) + zeta / std::sqrt(1.0 - zeta * zeta) * std::sin(wd * t));
}

// Step response of each vehicle's loop for a 0.1° α step (small enough that neither
// the ±limits nor anything else saturates — checked): θ(t) against the closed form with
// ω_n = √(15 b), ζ = K_q b / (2 ω_n). Tolerance 1e-12 rad: RK4 at h = 10 ms on
// |λ| ≈ 0.39 /s (local error (|λ|h)^5/120 ≈ 7e-14 of the state per step).
TEST(PdElevonLaw, StepResponseMatchesTheClosedFormSecondOrderLoop) {
  for (const PdElevonLaw<double>& law :
       {PdElevonLaw<double>::TableFiveBooster(), PdElevonLaw<double>::TableFiveOrbiter()}) {
    const double wn = std::sqrt(-law.k_alpha * kB), zeta = law.k_q * kB / (2.0 * wn);
    std::printf("  K_q = %.0f s: ω_n = %.4f rad/s, ζ = %.4f\n", law.k_q, wn, zeta);
    const double theta0 = law.alpha_cmd - 0.1 * kDeg;
    Eigen::Vector2d x(theta0, 0.0);
    const double h = 0.01;
    double max_defl = 0.0;
    auto f = [&](double, const Eigen::Vector2d& y) {
      PdElevonInputs<double> in;
      in.alpha = y[0];
      in.q = y[1];
      const PdElevonLaw<double>::States none;
      return Eigen::Vector2d(y[1], -kB * law.Output(in, none));
    };
    for (int k = 1; k <= 6000; ++k) {  // 60 s
      x = Rk4Step(f, (k - 1) * h, x, h);
      PdElevonInputs<double> in;
      in.alpha = x[0];
      in.q = x[1];
      max_defl = std::max(max_defl, std::abs(law.Command(in)));
      if (k % 500 == 0) {
        EXPECT_NEAR(x[0], ClosedFormSecondOrder(k * h, theta0, law.alpha_cmd, wn, zeta), 1e-12)
            << "t = " << k * h;
      }
    }
    EXPECT_LT(max_defl, 20.0 * kDeg);  // linear throughout
    EXPECT_NEAR(x[0], law.alpha_cmd, 1e-4 * kDeg);  // steady state α = α_cmd
  }
}

// Large error: the raw command (booster from α = 0: −15 · 5° = −75°) is clamped to −30°,
// the deflection never leaves −30°…+20°, and the loop still reaches α_cmd.
TEST(PdElevonLaw, SaturationIsRespected) {
  const PdElevonLaw<double> law = PdElevonLaw<double>::TableFiveBooster();
  PdElevonInputs<double> in;
  EXPECT_NEAR(law.Command(in), -30.0 * kDeg, 1e-15);
  in.alpha = 10.0 * kDeg;  // +75° raw → +20°
  EXPECT_NEAR(law.Command(in), 20.0 * kDeg, 1e-15);
  Eigen::Vector2d x(0.0, 0.0);
  const double h = 0.01;
  int saturated_steps = 0;
  auto f = [&](double, const Eigen::Vector2d& y) {
    PdElevonInputs<double> i;
    i.alpha = y[0];
    i.q = y[1];
    return Eigen::Vector2d(y[1], -kB * law.Output(i, PdElevonLaw<double>::States()));
  };
  for (int k = 1; k <= 30000; ++k) {  // 300 s
    x = Rk4Step(f, (k - 1) * h, x, h);
    PdElevonInputs<double> i;
    i.alpha = x[0];
    i.q = x[1];
    const double d = law.Output(i, PdElevonLaw<double>::States());
    ASSERT_GE(d, -30.0 * kDeg - 1e-15);
    ASSERT_LE(d, 20.0 * kDeg + 1e-15);
    if (std::abs(d + 30.0 * kDeg) < 1e-12 || std::abs(d - 20.0 * kDeg) < 1e-12) ++saturated_steps;
  }
  EXPECT_GT(saturated_steps, 0);
  EXPECT_NEAR(x[0], law.alpha_cmd, 1e-3 * kDeg);
}

TEST(PdElevonLaw, InactiveHoldsAndActuatorFollows) {
  PdElevonLaw<double> law = PdElevonLaw<double>::TableFiveOrbiter();
  law.held_deflection = -10.0 * kDeg;
  PdElevonInputs<double> in;
  in.alpha = 3.0 * kDeg;
  in.active = false;
  EXPECT_NEAR(law.Output(in, PdElevonLaw<double>::States()), -10.0 * kDeg, 1e-15);
  // With an actuator (τ_a = 0.05 s, 60 deg/s) δ is a state starting at the held value.
  law.actuator_time_constant = 0.05;
  law.actuator_rate_limit = 60.0 * kDeg;
  EXPECT_EQ(law.StateSize(), 1);
  EXPECT_EQ(ValidatePdElevonLaw(law), "");
  const PdElevonLaw<double>::States s = law.InitialState();
  EXPECT_NEAR(s[0], -10.0 * kDeg, 1e-15);
  EXPECT_EQ(law.Derivative(in, s)[0], 0.0);  // frozen while inactive
  in.active = true;
  in.alpha = 0.5 * kDeg;  // command −15·(−0.5°) = 7.5°: (7.5 + 10)/0.05 = 350 deg/s → 60
  EXPECT_NEAR(law.Derivative(in, s)[0], 60.0 * kDeg, 1e-12);
  in.alpha = -0.6 * kDeg;  // command −9°: (−9 + 10)/0.05 = 20 deg/s, linear zone
  EXPECT_NEAR(law.Derivative(in, s)[0], 20.0 * kDeg, 1e-12);
  EXPECT_NEAR(law.Output(in, s), -10.0 * kDeg, 1e-15);
}

TEST(PdElevonLaw, JetDerivativesCentralAwayFromSaturationFiniteAtIt) {
  // Parameters: α, q, K_α, K_q, α_cmd, bias.
  auto out = [](const auto* p) {
    using S = std::decay_t<decltype(p[0])>;
    PdElevonLaw<S> law;
    law.k_alpha = p[2];
    law.k_q = p[3];
    law.alpha_cmd = p[4];
    law.bias = p[5];
    PdElevonInputs<S> in;
    in.alpha = p[0];
    in.q = p[1];
    return law.Output(in, typename PdElevonLaw<S>::States());
  };
  const double x0[6] = {5.2 * kDeg, 0.1 * kDeg, -15.0, 38.0, 5.0 * kDeg, 0.5 * kDeg};
  Jet8 xj[6];
  for (int i = 0; i < 6; ++i) xj[i] = Seeded(x0[i], i);
  const Jet8 yj = out(xj);
  ASSERT_GT(yj.a, -30.0 * kDeg);
  ASSERT_LT(yj.a, 20.0 * kDeg);
  for (int i = 0; i < 6; ++i) {
    auto f = [&](double v) {
      double p[6];
      for (int k = 0; k < 6; ++k) p[k] = x0[k];
      p[i] = v;
      return out(p);
    };
    // Bilinear: central differences exact up to round-off ≈ ε |δ| / h.
    EXPECT_NEAR(yj.v[i], CentralDiff(f, x0[i], 1e-7), 1e-8) << "param " << i;
  }
  // Saturated (α far below α_cmd): derivative zero with respect to everything, finite.
  Jet8 sj[6];
  for (int i = 0; i < 6; ++i) sj[i] = Seeded(i == 0 ? 0.0 : x0[i], i);
  const Jet8 ys = out(sj);
  EXPECT_NEAR(ys.a, -30.0 * kDeg, 1e-15);
  EXPECT_TRUE(IsFiniteScalar(ys));
  for (int i = 0; i < 6; ++i) EXPECT_EQ(ys.v[i], 0.0);
  // Exactly at the limit: finite.
  Jet8 cj[6];
  for (int i = 0; i < 6; ++i) cj[i] = Seeded(x0[i], i);
  cj[5] = Seeded(20.0 * kDeg - (yj.a - 0.5 * kDeg), 5);  // bias so that δ = +20° exactly
  EXPECT_TRUE(IsFiniteScalar(out(cj)));
}

}  // namespace
}  // namespace sepsim::sim
