// Atmosphere models: U.S. Standard Atmosphere 1976 (−5 to 86 km) and the first seed
// paper's exponential atmosphere (Appendix B).
//
// U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562, NASA-TM-X-74335), lower atmosphere.
// The standard's equations are evaluated, not its tables:
//   geopotential altitude   H = r0 Z / (r0 + Z),  r0 = 6356766 m           (Eq. 18)
//   molecular-scale temp.   T_M = T_b + L_b (H − H_b)                       (Eq. 23)
//   pressure, L_b ≠ 0       P = P_b [T_b / T_M]^(g0' M0 / (R* L_b))          (Eq. 33a)
//   pressure, L_b = 0       P = P_b exp(−g0' M0 (H − H_b) / (R* T_b))        (Eq. 33b)
//   density                 ρ = P M0 / (R* T_M)                              (Eq. 42)
//   speed of sound          a = sqrt(γ R* T_M / M0)                          (Eq. 50)
//   kinetic temperature     T = T_M (M / M0)                                 (Eq. 21)
// with the seven layers of Table 4 (H_b = 0, 11, 20, 32, 47, 51, 71, 84.852 km;
// L_b = −6.5, 0, +1, +2.8, 0, −2.8, −2.0 K/km), g0' = 9.80665 m²/(s² m'),
// R* = 8314.32 J/(kmol K), M0 = 28.9644 kg/kmol, γ = 1.4, T_0 = 288.15 K,
// P_0 = 101325 Pa. P_b is chained from P_0 through the layers. M/M0 = 1 below 80 km
// geometric and follows Table 8 (linear interpolation in Z at its 0.5 km points,
// 1.000000 at 80 km to 0.999579 at 86 km) above; only the kinetic temperature needs it —
// ρ and a depend on T/M = T_M/M0, as in the published Table I (86 km: 186.87 K kinetic,
// 186.946 K molecular). Layer selection reads the value of H only; T flows through the
// equations of the selected layer, so derivatives are the one-sided ones of that layer.
//
// Outside −5…86 km geometric the caller chooses (Us1976Options): clamp to the nearest
// end (derivative 0 with respect to altitude), or extrapolate — below −5 km the first
// layer's law continues; above 86 km an isothermal layer at the 86 km temperature with
// hydrostatic pressure (a guard, not the standard's upper atmosphere: at 100 km it gives
// ρ within ~4 % of Table I). `in_range` reports whether the altitude was inside.
//
// Exponential atmosphere (first seed paper, Appendix B, Eq. B-7):
//   ρ = ρ0 exp(−(h − h0)/H_s),  H_s = 23,800 ft = 7254.24 m,
// isothermal at T (default T = g0 H_s / R = 247.8 K, for which p = ρ R T is exactly
// hydrostatic, dp/dh = −ρ g0), p = ρ R T, a = sqrt(γ R T). The paper matches the
// dynamic pressure q0 at the start: ρ0 = 2 q0 / V0² (ReferenceDensityForDynamicPressure).
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in atmosphere.cc.
#pragma once

#include "sim/core/scalar.h"

namespace sepsim::sim {

/// Thermodynamic state of the air at a point.
template <typename T>
struct AtmosphereState {
  T density;         ///< [kg/m³]
  T pressure;        ///< [Pa]
  T temperature;     ///< [K] kinetic temperature
  T speed_of_sound;  ///< [m/s]
};

/// What Us1976 does outside its −5…86 km geometric domain.
enum class Us1976OutOfRange {
  kClamp,        ///< evaluate at the nearest end of the domain (zero altitude derivative)
  kExtrapolate,  ///< first layer below −5 km; isothermal hydrostatic layer above 86 km
};

inline constexpr double kUs1976MinAltitude = -5000.0;  ///< [m] geometric
inline constexpr double kUs1976MaxAltitude = 86000.0;  ///< [m] geometric

/// U.S. Standard Atmosphere 1976 (see file comment).
/// @tparam T double or Jet8.
/// @param geometric_altitude Z above mean sea level [m]
/// @param out_of_range policy outside −5…86 km
/// @param in_range if not null, set to whether Z was inside −5…86 km
template <typename T>
AtmosphereState<T> Us1976(const T& geometric_altitude,
                          Us1976OutOfRange out_of_range = Us1976OutOfRange::kClamp,
                          bool* in_range = nullptr);

/// Geopotential altitude H = r0 Z/(r0 + Z) [m'] of geometric altitude Z [m], r0 = 6356766 m.
template <typename T>
T GeopotentialAltitude(const T& geometric_altitude);

/// Specific gas constant of air R*/M0 [J/(kg K)] of the 1976 standard (287.0531…).
inline constexpr double kAirGasConstant = 8314.32 / 28.9644;
inline constexpr double kStandardGravity = 9.80665;                ///< [m/s²] g0
inline constexpr double kAppendixBScaleHeight = 23800.0 * 0.3048;  ///< [m] 23,800 ft

/// Parameters of the exponential atmosphere (Appendix B, Eq. B-7).
struct ExponentialAtmosphereParams {
  double reference_density = 1.225;             ///< [kg/m³] ρ0 at reference_altitude
  double reference_altitude = 0.0;              ///< [m] h0
  double scale_height = kAppendixBScaleHeight;  ///< [m] H_s
  /// [K] isothermal temperature; the default makes p = ρRT hydrostatic (g0 H_s / R).
  double temperature = kStandardGravity * kAppendixBScaleHeight / kAirGasConstant;
  double gas_constant = kAirGasConstant;  ///< [J/(kg K)] R
  double ratio_of_specific_heats = 1.4;   ///< [-] γ
};

/// Exponential atmosphere state (Appendix B, Eq. B-7).
/// @tparam T double or Jet8.
/// @param altitude h [m], on the same datum as params.reference_altitude
/// @param params ρ0 [kg/m³], h0 [m], H_s [m], T [K], R [J/(kg K)], γ [-]
template <typename T>
AtmosphereState<T> ExponentialAtmosphere(const T& altitude,
                                         const ExponentialAtmosphereParams& params);

/// ρ0 = 2 q0 / V0² [kg/m³] that gives dynamic pressure q0 [Pa] at speed V0 [m/s].
/// @pre speed > 0.
double ReferenceDensityForDynamicPressure(double dynamic_pressure, double speed);

}  // namespace sepsim::sim
