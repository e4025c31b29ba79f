// The first paper's three-axis law (Figure 5) closing the loop through a body's aerodynamic
// surfaces, flown as a scenario (law, surface binding, table aerodynamics, equations of
// motion): the pitch step response against the closed-form response of the linear loop.
//
// The body is built so that the closed form is exact: no gravity, no aerodynamic force, a
// pitching moment linear in the surface deflection only (Cm = Cm_δ·δ from a two-point table
// of δ: linear interpolation is exact), Ixz = 0 and a pitch-only motion. Its velocity, altitude
// and so q̄ then stay constant, the sensed attitude error (the 3-2-1 pitch of R_Refᵀ R_WB) is
// the pitch angle itself (no small-angle approximation: the rotation is about y only) and q
// its rate. With M_δ = q̄ S c̄ Cm_δ, the unsaturated loop with K_I = 0 is
//   θ̇ = q,  q̇ = (M_δ/I) δ,  δ̇ = K_s (K_D (−(θ + K_R q)) − δ)
// (θ from the reference): x(t) = exp(A t) x0. As K_s → ∞ it is the second-order system
// θ̈ + 2ζω_n θ̇ + ω_n² θ = 0, ω_n² = (M_δ/I) K_D, 2ζω_n = (M_δ/I) K_D K_R.
#include <cmath>
#include <complex>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "io/scenario.h"
#include "sim/dynamics/simulate.h"

namespace sepsim {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

// Cm = kCmPerDeg · δ[deg] on δ ∈ [−30°, 30°].
constexpr double kCmPerDeg = 0.08;

std::string Scenario(double servo_gain) {
  return R"yaml(name: surface_step
stop_time: 8 s
earth: {shape: flat}
gravity: {g0: 0}
atmosphere: {model: us1976}
bodies:
  body:
    mass: 1000 kg
    inertia: {xx: 5000 kg*m^2, yy: 10000 kg*m^2, zz: 10000 kg*m^2}
    initial: {altitude: 10000 m, velocity_ned: [200 m/s, 0 m/s, 0 m/s]}
    aero:
      model: table
      file: linear_cm.yaml
      reference: {area: 1 m^2, span: 1 m, chord: 1 m}
      controls: [elev]
      inputs: {elev: control.elev}
control:
  hold:
    body: body
    law: three_axis
    effector: surfaces
    surfaces: {pitch: elev}
    reference: [0 deg, 2 deg, 0 deg]             # the step: 2 deg above the initial attitude
    pitch: {kd: 1, kr: 0.5 s, ki: 0 1/s, servo_gain: )yaml" +
         std::to_string(servo_gain) + R"yaml( 1/s, rate_limit: 1000 deg/s, min: -30 deg, max: 30 deg}
integrator: {method: dopri5, rtol: 1e-11, atol: 1e-11}
output: {interval: 0.05 s}
)yaml";
}

const char* kTable = R"yaml(format: sepsim-table 1
name: linear_cm
description: "a pitching moment linear in one surface deflection (test of the control loop)"
provenance:
  source: "tests/surface_law_step_test.cc (constructed)"
  method: "Cm = 0.08 per deg of elev, exact under linear interpolation"
interpolation: linear
out_of_range: error
axes:
  - {name: elev, units: deg, breakpoints: [-30, 30]}
outputs:
  - {name: Cm, units: nd, values: [-2.4, 2.4]}
)yaml";

struct StepRun {
  std::vector<double> t, theta, delta, qbar;
};

StepRun Fly(double servo_gain) {
  const fs::path dir = fs::temp_directory_path() /
                       ("sepsim_surface_step_" + std::to_string(static_cast<int>(servo_gain)));
  fs::create_directories(dir);
  std::ofstream(dir / "linear_cm.yaml") << kTable;
  std::ofstream(dir / "step.yaml") << Scenario(servo_gain);
  const sim::Problem p = io::LoadScenario((dir / "step.yaml").string());
  const sim::SimulationResult<double> r = sim::Simulate(sim::BuildModel(p, sim::Parameters<double>()));
  EXPECT_TRUE(r.ok()) << r.integration.message;
  const auto& tr = r.trajectory;
  auto col = [&](const std::string& name) {
    for (size_t i = 0; i < tr.channels.size(); ++i)
      if (tr.channels[i].name == name) return static_cast<int>(i);
    ADD_FAILURE() << name;
    return 0;
  };
  const int ct = col("time"), cp = col("body.pitch"), cd = col("hold.delta_pitch"),
            cq = col("body.qbar"), cr = col("body.roll"), cy = col("body.yaw");
  StepRun out;
  for (size_t k = 0; k < tr.samples.size(); ++k) {
    out.t.push_back(tr.samples[k][ct]);
    out.theta.push_back(tr.samples[k][cp] - 2 * kDeg);  // from the reference
    out.delta.push_back(tr.samples[k][cd]);
    out.qbar.push_back(tr.samples[k][cq]);
    EXPECT_NEAR(tr.samples[k][cr], 0.0, 1e-14);  // pitch only
    EXPECT_NEAR(tr.samples[k][cy], 0.0, 1e-14);
  }
  return out;
}

// exp(A t) x0 by the eigen decomposition of the 3 × 3 loop matrix.
Eigen::Vector3d LoopSolution(const Eigen::Matrix3d& A, const Eigen::Vector3d& x0, double t) {
  const Eigen::EigenSolver<Eigen::Matrix3d> es(A);
  const Eigen::Matrix3cd V = es.eigenvectors();
  const Eigen::Vector3cd l = es.eigenvalues();
  Eigen::Vector3cd c = V.inverse() * x0.cast<std::complex<double>>();
  for (int i = 0; i < 3; ++i) c[i] *= std::exp(l[i] * t);
  return (V * c).real();
}

TEST(SurfaceLaw, PitchStepMatchesTheClosedFormOfTheLinearLoop) {
  const double kd = 1.0, kr = 0.5, ks = 20.0, iyy = 10000.0;
  const StepRun r = Fly(ks);
  ASSERT_GT(r.t.size(), 100u);
  // q̄ constant (no force acts): the plant is time-invariant.
  for (double q : r.qbar) EXPECT_NEAR(q, r.qbar[0], 1e-9 * r.qbar[0]);
  const double m_delta = r.qbar[0] * 1.0 * 1.0 * kCmPerDeg / kDeg;  // [N m/rad]
  const double b = m_delta / iyy;
  Eigen::Matrix3d A;
  A << 0, 1, 0,  //
      0, 0, b,   //
      -ks * kd, -ks * kd * kr, -ks;
  const Eigen::Vector3d x0(-2 * kDeg, 0.0, 0.0);  // 2 deg below the reference, at rest
  double worst = 0.0, overshoot = 0.0;
  for (size_t k = 0; k < r.t.size(); ++k) {
    const Eigen::Vector3d x = LoopSolution(A, x0, r.t[k]);
    worst = std::max(worst, std::abs(r.theta[k] - x[0]));
    overshoot = std::max(overshoot, r.theta[k]);
    // rtol 1e-11 over 8 s and the dense output at the samples: ~1e-10 of the 2° step;
    // 1e-9 rad (3e-8 of the step) is the bar.
    EXPECT_NEAR(r.theta[k], x[0], 1e-9) << "t = " << r.t[k];
    EXPECT_NEAR(r.delta[k], x[2], 1e-9) << "t = " << r.t[k];
  }
  std::printf("M_delta/I = %.4f 1/s^2, worst |theta - exp(At)x0| = %.2e rad, overshoot %.3f deg\n",
              b, worst, overshoot / kDeg);
  EXPECT_GT(overshoot, 0.1 * kDeg);  // an underdamped loop: the check sees the dynamics
}

TEST(SurfaceLaw, FastServoApproachesTheSecondOrderResponse) {
  const double kd = 1.0, kr = 0.5, ks = 400.0, iyy = 10000.0;
  const StepRun r = Fly(ks);
  const double b = r.qbar[0] * kCmPerDeg / kDeg / iyy;
  const double wn = std::sqrt(b * kd), zeta = b * kd * kr / (2 * wn);
  ASSERT_LT(zeta, 1.0);
  const double wd = wn * std::sqrt(1 - zeta * zeta);
  std::printf("omega_n %.4f rad/s, zeta %.4f\n", wn, zeta);
  double worst = 0.0;
  for (size_t k = 0; k < r.t.size(); ++k) {
    const double t = r.t[k];
    const double theta2 =
        -2 * kDeg * std::exp(-zeta * wn * t) * (std::cos(wd * t) + zeta / std::sqrt(1 - zeta * zeta) * std::sin(wd * t));
    worst = std::max(worst, std::abs(r.theta[k] - theta2));
  }
  std::printf("worst |theta - second order| = %.3e rad (%.2e of the step)\n", worst, worst / (2 * kDeg));
  // The servo lag 1/K_s = 2.5 ms against 1/ω_n ≈ 0.5 s shifts the poles by O(ω_n/K_s) ≈ 0.5 %:
  // the response differs by less than 1 % of the step.
  EXPECT_LT(worst, 0.01 * 2 * kDeg);
}

}  // namespace
}  // namespace sepsim
