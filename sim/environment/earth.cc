#include "sim/environment/earth.h"

#include <cmath>

#include "sim/core/default_scalars.h"
#include "sim/core/rotation.h"

namespace sepsim::sim {
namespace {

// Bowring passes. Measured worst round-trip error from −5 km to 1000 km (earth_test.cc):
// one pass 6.7e-3 m, two 1.4e-9 m, three 9.3e-10 m = one ulp of 6.4e6 m (round-off floor).
constexpr int kBowringPasses = 3;

}  // namespace

double EarthParams::Flattening() const {
  if (inverse_flattening == 0.0 || std::isinf(inverse_flattening)) return 0.0;
  return 1.0 / inverse_flattening;
}

double EarthParams::EccentricitySquared() const {
  const double f = Flattening();
  return f * (2.0 - f);
}

double EarthParams::PolarRadius() const { return equatorial_radius * (1.0 - Flattening()); }

EarthParams Wgs84Earth() { return EarthParams{}; }

EarthParams SphericalEarth(double radius) {
  EarthParams earth;
  earth.equatorial_radius = radius;
  earth.inverse_flattening = 0.0;
  return earth;
}

template <typename T>
Vector3<T> EcefFromGeodetic(const T& latitude, const T& longitude, const T& altitude,
                            const EarthParams& earth) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const double a = earth.equatorial_radius;
  const double e2 = earth.EccentricitySquared();
  const T sin_lat = sin(latitude);
  const T cos_lat = cos(latitude);
  // Prime-vertical radius of curvature N; 1 − e² sin²φ ≥ 1 − e² > 0, so sqrt is safe.
  const T n = a / sqrt(T(1.0) - e2 * sin_lat * sin_lat);
  const T r_xy = (n + altitude) * cos_lat;
  return Vector3<T>(r_xy * cos(longitude), r_xy * sin(longitude),
                    (n * (1.0 - e2) + altitude) * sin_lat);
}

template <typename T>
Geodetic<T> GeodeticFromEcef(const Vector3<T>& p_EP_E, const EarthParams& earth) {
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const double a = earth.equatorial_radius;
  const double f = earth.Flattening();
  const double b = earth.PolarRadius();
  const double e2 = earth.EccentricitySquared();
  const double ep2 = e2 / (1.0 - e2);  // second eccentricity squared e'²
  const T& x = p_EP_E[0];
  const T& y = p_EP_E[1];
  const T& z = p_EP_E[2];
  // Distance from the spin axis; SafeNorm keeps its derivative finite on the axis.
  const T p = SafeNorm(Vector3<T>(x, y, T(0.0)));

  T beta = atan2(a * z, b * p);  // parametric (reduced) latitude, first guess
  T latitude = beta;
  for (int i = 0; i < kBowringPasses; ++i) {
    const T sb = sin(beta);
    const T cb = cos(beta);
    latitude = atan2(z + (ep2 * b) * sb * sb * sb, p - (e2 * a) * cb * cb * cb);
    beta = atan2((1.0 - f) * sin(latitude), cos(latitude));
  }
  const T sin_lat = sin(latitude);
  const T cos_lat = cos(latitude);
  const T altitude = p * cos_lat + z * sin_lat - a * sqrt(T(1.0) - e2 * sin_lat * sin_lat);

  // atan2(0, 0) has a 0/0 derivative: on the axis the longitude is conventionally 0.
  const bool on_axis = ValueOf(x) == 0.0 && ValueOf(y) == 0.0;
  const T longitude = on_axis ? T(0.0) : T(atan2(y, x));
  return Geodetic<T>{latitude, longitude, altitude};
}

template <typename T>
T GeocentricLatitude(const Vector3<T>& p_EP_E) {
  using std::atan2;
  const T p = SafeNorm(Vector3<T>(p_EP_E[0], p_EP_E[1], T(0.0)));
  return atan2(p_EP_E[2], p);
}

template <typename T>
Matrix3<T> RotationEcefFromNed(const T& latitude, const T& longitude) {
  using std::cos;
  using std::sin;
  const T sl = sin(latitude);
  const T cl = cos(latitude);
  const T so = sin(longitude);
  const T co = cos(longitude);
  Matrix3<T> R_EN;
  // Columns: North, East, Down unit vectors expressed in ECEF.
  R_EN << -sl * co, -so, -cl * co, -sl * so, co, -cl * so, cl, T(0.0), -sl;
  return R_EN;
}

template <typename T>
Matrix3<T> RotationEciFromEcef(const T& time, double rotation_rate) {
  return RotZ<T>(rotation_rate * time);
}

#define SEPSIM_EARTH_INSTANTIATE(T)                                                          \
  template Vector3<T> EcefFromGeodetic<T>(const T&, const T&, const T&, const EarthParams&); \
  template Geodetic<T> GeodeticFromEcef<T>(const Vector3<T>&, const EarthParams&);           \
  template T GeocentricLatitude<T>(const Vector3<T>&);                                       \
  template Matrix3<T> RotationEcefFromNed<T>(const T&, const T&);                            \
  template Matrix3<T> RotationEciFromEcef<T>(const T&, double);

SEPSIM_FOR_EACH_SCALAR(SEPSIM_EARTH_INSTANTIATE)
#undef SEPSIM_EARTH_INSTANTIATE

}  // namespace sepsim::sim
