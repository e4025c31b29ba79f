// Output channels of the multibody model: definitions and evaluation.
#pragma once

#include <cmath>

#include "sim/core/rotation.h"
#include "sim/dynamics/environment_eval.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/joints.h"
#include "sim/dynamics/clearance_channels_impl.h"

namespace sepsim::sim {

namespace channel_units {
inline constexpr double kFt = 1.0 / 0.3048;
inline constexpr double kDeg = 180.0 / M_PI;
inline constexpr double kLbf = 1.0 / 4.4482216152605;
inline constexpr double kPsf = 0.3048 * 0.3048 / 4.4482216152605;
inline constexpr double kSlugPerFt3 = 0.3048 * 0.3048 * 0.3048 / 14.593902937206364;
inline constexpr double kRankine = 1.8;
inline constexpr double kLbm = 1.0 / 0.45359237;
}  // namespace channel_units

template <typename T>
std::vector<Channel> ModelChannels(const Model<T>& model) {
  using namespace channel_units;
  std::vector<Channel> c;
  // Room for every channel at once (a list of a few hundred strings built once per run, so
  // no reallocation moves them): an upper bound of what is appended below (per body 52 and
  // 4 per interference entry, per joint 27, per body pair 6, ...).
  size_t bound = 2 + model.tanks.size() + 3 * model.springs.size() + 10 * model.controllers.size() +
                 27 * model.mechanism.joints.size() + 3 * model.bodies.size() * model.bodies.size() +
                 model.geometry.monitors.size() + 6 * model.geometry.impingements.size();
  for (const BodyModel<T>& body : model.bodies) bound += 52 + 4 * body.interference.size();
  for (const auto& gb : model.geometry.bodies) bound += 3 * gb.stations.size();
  c.reserve(bound);
  c.push_back({"time", "s", 1.0, "s", 1.0});
  const bool round = model.env.shape != EarthProblem::Shape::kFlat;
  for (const BodyModel<T>& body : model.bodies) {
    const std::string& n = body.name;
    auto add = [&](const std::string& q, const char* si, double si_s, const char* us, double us_s) {
      Channel& ch = c.emplace_back();
      ch.name.reserve(n.size() + 1 + q.size());
      ch.name.append(n).append(1, '.').append(q);
      ch.si_unit = si, ch.si_scale = si_s, ch.us_unit = us, ch.us_scale = us_s;
    };
    for (const char* a : {"x", "y", "z"}) add(a, "m", 1.0, "ft", kFt);
    for (const char* a : {"vx", "vy", "vz"}) add(a, "m/s", 1.0, "ft/s", kFt);
    if (round)
      for (const char* a : {"ecef_x", "ecef_y", "ecef_z"}) add(a, "m", 1.0, "ft", kFt);
    add("latitude", "deg", kDeg, "deg", kDeg);
    add("longitude", "deg", kDeg, "deg", kDeg);
    add("altitude", "m", 1.0, "ft", kFt);
    for (const char* a : {"v_north", "v_east", "v_down"}) add(a, "m/s", 1.0, "ft/s", kFt);
    for (const char* a : {"roll", "pitch", "yaw"}) add(a, "deg", kDeg, "deg", kDeg);
    for (const char* a : {"p", "q", "r"}) add(a, "deg/s", kDeg, "deg/s", kDeg);
    add("alpha", "deg", kDeg, "deg", kDeg);
    add("beta", "deg", kDeg, "deg", kDeg);
    add("airspeed", "m/s", 1.0, "ft/s", kFt);
    add("mach", "-", 1.0, "-", 1.0);
    add("qbar", "Pa", 1.0, "psf", kPsf);
    add("density", "kg/m^3", 1.0, "slug/ft^3", kSlugPerFt3);
    add("pressure", "Pa", 1.0, "psf", kPsf);
    add("temperature", "K", 1.0, "degR", kRankine);
    add("speed_of_sound", "m/s", 1.0, "ft/s", kFt);
    add("gravity_down", "m/s^2", 1.0, "ft/s^2", kFt);
    for (const char* a : {"aero_fx", "aero_fy", "aero_fz"}) add(a, "N", 1.0, "lbf", kLbf);
    for (const char* a : {"aero_l", "aero_m", "aero_n"}) add(a, "N*m", 1.0, "ft*lbf", kLbf * kFt);
    if (!body.interference.empty()) {  // Σ weights; 1-based entry in use (0: none)
      add("interference_weight", "-", 1.0, "-", 1.0);
      add("interference_entry", "-", 1.0, "-", 1.0);
      // Per entry: the placement in the pair's frame (sim/aero/interference.h).
      for (const InterferenceModel<T>& im : body.interference) {
        add(im.name + ".dx_over_l", "-", 1.0, "-", 1.0);
        add(im.name + ".dz_over_l", "-", 1.0, "-", 1.0);
        add(im.name + ".dalpha", "deg", kDeg, "deg", kDeg);
        add(im.name + ".clock", "deg", kDeg, "deg", kDeg);
      }
    }
    if (!body.propulsion.empty()) {
      add("thrust", "N", 1.0, "lbf", kLbf);
      add("thruster_thrust", "N", 1.0, "lbf", kLbf);
      add("throttle", "-", 1.0, "-", 1.0);
      for (const char* a : {"prop_fx", "prop_fy", "prop_fz"}) add(a, "N", 1.0, "lbf", kLbf);
      for (const char* a : {"prop_l", "prop_m", "prop_n"}) add(a, "N*m", 1.0, "ft*lbf", kLbf * kFt);
    }
    // Variable mass: current mass and propellant on board; the engines' propellant flow.
    if (body.mass_model.enabled) {
      add("mass", "kg", 1.0, "lbm", kLbm);
      add("propellant", "kg", 1.0, "lbm", kLbm);
    }
    // A body whose engines draw from tanks (an ascent vehicle): its inertial speed |v|
    // in the simulation frame (ECI for a round Earth), what an insertion cutoff reads.
    if (!body.engine_feeds.empty()) {
      add("mass_flow", "kg/s", 1.0, "lbm/s", kLbm);
      add("inertial_speed", "m/s", 1.0, "ft/s", kFt);
    }
  }
  // Per tank: its propellant.
  for (const TankModel<T>& tank : model.tanks)
    c.push_back({tank.name + ".propellant", "kg", 1.0, "lbm", kLbm});
  // Per spring: compression (+ when compressed), force (+ pushing apart),
  // stored energy.
  for (const BodySpringModel<T>& sp : model.springs) {
    c.push_back({sp.name + ".compression", "m", 1.0, "ft", kFt});
    c.push_back({sp.name + ".force", "N", 1.0, "lbf", kLbf});
    c.push_back({sp.name + ".energy", "J", 1.0, "ft*lbf", kLbf * kFt});
  }
  // Per controller: deflections, errors (and integrals of the three-axis law),
  // whether it is active (0/1).
  for (const ControllerModel<T>& ct : model.controllers) {
    auto add = [&](const std::string& q, const char* si, double si_s, const char* us, double us_s) {
      c.push_back({ct.name + "." + q, si, si_s, us, us_s});
    };
    if (ct.law == ControllerProblem::Law::kAccelerationLimit) {
      add("sensed_acceleration", "m/s^2", 1.0, "ft/s^2", kFt);
      add("throttle_command", "-", 1.0, "-", 1.0);
    } else if (ct.law == ControllerProblem::Law::kThreeAxis) {
      for (const char* a : {"delta_roll", "delta_pitch", "delta_yaw"}) add(a, "deg", kDeg, "deg", kDeg);
      for (const char* a : {"error_roll", "error_pitch", "error_yaw"}) add(a, "deg", kDeg, "deg", kDeg);
      for (const char* a : {"integral_roll", "integral_pitch", "integral_yaw"})
        add(a, "deg*s", kDeg, "deg*s", kDeg);
    } else {
      add("delta", "deg", kDeg, "deg", kDeg);
      add("error", "deg", kDeg, "deg", kDeg);
    }
    add("active", "-", 1.0, "-", 1.0);
  }
  // The core's ΔV loss against its undisturbed reference (PerformanceProblem).
  if (model.performance_core >= 0)
    c.push_back({model.bodies[model.performance_core].name + ".delta_v_loss", "m/s", 1.0, "ft/s", kFt});
  // Per joint: phase, hinge angle and rate, link length, link loads (compression
  // +), the reaction of the parent on the child at the child pivot in parent (core) axes,
  // child (auxiliary) axes and parent joint axes, and the position-level constraint error.
  for (const JointModel<T>& j : model.mechanism.joints) {
    auto add = [&](const std::string& q, const char* si, double si_s, const char* us, double us_s) {
      c.push_back({j.name + "." + q, si, si_s, us, us_s});
    };
    add("phase", "-", 1.0, "-", 1.0);
    add("theta", "deg", kDeg, "deg", kDeg);
    add("theta_rate", "deg/s", kDeg, "deg/s", kDeg);
    add("l1", "m", 1.0, "ft", kFt);
    add("l1_rate", "m/s", 1.0, "ft/s", kFt);
    add("t1", "N", 1.0, "lbf", kLbf);
    add("t2", "N", 1.0, "lbf", kLbf);
    for (const char* frame : {"parent", "child", "joint"}) {
      for (const char* a : {"x", "y", "z"})
        add(std::string("force_") + frame + "_" + a, "N", 1.0, "lbf", kLbf);
      for (const char* a : {"x", "y", "z"})
        add(std::string("moment_") + frame + "_" + a, "N*m", 1.0, "ft*lbf", kLbf * kFt);
    }
    add("drift_position", "m", 1.0, "ft", kFt);
    add("drift_angle", "deg", kDeg, "deg", kDeg);
  }
  // Every pair of bodies (i < j): body j relative to body i in body-i axes.
  if (!model.mechanism.joints.empty()) {
    for (size_t i = 0; i < model.bodies.size(); ++i)
      for (size_t j = i + 1; j < model.bodies.size(); ++j) {
        const std::string pre = model.bodies[i].name + "." + model.bodies[j].name + ".";
        for (const char* a : {"dx", "dy", "dz"}) c.push_back({pre + a, "m", 1.0, "ft", kFt});
        for (const char* a : {"dphi", "dtheta", "dpsi"})
          c.push_back({pre + a, "deg", kDeg, "deg", kDeg});
      }
  }
  AppendGeometryChannels(model, &c);  // clearances, pilot stations
  return c;
}

template <typename T>
void ComputeChannels(const Model<T>& model, const T& t, const VectorX<T>& x, Data<T>* data,
                     T* out) {
  int k = 0;
  out[k++] = t;
  const bool round = model.env.shape != EarthProblem::Shape::kFlat;
  // With joints the loads need the whole right-hand side, which evaluates every
  // body first: evaluate it once here and read the bodies from it (each body on its own
  // only when the right-hand side stopped early at a body it could not evaluate).
  // An acceleration limit senses the accelerations: they are evaluated here too.
  const bool joints = !model.mechanism.joints.empty();
  bool limits = false;
  for (const ControllerModel<T>& ct : model.controllers)
    limits = limits || ct.law == ControllerProblem::Law::kAccelerationLimit;
  bool bodies_done = false;
  if (joints || limits) bodies_done = EvaluateAccelerations(model, t, x, data).ok;
  if (joints) UpdateJointKinematics(model, t, x, data, bodies_done);
  for (int b = 0; b < static_cast<int>(model.bodies.size()); ++b) {
    if (!bodies_done) EvaluateBody(model, b, t, x, data);
    const BodyData<T>& bd = data->bodies[b];
    const int o = model.BodyOffset(b);
    for (int i = 0; i < 6; ++i) out[k++] = x[o + i];
    if (round)
      for (int i = 0; i < 3; ++i) out[k++] = bd.p_E[i];
    out[k++] = bd.latitude;
    out[k++] = bd.longitude;
    out[k++] = bd.altitude;
    const Vector3<T> v_N = bd.R_WN.transpose() * bd.v_rel_W;
    for (int i = 0; i < 3; ++i) out[k++] = v_N[i];
    const Matrix3<T> R_NB = bd.R_WN.transpose() * bd.R_WB;
    const Vector3<T> euler = Euler321FromRotation(R_NB);
    for (int i = 0; i < 3; ++i) out[k++] = euler[i];
    for (int i = 0; i < 3; ++i) out[k++] = x[o + 10 + i];
    EvaluateAirData(model, b, x, &data->bodies[b]);  // (EvaluateBody skips them without aero)
    const AeroInputs<T>& in = bd.aero_in;
    out[k++] = in.alpha;
    out[k++] = in.beta;
    out[k++] = in.airspeed;
    out[k++] = in.mach;
    out[k++] = in.qbar;
    out[k++] = bd.density;
    out[k++] = bd.pressure;
    out[k++] = bd.temperature;
    out[k++] = bd.speed_of_sound;
    out[k++] = (bd.R_WN.transpose() * bd.g_W)[2];
    for (int i = 0; i < 3; ++i) out[k++] = bd.F_aero_B[i];
    for (int i = 0; i < 3; ++i) out[k++] = bd.M_aero_B[i];
    if (!model.bodies[b].interference.empty()) {
      out[k++] = bd.interference_weight;
      out[k++] = T(static_cast<double>(bd.interference_active));
      for (const PairCoordinates<T>& pc : bd.interference_pair) {
        out[k++] = pc.dx_over_l;
        out[k++] = pc.dz_over_l;
        out[k++] = pc.alpha - pc.alpha_other;
        out[k++] = pc.clock;
      }
    }
    if (!model.bodies[b].propulsion.empty()) {
      out[k++] = bd.propulsion.engine_thrust;
      out[k++] = bd.propulsion.thruster_thrust;
      out[k++] = bd.propulsion.throttle;
      for (int i = 0; i < 3; ++i) out[k++] = bd.propulsion.F_B[i];
      for (int i = 0; i < 3; ++i) out[k++] = bd.propulsion.M_B[i];
    }
    if (model.bodies[b].mass_model.enabled) {
      out[k++] = bd.mass_now.mass;
      out[k++] = bd.propellant;
    }
    if (!model.bodies[b].engine_feeds.empty()) {
      out[k++] = bd.propulsion.total_mass_flow;
      out[k++] = SafeNorm(Vector3<T>(x.template segment<3>(o + 3)));
    }
  }
  for (const TankModel<T>& tank : model.tanks) out[k++] = x[tank.state];
  // Springs (every body's R_WB is current).
  if (!model.springs.empty()) EvaluateSprings(model, x, data);
  for (size_t s = 0; s < model.springs.size(); ++s) {
    const SpringLoads<T>& l = data->springs[s];
    out[k++] = l.compression;
    out[k++] = l.force;
    out[k++] = SpringEnergy(model.springs[s].spring, l.compression);
  }
  // Controllers (computed by EvaluateBody above).
  for (size_t ci = 0; ci < model.controllers.size(); ++ci) {
    const ControllerModel<T>& ct = model.controllers[ci];
    const ControllerData<T>& cd = data->controllers[ci];
    if (ct.law == ControllerProblem::Law::kAccelerationLimit) {
      if (bodies_done) UpdateAccelerationLimit(model, static_cast<int>(ci), t, x, data);
      out[k++] = cd.sensed_acceleration;
      out[k++] = cd.throttle_command;
    } else if (ct.law == ControllerProblem::Law::kThreeAxis) {
      for (int i = 0; i < 3; ++i) out[k++] = cd.deflection[i];
      for (int i = 0; i < 3; ++i) out[k++] = cd.error[i];
      for (int i = 0; i < 3; ++i) out[k++] = x[ct.state + 3 + i];
    } else {
      out[k++] = cd.deflection[1];
      out[k++] = cd.error[1];
    }
    out[k++] = T(cd.active ? 1.0 : 0.0);
  }
  if (model.performance_core >= 0) {
    // ΔV_loss = (v_ref − v_core)·û, û = v_ref/|v_ref|: the velocity the core lacks along
    // the direction the undisturbed core flies (0 when the reference is at rest).
    const Vector3<T> v = x.template segment<3>(model.BodyOffset(model.performance_core) + 3);
    const Vector3<T> v_ref = x.template segment<3>(model.BodyOffset(model.performance_reference) + 3);
    const T speed = SafeNorm(v_ref);
    out[k++] = ValueOf(speed) > 0.0 ? T((v_ref - v).dot(v_ref) / speed) : T(0.0);
  }
  // Joints (the loads need the whole right-hand side) and body pairs.
  if (!joints) return ComputeGeometryChannels(model, t, x, data, out + k);
  if (!bodies_done) EvaluateAccelerations(model, t, x, data);
  for (const JointState<T>& js : data->mechanism.joints) {
    out[k++] = T(static_cast<double>(js.phase));
    out[k++] = js.theta;
    out[k++] = js.theta_dot;
    out[k++] = js.l1;
    out[k++] = js.l1_dot;
    out[k++] = js.t1;
    out[k++] = js.t2;
    for (const Vector3<T>* v : {&js.F_P, &js.M_P, &js.F_C, &js.M_C, &js.F_Jp, &js.M_Jp})
      for (int i = 0; i < 3; ++i) out[k++] = (*v)[i];
    out[k++] = js.drift_position;
    out[k++] = js.drift_angle;
  }
  const int nb = static_cast<int>(model.bodies.size());
  for (int i = 0; i < nb; ++i)
    for (int j = i + 1; j < nb; ++j) {
      Vector3<T> p, e;  // the bodies' R_WB are those of x: EvaluateBody ran for each above
      RelativePlacement(Vector3<T>(x.template segment<3>(model.BodyOffset(i))), data->bodies[i].R_WB,
                        Vector3<T>(x.template segment<3>(model.BodyOffset(j))), data->bodies[j].R_WB,
                        &p, &e);
      for (int a = 0; a < 3; ++a) out[k++] = p[a];
      for (int a = 0; a < 3; ++a) out[k++] = e[a];
    }
  ComputeGeometryChannels(model, t, x, data, out + k);
}

}  // namespace sepsim::sim
