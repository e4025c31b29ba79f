#include "sim/propulsion/engine.h"

#include <cmath>
#include <string>

#include "sim/core/default_scalars.h"
#include "sim/core/rotation.h"

namespace sepsim::sim {

template <typename T>
T CutoffFactor(const CutoffModel<T>& cutoff, const T& time) {
  using std::exp;
  const T s = time - cutoff.cutoff_time;
  if (cutoff.kind == CutoffModel<T>::Kind::kNone || ValueOf(s) <= 0.0) return T(1.0);
  if (cutoff.kind == CutoffModel<T>::Kind::kExponential) return exp(-s / cutoff.time_constant);
  const T m = T(1.0) - s / cutoff.time_constant;
  return ValueOf(m) > 0.0 ? m : T(0.0);
}

template <typename T>
T EngineThrust(const EngineModel<T>& engine, const EngineInputs<T>& in) {
  const T f = CutoffFactor(engine.cutoff, in.time) *
              (engine.vacuum_thrust * in.throttle - in.ambient_pressure * engine.exit_area);
  return ValueOf(f) > 0.0 ? f : T(0.0);
}

template <typename T>
ThrustLoads<T> EvaluateEngine(const EngineModel<T>& engine, const EngineInputs<T>& in) {
  ThrustLoads<T> out;
  out.thrust = EngineThrust(engine, in);
  const Vector3<T> d_B = RotZ(in.gimbal_yaw) * (RotY(in.gimbal_pitch) * engine.d0_B);
  out.F_B = (T(static_cast<double>(engine.count)) * out.thrust) * d_B;
  out.M_B = engine.p_CgE_B.cross(out.F_B);
  return out;
}

template <typename T>
std::string ValidateEngine(const EngineModel<T>& engine) {
  if (ValueOf(engine.vacuum_thrust) < 0.0) return "vacuum thrust < 0";
  if (ValueOf(engine.exit_area) < 0.0) return "nozzle exit area < 0";
  if (engine.count < 1) return "number of engines < 1";
  if (std::abs(ValueOf(engine.d0_B.norm()) - 1.0) > 1e-9) return "thrust direction not a unit vector";
  if (engine.cutoff.kind != CutoffModel<T>::Kind::kNone && !(ValueOf(engine.cutoff.time_constant) > 0.0))
    return "cutoff time constant must be > 0";
  return "";
}

#define SEPSIM_INSTANTIATE_ENGINE(T)                                             \
  template T CutoffFactor(const CutoffModel<T>&, const T&);                      \
  template T EngineThrust(const EngineModel<T>&, const EngineInputs<T>&);        \
  template ThrustLoads<T> EvaluateEngine(const EngineModel<T>&, const EngineInputs<T>&); \
  template std::string ValidateEngine(const EngineModel<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_INSTANTIATE_ENGINE)
#undef SEPSIM_INSTANTIATE_ENGINE

}  // namespace sepsim::sim
