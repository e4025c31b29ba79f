#include "sim/propulsion/thruster.h"
#include "sim/core/default_scalars.h"

namespace sepsim::sim {

template <typename T>
T ThrusterThrust(const ThrusterModel<T>& thruster, const T& time) {
  if (!thruster.armed || thruster.thrust.x.empty()) return T(0.0);
  return thruster.thrust.Evaluate(T(time - thruster.fire_time));
}

template <typename T>
ThrustLoads<T> EvaluateThruster(const ThrusterModel<T>& thruster, const T& time) {
  return EvaluateThruster(thruster, time, thruster.armed, thruster.fire_time);
}

template <typename T>
ThrustLoads<T> EvaluateThruster(const ThrusterModel<T>& thruster, const T& time, bool armed,
                                const T& fire_time) {
  ThrustLoads<T> out;
  out.thrust = armed && !thruster.thrust.x.empty() ? thruster.thrust.Evaluate(T(time - fire_time))
                                                   : T(0.0);
  out.F_B = out.thrust * thruster.d_B;
  out.M_B = thruster.p_CgJ_B.cross(out.F_B);
  return out;
}

template <typename T>
T ThrusterImpulse(const ThrusterModel<T>& thruster) {
  if (thruster.thrust.x.empty()) return T(0.0);
  return thruster.thrust.Integral(T(thruster.thrust.x.back()));
}

#define SEPSIM_INSTANTIATE_THRUSTER(T)                                      \
  template T ThrusterThrust(const ThrusterModel<T>&, const T&);             \
  template ThrustLoads<T> EvaluateThruster(const ThrusterModel<T>&, const T&); \
  template ThrustLoads<T> EvaluateThruster(const ThrusterModel<T>&, const T&, bool, const T&); \
  template T ThrusterImpulse(const ThrusterModel<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_INSTANTIATE_THRUSTER)
#undef SEPSIM_INSTANTIATE_THRUSTER

}  // namespace sepsim::sim
