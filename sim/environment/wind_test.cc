#include "sim/environment/wind.h"

#include <gtest/gtest.h>

#include <cmath>

namespace sepsim::sim {
namespace {

constexpr double kFt = 0.3048;  // [m/ft]
constexpr double kDeg = M_PI / 180.0;

// NESC case 8 (CASES.md): (0.003 h[ft] − 20) ft/s from the west: air moving east,
// 70 ft/s at 30,000 ft, −20 ft/s (i.e. moving west) at 0 ft. Exact arithmetic up to
// round-off of ~20 m/s values: 1e-12 m/s.
TEST(WindTest, NescCase8ShearFromTheWest) {
  const WindParams wind = MeteorologicalWind(-20.0 * kFt, 270.0 * kDeg, 0.003, 0.0);
  const Vector3<double> v30k = WindVelocityNed(30000.0 * kFt, wind);
  EXPECT_LT((v30k - Vector3<double>(0.0, 70.0 * kFt, 0.0)).norm(), 1e-12);
  const Vector3<double> v0 = WindVelocityNed(0.0, wind);
  EXPECT_LT((v0 - Vector3<double>(0.0, -20.0 * kFt, 0.0)).norm(), 1e-12);
  // The same wind written directly as NED air velocity and shear.
  WindParams direct;
  direct.steady_N = Vector3<double>(0.0, -6.096, 0.0);
  direct.shear_N = Vector3<double>(0.0, 0.003, 0.0);
  EXPECT_LT((WindVelocityNed(5000.0, direct) - WindVelocityNed(5000.0, wind)).norm(), 1e-12);
}

// Case 7: 20 ft/s from the west is air moving east; a north wind moves the air south.
TEST(WindTest, MeteorologicalDirection) {
  const Vector3<double> v7 = WindVelocityNed(1234.0, MeteorologicalWind(20.0 * kFt, 270.0 * kDeg));
  EXPECT_LT((v7 - Vector3<double>(0.0, 6.096, 0.0)).norm(), 1e-12);
  const Vector3<double> vn = WindVelocityNed(0.0, MeteorologicalWind(10.0, 0.0));
  EXPECT_LT((vn - Vector3<double>(-10.0, 0.0, 0.0)).norm(), 1e-12);
}

// d v_air / dh is the shear exactly (linear model); reference altitude shifts the origin.
TEST(WindTest, JetDerivativeIsShear) {
  const WindParams wind = MeteorologicalWind(5.0, 30.0 * kDeg, 0.01, 1000.0);
  const Vector3<Jet8> v = WindVelocityNed(Jet8(2500.0, 0), wind);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(v[i].v[0], wind.shear_N[i], 1e-18);
    EXPECT_TRUE(IsFiniteScalar(v[i]));
  }
  EXPECT_LT((WindVelocityNed(1000.0, wind) - wind.steady_N).norm(), 1e-15);
}

}  // namespace
}  // namespace sepsim::sim
