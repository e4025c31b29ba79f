// Earth geometry: reference ellipsoid (WGS-84) or sphere, geodetic coordinates, the
// local North-East-Down frame and the Earth's rotation.
//
// Frames (Drake monogram notation): I = Earth-centred inertial (ECI), E = Earth-centred
// Earth-fixed (ECEF), N = local geodetic North-East-Down at a point. p_EP_E is the
// position of point P from the Earth's centre, expressed in E. The ECEF z axis is the
// spin axis; ECI and ECEF coincide at t = 0 (NESC TM-2015-218675 convention), so
//   R_IE(t) = Rz(ω t),   p_EP_I = R_IE(t) p_EP_E.
//
// Geodetic → ECEF (e² = f(2 − f), N = a / sqrt(1 − e² sin²φ)):
//   x = (N + h) cosφ cosλ,  y = (N + h) cosφ sinλ,  z = (N(1 − e²) + h) sinφ.
// ECEF → geodetic: Bowring's (1976) parametric-latitude iteration, a fixed number of
// passes (so Jets see a fixed, smooth sequence of operations):
//   β₀ = atan2(a z, b p),  φ = atan2(z + e'² b sin³β, p − e² a cos³β),
//   β  = atan2((1 − f) sinφ, cosφ),  …
// then h = p cosφ + z sinφ − a sqrt(1 − e² sin²φ), which is well conditioned at every
// latitude (no division by cosφ at the poles). Bowring, "Transformation from spatial to
// geographical coordinates", Survey Review 23 (1976) 323–327. Convergence is fast (one
// pass 7 mm, two 1.4e-9 m at 1000 km); three passes reach the double round-off floor,
// < 1e-9 m from −5 km to 1000 km (earth_test.cc).
//
// A sphere is the ellipsoid with f = 0: inverse_flattening = 0 (or ∞) selects it.
// WGS-84 constants: NIMA TR8350.2 (3rd ed., 2000), as in
// ../shared/data/earth/wgs84_earth_constants.json.
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in earth.cc.
#pragma once

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

/// Size, shape, rotation and gravitational parameter of the Earth model.
struct EarthParams {
  double equatorial_radius = 6378137.0;             ///< [m] semi-major axis a
  double inverse_flattening = 298.257223563;        ///< [-] 1/f; 0 or +∞ means a sphere
  double rotation_rate = 7.292115e-5;               ///< [rad/s] ω about the ECEF z axis
  double gravitational_parameter = 3.986004418e14;  ///< [m³/s²] μ = GM

  /// Flattening f [-] (0 for a sphere).
  double Flattening() const;
  /// First eccentricity squared e² = f (2 − f) [-].
  double EccentricitySquared() const;
  /// Polar radius b = a (1 − f) [m].
  double PolarRadius() const;
  bool IsSphere() const { return Flattening() == 0.0; }
};

/// WGS-84 ellipsoid, rotation rate and GM (NIMA TR8350.2).
EarthParams Wgs84Earth();

/// Sphere of radius `radius` [m] with the WGS-84 rotation rate and GM. The NESC
/// check-cases 4–5 use radius 6371007.1809 m (rotation_rate set to 0 for case 4).
EarthParams SphericalEarth(double radius);

/// Geodetic coordinates of a point.
template <typename T>
struct Geodetic {
  T latitude;   ///< [rad] geodetic latitude φ, in [−π/2, π/2]
  T longitude;  ///< [rad] longitude λ, in (−π, π]
  T altitude;   ///< [m] height h above the ellipsoid, along its normal
};

/// Position of P from the Earth's centre in ECEF.
/// @tparam T double or Jet8.
/// @param latitude  geodetic latitude φ [rad]
/// @param longitude longitude λ [rad]
/// @param altitude  height above the ellipsoid h [m]
/// @return p_EP_E [m] (dim 3)
template <typename T>
Vector3<T> EcefFromGeodetic(const T& latitude, const T& longitude, const T& altitude,
                            const EarthParams& earth);

/// Geodetic coordinates of p_EP_E [m] (dim 3). Accurate to < 1e-9 m in position for
/// heights from −5 km to 1000 km (tested), at every latitude including the poles.
/// On the spin axis the longitude is returned as 0 and the derivatives of latitude and
/// longitude with respect to x and y (direction-dependent there) as 0: finite, not NaN.
/// @pre |p_EP_E| is larger than ~0.1 a (the method is for points near the surface;
///      the Earth's centre itself is singular).
template <typename T>
Geodetic<T> GeodeticFromEcef(const Vector3<T>& p_EP_E, const EarthParams& earth);

/// Geocentric latitude atan2(z, sqrt(x² + y²)) [rad] of p_EP_E [m]; ±π/2 on the axis
/// (with zero derivative with respect to x and y there).
template <typename T>
T GeocentricLatitude(const Vector3<T>& p_EP_E);

/// R_EN: rotates vectors from the local geodetic NED frame at (latitude, longitude)
/// [rad] to ECEF, v_E = R_EN v_N. Columns are the North, East and Down unit vectors
/// expressed in ECEF. For a sphere geodetic and geocentric latitude coincide.
template <typename T>
Matrix3<T> RotationEcefFromNed(const T& latitude, const T& longitude);

/// R_IE(t) = Rz(ω t): rotates vectors from ECEF to ECI at time t [s] after the epoch at
/// which the two frames coincide; rotation_rate ω [rad/s].
template <typename T>
Matrix3<T> RotationEciFromEcef(const T& time, double rotation_rate);

}  // namespace sepsim::sim
