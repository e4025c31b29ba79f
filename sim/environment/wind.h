// Wind: velocity of the air mass over the Earth, in local NED axes, as a steady part plus
// a linear shear with altitude:
//   v_air_N(h) = v_steady_N + shear_N (h − h_ref).
// v_air_N is where the air is GOING (the velocity of an air parcel relative to the
// Earth), not the meteorological "from" direction. The air-relative velocity of a
// vehicle is v_rel_N = v_vehicle_N − v_air_N (Earth-relative vehicle velocity).
//
// Meteorological form (MeteorologicalWind): a wind of speed s(h) = s_ref + s' (h − h_ref)
// blowing FROM azimuth ψ (clockwise from north) moves the air toward ψ + π:
//   v_air_N = −s(h) (cos ψ, sin ψ, 0).
// NESC TM-2015-218675 check-case 7: 20 ft/s from the west (ψ = 270°), i.e. air moving
// east at 20 ft/s. Case 8: (0.003 h[ft] − 20) ft/s from the west, i.e. east component
// v_E = 0.003 h − 20 ft/s = 0.003 [1/s] h[m] − 6.096 m/s (the shear 0.003 (ft/s)/ft is
// 0.003 1/s in any length unit); 70 ft/s east at 30,000 ft, negative (air moving west)
// below 6,667 ft. Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in wind.cc.
#pragma once

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

struct WindParams {
  Vector3<double> steady_N = Vector3<double>::Zero();  ///< [m/s] air velocity at h_ref, NED
  Vector3<double> shear_N = Vector3<double>::Zero();   ///< [1/s] d v_air_N / dh
  double reference_altitude = 0.0;                     ///< [m] h_ref
};

/// Wind blowing FROM azimuth `from_azimuth` [rad, clockwise from north] with horizontal
/// speed speed_ref [m/s] at reference_altitude [m] and speed gradient shear [1/s].
WindParams MeteorologicalWind(double speed_ref, double from_azimuth, double shear = 0.0,
                              double reference_altitude = 0.0);

/// Air velocity v_air_N [m/s] (dim 3, NED, relative to the Earth) at altitude h [m].
template <typename T>
Vector3<T> WindVelocityNed(const T& altitude, const WindParams& wind);

}  // namespace sepsim::sim
