#include "sim/environment/earth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/core/rotation.h"
#include "testing/environment_util.h"

namespace sepsim::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kA = 6378137.0;          // [m] WGS-84 a
constexpr double kB = 6356752.314245179;  // [m] WGS-84 b = a (1 − f)

// Points evaluated independently (Python, the closed form in earth.h). The double
// round-off of coordinates of ~5e6 m is ~1e-9 m, so 1e-8 m (10 ulp) is the tolerance.
TEST(EarthTest, EcefFromGeodeticHandComputedPoints) {
  const EarthParams wgs84 = Wgs84Earth();
  EXPECT_NEAR(wgs84.PolarRadius(), kB, 1e-8);
  const Vector3<double> p0 = EcefFromGeodetic(0.0, 0.0, 0.0, wgs84);
  EXPECT_NEAR((p0 - Vector3<double>(kA, 0, 0)).norm(), 0.0, 1e-8);
  const Vector3<double> p1 = EcefFromGeodetic(0.0, 90.0 * kDeg, 100.0, wgs84);
  EXPECT_NEAR((p1 - Vector3<double>(0, kA + 100.0, 0)).norm(), 0.0, 1e-8);
  const Vector3<double> pole = EcefFromGeodetic(90.0 * kDeg, 0.0, 10.0, wgs84);
  EXPECT_NEAR((pole - Vector3<double>(0, 0, kB + 10.0)).norm(), 0.0, 1e-8);
  const Vector3<double> p2 = EcefFromGeodetic(45.0 * kDeg, 45.0 * kDeg, 1000.0, wgs84);
  EXPECT_NEAR(
      (p2 - Vector3<double>(3194919.1450605746, 3194919.145060574, 4488055.515647106)).norm(), 0.0,
      1e-8);
  const Vector3<double> p3 = EcefFromGeodetic(-30.0 * kDeg, 120.0 * kDeg, -2000.0, wgs84);
  EXPECT_NEAR(
      (p3 - Vector3<double>(-2763262.294242632, 4786110.688267582, -3169373.735383637)).norm(), 0.0,
      1e-8);
  // Sphere: |p| = R + h.
  const EarthParams sphere = SphericalEarth(6371007.1809);
  EXPECT_TRUE(sphere.IsSphere());
  const Vector3<double> ps = EcefFromGeodetic(0.3, -1.2, 9144.0, sphere);
  EXPECT_NEAR(ps.norm(), 6371007.1809 + 9144.0, 1e-8);
}

// Round trips geodetic → ECEF → geodetic from −5 km to 1000 km, poles and equator
// included. Tolerance 1e-9 m on the height and on the latitude as an arc length
// (N + h) Δφ, and on the longitude as (N + h) cosφ Δλ: the brief's accuracy requirement.
// It is at the round-off floor of double (ulp of 6.4e6 m is 9.3e-10 m), so the worst case
// is printed.
TEST(EarthTest, GeodeticRoundTrip) {
  for (const EarthParams& earth : {Wgs84Earth(), SphericalEarth(6371007.1809)}) {
    double worst = 0.0;
    for (double lat_deg :
         {-90.0, -89.9999, -60.0, -45.0, -10.0, 0.0, 1e-7, 30.0, 45.0, 60.0, 89.0, 89.9999, 90.0}) {
      for (double lon_deg : {-179.5, 0.0, 37.0, 180.0}) {
        for (double h : {-5000.0, 0.0, 9144.0, 1.0e5, 4.0e5, 1.0e6}) {
          const double lat = lat_deg * kDeg;
          const double lon = lon_deg * kDeg;
          const Vector3<double> p = EcefFromGeodetic(lat, lon, h, earth);
          const Geodetic<double> g = GeodeticFromEcef(p, earth);
          const double radius = earth.equatorial_radius + h;
          double dlon = std::remainder(g.longitude - lon, 2.0 * M_PI);
          if (std::abs(lat_deg) == 90.0) dlon = 0.0;  // longitude undefined on the axis
          const double err =
              std::max({std::abs(g.altitude - h), radius * std::abs(g.latitude - lat),
                        radius * std::cos(lat) * std::abs(dlon)});
          EXPECT_LT(err, 1e-9) << lat_deg << " " << lon_deg << " " << h;
          worst = std::max(worst, err);
          // And back to the same position.
          const Vector3<double> p_back =
              EcefFromGeodetic(g.latitude, g.longitude, g.altitude, earth);
          EXPECT_LT((p_back - p).norm(), 4e-9);  // a few ulp of 7e6 m
        }
      }
    }
    std::printf("  round trip (%s): worst error %.2e m\n", earth.IsSphere() ? "sphere" : "WGS-84",
                worst);
  }
}

Eigen::Matrix3d JacobianOf(const Vector3<Jet8>& v) {
  Eigen::Matrix3d J;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) J(i, j) = v[i].v[j];
  return J;
}

// Jet Jacobians vs central differences. Forward map: step 1e-7 rad / 1 m; its truncation
// (δ²/6 relative) is ~1e-14 and round-off ε·|p|/δ ≈ 1.5e-2 m/rad against entries of ~6e6
// m/rad, i.e. ~3e-9 relative: tolerance 1e-7 of the Jacobian's largest entry per column.
// The inverse map's Jacobian must be the inverse of the forward one (chain rule, exact up
// to round-off: 1e-9).
TEST(EarthTest, JetDerivatives) {
  const EarthParams earth = Wgs84Earth();
  for (double lat_deg : {-70.0, 0.0, 33.0, 89.0}) {
    const double lat = lat_deg * kDeg;
    const double lon = 0.7;
    const double h = 12000.0;
    const Vector3<Jet8> pj = EcefFromGeodetic(Jet8(lat, 0), Jet8(lon, 1), Jet8(h, 2), earth);
    const Eigen::Matrix3d J = JacobianOf(pj);
    const double steps[3] = {1e-7, 1e-7, 1.0};
    for (int j = 0; j < 3; ++j) {
      Vector3<double> xp(lat, lon, h), xm(lat, lon, h);
      xp[j] += steps[j];
      xm[j] -= steps[j];
      const Vector3<double> fd = (EcefFromGeodetic(xp[0], xp[1], xp[2], earth) -
                                  EcefFromGeodetic(xm[0], xm[1], xm[2], earth)) /
                                 (2.0 * steps[j]);
      EXPECT_LT((J.col(j) - fd).norm(), 1e-7 * J.col(j).norm()) << lat_deg << " col " << j;
    }
    Vector3<Jet8> p_jet;
    for (int i = 0; i < 3; ++i) p_jet[i] = Jet8(pj[i].a, i);
    const Geodetic<Jet8> g = GeodeticFromEcef(p_jet, earth);
    Eigen::Matrix3d J_inv;
    for (int j = 0; j < 3; ++j) {
      J_inv(0, j) = g.latitude.v[j];
      J_inv(1, j) = g.longitude.v[j];
      J_inv(2, j) = g.altitude.v[j];
    }
    Eigen::Matrix3d scale = Eigen::Matrix3d::Identity();  // make rows dimensionless
    scale(0, 0) = scale(1, 1) = kA;
    EXPECT_LT((scale * J_inv * J * scale.inverse() - Eigen::Matrix3d::Identity()).norm(), 1e-9)
        << lat_deg;
  }
}

// On the spin axis the inverse map is singular for x and y (longitude undefined, latitude
// a cone): the derivatives must be finite, and d h/d z = ±1, d lat/d z = 0 exactly.
TEST(EarthTest, PoleDerivativesAreFinite) {
  const EarthParams earth = Wgs84Earth();
  for (double sign : {1.0, -1.0}) {
    const Vector3<Jet8> p(Jet8(0.0, 0), Jet8(0.0, 1), Jet8(sign * (kB + 500.0), 2));
    const Geodetic<Jet8> g = GeodeticFromEcef(p, earth);
    EXPECT_TRUE(IsFiniteScalar(g.latitude) && IsFiniteScalar(g.longitude) &&
                IsFiniteScalar(g.altitude));
    EXPECT_DOUBLE_EQ(g.latitude.a, sign * M_PI / 2.0);
    EXPECT_NEAR(g.altitude.a, 500.0, 1e-9);
    EXPECT_NEAR(g.altitude.v[2], sign, 1e-12);
    EXPECT_NEAR(g.latitude.v[2], 0.0, 1e-20);
    const Jet8 phi_c = GeocentricLatitude(p);
    EXPECT_TRUE(IsFiniteScalar(phi_c));
    EXPECT_DOUBLE_EQ(phi_c.a, sign * M_PI / 2.0);
  }
}

// On the surface tan φ_c = (1 − e²) tan φ (hand formula); equal on a sphere.
TEST(EarthTest, GeocentricLatitude) {
  const EarthParams earth = Wgs84Earth();
  const double e2 = earth.EccentricitySquared();
  for (double lat_deg : {-80.0, -45.0, 0.0, 10.0, 60.0}) {
    const double lat = lat_deg * kDeg;
    const double phi_c = GeocentricLatitude(EcefFromGeodetic(lat, 0.4, 0.0, earth));
    EXPECT_NEAR(phi_c, std::atan((1.0 - e2) * std::tan(lat)), 1e-14);
    const EarthParams sphere = SphericalEarth(6.0e6);
    EXPECT_NEAR(GeocentricLatitude(EcefFromGeodetic(lat, 0.4, 1.0e4, sphere)), lat, 1e-14);
  }
}

// R_EN: orthonormal with det +1; at (0, 0) North = +z, East = +y, Down = −x; its Down
// column is minus the ellipsoid normal ∂p/∂h and North is along ∂p/∂φ (via Jets).
TEST(EarthTest, RotationEcefFromNed) {
  const Matrix3<double> R0 = RotationEcefFromNed(0.0, 0.0);
  Matrix3<double> expected;
  expected << 0, 0, -1, 0, 1, 0, 1, 0, 0;
  EXPECT_LT((R0 - expected).norm(), 1e-15);
  const EarthParams earth = Wgs84Earth();
  for (double lat_deg : {-89.0, -20.0, 0.0, 47.0, 90.0}) {
    const double lat = lat_deg * kDeg;
    const double lon = -2.0;
    const Matrix3<double> R = RotationEcefFromNed(lat, lon);
    EXPECT_LT((R.transpose() * R - Matrix3<double>::Identity()).norm(), 1e-15);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
    const Vector3<Jet8> p = EcefFromGeodetic(Jet8(lat, 0), Jet8(lon), Jet8(300.0, 2), earth);
    Vector3<double> dp_dlat, dp_dh;
    for (int i = 0; i < 3; ++i) {
      dp_dlat[i] = p[i].v[0];
      dp_dh[i] = p[i].v[2];
    }
    EXPECT_LT((R.col(2) + dp_dh).norm(), 1e-14);
    EXPECT_LT((R.col(0) - dp_dlat.normalized()).norm(), 1e-14);
  }
}

// R_IE(t) = Rz(ωt): identity at t = 0; after a quarter turn the ECEF x axis is ECI y;
// dR_IE/dt = [ω ẑ×] R_IE (Jet derivative in t).
TEST(EarthTest, RotationEciFromEcef) {
  const double w = 7.292115e-5;
  EXPECT_LT((RotationEciFromEcef(0.0, w) - Matrix3<double>::Identity()).norm(), 1e-16);
  const Vector3<double> x_I = RotationEciFromEcef(M_PI / 2.0 / w, w) * Vector3<double>::UnitX();
  EXPECT_LT((x_I - Vector3<double>::UnitY()).norm(), 1e-15);
  const Matrix3<Jet8> Rj = RotationEciFromEcef(Jet8(1234.5, 0), w);
  Matrix3<double> R, Rdot;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      R(i, j) = Rj(i, j).a;
      Rdot(i, j) = Rj(i, j).v[0];
    }
  EXPECT_LT((Rdot - Skew(Vector3<double>(0, 0, w)) * R).norm(), 1e-18);
}

}  // namespace
}  // namespace sepsim::sim
