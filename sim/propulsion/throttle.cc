#include "sim/propulsion/throttle.h"

#include "sim/control/saturation.h"
#include "sim/core/default_scalars.h"

namespace sepsim::sim {

template <typename T>
T ThrottleSchedule<T>::Command(const T& time) const {
  return CommandFrom(time, true, start_time);
}

template <typename T>
T ThrottleSchedule<T>::LevelRate(const T& time, const T& level) const {
  return LevelRateFrom(time, level, true, start_time);
}

template <typename T>
T ThrottleSchedule<T>::CommandFrom(const T& time, bool started, const T& start) const {
  if (!started || ValueOf(time) < ValueOf(start) || command.x.empty()) return initial_level;
  return command.Evaluate(T(time - start));
}

template <typename T>
T ThrottleSchedule<T>::LevelRateFrom(const T& time, const T& level, bool started,
                                     const T& start) const {
  return RateLimitedFollowerRate(CommandFrom(time, started, start), level, time_constant,
                                 rate_limit, min_level, max_level);
}

template <typename T>
std::string ValidateThrottleSchedule(const ThrottleSchedule<T>& s) {
  if (!s.command.x.empty()) {
    const std::string e = ValidatePiecewiseLinear(s.command);
    if (!e.empty()) return "throttle command table: " + e;
  }
  if (!(ValueOf(s.rate_limit) > 0.0)) return "throttle rate limit must be > 0";
  if (!(ValueOf(s.time_constant) > 0.0)) return "throttle time constant must be > 0";
  if (!(ValueOf(s.min_level) >= 0.0 && ValueOf(s.min_level) <= ValueOf(s.initial_level) &&
        ValueOf(s.initial_level) <= ValueOf(s.max_level)))
    return "throttle levels must satisfy 0 <= min <= initial <= max";
  return "";
}

#define SEPSIM_DEFINE_THROTTLE_SCHEDULE(T) \
  template struct ThrottleSchedule<T>;  \
  template std::string ValidateThrottleSchedule(const ThrottleSchedule<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DEFINE_THROTTLE_SCHEDULE)
#undef SEPSIM_DEFINE_THROTTLE_SCHEDULE

}  // namespace sepsim::sim
