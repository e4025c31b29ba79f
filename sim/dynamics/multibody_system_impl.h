// Definitions of MultibodySystem<T>; included by one .cc per scalar type.
#pragma once

#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include <Eigen/Eigenvalues>

#include "sim/core/rotation.h"
#include "sim/dynamics/environment_eval.h"
#include "sim/dynamics/interference_eval.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/joints.h"
#include "sim/dynamics/clearance_channels_impl.h"  // RecontactArmed

namespace sepsim::sim {

namespace multibody_detail {

// The Jet arithmetic of EvaluateBody's own steps, in flattened helpers: in
// EvaluateBody (large, it calls the models) GCC left ceres' Jet operator* out of line, a
// call per multiply (≈ 5 % of a Jet8 cluster run).

/// Step 3: air-relative velocity and rates in body axes, airspeed, dynamic pressure, Mach
/// number. The atmosphere turns with the Earth at earth_rate [rad/s] about W's z axis.
template <typename T>
SEPSIM_FLATTEN void AirData(const Matrix3<T>& R_WB, const Vector3<T>& v_air_W, const Vector3<T>& w_B,
                            double earth_rate, const T& density, const T& speed_of_sound,
                            AeroInputs<T>* in) {
  in->v_air_B = R_WB.transpose() * v_air_W;
  if (earth_rate == 0.0)
    in->w_air_B = w_B;
  else
    in->w_air_B = w_B - R_WB.row(2).transpose() * T(earth_rate);  // R_BW (0, 0, ω_E)
  in->airspeed = SafeNorm(in->v_air_B);
  in->qbar = 0.5 * density * in->airspeed * in->airspeed;
  in->mach = in->airspeed / speed_of_sound;
}

/// Step 4c: the body-axis force in W.
template <typename T>
SEPSIM_FLATTEN Vector3<T> ForceToWorld(const Matrix3<T>& R_WB, const Vector3<T>& F_B) {
  return R_WB * F_B;
}

/// The current mass, inertia and CG of a body with tanks from its tanks' propellant in x
/// (SetMassProperties, model.h).
template <typename T>
SEPSIM_FLATTEN DavemlStatus UpdateMassProperties(const Model<T>& model, const BodyModel<T>& body,
                                                 const VectorX<T>& x, const Data<T>& data,
                                                 BodyData<T>* bd) {
  if (body.mass_model.daveml)
    return SetDavemlMassProperties(model, body, x, data.mass_switch_on, bd);
  T propellant(0.0);
  for (const int k : body.mass_model.tanks) propellant += x[model.tanks[k].state];
  SetMassProperties(body.mass_model, propellant, bd);
  return DavemlStatus{};
}

/// Empty when the current mass properties of a body with tanks (UpdateMassProperties) are
/// those of a rigid body — mass > 0, inertia positive definite (Sylvester: the leading
/// minors of the inertia are positive) —, else what is wrong, naming the body, the
/// propellant on board and the principal moments. Between a full and an empty state that
/// are both physical every state is (a convex combination); an empty inertia that is not
/// (a dispersed one) makes the inertia indefinite once enough propellant is gone, and the
/// equations of motion then have no meaning (a rotation about that axis would accelerate
/// against its moment).
template <typename T>
std::string MassPropertiesFault(const BodyModel<T>& body, const BodyData<T>& bd) {
  const double m = ValueOf(bd.mass_now.mass);
  Eigen::Matrix3d I;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) I(i, j) = ValueOf(bd.I_B_now(i, j));
  const double d2 = I(0, 0) * I(1, 1) - I(0, 1) * I(1, 0);
  if (m > 0.0 && std::isfinite(m) && I(0, 0) > 0.0 && d2 > 0.0 && I.determinant() > 0.0 &&
      I.allFinite())
    return "";
  std::ostringstream out;
  out.precision(6);
  out << "body '" << body.name << "': its mass properties with " << ValueOf(bd.propellant)
      << " kg of propellant on board are not those of a rigid body (";
  if (!(m > 0.0) || !std::isfinite(m)) {
    out << "mass " << m << " kg";
  } else {
    const Eigen::Vector3d principal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
        I, Eigen::EigenvaluesOnly).eigenvalues();
    out << "inertia not positive definite: principal moments " << principal[0] << ", "
        << principal[1] << ", " << principal[2] << " kg*m^2";
  }
  out << ")";
  return out.str();
}

/// Which tank each engine of body b draws from now: its first feed whose tank is not dry
/// and, for a cross-feed, whose line is open (one of its joints attached).
template <typename T>
void UpdateEngineFeeds(const Model<T>& model, const BodyModel<T>& body, const Data<T>& data,
                       BodyData<T>* bd) {
  for (size_t i = 0; i < body.engine_feeds.size(); ++i) {
    const std::vector<EngineFeed>& feeds = body.engine_feeds[i];
    int tank = -1;
    for (const EngineFeed& feed : feeds) {
      if (data.tank_dry[feed.tank]) continue;
      bool open = feed.joints.empty();
      for (const int j : feed.joints)
        open = open || data.mechanism.joints[j].type != JointType::kFree;
      if (!open) continue;
      tank = feed.tank;
      break;
    }
    bd->engine_tank[i] = tank;
    bd->engine_fed[i] = feeds.empty() || tank >= 0 ? 1 : 0;
  }
  (void)model;
}

}  // namespace multibody_detail

template <typename T>
void EvaluateAirData(const Model<T>& model, int b, const VectorX<T>& x, BodyData<T>* bd) {
  // Rates relative to the air mass: the atmosphere turns with the Earth.
  const Vector3<T> w_B = x.template segment<3>(model.BodyOffset(b) + 10);
  multibody_detail::AirData(bd->R_WB, Vector3<T>(bd->v_rel_W - bd->wind_W), w_B,
                            model.env.earth.rotation_rate, bd->density, bd->speed_of_sound,
                            &bd->aero_in);
  AirAngles(&bd->aero_in);
}

template <typename T>
RhsStatus EvaluateBody(const Model<T>& model, int b, const T& t, const VectorX<T>& x,
                       Data<T>* data) {
  const BodyModel<T>& body = model.bodies[b];
  BodyData<T>& bd = data->bodies[b];
  const int o = model.BodyOffset(b);
  const Vector3<T> p_W = x.template segment<3>(o);
  const Vector3<T> v_W = x.template segment<3>(o + 3);
  const Vector4<T> q_WB = x.template segment<4>(o + 6);
  const Vector3<T> w_B = x.template segment<3>(o + 10);

  // 0. Variable mass: current mass properties and engine feeds (bodies with tanks or
  //    engines that draw from them only).
  if (body.mass_model.enabled) {
    const DavemlStatus s = multibody_detail::UpdateMassProperties(model, body, x, *data, &bd);
    if (!s.ok) return RhsStatus{false, "body '" + body.name + "' mass properties: " + s.message};
  }
  if (!body.engine_feeds.empty()) multibody_detail::UpdateEngineFeeds(model, body, *data, &bd);

  // 1–2. Kinematics and environment at the body.
  bd.R_WB = RotationFromQuaternion(q_WB);
  EvaluateEnvironment(model.env, t, p_W, v_W, &bd);

  // 3. Air data (EvaluateAirData). Only for the models that read them: without
  //    aerodynamics (a vacuum run) they were ≈ 4 % of a Jet8 cluster run; the channels
  //    complete them (ComputeChannels).
  AeroInputs<T>& in = bd.aero_in;
  bool air_data = body.aero.enabled || body.aero_db.enabled || !body.interference.empty();
  for (const ControllerModel<T>& cm : model.controllers)
    air_data = air_data || (cm.body == b && cm.effector != ControllerProblem::Effector::kThrottle);
  if (air_data) EvaluateAirData(model, b, x, &bd);

  // 3b. the body's controllers (sense, deflect; WIRING.md). Their deflections feed
  //     the aerodynamics (surfaces) and the propulsion (gimbal) of this evaluation.
  PropulsionCommands<T> commands;
  commands.triggers = data->triggers.empty() ? nullptr : data->triggers.data();
  if (!body.engine_feeds.empty()) commands.engine_fed = bd.engine_fed.data();
  for (size_t c = 0; c < model.controllers.size(); ++c) {
    const ControllerModel<T>& cm = model.controllers[c];
    if (cm.body != b) continue;
    const bool active = cm.enable_trigger < 0 || data->triggers[cm.enable_trigger].Active(t);
    ControllerData<T>& cd = data->controllers[c];
    EvaluateController(cm, active, bd.R_WB, w_B, in, cm.state >= 0 ? x.data() + cm.state : nullptr,
                       &cd);
    if (cm.effector == ControllerProblem::Effector::kSurfaces) {
      for (int i = 0; i < 3; ++i)
        if (cm.surface[i] >= 0) in.delta[cm.surface[i]] = cd.deflection[i];
    } else if (cm.effector == ControllerProblem::Effector::kGimbal) {
      commands.gimbal_pitch = cd.deflection[1];
      commands.gimbal_yaw = cd.deflection[2];
    }
  }

  // 4. Loads: aerodynamics.
  bd.F_aero_B.setZero();
  bd.M_aero_B.setZero();
  if (body.aero.enabled) {
    bd.aero_coeff = EvaluateConstantAero(body.aero, body.aero_ref, in);
    AeroLoads(bd.aero_coeff, body.aero_ref, in.qbar, &bd.F_aero_B, &bd.M_aero_B);
  } else if (body.aero_db.enabled) {  // table / DAVE-ML model
    in.altitude = bd.altitude;
    bd.aero_coeff = AeroCoefficients<T>();
    const AeroStatus s = EvaluateDatabaseAero(body.aero_db, body.aero_ref, in, &bd.aero_ws, &bd.aero_coeff,
                                                &body.aero_adjust);
    if (!s.ok) return RhsStatus{false, "body '" + body.name + "' aerodynamics: " + s.message};
    AeroLoads(bd.aero_coeff, body.aero_ref, in.qbar, &bd.F_aero_B, &bd.M_aero_B);
  }
  // 4a. proximity increments on top of the isolated coefficients and loads
  //     (sim/dynamics/interference_eval.h).
  if (!body.interference.empty()) {
    const RhsStatus s = ApplyInterference(model, b, x, &bd);
    if (!s.ok) return s;
  }
  // 4b. engines (ambient pressure of step 2, throttle level from its state)
  //     and thrusters, after aerodynamics.
  const BodyPropulsionModel<T>& prop = body.propulsion;
  if (!prop.empty()) {
    const T level = prop.throttle_state >= 0 ? T(x[prop.throttle_state]) : T(1.0);
    EvaluateBodyPropulsion(prop, t, level, bd.pressure, &bd.propulsion, commands);
  }
  // 4c'. A moving CG: the models' moment arms are from the full CG; about the current
  //      one, M = M_full − s × F with s the current CG from the full CG.
  //      A DAVE-ML mass model gives the CG from the aerodynamic moment reference centre
  //      (the aerodynamics' moment point is then the start CG, a zero arm).
  if (body.mass_model.cg_moves) {
    bd.M_aero_B -= (body.mass_model.daveml ? bd.p_MrcCg_B : bd.cg_shift_B).cross(bd.F_aero_B);
    if (!prop.empty()) bd.propulsion.M_B -= bd.cg_shift_B.cross(bd.propulsion.F_B);
  }
  bd.F_total_W = multibody_detail::ForceToWorld(
      bd.R_WB, prop.empty() ? bd.F_aero_B : Vector3<T>(bd.F_aero_B + bd.propulsion.F_B));
  bd.M_total_B = prop.empty() ? bd.M_aero_B : Vector3<T>(bd.M_aero_B + bd.propulsion.M_B);
  return RhsStatus{};
}

template <typename T>
MultibodySystem<T>::MultibodySystem(const Model<T>& model)
    : model_(model), data_(model) {
  trajectory_.channels = ModelChannels(model);
  channel_buffer_.resize(trajectory_.channels.size());
  // Room for the regular outputs, plus a few event samples (a before/after pair each).
  const double interval = model.integrator.output_interval;
  const double span = model.stop_time - ValueOf(model.start_time);
  const size_t rows = interval > 0.0 && span > 0.0 && span / interval < 1e6
                          ? static_cast<size_t>(span / interval) + 16 : 64;
  trajectory_.samples.reserve(rows, trajectory_.channels.size());
  all_events_are_clearances_ = !model.events.empty();
  for (const EventModel& e : model.events) {
    int monitor = -1;
    for (size_t i = 0; i < model.geometry.monitors.size() && monitor < 0; ++i) {
      const ClearanceMonitorModel& mon = model.geometry.monitors[i];
      if (mon.kind != ClearanceMonitorModel::Kind::kPlume && e.channel >= 0 &&
          trajectory_.channels[e.channel].name == mon.channel)
        monitor = static_cast<int>(i);
    }
    event_monitor_.push_back(monitor);
    all_events_are_clearances_ = all_events_are_clearances_ && monitor >= 0;
    EventSpec spec;
    spec.name = e.name;
    spec.direction = e.direction;
    event_specs_.push_back(spec);
  }
  // One rising event function per joint release/switch condition, after the
  // model's events; conditions that already hold at the start apply at once.
  for (const JointEventRef& e : model.mechanism.events) {
    EventSpec spec;
    spec.name = e.name;
    spec.direction = EventDirection::kRising;
    event_specs_.push_back(spec);
  }
  // One rising event function per delayed trigger (t − event time −
  // delay once its event happened), after the joints': the integrator steps exactly to it.
  for (int k : model.delayed_triggers) {
    EventSpec spec;
    spec.name = model.triggers[k].event + "+delay";
    for (const SequenceEventModel& se : model.sequence_events)
      if (se.trigger == k) spec.name = se.name;
    spec.direction = EventDirection::kRising;
    event_specs_.push_back(spec);
  }
  // One falling event function per tank (its propellant mass), after the delayed
  // triggers': the depletion.
  for (const TankModel<T>& tank : model.tanks) {
    EventSpec spec;
    spec.name = tank.name + ".depleted";
    spec.direction = EventDirection::kFalling;
    event_specs_.push_back(spec);
  }
  // Two per acceleration limit, after the tanks': it starts and stops limiting (the kink of
  // the throttle command min(C, c_lim), located so that no step straddles it).
  for (const ControllerModel<T>& c : model.controllers) {
    if (c.law != ControllerProblem::Law::kAccelerationLimit) continue;
    for (const char* what : {".engaged", ".disengaged"}) {
      EventSpec spec;
      spec.name = c.name + what;
      spec.direction = what[1] == 'e' ? EventDirection::kRising : EventDirection::kFalling;
      event_specs_.push_back(spec);
    }
  }
  phases_before_.resize(model.mechanism.joints.size());
  if (!model.mechanism.joints.empty() && model.x0.size() == model.StateSize())
    SettleJoints(model.start_time, model.x0, {});
}

template <typename T>
RhsStatus EvaluateAccelerations(const Model<T>& model, const T& t, const VectorX<T>& x,
                                Data<T>* data, bool joint_loads) {
  const int n = static_cast<int>(model.bodies.size());
  for (int b = 0; b < n; ++b) {
    RhsStatus s = EvaluateBody(model, b, t, x, data);
    if (!s.ok) return s;
  }
  // 4c. springs: equal and opposite forces at the two attachment points.
  if (!model.springs.empty()) {
    EvaluateSprings(model, x, data);
    for (size_t s = 0; s < model.springs.size(); ++s) {
      const BodySpringModel<T>& sm = model.springs[s];
      const SpringLoads<T>& l = data->springs[s];
      data->bodies[sm.body_a].F_total_W -= l.F_B_W;
      data->bodies[sm.body_a].M_total_B += l.M_A_A;
      data->bodies[sm.body_b].F_total_W += l.F_B_W;
      data->bodies[sm.body_b].M_total_B += l.M_B_B;
    }
  }
  // 4d. plume impingement on the other bodies' outlines (clearance_channels_impl.h).
  if (!model.geometry.impingements.empty()) ApplyPlumeImpingement(model, x, data);
  // 5. Newton–Euler per body, without joint reactions.
  for (int b = 0; b < n; ++b) {
    const BodyModel<T>& body = model.bodies[b];
    BodyData<T>& bd = data->bodies[b];
    const Vector3<T> w_B = x.template segment<3>(model.BodyOffset(b) + 10);
    if (body.mass_model.enabled) {  // the current mass properties (UpdateMassProperties)
      bd.a_W = bd.F_total_W / bd.mass_now.mass + bd.g_W;
      const Vector3<T> h_B = bd.I_B_now * w_B;
      bd.alpha_B = bd.mass_now.I_inv_B * Vector3<T>(bd.M_total_B - w_B.cross(h_B));
      continue;
    }
    bd.a_W = bd.F_total_W / body.mass + bd.g_W;
    const Vector3<T> h_B = InertiaTimes(body, w_B);
    bd.alpha_B = InverseInertiaTimes(body, Vector3<T>(bd.M_total_B - w_B.cross(h_B)));
  }
  // 6. Joint reactions: the constraint multipliers λ that make the accelerations satisfy
  //    the joint rows G a = γ are added (a += M⁻¹ Gᵀ λ); λ are kept as the joint loads.
  if (!model.mechanism.joints.empty()) {
    RhsStatus s = ApplyJointReactions(model, t, x, data, joint_loads);
    if (!s.ok) return s;
  }
  return RhsStatus{};
}

template <typename T>
void MultibodySystem<T>::JointEventValues(const T& t, const VectorX<T>& x) {
  // Conditions on output channels need the channels: formed once, first (they evaluate
  // the right-hand side), and only when such a condition is armed.
  using Kind = typename JointCondition<T>::Kind;
  const MechanismModel<T>& mech = model_.mechanism;
  auto armed_channel_condition = [&](size_t e) -> const JointCondition<T>* {
    const JointEventRef& ref = mech.events[e];
    if (data_.mechanism.joints[ref.joint].phase != ref.phase) return nullptr;
    const JointCondition<T>& c = mech.joints[ref.joint].phases[ref.phase].until[ref.condition];
    return c.kind == Kind::kChannel ? &c : nullptr;
  };
  bool channels = false;
  if (mech.has_channel_conditions)
    for (size_t e = 0; e < mech.events.size() && !channels; ++e)
      channels = armed_channel_condition(e) != nullptr;
  if (channels) ComputeChannels(model_, t, x, &data_, channel_buffer_.data());
  // Load conditions need the reactions, hence the whole right-hand side.
  else if (mech.has_load_conditions) EvaluateAccelerations(model_, t, x, &data_);
  MechanismEventFunctions(model_, t, x, &data_);
  // The mechanism left −1 for channel conditions: direction·(channel − threshold).
  if (!channels) return;
  for (size_t e = 0; e < mech.events.size(); ++e)
    if (const JointCondition<T>* c = armed_channel_condition(e))
      data_.mechanism.event_values[e] = c->direction * (channel_buffer_[c->channel] - c->threshold);
}

template <typename T>
int MultibodySystem<T>::SettleJoints(const T& t, const VectorX<T>& x,
                                     std::vector<std::string> names, bool snapshot) {
  const int nj = static_cast<int>(model_.mechanism.joints.size());
  if (snapshot)
    for (int j = 0; j < nj; ++j) phases_before_[j] = data_.mechanism.joints[j].phase;
  const int changes = SettleMechanism(model_.mechanism, &data_.mechanism, std::move(names),
                                      [&] { JointEventValues(t, x); });
  // The names the phase changes emitted (AdvanceJointPhase) start
  // what listens for them, at this event's time (phases since the snapshot).
  if (!model_.triggers.empty()) {
    for (int j = 0; j < nj; ++j) {
      const JointModel<T>& jm = model_.mechanism.joints[j];
      for (int p = phases_before_[j] + 1; p <= data_.mechanism.joints[j].phase; ++p) {
        FireTriggers(jm.name + ".phase" + std::to_string(p), t);
        if (jm.phases[p].type == JointType::kFree) FireTriggers(jm.name + ".released", t);
      }
    }
  }
  return changes;
}

template <typename T>
int MultibodySystem<T>::FireTriggers(const std::string& name, const T& t) {
  int fired = 0;
  for (size_t k = 0; k < model_.triggers.size(); ++k) {
    TriggerState<T>& s = data_.triggers[k];
    if (s.fired || model_.triggers[k].event != name) continue;
    s.fired = true;  // the first occurrence only
    s.time = t + model_.triggers[k].delay;
    ++fired;
  }
  return fired;
}

template <typename T>
std::string MultibodySystem<T>::StateName(int i) const {
  static const char* kNames[kBodyStateSize] = {"x", "y", "z", "vx", "vy", "vz", "qw",
                                               "qx", "qy", "qz", "p", "q", "r"};
  const int b = i / kBodyStateSize;
  for (const BodyModel<T>& body : model_.bodies)
    if (body.propulsion.throttle_state == i) return body.name + ".throttle";
  for (const ControllerModel<T>& c : model_.controllers)
    if (c.state >= 0 && i >= c.state && i < c.state + c.StateSize()) {
      static const char* kThreeAxis[6] = {"delta_roll", "delta_pitch", "delta_yaw",
                                          "integral_roll", "integral_pitch", "integral_yaw"};
      return c.name + "." +
             (c.law == ControllerProblem::Law::kThreeAxis ? kThreeAxis[i - c.state] : "delta");
    }
  for (const TankModel<T>& tank : model_.tanks)
    if (tank.state == i) return tank.name + ".propellant";
  if (b < 0 || b >= static_cast<int>(model_.bodies.size())) return "x[" + std::to_string(i) + "]";
  return model_.bodies[b].name + "." + kNames[i % kBodyStateSize];
}

/// What is known to be wrong with the model at the state x a run failed at, naming the
/// part and the quantity; empty when nothing is (Simulate appends it to the failure
/// message): a body whose current mass properties are not physical (MassPropertiesFault),
/// a linkage phase at its dead point (its two link lines in one: the joint rows are
/// dependent, the motion is not determined). Uses data_'s body records as scratch.
template <typename T>
std::string FailureDiagnosis(const Model<T>& model_, Data<T>& data_, const VectorX<T>& x) {
  if (x.size() != model_.StateSize()) return "";
  std::string out;
  auto add = [&](const std::string& s) { out += (out.empty() ? "" : "; ") + s; };
  for (const BodyModel<T>& body : model_.bodies) {
    if (!body.mass_model.enabled) continue;
    BodyData<T>& bd = data_.bodies[&body - model_.bodies.data()];
    (void)multibody_detail::UpdateMassProperties(model_, body, x, data_, &bd);
    add(multibody_detail::MassPropertiesFault(body, bd));
  }
  // Linkages: the rows of the two links, forces along P1Q1 and P2Q2 on the child's planar
  // motion, are dependent exactly when the two link lines are one line (with LC = 0, P1 =
  // P2: when P1, Q1 and Q2 are in line, the triangle of L1, L2 and LA is flat). Measured by
  // the sine of the angle between the links and, with LC > 0, the distance of P2 from the
  // line P1Q1 over LC. Below 1e-3 the joint solver's Schur complement has a pivot ~1e-6 of
  // its diagonal (it stops itself at 1e-10): a run that fails there failed at the dead point.
  for (size_t j = 0; j < model_.mechanism.joints.size(); ++j) {
    const JointModel<T>& jm = model_.mechanism.joints[j];
    if (data_.mechanism.joints[j].type != JointType::kLinkage) continue;
    auto pose = [&](int b, Vector3<double>* p, Matrix3<double>* R) {
      const int o = model_.BodyOffset(b);
      Vector4<double> q;
      for (int k = 0; k < 3; ++k) (*p)[k] = ValueOf(x[o + k]);
      for (int k = 0; k < 4; ++k) q[k] = ValueOf(x[o + 6 + k]);
      *R = RotationFromQuaternion<double>(q);
    };
    Vector3<double> pA, pB;
    Matrix3<double> RA, RB;
    pose(jm.parent, &pA, &RA);
    pose(jm.child, &pB, &RB);
    Vector3<double> p_P1, p_Q1, x_Jp, x_Jc;
    Matrix3<double> R_PJp, R_CJc;
    for (int a = 0; a < 3; ++a) {
      p_P1[a] = ValueOf(jm.p_PoJp_P[a]);
      p_Q1[a] = ValueOf(jm.p_CoJc_C[a]);
      for (int b = 0; b < 3; ++b) {
        R_PJp(a, b) = ValueOf(jm.R_PJp(a, b));
        R_CJc(a, b) = ValueOf(jm.R_CJc(a, b));
      }
    }
    const double lc = ValueOf(jm.lc), la = ValueOf(jm.la), l2 = ValueOf(jm.l2);
    const Vector3<double> P1 = pA + RA * p_P1, Q1 = pB + RB * p_Q1;
    const Vector3<double> P2 = P1 + RA * R_PJp.col(0) * lc, Q2 = Q1 + RB * R_CJc.col(0) * la;
    const Vector3<double> d1 = Q1 - P1, d2 = Q2 - P2;
    if (!(d1.norm() > 0.0) || !(d2.norm() > 0.0)) continue;
    const Vector3<double> u1 = d1 / d1.norm(), u2 = d2 / d2.norm();
    double in_line = u1.cross(u2).norm();
    if (lc > 0.0) in_line = std::max(in_line, u1.cross(P2 - P1).norm() / lc);
    if (!(in_line < 1e-3)) continue;
    // θ as the joint's channel (joint_kinematics.h, JointAngleWith).
    const Vector3<double> xp = RA * R_PJp.col(0), zp = RA * R_PJp.col(2);
    const Vector3<double> xc = RB * R_CJc.col(0), zc = RB * R_CJc.col(2);
    const double theta = std::atan2(xp.dot(zc) - zp.dot(xc), xp.dot(xc) + zp.dot(zc));
    std::ostringstream m;
    m.precision(6);
    m << "joint '" << jm.name << "' (linkage between '" << model_.bodies[jm.parent].name
      << "' and '" << model_.bodies[jm.child].name << "') is at its dead point: its links are "
      << "in line (sine " << in_line << "), the joint rows are dependent and the motion is "
      << "not determined (L1 = " << d1.norm() << " m, L2 = " << l2 << " m, LA = " << la
      << " m, LC = " << lc << " m, THETA = " << theta * (180.0 / 3.14159265358979323846)
      << " deg)";
    add(m.str());
  }
  return out;
}

namespace multibody_detail {

// The knot `knot` of a schedule that starts at `start`, as the last time value whose
// schedule time (t − start, rounded) is still ≤ knot: the step that lands there sees the
// left side, the next double (Stepper::Resume) the right side of a jump.
inline double KnotTime(double start, double knot) {
  double t = start + knot;
  for (int i = 0; i < 4 && t - start > knot; ++i)
    t = std::nextafter(t, -std::numeric_limits<double>::infinity());
  return t;
}

// *next = min(*next, first knot time > t) over start + knots[k].
inline void EarliestKnotAfter(double t, double start, const std::vector<double>& knots,
                              double* next) {
  for (const double knot : knots) {
    const double tk = KnotTime(start, knot);
    if (tk > t) {
      if (tk < *next) *next = tk;
      return;  // knots increase
    }
  }
}

}  // namespace multibody_detail

template <typename T>
double MultibodySystem<T>::NextDiscontinuity(double t) const {
  using multibody_detail::EarliestKnotAfter;
  double next = std::numeric_limits<double>::infinity();
  for (const JointModel<T>& j : model_.mechanism.joints)  // L1DD(t)
    if (j.l1.knot_times.size() > 1) EarliestKnotAfter(t, j.l1.t0, j.l1.knot_times, &next);
  // A part started by a trigger has a known schedule once it fired.
  const auto start_of = [&](int trigger, double timed, double* start) {
    if (trigger < 0) {
      *start = timed;
      return true;
    }
    if (data_.triggers.empty() || !data_.triggers[trigger].fired) return false;
    *start = ValueOf(data_.triggers[trigger].time);
    return true;
  };
  double start = 0.0;
  for (const BodyModel<T>& body : model_.bodies) {
    const BodyPropulsionModel<T>& prop = body.propulsion;
    if (prop.has_throttle &&
        start_of(prop.start_trigger, ValueOf(prop.throttle.start_time), &start))
      EarliestKnotAfter(t, start, prop.throttle.command.x, &next);
    for (size_t i = 0; i < prop.thrusters.size(); ++i) {
      const ThrusterModel<T>& th = prop.thrusters[i];
      const int k = i < prop.fire_trigger.size() ? prop.fire_trigger[i] : -1;
      if (k < 0 && !th.armed) continue;
      if (start_of(k, ValueOf(th.fire_time), &start)) EarliestKnotAfter(t, start, th.thrust.x, &next);
    }
    for (size_t i = 0; i < prop.engines.size(); ++i) {
      const CutoffModel<T>& c = prop.engines[i].cutoff;
      if (c.kind == CutoffModel<T>::Kind::kNone) continue;
      const int k = i < prop.cutoff_trigger.size() ? prop.cutoff_trigger[i] : -1;
      if (!start_of(k, ValueOf(c.cutoff_time), &start)) continue;
      const double tail = c.kind == CutoffModel<T>::Kind::kLinear ? ValueOf(c.time_constant) : 0.0;
      const double tk[2] = {start, start + tail};
      for (const double v : tk)
        if (v > t && v < next) next = v;
    }
  }
  return next;
}

template <typename T>
RhsStatus MultibodySystem<T>::Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) {
  const int n = static_cast<int>(model_.bodies.size());
  // 1–6 (EvaluateAccelerations, shared with the load channels).
  // Without the per-joint loads: the channels and load conditions evaluate their own.
  {
    RhsStatus s = EvaluateAccelerations(model_, t, x, &data_, /*joint_loads=*/false);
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
        QuaternionRate(Vector4<T>(x.template segment<4>(o + 6)), w_B);
    xdot->template segment<3>(o + 10) = bd.alpha_B;
    // 7b. throttle level τ̇ (rate-limited follower of the schedule, started
    //     at its trigger's time if it has one; of min(schedule, c_lim) under an
    //     acceleration limit, which senses the accelerations of steps 5–6).
    const BodyPropulsionModel<T>& prop = model_.bodies[b].propulsion;
    if (prop.throttle_state >= 0) {
      const T* limit = nullptr;
      if (prop.acceleration_limit >= 0) {
        UpdateAccelerationLimit(model_, prop.acceleration_limit, t, x, &data_);
        limit = &data_.controllers[prop.acceleration_limit].throttle_command;
      }
      (*xdot)[prop.throttle_state] = ThrottleLevelRate(
          prop, t, T(x[prop.throttle_state]),
          data_.triggers.empty() ? nullptr : data_.triggers.data(), limit);
    }
  }
  // 7d. propellant: each tank loses the flow of the engines it feeds now (any body).
  if (!model_.tanks.empty()) {
    for (const TankModel<T>& tank : model_.tanks) (*xdot)[tank.state] = T(0.0);
    for (int b = 0; b < n; ++b) {
      const BodyData<T>& bd = data_.bodies[b];
      for (size_t i = 0; i < bd.engine_tank.size(); ++i)
        if (bd.engine_tank[i] >= 0)
          (*xdot)[model_.tanks[bd.engine_tank[i]].state] -= bd.propulsion.mass_flow[i];
    }
  }
  // 7c. controller states (inputs sensed in step 3b).
  for (size_t c = 0; c < model_.controllers.size(); ++c) {
    const ControllerModel<T>& cm = model_.controllers[c];
    if (cm.state >= 0)
      ControllerRates(cm, data_.controllers[c], x.data() + cm.state, xdot->data() + cm.state);
  }
  return RhsStatus{};
}

template <typename T>
void MultibodySystem<T>::EventFunctions(const T& t, const VectorX<T>& x, VectorX<T>* g) {
  const int nm = static_cast<int>(model_.events.size());
  if (nm > 0 && all_events_are_clearances_) {  // only the clearances
    for (int k = 0; k < nm; ++k) {
      const EventModel& e = model_.events[k];
      if (e.recontact_monitor >= 0 && !RecontactArmed(model_, data_, e.recontact_monitor))
        (*g)[k] = T(1.0);  // counts only after the pair's release
      else
        (*g)[k] = MonitorClearance(model_, x, event_monitor_[k]) - model_.event_threshold[k];
    }
  } else if (nm > 0) {
    ComputeChannels(model_, t, x, &data_, channel_buffer_.data());
    for (int k = 0; k < nm; ++k) {
      const EventModel& e = model_.events[k];
      (*g)[k] = channel_buffer_[e.channel] - model_.event_threshold[k];
      if (e.recontact_monitor >= 0 && !RecontactArmed(model_, data_, e.recontact_monitor))
        (*g)[k] = T(1.0);  // recontact counts only after the pair's release
    }
  }
  // Joint conditions (−1 while not armed).
  const int ne = static_cast<int>(model_.mechanism.events.size());
  if (ne > 0) {
    JointEventValues(t, x);
    for (int e = 0; e < ne; ++e) (*g)[nm + e] = data_.mechanism.event_values[e];
  }
  // Delayed triggers: t − (event time + delay) once the event
  // happened, −1 before.
  for (size_t d = 0; d < model_.delayed_triggers.size(); ++d) {
    const TriggerState<T>& s = data_.triggers[model_.delayed_triggers[d]];
    (*g)[nm + ne + static_cast<int>(d)] = s.fired ? T(t - s.time) : T(-1.0);
  }
  // Tanks: the propellant mass while not dry, +1 after.
  const int nd = static_cast<int>(model_.delayed_triggers.size());
  for (size_t k = 0; k < model_.tanks.size(); ++k)
    (*g)[nm + ne + nd + static_cast<int>(k)] =
        data_.tank_dry[k] ? T(1.0) : T(x[model_.tanks[k].state]);
  // Acceleration limits: C_eff·a_s − τ·a_max [m/s^2], C_eff = min(C(t), τ_max), positive
  // while the limit binds (c_lim < C_eff); −1 while inactive.
  int e = nm + ne + nd + static_cast<int>(model_.tanks.size());
  bool evaluated = false;
  for (size_t c = 0; c < model_.controllers.size(); ++c) {
    const ControllerModel<T>& cm = model_.controllers[c];
    if (cm.law != ControllerProblem::Law::kAccelerationLimit) continue;
    if (!evaluated) EvaluateAccelerations(model_, t, x, &data_, /*joint_loads=*/false);
    evaluated = true;
    UpdateAccelerationLimit(model_, static_cast<int>(c), t, x, &data_);
    const ControllerData<T>& cd = data_.controllers[c];
    const BodyPropulsionModel<T>& prop = model_.bodies[cm.body].propulsion;
    T value(-1.0);
    if (cd.active) {
      const int k = prop.start_trigger;
      const bool started = k < 0 || data_.triggers[k].fired;
      const T command = prop.throttle.CommandFrom(
          t, started, k >= 0 && started ? data_.triggers[k].time : prop.throttle.start_time);
      const T& top = prop.throttle.max_level;
      const T c_eff = ValueOf(command) < ValueOf(top) ? command : top;
      value = c_eff * cd.sensed_acceleration - T(x[prop.throttle_state]) * cm.acceleration_limit.a_max;
    }
    (*g)[e++] = value;
    (*g)[e++] = value;
  }
}

template <typename T>
RhsStatus MultibodySystem<T>::Project(const T& t, VectorX<T>* x, bool* changed) {
  // Attitude quaternions that drifted off the unit sphere (rotation.h: the equations of
  // motion carry no norm-restoring term), in every drift mode; then the joints.
  const bool normalized = NormalizeDriftedAttitudes(model_, x);
  *changed = false;
  RhsStatus status;
  // The mass properties of the bodies with tanks at this accepted state: physical
  // (MassPropertiesFault), and the joint solver's masses (joints.h). Checked here, at step
  // ends, not in the right-hand side: a trial stage past a tank's depletion (before the
  // event is located) may see negative propellant, which the step control rejects or the
  // event replaces; an accepted state never carries it.
  for (const BodyModel<T>& body : model_.bodies) {
    if (!body.mass_model.enabled) continue;
    BodyData<T>& bd = data_.bodies[&body - model_.bodies.data()];
    const DavemlStatus ms = multibody_detail::UpdateMassProperties(model_, body, *x, data_, &bd);
    if (!ms.ok) return RhsStatus{false, "body '" + body.name + "' mass properties: " + ms.message};
    std::string fault = multibody_detail::MassPropertiesFault(body, bd);
    if (!fault.empty()) return RhsStatus{false, std::move(fault)};
  }
  if (model_.mechanism.project) status = ProjectOntoJoints(model_, t, x, &data_, changed);
  *changed = *changed || normalized;
  return status;
}

template <typename T>
EventAction MultibodySystem<T>::HandleEvent(int k, const T& t, VectorX<T>* x) {
  const EventAction action = HandleEventAt(k, t, x);
  if (action == EventAction::kStop || model_.mass_switches.empty()) return action;
  return SwitchMassModels(k, x) ? EventAction::kRestart : action;
}

template <typename T>
bool MultibodySystem<T>::SwitchMassModels(int k, VectorX<T>* x) {
  const int first_delayed =
      static_cast<int>(model_.events.size() + model_.mechanism.events.size());
  const int nd = static_cast<int>(model_.delayed_triggers.size());
  const int delayed = k >= first_delayed && k < first_delayed + nd
                          ? model_.delayed_triggers[k - first_delayed] : -1;
  bool any = false;
  for (size_t s = 0; s < model_.mass_switches.size(); ++s) {
    const MassSwitchModel& sw = model_.mass_switches[s];
    if (data_.mass_switch_on[s] || !data_.triggers[sw.trigger].fired) continue;
    if (sw.trigger != delayed && ValueOf(model_.triggers[sw.trigger].delay) != 0.0) continue;
    // The CG before and after the switch, at this state: the state follows the CG, whose
    // velocity is the structure's at the new point (v + ω × Δ; the rates are unchanged).
    const BodyModel<T>& body = model_.bodies[sw.body];
    BodyData<T>& bd = data_.bodies[sw.body];
    (void)multibody_detail::UpdateMassProperties(model_, body, *x, data_, &bd);
    const Vector3<T> before_B = bd.cg_shift_B;
    data_.mass_switch_on[s] = 1;
    (void)multibody_detail::UpdateMassProperties(model_, body, *x, data_, &bd);
    const Vector3<T> d_B = bd.cg_shift_B - before_B;
    const int o = model_.BodyOffset(sw.body);
    const Matrix3<T> R_WB = RotationFromQuaternion(Vector4<T>(x->template segment<4>(o + 6)));
    const Vector3<T> w_B = x->template segment<3>(o + 10);
    x->template segment<3>(o) += R_WB * d_B;
    x->template segment<3>(o + 3) += R_WB * w_B.cross(d_B);
    any = true;
  }
  return any;
}

template <typename T>
EventAction MultibodySystem<T>::HandleEventAt(int k, const T& t, VectorX<T>* x) {
  const int nm = static_cast<int>(model_.events.size());
  const int ne = static_cast<int>(model_.mechanism.events.size());
  if (k < nm) {
    if (model_.events[k].stop) return EventAction::kStop;
    // What starts at this event.
    const int fired = FireTriggers(model_.events[k].name, t);
    // A joint may switch on a model event (kOnEvent).
    if (!model_.mechanism.joints.empty() && SettleJoints(t, *x, {model_.events[k].name}) > 0)
      return EventAction::kRestart;
    return fired > 0 ? EventAction::kRestart : EventAction::kContinue;
  }
  // An acceleration limit starts or stops limiting: the command's branch changes; what
  // listens for <controller>.engaged / .disengaged starts.
  const int nd = static_cast<int>(model_.delayed_triggers.size());
  const int nt = static_cast<int>(model_.tanks.size());
  if (k >= nm + ne + nd + nt) {
    const std::string& name = event_specs_[k].name;
    FireTriggers(name, t);
    if (!model_.mechanism.joints.empty()) SettleJoints(t, *x, {name});
    return EventAction::kRestart;
  }
  // A tank ran dry: exactly empty from now on, its engines draw from their next tank or
  // are starved; what listens for <tank>.depleted starts (triggers, joint phases).
  if (k >= nm + ne + nd) {
    const int tank = k - nm - ne - nd;
    data_.tank_dry[tank] = 1;
    (*x)[model_.tanks[tank].state] = T(0.0);
    const std::string name = model_.tanks[tank].name + ".depleted";
    FireTriggers(name, t);
    if (!model_.mechanism.joints.empty()) SettleJoints(t, *x, {name});
    return EventAction::kRestart;
  }
  // A delayed trigger's time: the right-hand side switches there; a sequence event on it
  // emits its name (triggers, joint phases).
  if (k >= nm + ne) {
    const int trigger = model_.delayed_triggers[k - nm - ne];
    for (const SequenceEventModel& se : model_.sequence_events) {
      if (se.trigger != trigger) continue;
      FireTriggers(se.name, t);
      if (!model_.mechanism.joints.empty()) SettleJoints(t, *x, {se.name});
    }
    return EventAction::kRestart;
  }
  // A joint condition fired: next phase (type change or release), then the
  // conditions it triggers; the rows change, so the integrator restarts.
  const JointEventRef& ref = model_.mechanism.events[k - nm];
  std::vector<std::string> names;
  const int nj = static_cast<int>(model_.mechanism.joints.size());
  for (int j = 0; j < nj; ++j) phases_before_[j] = data_.mechanism.joints[j].phase;
  if (data_.mechanism.joints[ref.joint].phase == ref.phase)
    AdvanceJointPhase(model_.mechanism, ref.joint, &data_.mechanism, &names);
  SettleJoints(t, *x, std::move(names), /*snapshot=*/false);
  return EventAction::kRestart;
}

template <typename T>
void MultibodySystem<T>::Output(const T& t, const VectorX<T>& x) {
  ComputeChannels(model_, t, x, &data_, channel_buffer_.data());
  trajectory_.samples.push_back(channel_buffer_);
}

}  // namespace sepsim::sim
