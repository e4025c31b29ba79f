#include "sim/environment/wind.h"
#include "sim/core/default_scalars.h"

#include <cmath>

namespace sepsim::sim {

WindParams MeteorologicalWind(double speed_ref, double from_azimuth, double shear,
                              double reference_altitude) {
  // The air moves toward from_azimuth + π.
  const Vector3<double> toward_N(-std::cos(from_azimuth), -std::sin(from_azimuth), 0.0);
  WindParams wind;
  wind.steady_N = speed_ref * toward_N;
  wind.shear_N = shear * toward_N;
  wind.reference_altitude = reference_altitude;
  return wind;
}

template <typename T>
Vector3<T> WindVelocityNed(const T& altitude, const WindParams& wind) {
  const T dh = altitude - wind.reference_altitude;
  Vector3<T> v_air_N;
  for (int i = 0; i < 3; ++i) v_air_N[i] = wind.steady_N[i] + wind.shear_N[i] * dh;
  return v_air_N;
}

#define SEPSIM_DEFINE_WIND(T) template Vector3<T> WindVelocityNed<T>(const T&, const WindParams&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DEFINE_WIND)
#undef SEPSIM_DEFINE_WIND

}  // namespace sepsim::sim
