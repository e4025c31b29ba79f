// DOPRI5, Runge–Kutta–Merson, RK4 and CVODE agree with each other on NASA check-cases
// (3: tumbling brick with damping — attitude dynamics; 9: cannonball over the rotating
// Earth — translation with drag).
#include <cmath>

#include "testing/scenario_support.h"

namespace sepsim {
namespace {

struct Agreement {
  const char* scenario;
  const char* method;
  double rtol;
  double position_tol;  // [m]
  double rate_tol;      // [rad/s]
};

class IntegratorAgreement : public ::testing::TestWithParam<Agreement> {};

TEST_P(IntegratorAgreement, FinalStateMatchesTightDopri5) {
  const Agreement& a = GetParam();
  sim::Problem p = testing::LoadProblem(std::string("nesc/") + a.scenario);
  p.integrator.method = sim::IntegratorMethod::kDopri5;
  p.integrator.rtol = p.integrator.atol = 1e-13;
  const auto truth = sim::Simulate(sim::BuildModel(p, sim::Parameters<double>()));
  ASSERT_TRUE(truth.ok()) << truth.integration.message;
  p.integrator.method = sim::IntegratorMethodFromName(a.method);
  p.integrator.rtol = p.integrator.atol = a.rtol;
  p.integrator.fixed_step = 1e-3;
  const auto r = sim::Simulate(sim::BuildModel(p, sim::Parameters<double>()));
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const VectorX<double>& x = r.integration.x_final;
  const VectorX<double>& xt = truth.integration.x_final;
  EXPECT_LT((x.head<3>() - xt.head<3>()).norm(), a.position_tol) << a.method;
  EXPECT_LT((x.segment<3>(10) - xt.segment<3>(10)).norm(), a.rate_tol) << a.method;
  // Quaternions may differ in sign, and in norm by the drift Project allows (the attitude
  // is q/|q|): compare the unit quaternions.
  const double qdot =
      std::abs(x.segment<4>(6).normalized().dot(xt.segment<4>(6).normalized()));
  EXPECT_NEAR(qdot, 1.0, 1e-8) << a.method;
}

// Tolerances: at rtol 1e-10 over 30 s the global error of a tolerance-controlled method is
// a few times rtol·|x| — |x| ≈ 6.4e6 m for ECI positions, so ~1e-3 m; rates O(1) rad/s
// → 1e-8. RK4 at 1 ms has global error ~h⁴ ≈ 1e-12 relative on these smooth problems.
// CVODE (BDF, order ≤ 5) is looser per tolerance than one-step methods: 1e-2 m, 1e-6 rad/s.
const Agreement kAgreements[] = {
    {"atmos_03_tumbling_brick_damping.yaml", "merson", 1e-10, 1e-3, 1e-8},
    {"atmos_03_tumbling_brick_damping.yaml", "rk4", 0, 1e-3, 1e-8},
    {"atmos_03_tumbling_brick_damping.yaml", "cvode", 1e-10, 1e-2, 1e-6},
    {"atmos_09_eastward_cannonball.yaml", "merson", 1e-10, 1e-3, 1e-8},
    {"atmos_09_eastward_cannonball.yaml", "rk4", 0, 1e-3, 1e-8},
    {"atmos_09_eastward_cannonball.yaml", "cvode", 1e-10, 1e-2, 1e-6},
};

INSTANTIATE_TEST_SUITE_P(Nesc, IntegratorAgreement, ::testing::ValuesIn(kAgreements),
                         [](const ::testing::TestParamInfo<Agreement>& info) {
                           std::string s = info.param.scenario;
                           return s.substr(0, 8) + "_" + info.param.method;
                         });

}  // namespace
}  // namespace sepsim
