// The first paper's three-axis law (Control Equations, Figure 5): step response against the
// closed-form response of the linearised loop, flow (rate) and position limits, frozen
// (attached) operation, and Jet derivatives.
#include "sim/control/three_axis_law.h"

#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "testing/rk4_util.h"

namespace sepsim::sim {
namespace {

using testing::MatrixExp;
using testing::Rk4Step;
using testing::Seeded;

constexpr double kDeg = M_PI / 180.0;

// Pitch plant: the staging core of Table 3 (Iyy = 10.02e6 slug ft² = 1.3585e7 kg m²) with
// its two 400,400 lb nozzles gimballed 30 m aft of the CG: M_δ = 2 T l per radian of the
// law's deflection (the wiring maps δ to the gimbal with the sign that makes M_δ > 0).
constexpr double kIyy = 10.02e6 * 1.3558179483314004;  // [kg m^2]
constexpr double kMdelta = 2.0 * 400400.0 * 4.4482216152605 * 30.0;  // [N m/rad]
constexpr double kA = kMdelta / kIyy;                                // [1/s^2] ≈ 7.87

template <typename T>
ThreeAxisLaw<T> PitchLaw(double kd, double kr, double ki, double rate_limit, double limit) {
  ThreeAxisLaw<T> law;
  for (AxisLawGains<T>& g : law.axes) {
    g.kd = T(kd);
    g.kr = T(kr);
    g.ki = T(ki);
    g.servo_gain = T(1.0);
    g.rate_limit = T(rate_limit);
    g.min_deflection = T(-limit);
    g.max_deflection = T(limit);
  }
  return law;
}

// Closed loop: plant states (θ, θ̇) of each axis with the law's six states; all three axes
// see the same pure-inertia plant. x = (θ[3], θ̇[3], δ[3], E[3]).
using Loop = Eigen::Matrix<double, 12, 1>;
Loop LoopRate(const ThreeAxisLaw<double>& law, const Loop& x, bool active = true) {
  AttitudeLawInputs<double> in;
  in.angle = x.segment<3>(0);
  in.rate = x.segment<3>(3);
  in.active = active;
  ThreeAxisLaw<double>::States s;
  s << x.segment<3>(6), x.segment<3>(9);
  const ThreeAxisLaw<double>::States sd = law.Derivative(in, s);
  const Eigen::Vector3d delta = law.Output(in, s);
  Loop d;
  d << x.segment<3>(3), kA * delta, sd;
  return d;
}

// Unsaturated: the linearised loop ẋ = A x (three_axis_law.h), x = (θ, θ̇, δ, E), solved
// in closed form as exp(A t) x0. Gains K_D = 0.1, K_R = 2 s, K_I = 0.1 /s, K_s = 1 /s
// (the paper's direct integration of c − δ). Characteristic polynomial
//   s⁴ + K_s s³ + g K_R s² + g (1 + K_R K_I) s + g K_I,  g = (M_δ/I) K_s K_D,
// Routh–Hurwitz: K_s K_R > 1 + K_R K_I (2 > 1.2) and the cubic condition, both met.
// Tolerance 1e-9 rad on θ ~ 1e-2 rad: RK4 at h = 1 ms on poles with |λ| h ≲ 3e-3.
TEST(ThreeAxisLaw, StepResponseMatchesTheLinearisedLoop) {
  const double kd = 0.1, kr = 2.0, ki = 0.1, ks = 1.0;
  const ThreeAxisLaw<double> law = PitchLaw<double>(kd, kr, ki, 10.0, 1.0);
  EXPECT_EQ(ValidateThreeAxisLaw(law), "");
  Eigen::Matrix4d A;
  A << 0, 1, 0, 0,  //
      0, 0, kA, 0,  //
      -ks * kd, -ks * kd * kr, -ks, ks * kd * ki,  //
      -1, -kr, 0, 0;
  const Eigen::Vector4cd poles = A.eigenvalues();
  for (int i = 0; i < 4; ++i) EXPECT_LT(poles[i].real(), 0.0) << poles[i];
  std::printf("  poles:");
  for (int i = 0; i < 4; ++i) std::printf(" (%.4f%+.4fi)", poles[i].real(), poles[i].imag());
  std::printf("\n");

  // Roll, pitch, yaw start at 0.01, −0.02, 0.005 rad (one step response per axis).
  Loop x = Loop::Zero();
  x.segment<3>(0) << 0.01, -0.02, 0.005;
  const Loop x0 = x;
  const double h = 1e-3;
  double max_err = 0.0;
  for (int k = 1; k <= 20000; ++k) {
    x = Rk4Step([&](double, const Loop& y) { return LoopRate(law, y); }, (k - 1) * h, x, h);
    if (k % 1000 == 0) {
      const Eigen::Matrix4d phi = MatrixExp<4>(A * (k * h));
      for (int axis = 0; axis < 3; ++axis) {
        const Eigen::Vector4d z0(x0[axis], 0.0, 0.0, 0.0);
        const Eigen::Vector4d z = phi * z0;
        const Eigen::Vector4d zn(x[axis], x[3 + axis], x[6 + axis], x[9 + axis]);
        max_err = std::max(max_err, (z - zn).cwiseAbs().maxCoeff());
        EXPECT_NEAR(zn[0], z[0], 1e-9) << "axis " << axis << " t " << k * h;
        EXPECT_NEAR(zn[2], z[2], 1e-9) << "axis " << axis << " t " << k * h;
      }
    }
  }
  std::printf("  max |law − exp(At)x0| over 20 s: %.2e\n", max_err);
  // The loop settles: after 20 s the attitude is within 2 % of its initial error.
  EXPECT_LT(std::abs(x[1]), 0.02 * 0.02);
}

// Flow limit: a large error makes c − δ far exceed the rate limit, so δ ramps at exactly
// −δ̇_max until it reaches δ_min, where it is held (δ̇ = 0) although c keeps pushing.
TEST(ThreeAxisLaw, FlowAndPositionLimitsAreRespected) {
  const double rate = 5.0 * kDeg, limit = 6.0 * kDeg;
  const ThreeAxisLaw<double> law = PitchLaw<double>(10.0, 1.0, 0.0, rate, limit);
  // Plant frozen (no feedback through θ): hold θ = 0.2 rad, θ̇ = 0.
  AttitudeLawInputs<double> in;
  in.angle = Eigen::Vector3d(0.0, 0.2, 0.0);
  ThreeAxisLaw<double>::States s = law.InitialState();
  const double h = 1e-3;
  for (int k = 1; k <= 3000; ++k) {
    s = Rk4Step([&](double, const ThreeAxisLaw<double>::States& y) { return law.Derivative(in, y); },
                (k - 1) * h, s, h);
    const double t = k * h;
    const double expected = std::max(-rate * t, -limit);
    // Before the limit the ramp is exact; the step that reaches the limit overshoots by at
    // most h·rate before the hold takes over, and the output is clamped.
    if (t < limit / rate - h) {
      EXPECT_NEAR(s[1], expected, 1e-12) << t;
    }
    EXPECT_GE(law.Output(in, s)[1], -limit - 1e-15);
    EXPECT_LE(law.Output(in, s)[1], limit);
  }
  EXPECT_NEAR(law.Output(in, s)[1], -limit, 1e-15);
  EXPECT_EQ(law.Derivative(in, s)[1], 0.0);  // held at the limit, pushing outwards
  EXPECT_DOUBLE_EQ(law.Derivative(in, s)[4], -0.2);  // the integral still integrates e
  // Pushing back inwards leaves the limit at the rate limit.
  in.angle[1] = -0.2;
  EXPECT_DOUBLE_EQ(law.Derivative(in, s)[1], rate);
}

// Closed loop with saturation active: deflection never leaves its limits and the
// attitude still converges (the limits are generous enough to hold the plant).
TEST(ThreeAxisLaw, SaturatedClosedLoopStaysWithinLimits) {
  const double rate = 0.5 * kDeg, limit = 0.2 * kDeg;
  const ThreeAxisLaw<double> law = PitchLaw<double>(0.1, 2.0, 0.1, rate, limit);
  Loop x = Loop::Zero();
  x.segment<3>(0) << 0.0, 0.3, 0.0;  // 17° pitch error: c = −1.7° ≫ the 0.2° limit
  const double h = 1e-3;
  bool hit_limit = false;
  for (int k = 1; k <= 60000; ++k) {
    x = Rk4Step([&](double, const Loop& y) { return LoopRate(law, y); }, (k - 1) * h, x, h);
    AttitudeLawInputs<double> in;
    ThreeAxisLaw<double>::States s;
    s << x.segment<3>(6), x.segment<3>(9);
    const double d = law.Output(in, s)[1];
    ASSERT_LE(std::abs(d), limit + 1e-15);
    hit_limit = hit_limit || std::abs(d) >= limit - 1e-12;
  }
  EXPECT_TRUE(hit_limit);
  std::printf("  pitch after 60 s: %.3e rad (from 0.3)\n", x[1]);
  EXPECT_LT(std::abs(x[1]), 0.01 * 0.3);  // converged to 1 % of the error within 60 s
}

TEST(ThreeAxisLaw, InactiveLawIsFrozenAtItsTrim) {
  // "Booster trimmer at −10° until release" (Figure 14): δ_0 = −10°, inactive.
  ThreeAxisLaw<double> law = PitchLaw<double>(1.0, 1.0, 0.1, 0.5, 20.0 * kDeg);
  law.initial_deflection = Eigen::Vector3d(0.0, -10.0 * kDeg, 0.0);
  AttitudeLawInputs<double> in;
  in.angle = Eigen::Vector3d(0.1, 0.2, 0.3);
  in.rate = Eigen::Vector3d(0.1, 0.1, 0.1);
  in.active = false;
  const ThreeAxisLaw<double>::States s = law.InitialState();
  EXPECT_TRUE(law.Derivative(in, s).isZero(0.0));
  EXPECT_NEAR(law.Output(in, s)[1], -10.0 * kDeg, 1e-15);
  in.active = true;  // released: the law acts
  EXPECT_FALSE(law.Derivative(in, s).isZero(0.0));
}

TEST(ThreeAxisLaw, ValidationMessages) {
  ThreeAxisLaw<double> law = PitchLaw<double>(1.0, 1.0, 0.1, 0.5, 0.1);
  EXPECT_EQ(ValidateThreeAxisLaw(law), "");
  law.initial_deflection[2] = 0.2;
  EXPECT_NE(ValidateThreeAxisLaw(law), "");
  law = PitchLaw<double>(1.0, 1.0, 0.1, 0.0, 0.1);
  EXPECT_NE(ValidateThreeAxisLaw(law), "");
}

// Jet derivatives: equal to central differences away from saturation (inputs, states and
// gains), finite at the rate limit, the position limit and exactly at the corners.
TEST(ThreeAxisLaw, JetDerivativesCentralAwayFromSaturationFiniteAtIt) {
  // Parameters seeded: θ_pitch, q, δ_pitch, E_pitch, K_D, K_R, K_I, rate limit.
  auto rate_of = [](const auto* p) {
    using S = std::decay_t<decltype(p[0])>;
    ThreeAxisLaw<S> law = PitchLaw<S>(0.0, 0.0, 0.0, 1.0, 0.2);
    law.axes[1].kd = p[4];
    law.axes[1].kr = p[5];
    law.axes[1].ki = p[6];
    law.axes[1].rate_limit = p[7];
    AttitudeLawInputs<S> in;
    in.angle = Vector3<S>(S(0.0), p[0], S(0.0));
    in.rate = Vector3<S>(S(0.0), p[1], S(0.0));
    typename ThreeAxisLaw<S>::States s = ThreeAxisLaw<S>::States::Zero();
    s[1] = p[2];
    s[4] = p[3];
    const typename ThreeAxisLaw<S>::States d = law.Derivative(in, s);
    return Eigen::Matrix<S, 2, 1>(d[1], d[4]);
  };
  const double x0[8] = {0.02, 0.01, 0.01, 0.05, 0.5, 1.5, 0.2, 1.0};  // unsaturated
  Jet8 xj[8];
  for (int i = 0; i < 8; ++i) xj[i] = Seeded(x0[i], i);
  const Eigen::Matrix<Jet8, 2, 1> dj = rate_of(xj);
  for (int i = 0; i < 8; ++i) {
    double xp[8], xm[8];
    for (int k = 0; k < 8; ++k) xp[k] = xm[k] = x0[k];
    xp[i] += 1e-6;
    xm[i] -= 1e-6;
    const Eigen::Vector2d cd = (rate_of(xp) - rate_of(xm)) / 2e-6;
    // Bilinear in the parameters: central differences exact up to round-off ε/h ≈ 1e-10.
    EXPECT_NEAR(dj[0].v[i], cd[0], 1e-8) << "δ̇ wrt " << i;
    EXPECT_NEAR(dj[1].v[i], cd[1], 1e-8) << "Ė wrt " << i;
  }
  // At saturation: on the rate limit (large error), held at the position limit, and at
  // the exact corner c − δ = −δ̇_max.
  const double sat_cases[3][8] = {{0.5, 0.0, 0.0, 0.0, 5.0, 1.0, 0.0, 0.1},
                                  {0.5, 0.0, -0.2, 0.0, 5.0, 1.0, 0.0, 0.1},
                                  {0.02, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0, 0.1}};
  for (const auto& c : sat_cases) {
    for (int i = 0; i < 8; ++i) xj[i] = Seeded(c[i], i);
    const Eigen::Matrix<Jet8, 2, 1> d = rate_of(xj);
    EXPECT_TRUE(IsFiniteScalar(d[0]) && IsFiniteScalar(d[1]));
  }
  // On the rate limit the deflection rate depends on the rate limit only.
  for (int i = 0; i < 8; ++i) xj[i] = Seeded(sat_cases[0][i], i);
  const Jet8 d = rate_of(xj)[0];
  EXPECT_DOUBLE_EQ(d.a, -0.1);
  EXPECT_DOUBLE_EQ(d.v[7], -1.0);
  EXPECT_DOUBLE_EQ(d.v[0], 0.0);
}

}  // namespace
}  // namespace sepsim::sim
