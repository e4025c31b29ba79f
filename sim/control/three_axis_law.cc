#include "sim/control/three_axis_law.h"

#include "sim/control/saturation.h"
#include "sim/core/default_scalars.h"

namespace sepsim::sim {

template <typename T>
typename ThreeAxisLaw<T>::States ThreeAxisLaw<T>::InitialState() const {
  States x;
  x << initial_deflection, initial_integral;
  return x;
}

template <typename T>
Vector3<T> ThreeAxisLaw<T>::Command(const AttitudeLawInputs<T>& in, const States& x) const {
  Vector3<T> c;
  for (int i = 0; i < 3; ++i) {
    const AxisLawGains<T>& g = axes[i];
    const T e = -(in.angle[i] + g.kr * in.rate[i]);
    c[i] = g.kd * (e + g.ki * x[3 + i]);
  }
  return c;
}

template <typename T>
typename ThreeAxisLaw<T>::States ThreeAxisLaw<T>::Derivative(const AttitudeLawInputs<T>& in,
                                                              const States& x) const {
  States xdot = States::Zero();
  if (!in.active) return xdot;
  const Vector3<T> c = Command(in, x);
  for (int i = 0; i < 3; ++i) {
    const AxisLawGains<T>& g = axes[i];
    // The follower's time constant is 1/K_s: u = K_s (c − δ).
    xdot[i] = RateLimitedFollowerRate(c[i], x[i], T(1.0 / g.servo_gain), g.rate_limit,
                                      g.min_deflection, g.max_deflection);
    xdot[3 + i] = -(in.angle[i] + g.kr * in.rate[i]);
  }
  return xdot;
}

template <typename T>
Vector3<T> ThreeAxisLaw<T>::Output(const AttitudeLawInputs<T>& in, const States& x) const {
  Vector3<T> d;
  for (int i = 0; i < 3; ++i)
    d[i] = ClampT(T(x[i]), axes[i].min_deflection, axes[i].max_deflection);
  return d;
}

template <typename T>
std::string ValidateThreeAxisLaw(const ThreeAxisLaw<T>& law) {
  static const char* kAxis[3] = {"roll", "pitch", "yaw"};
  for (int i = 0; i < 3; ++i) {
    const AxisLawGains<T>& g = law.axes[i];
    const std::string a = kAxis[i];
    if (!(ValueOf(g.rate_limit) > 0.0)) return a + ": rate limit must be > 0";
    if (!(ValueOf(g.servo_gain) > 0.0)) return a + ": servo gain must be > 0";
    if (!(ValueOf(g.min_deflection) <= ValueOf(law.initial_deflection[i]) &&
          ValueOf(law.initial_deflection[i]) <= ValueOf(g.max_deflection)))
      return a + ": need min deflection <= initial deflection <= max deflection";
  }
  return "";
}

#define SEPSIM_DEFINE_THREE_AXIS_LAW(T) \
  template struct ThreeAxisLaw<T>;  \
  template std::string ValidateThreeAxisLaw(const ThreeAxisLaw<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DEFINE_THREE_AXIS_LAW)
#undef SEPSIM_DEFINE_THREE_AXIS_LAW

}  // namespace sepsim::sim
