// EvaluateEnvironment writes the parts its environment keeps constant on a BodyData's
// first evaluation only (environment_eval.h). A reused BodyData must then hold exactly what
// a fresh one gets, values and derivatives, for every kind of environment.
#include "sim/dynamics/environment_eval.h"

#include <gtest/gtest.h>

#include <string>

namespace sepsim::sim {
namespace {

using Shape = EarthProblem::Shape;
using Gravity = GravityProblem::Model;
using Atmosphere = AtmosphereProblem::Model;

Vector3<Jet8> Seeded(double x, double y, double z, int first) {
  return Vector3<Jet8>(Jet8(x, first), Jet8(y, first + 1), Jet8(z, first + 2));
}

void ExpectSame(const Jet8& a, const Jet8& b, const std::string& what) {
  EXPECT_EQ(a.a, b.a) << what;
  EXPECT_TRUE(a.v == b.v) << what << " (derivatives)";
}

template <int R, int C>
void ExpectSame(const Eigen::Matrix<Jet8, R, C>& a, const Eigen::Matrix<Jet8, R, C>& b,
                const std::string& what) {
  for (int i = 0; i < a.size(); ++i) ExpectSame(a(i), b(i), what + "[" + std::to_string(i) + "]");
}

TEST(EnvironmentEval, ReusedBodyDataEqualsAFreshOneInEveryEnvironment) {
  // Exact equality: both evaluations run the same expressions on the same inputs (the
  // reused one only skips writing what the first evaluation wrote already).
  for (const Shape shape : {Shape::kFlat, Shape::kSphere})
    for (const bool windy : {false, true})
      for (const Gravity gravity : {Gravity::kConstant, Gravity::kInverseSquare})
        for (const Atmosphere atmosphere : {Atmosphere::kNone, Atmosphere::kUs1976}) {
          EnvironmentModel env;
          env.shape = shape;
          env.gravity = gravity;
          env.atmosphere = atmosphere;
          if (windy) env.wind.steady_N = Vector3<double>(5.0, -3.0, 0.0);
          const std::string name = std::string(shape == Shape::kFlat ? "flat" : "sphere") +
                                   (windy ? " windy" : " calm") +
                                   (gravity == Gravity::kConstant ? " g0" : " 1/r2") +
                                   (atmosphere == Atmosphere::kNone ? " vacuum" : " us1976");
          const double r0 = shape == Shape::kFlat ? 0.0 : env.earth.equatorial_radius;
          const Jet8 t(2.0, 6);
          BodyData<Jet8> reused, fresh;
          EvaluateEnvironment(env, Jet8(0.0), Seeded(r0 + 10.0, 20.0, -3000.0, 0),
                              Seeded(100.0, 5.0, -10.0, 3), &reused);
          EXPECT_TRUE(reused.environment_constants);
          const Vector3<Jet8> p = Seeded(r0 + 500.0, -40.0, -12000.0, 0);
          const Vector3<Jet8> v = Seeded(250.0, 12.0, -30.0, 3);
          EvaluateEnvironment(env, t, p, v, &reused);
          EvaluateEnvironment(env, t, p, v, &fresh);
          ExpectSame(reused.p_E, fresh.p_E, name + " p_E");
          ExpectSame(reused.latitude, fresh.latitude, name + " latitude");
          ExpectSame(reused.longitude, fresh.longitude, name + " longitude");
          ExpectSame(reused.altitude, fresh.altitude, name + " altitude");
          ExpectSame(reused.R_WN, fresh.R_WN, name + " R_WN");
          ExpectSame(reused.v_rel_W, fresh.v_rel_W, name + " v_rel_W");
          ExpectSame(reused.wind_W, fresh.wind_W, name + " wind_W");
          ExpectSame(reused.g_W, fresh.g_W, name + " g_W");
          ExpectSame(reused.density, fresh.density, name + " density");
          ExpectSame(reused.pressure, fresh.pressure, name + " pressure");
          ExpectSame(reused.temperature, fresh.temperature, name + " temperature");
          ExpectSame(reused.speed_of_sound, fresh.speed_of_sound, name + " speed_of_sound");
        }
}

TEST(EnvironmentEval, FlatVacuumConstantsAreTheDocumentedOnes) {
  // The constant parts themselves (a wrong constant would pass the test above): NED = W,
  // g0 along +z (down), no wind, the vacuum's air state (speed of sound 1 keeps Mach finite).
  EnvironmentModel env;
  env.atmosphere = Atmosphere::kNone;
  BodyData<double> bd;
  EvaluateEnvironment(env, 0.0, Vector3<double>(1.0, 2.0, -500.0), Vector3<double>(3.0, 0.0, 0.0), &bd);
  EXPECT_EQ(bd.R_WN, Matrix3<double>::Identity());
  EXPECT_EQ(bd.g_W, Vector3<double>(0.0, 0.0, env.g0));
  EXPECT_EQ(bd.wind_W, Vector3<double>::Zero());
  EXPECT_EQ(bd.altitude, 500.0);
  EXPECT_EQ(bd.latitude, 0.0);
  EXPECT_EQ(bd.density, 0.0);
  EXPECT_EQ(bd.pressure, 0.0);
  EXPECT_EQ(bd.speed_of_sound, 1.0);
}

}  // namespace
}  // namespace sepsim::sim
