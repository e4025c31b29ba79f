#include "sim/control/controller.h"

#include <stdexcept>

#include "sim/core/default_scalars.h"
#include "sim/core/rotation.h"
#include "sim/core/rotation_vector.h"

namespace sepsim::sim {

template <typename T>
void EvaluateController(const ControllerModel<T>& c, bool active, const Matrix3<T>& R_WB,
                        const Vector3<T>& w_B, const AeroInputs<T>& air, const T* states,
                        ControllerData<T>* out) {
  out->active = active;
  // Senses after the accelerations (sim/dynamics: UpdateAccelerationLimit).
  if (c.law == ControllerProblem::Law::kAccelerationLimit) return;
  if (c.law == ControllerProblem::Law::kThreeAxis) {
    using States = typename ThreeAxisLaw<T>::States;
    const States x = Eigen::Map<const States>(states);
    AttitudeLawInputs<T>& in = out->attitude;
    // θ: the rotation vector of B relative to the reference (three_axis_law.h).
    in.angle = RotationVectorFromRotation(Matrix3<T>(c.R_WRef.transpose() * R_WB));
    in.rate = w_B;
    in.active = active;
    out->deflection = c.three_axis.Output(in, x);
    for (int i = 0; i < 3; ++i) out->error[i] = -(in.angle[i] + c.three_axis.axes[i].kr * in.rate[i]);
    return;
  }
  PdElevonInputs<T>& in = out->pd_in;
  in.alpha = air.alpha;
  in.q = w_B[1];
  in.active = active;
  typename PdElevonLaw<T>::States x = c.pd.InitialState();
  if (c.pd.StateSize() == 1) x[0] = states[0];
  out->deflection = Vector3<T>(T(0.0), c.pd.Output(in, x), T(0.0));
  out->error = Vector3<T>(T(0.0), T(c.pd.alpha_cmd - in.alpha), T(0.0));
}

template <typename T>
void ControllerRates(const ControllerModel<T>& c, const ControllerData<T>& d, const T* states,
                     T* rates) {
  if (c.law == ControllerProblem::Law::kThreeAxis) {
    using States = typename ThreeAxisLaw<T>::States;
    const States x = Eigen::Map<const States>(states);
    const States xdot = c.three_axis.Derivative(d.attitude, x);
    for (int i = 0; i < ThreeAxisLaw<T>::kStateSize; ++i) rates[i] = xdot[i];
    return;
  }
  if (c.law == ControllerProblem::Law::kAccelerationLimit || c.pd.StateSize() == 0) return;
  typename PdElevonLaw<T>::States x;
  x[0] = states[0];
  rates[0] = c.pd.Derivative(d.pd_in, x)[0];
}

template <typename T>
void ControllerInitialStates(const ControllerModel<T>& c, T* states) {
  if (c.law == ControllerProblem::Law::kThreeAxis) {
    const typename ThreeAxisLaw<T>::States x0 = c.three_axis.InitialState();
    for (int i = 0; i < ThreeAxisLaw<T>::kStateSize; ++i) states[i] = x0[i];
  } else if (c.law == ControllerProblem::Law::kPdElevon && c.pd.StateSize() == 1) {
    states[0] = c.pd.InitialState()[0];
  }
}

template <typename T>
ControllerModel<T> BuildController(const ControllerProblem& cp, const BodyProblem& body,
                                   const Parameters<T>& P) {
  ControllerModel<T> m;
  m.name = cp.name;
  m.law = cp.law;
  m.effector = cp.effector;
  const std::string p = "control." + cp.name;
  auto surface_index = [&](const std::string& name) {
    if (name.empty()) return -1;
    for (size_t i = 0; i < body.aero.controls.size(); ++i)
      if (body.aero.controls[i] == name) return static_cast<int>(i);
    throw std::invalid_argument(p + ".surfaces: body '" + body.name +
                                "' has no aero control '" + name + "'");
  };
  if (cp.law == ControllerProblem::Law::kThreeAxis) {
    static const char* kAxis[3] = {"roll", "pitch", "yaw"};
    for (int i = 0; i < 3; ++i) {
      const AxisGainsProblem& a = cp.axes[i];
      const std::string ap = p + "." + kAxis[i];
      AxisLawGains<T>& g = m.three_axis.axes[i];
      g.kd = P.Get(ap + ".kd", a.kd);
      g.kr = P.Get(ap + ".kr", a.kr);
      g.ki = P.Get(ap + ".ki", a.ki);
      g.servo_gain = P.Get(ap + ".servo_gain", a.servo_gain);
      g.rate_limit = P.Get(ap + ".rate_limit", a.rate_limit);
      g.min_deflection = P.Get(ap + ".min", a.min_deflection);
      g.max_deflection = P.Get(ap + ".max", a.max_deflection);
      m.three_axis.initial_deflection[i] = P.Get(ap + ".initial", a.initial_deflection);
    }
    const std::string e = ValidateThreeAxisLaw(m.three_axis);
    if (!e.empty()) throw std::invalid_argument(p + ": " + e);
    if (cp.effector == ControllerProblem::Effector::kSurfaces)
      for (int i = 0; i < 3 && i < static_cast<int>(cp.surfaces.size()); ++i)
        m.surface[i] = surface_index(cp.surfaces[i]);
  } else if (cp.law == ControllerProblem::Law::kAccelerationLimit) {
    m.acceleration_limit.a_max = P.Get(p + ".a_max", cp.acceleration_limit);
    const std::string e = ValidateAccelerationLimitLaw(m.acceleration_limit);
    if (!e.empty()) throw std::invalid_argument(p + ": " + e);
  } else {
    PdElevonLaw<T>& l = m.pd;
    l.k_alpha = P.Get(p + ".k_alpha", cp.k_alpha);
    l.k_q = P.Get(p + ".k_q", cp.k_q);
    l.alpha_cmd = P.Get(p + ".alpha_cmd", cp.alpha_cmd);
    l.bias = P.Get(p + ".bias", cp.bias);
    l.min_deflection = P.Get(p + ".min", cp.min_deflection);
    l.max_deflection = P.Get(p + ".max", cp.max_deflection);
    l.held_deflection = P.Get(p + ".held", cp.held_deflection);
    l.actuator_time_constant = P.Get(p + ".actuator.time_constant", cp.actuator_time_constant);
    l.actuator_rate_limit = P.Get(p + ".actuator.rate_limit", cp.actuator_rate_limit);
    const std::string e = ValidatePdElevonLaw(l);
    if (!e.empty()) throw std::invalid_argument(p + ": " + e);
    if (cp.effector == ControllerProblem::Effector::kSurfaces && !cp.surfaces.empty())
      m.surface[1] = surface_index(cp.surfaces[0]);
  }
  m.reference_from_initial = cp.reference_from_initial;
  if (!cp.reference_from_initial)
    for (int i = 0; i < 3; ++i)
      m.reference_euler[i] = P.Get(Path(p + ".reference", i), cp.reference_euler[i]);
  return m;
}

#define SEPSIM_INSTANTIATE_CONTROLLER(T)                                                        \
  template void EvaluateController(const ControllerModel<T>&, bool, const Matrix3<T>&,          \
                                   const Vector3<T>&, const AeroInputs<T>&, const T*,           \
                                   ControllerData<T>*);                                         \
  template void ControllerRates(const ControllerModel<T>&, const ControllerData<T>&, const T*,  \
                                T*);                                                            \
  template void ControllerInitialStates(const ControllerModel<T>&, T*);                         \
  template ControllerModel<T> BuildController(const ControllerProblem&, const BodyProblem&,     \
                                              const Parameters<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_INSTANTIATE_CONTROLLER)
#undef SEPSIM_INSTANTIATE_CONTROLLER

}  // namespace sepsim::sim
