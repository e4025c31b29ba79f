// Gravitation models, from the flat-Earth constant to the J2–J4 zonal field.
//
// * Constant: g = g0 d̂, d̂ a fixed "down" unit vector (flat, non-rotating local frame).
// * Inverse square (point mass): g = −μ r / |r|³.
// * Zonal harmonics J2, J3, J4 of the potential
//     U = μ/r [1 − Σₙ Jₙ (a/r)ⁿ Pₙ(u)],  u = sinφ_c = z/r  (φ_c geocentric latitude),
//   whose gradient is, with r̂ = r/|r| and ẑ the spin axis,
//     g = −μ r̂/r² + Σₙ μ Jₙ (a/r)ⁿ / r² [((n+1) Pₙ(u) + u Pₙ'(u)) r̂ − Pₙ'(u) ẑ].
//   For n = 2 this is the NESC TM-2015-218675 form
//     ẍ = −μx/r³ [1 − 3J2 a² (5z² − r²)/(2r⁴)],  z̈ = −μz/r³ [1 − 3J2 a² (5z² − 3r²)/(2r⁴)].
//   The field is axisymmetric about z, so the same formula holds in ECI or ECEF
//   (z the spin axis); it is gravitation only — no centrifugal term.
//   Constants: J2 (WGS-84 / NESC) 1.08262982e-3; EGM96 J2 = 1.0826266836e-3,
//   J3 = −2.5326564853e-6, J4 = −1.6196215914e-6 (Jₙ = −√(2n+1) C̄ₙ₀;
//   ../shared/data/earth/wgs84_earth_constants.json).
// * Inverse square with centrifugal relief (first seed paper, Appendix B, Eq. B-3): the
//   scalar net downward acceleration along a planar trajectory over a non-rotating
//   spherical Earth,
//     g_alt = g0 (R0/(R0 + h))² − (V cos γ)² / (R0 + h),
//   with g0 = 32.169 ft/s² and R0 = 20.92e6 ft (the paper's mean geo-radius); V is the
//   speed and γ the flight-path angle. The second term is the centripetal acceleration of
//   flight along the curved Earth (the paper: ~2.9 ft/s² at 7,937 ft/s, γ = 11.5°).
//
// Every function returns the acceleration in the frame its position is expressed in.
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in gravity.cc.
#pragma once

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

/// Constant gravity g0 d̂.
/// @param g0 magnitude [m/s²]
/// @param down_unit direction of gravity, a unit vector (dim 3) in the caller's frame
/// @return acceleration [m/s²] (a constant of type T)
template <typename T>
Vector3<T> ConstantGravity(double g0, const Vector3<double>& down_unit);

/// Point-mass gravitation −μ r/|r|³ [m/s²] at p_EP [m] (dim 3) from the Earth's centre,
/// μ [m³/s²]. At p_EP = 0 (singular) it returns 0 with zero derivatives instead of NaN.
template <typename T>
Vector3<T> InverseSquareGravity(const Vector3<T>& p_EP, double mu);

/// Zonal gravitation field: μ, reference radius and J2…J4.
struct ZonalGravityParams {
  double mu = 3.986004418e14;  ///< [m³/s²] GM
  double radius = 6378137.0;   ///< [m] reference (equatorial) radius a
  double j2 = 1.08262982e-3;   ///< [-] (WGS-84 / NESC check-case value)
  double j3 = 0.0;             ///< [-]
  double j4 = 0.0;             ///< [-]
};

/// J2 only, with the NESC TM-2015-218675 (Table 73) constants.
ZonalGravityParams NescJ2Gravity();
/// EGM96 J2, J3, J4 with WGS-84 μ and a.
ZonalGravityParams Egm96ZonalGravity();

/// Zonal gravitation (point mass + J2 + J3 + J4; set a J to 0 to drop it) [m/s²] at
/// p_EP [m] (dim 3), z along the spin axis, ECI or ECEF. Returns 0 with zero derivatives
/// at p_EP = 0.
/// @pre |p_EP| well above 0 for a meaningful value (the series diverges inside the Earth's
///      centre region; it is exact outside the reference sphere).
template <typename T>
Vector3<T> ZonalGravity(const Vector3<T>& p_EP, const ZonalGravityParams& params);

/// Zonal potential U [m²/s²] (the function ZonalGravity is the gradient of). Exposed for
/// energy checks and tests. Returns 0 at p_EP = 0.
template <typename T>
T ZonalPotential(const Vector3<T>& p_EP, const ZonalGravityParams& params);

/// Appendix B constants: g0 = 32.169 ft/s², R0 = 20.92e6 ft, in SI.
struct CentrifugalReliefGravityParams {
  double g0 = 32.169 * 0.3048;       ///< [m/s²] gravity at R0 (GZERO)
  double radius = 20.92e6 * 0.3048;  ///< [m] mean geo-radius R0 (RZERO)
};

/// Net downward acceleration g_alt [m/s²] of Appendix B, Eq. B-3 (see file comment).
/// @param altitude h above the sphere of radius R0 [m]
/// @param speed V [m/s]
/// @param flight_path_angle γ [rad], positive climbing
/// @pre altitude > −R0.
template <typename T>
T CentrifugalReliefGravity(const T& altitude, const T& speed, const T& flight_path_angle,
                           const CentrifugalReliefGravityParams& params);

}  // namespace sepsim::sim
