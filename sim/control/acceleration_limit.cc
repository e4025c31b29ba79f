#include "sim/control/acceleration_limit.h"

#include <cmath>

namespace sepsim::sim {

template <typename T>
T AccelerationLimitLaw<T>::Command(const T& level, const T& sensed, const T& max_level) const {
  // τ a_max / a_s ≥ τ_max (also a_s = 0): the limit asks for no less than the maximum.
  if (ValueOf(level) * ValueOf(a_max) >= ValueOf(max_level) * ValueOf(sensed)) return max_level;
  return level * a_max / sensed;
}

template <typename T>
std::string ValidateAccelerationLimitLaw(const AccelerationLimitLaw<T>& law) {
  const double a = ValueOf(law.a_max);
  if (!(a > 0.0) || !std::isfinite(a)) return "a_max must be positive";
  return "";
}

#define SEPSIM_DEFINE_ACCELERATION_LIMIT(T) \
  template struct AccelerationLimitLaw<T>;  \
  template std::string ValidateAccelerationLimitLaw(const AccelerationLimitLaw<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DEFINE_ACCELERATION_LIMIT)
#undef SEPSIM_DEFINE_ACCELERATION_LIMIT

}  // namespace sepsim::sim
