// Definitions of MultibodySystem<T>; included by one .cc per scalar type.
#pragma once

#include <cmath>
#include <sstream>

#include "sim/core/rotation.h"
#include "sim/dynamics/environment_eval.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/mechanics/joint_reactions.h"
#include "sim/dynamics/clearance_channels_impl.h"  // [geometry] RecontactArmed

namespace sepsim::sim {

template <typename T>
RhsStatus EvaluateBody(const Model<T>& model, int b, const T& t, const VectorX<T>& x,
                       Data<T>* data) {
  using std::atan2;
  using std::asin;
  const BodyModel<T>& body = model.bodies[b];
  BodyData<T>& bd = data->bodies[b];
  const int o = model.BodyOffset(b);
  const Vector3<T> p_W = x.template segment<3>(o);
  const Vector3<T> v_W = x.template segment<3>(o + 3);
  const Vector4<T> q_WB = x.template segment<4>(o + 6);
  const Vector3<T> w_B = x.template segment<3>(o + 10);

  // 1–2. Kinematics and environment at the body.
  bd.R_WB = RotationFromQuaternion(q_WB);
  EvaluateEnvironment(model.env, t, p_W, v_W, &bd);

  // 3. Air data. Rates relative to the air mass: the atmosphere turns with the Earth.
  const Vector3<T> v_air_W = bd.v_rel_W - bd.wind_W;
  AeroInputs<T>& in = bd.aero_in;
  in.v_air_B = bd.R_WB.transpose() * v_air_W;
  const Vector3<T> w_E_W(T(0.0), T(0.0), T(model.env.earth.rotation_rate));
  in.w_air_B = w_B - bd.R_WB.transpose() * w_E_W;
  in.airspeed = SafeNorm(in.v_air_B);
  in.qbar = T(0.5) * bd.density * in.airspeed * in.airspeed;
  in.mach = in.airspeed / bd.speed_of_sound;
  const T uw2 = in.v_air_B[0] * in.v_air_B[0] + in.v_air_B[2] * in.v_air_B[2];
  // α, β are undefined at rest; zero them there (q̄ = 0 too) so derivatives stay finite.
  in.alpha = ValueOf(uw2) > 0.0 ? T(atan2(in.v_air_B[2], in.v_air_B[0])) : T(0.0);
  in.beta = ValueOf(in.airspeed) > 0.0 ? T(asin(Clamp(T(in.v_air_B[1] / in.airspeed), -1.0, 1.0)))
                                       : T(0.0);

  // 4. Loads: aerodynamics.
  bd.F_aero_B.setZero();
  bd.M_aero_B.setZero();
  if (body.aero.enabled) {
    bd.aero_coeff = EvaluateConstantAero(body.aero, body.aero_ref, in);
    AeroLoads(bd.aero_coeff, body.aero_ref, in.qbar, &bd.F_aero_B, &bd.M_aero_B);
  } else if (body.aero_db.enabled) {  // [aero database] table / DAVE-ML model
    in.altitude = bd.altitude;
    bd.aero_coeff = AeroCoefficients<T>();
    const AeroStatus s = EvaluateDatabaseAero(body.aero_db, body.aero_ref, in, &bd.aero_ws, &bd.aero_coeff);
    if (!s.ok) return RhsStatus{false, "body '" + body.name + "' aerodynamics: " + s.message};
    AeroLoads(bd.aero_coeff, body.aero_ref, in.qbar, &bd.F_aero_B, &bd.M_aero_B);
  }
  // 4b. [propulsion] engines (ambient pressure of step 2, throttle level from its state)
  //     and thrusters, after aerodynamics.
  const BodyPropulsionModel<T>& prop = body.propulsion;
  if (!prop.empty()) {
    const T level = prop.throttle_state >= 0 ? T(x[prop.throttle_state]) : T(1.0);
    EvaluateBodyPropulsion(prop, t, level, bd.pressure, &bd.propulsion);
  }
  bd.F_total_W = bd.R_WB * (prop.empty() ? bd.F_aero_B : Vector3<T>(bd.F_aero_B + bd.propulsion.F_B));
  bd.M_total_B = prop.empty() ? bd.M_aero_B : Vector3<T>(bd.M_aero_B + bd.propulsion.M_B);
  return RhsStatus{};
}

template <typename T>
MultibodySystem<T>::MultibodySystem(const Model<T>& model)
    : model_(model), data_(model) {
  trajectory_.channels = ModelChannels(model);
  channel_buffer_.resize(trajectory_.channels.size());
  for (const EventModel& e : model.events) {
    EventSpec spec;
    spec.name = e.name;
    spec.direction = e.direction;
    event_specs_.push_back(spec);
  }
  // [mechanics] one rising event function per joint release/switch condition, after the
  // model's events; conditions that already hold at the start apply at once.
  for (const JointEventRef& e : model.mechanism.events) {
    EventSpec spec;
    spec.name = e.name;
    spec.direction = EventDirection::kRising;
    event_specs_.push_back(spec);
  }
  if (!model.mechanism.joints.empty() && model.x0.size() == model.StateSize())
    SettleJoints(model.start_time, model.x0, {});
}

template <typename T>
RhsStatus EvaluateAccelerations(const Model<T>& model, const T& t, const VectorX<T>& x,
                                Data<T>* data) {
  const int n = static_cast<int>(model.bodies.size());
  for (int b = 0; b < n; ++b) {
    RhsStatus s = EvaluateBody(model, b, t, x, data);
    if (!s.ok) return s;
  }
  // 5. Newton–Euler per body, without joint reactions.
  for (int b = 0; b < n; ++b) {
    const BodyModel<T>& body = model.bodies[b];
    BodyData<T>& bd = data->bodies[b];
    const Vector3<T> w_B = x.template segment<3>(model.BodyOffset(b) + 10);
    bd.a_W = bd.F_total_W / body.mass + bd.g_W;
    const Vector3<T> h_B = body.I_B * w_B;
    bd.alpha_B = body.I_inv_B * (bd.M_total_B - w_B.cross(h_B));
  }
  // 6. Joint reactions: the constraint multipliers λ that make the accelerations satisfy
  //    the joint rows G a = γ are added (a += M⁻¹ Gᵀ λ); λ are kept as the joint loads.
  if (!model.mechanism.joints.empty()) {
    RhsStatus s = ApplyJointReactions(model, t, x, data);
    if (!s.ok) return s;
  }
  return RhsStatus{};
}

template <typename T>
void MultibodySystem<T>::JointEventValues(const T& t, const VectorX<T>& x) {
  // Load conditions need the reactions, hence the whole right-hand side.
  if (model_.mechanism.has_load_conditions) EvaluateAccelerations(model_, t, x, &data_);
  MechanismEventFunctions(model_, t, x, &data_);
}

template <typename T>
int MultibodySystem<T>::SettleJoints(const T& t, const VectorX<T>& x,
                                     std::vector<std::string> names) {
  return SettleMechanism(model_.mechanism, &data_.mechanism, std::move(names),
                         [&] { JointEventValues(t, x); });
}

template <typename T>
std::string MultibodySystem<T>::StateName(int i) const {
  static const char* kNames[kBodyStateSize] = {"x", "y", "z", "vx", "vy", "vz", "qw",
                                               "qx", "qy", "qz", "p", "q", "r"};
  const int b = i / kBodyStateSize;
  for (const BodyModel<T>& body : model_.bodies)  // [propulsion]
    if (body.propulsion.throttle_state == i) return body.name + ".throttle";
  if (b < 0 || b >= static_cast<int>(model_.bodies.size())) return "x[" + std::to_string(i) + "]";
  return model_.bodies[b].name + "." + kNames[i % kBodyStateSize];
}

template <typename T>
RhsStatus MultibodySystem<T>::Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) {
  const int n = static_cast<int>(model_.bodies.size());
  // 1–6 ([mechanics]: moved into EvaluateAccelerations, shared with the load channels).
  {
    RhsStatus s = EvaluateAccelerations(model_, t, x, &data_);
    if (!s.ok) return s;
  }
  // 7. State derivative.
  for (int b = 0; b < n; ++b) {
    const BodyData<T>& bd = data_.bodies[b];
    const int o = model_.BodyOffset(b);
    const Vector3<T> w_B = x.template segment<3>(o + 10);
    xdot->template segment<3>(o) = x.template segment<3>(o + 3);
    xdot->template segment<3>(o + 3) = bd.a_W;
    xdot->template segment<4>(o + 6) =
        QuaternionRate(Vector4<T>(x.template segment<4>(o + 6)), w_B, 1.0);
    xdot->template segment<3>(o + 10) = bd.alpha_B;
    // 7b. [propulsion] throttle level τ̇ (rate-limited follower of the schedule).
    const BodyPropulsionModel<T>& prop = model_.bodies[b].propulsion;
    if (prop.throttle_state >= 0)
      (*xdot)[prop.throttle_state] = prop.throttle.LevelRate(t, T(x[prop.throttle_state]));
  }
  return RhsStatus{};
}

template <typename T>
void MultibodySystem<T>::EventFunctions(const T& t, const VectorX<T>& x, VectorX<T>* g) {
  const int nm = static_cast<int>(model_.events.size());
  if (nm > 0) {
    ComputeChannels(model_, t, x, &data_, channel_buffer_.data());
    for (int k = 0; k < nm; ++k) {
      const EventModel& e = model_.events[k];
      (*g)[k] = channel_buffer_[e.channel] - T(e.threshold);
      if (e.recontact_monitor >= 0 && !RecontactArmed(model_, data_, e.recontact_monitor))
        (*g)[k] = T(1.0);  // [geometry] recontact counts only after the pair's release
    }
  }
  // [mechanics] joint conditions (−1 while not armed).
  const int ne = static_cast<int>(model_.mechanism.events.size());
  if (ne > 0) {
    JointEventValues(t, x);
    for (int e = 0; e < ne; ++e) (*g)[nm + e] = data_.mechanism.event_values[e];
  }
}

template <typename T>
EventAction MultibodySystem<T>::HandleEvent(int k, const T& t, VectorX<T>* x) {
  const int nm = static_cast<int>(model_.events.size());
  if (k < nm) {
    if (model_.events[k].stop) return EventAction::kStop;
    // [mechanics] a joint may switch on a model event (kOnEvent).
    if (!model_.mechanism.joints.empty() && SettleJoints(t, *x, {model_.events[k].name}) > 0)
      return EventAction::kRestart;
    return EventAction::kContinue;
  }
  // [mechanics] a joint condition fired: next phase (type change or release), then the
  // conditions it triggers; the rows change, so the integrator restarts.
  const JointEventRef& ref = model_.mechanism.events[k - nm];
  std::vector<std::string> names;
  if (data_.mechanism.joints[ref.joint].phase == ref.phase)
    AdvanceJointPhase(model_.mechanism, ref.joint, &data_.mechanism, &names);
  SettleJoints(t, *x, std::move(names));
  return EventAction::kRestart;
}

template <typename T>
void MultibodySystem<T>::Output(const T& t, const VectorX<T>& x) {
  ComputeChannels(model_, t, x, &data_, channel_buffer_.data());
  trajectory_.samples.push_back(channel_buffer_);
}

}  // namespace sepsim::sim
