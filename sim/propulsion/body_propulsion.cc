#include "sim/propulsion/body_propulsion.h"
#include "sim/control/saturation.h"
#include "sim/core/default_scalars.h"

#include <stdexcept>
#include <string>

namespace sepsim::sim {

template <typename T>
void EvaluateBodyPropulsion(const BodyPropulsionModel<T>& model, const T& t, const T& throttle,
                            const T& ambient_pressure, BodyPropulsionLoads<T>* out,
                            const PropulsionCommands<T>& cmd) {
  out->throttle = model.has_throttle ? throttle : T(1.0);
  out->engine_thrust = T(0.0);
  out->thruster_thrust = T(0.0);
  out->F_B.setZero();
  out->M_B.setZero();
  EngineInputs<T> in;
  in.time = t;
  in.ambient_pressure = ambient_pressure;
  const bool flows = !model.flow_per_thrust.empty();
  if (flows) {
    out->mass_flow.resize(model.engines.size());  // allocates on the first call only
    out->total_mass_flow = T(0.0);
  }
  const bool each = out->thrust_each.size() == model.engines.size() &&
                    out->gimbal_each.size() == model.engines.size();
  for (size_t i = 0; i < model.engines.size(); ++i) {
    in.gimbal_pitch = model.gimbal[i][0] + model.gimbal_gain[i][0] * cmd.gimbal_pitch;
    in.gimbal_yaw = model.gimbal[i][1] + model.gimbal_gain[i][1] * cmd.gimbal_yaw;
    if (each) {
      out->thrust_each[i] = T(0.0);
      out->gimbal_each[i] = {in.gimbal_pitch, in.gimbal_yaw};
    }
    const int ig = model.ignition_trigger[i];
    const bool unlit = ig >= 0 && !(cmd.triggers != nullptr && cmd.triggers[ig].Active(t));
    if (unlit || (cmd.engine_fed != nullptr && !cmd.engine_fed[i])) {  // off or starved
      if (flows) out->mass_flow[i] = T(0.0);
      continue;
    }
    in.throttle = model.throttled[i] ? out->throttle : T(1.0);
    const int k = model.cutoff_trigger[i];
    ThrustLoads<T> l;
    T cutoff_factor(1.0);
    if (k < 0) {
      l = EvaluateEngine(model.engines[i], in);
      if (flows) cutoff_factor = CutoffFactor(model.engines[i].cutoff, t);
    } else {
      // Cutoff at the trigger's time; no cutoff before it fired (a stack copy: no heap).
      EngineModel<T> e = model.engines[i];
      const bool fired = cmd.triggers != nullptr && cmd.triggers[k].fired;
      if (!fired) e.cutoff.kind = CutoffModel<T>::Kind::kNone;
      else e.cutoff.cutoff_time = cmd.triggers[k].time;
      l = EvaluateEngine(e, in);
      if (flows) cutoff_factor = CutoffFactor(e.cutoff, t);
    }
    if (flows) {
      // ṁ = n m_c τ T_vac / (g0 Isp) (file comment of body_propulsion.h).
      const EngineModel<T>& e = model.engines[i];
      out->mass_flow[i] = T(static_cast<double>(e.count)) * cutoff_factor * in.throttle *
                          e.vacuum_thrust * model.flow_per_thrust[i];
      out->total_mass_flow += out->mass_flow[i];
    }
    if (each) out->thrust_each[i] = l.thrust;
    out->engine_thrust += T(static_cast<double>(model.engines[i].count)) * l.thrust;
    out->F_B += l.F_B;
    out->M_B += l.M_B;
  }
  for (size_t j = 0; j < model.thrusters.size(); ++j) {
    const ThrusterModel<T>& th = model.thrusters[j];
    const int k = model.fire_trigger[j];
    const ThrustLoads<T> l =
        k < 0 ? EvaluateThruster(th, t)
              : cmd.triggers != nullptr && cmd.triggers[k].fired
                    ? EvaluateThruster(th, t, true, cmd.triggers[k].time)
                    : EvaluateThruster(th, t, false, T(0.0));
    out->thruster_thrust += l.thrust;
    out->F_B += l.F_B;
    out->M_B += l.M_B;
  }
}

template <typename T>
T ThrottleLevelRate(const BodyPropulsionModel<T>& model, const T& t, const T& level,
                    const TriggerState<T>* triggers, const T* limit_command) {
  const int k = model.start_trigger;
  const ThrottleSchedule<T>& s = model.throttle;
  if (limit_command == nullptr) {
    if (k < 0) return s.LevelRate(t, level);
    const bool started = triggers != nullptr && triggers[k].fired;
    return s.LevelRateFrom(t, level, started, started ? triggers[k].time : s.start_time);
  }
  const bool started = k < 0 || (triggers != nullptr && triggers[k].fired);
  const T& start = k >= 0 && started ? triggers[k].time : s.start_time;
  const T command = s.CommandFrom(t, started, start);
  const T c = ValueOf(*limit_command) < ValueOf(command) ? *limit_command : command;
  return RateLimitedFollowerRate(c, level, s.time_constant, s.rate_limit, s.min_level, s.max_level);
}

namespace {

template <typename T>
Vector3<T> Vec(const Parameters<T>& P, const std::string& path, const std::array<double, 3>& v) {
  return Vector3<T>(P.Get(Path(path, 0), v[0]), P.Get(Path(path, 1), v[1]),
                    P.Get(Path(path, 2), v[2]));
}

template <typename T>
Vector3<T> FromReference(const Vector3<T>& p_ref, const Vector3<T>& p_RefCg_Ref) {
  const Vector3<T> d = p_ref - p_RefCg_Ref;
  return Vector3<T>(-d[0], d[1], -d[2]);
}

template <typename T>
Vector3<T> UnitDirection(const Vector3<T>& d, const std::string& path) {
  const double n = ValueOf(d.norm());
  if (!(n > 0.0)) throw std::invalid_argument(path + ": zero direction");
  return d / d.norm();
}

template <typename T>
PiecewiseLinear<T> Table(const TableProblem& tp, const Parameters<T>& P, const std::string& path,
                         Extrapolation policy) {
  PiecewiseLinear<T> f;
  f.x = tp.breakpoints;
  for (size_t k = 0; k < tp.values.size(); ++k)
    f.y.push_back(P.Get(Path(path + ".values", static_cast<int>(k)), tp.values[k]));
  f.out_of_range = policy;
  const std::string e = ValidatePiecewiseLinear(f);
  if (!e.empty()) throw std::invalid_argument(path + ": " + e);
  return f;
}

}  // namespace

template <typename T>
BodyPropulsionModel<T> BuildBodyPropulsion(const BodyProblem& body, const Vector3<T>& p_RefCg_Ref,
                                           const Parameters<T>& P) {
  BodyPropulsionModel<T> m;
  const std::string b = "bodies." + body.name;
  for (size_t i = 0; i < body.engines.size(); ++i) {
    const EngineProblem& ep = body.engines[i];
    const std::string p = Path(b + ".engines", static_cast<int>(i));
    EngineModel<T> e;
    e.p_CgE_B = FromReference(Vec(P, p + ".position", ep.position_reference), p_RefCg_Ref);
    e.d0_B = UnitDirection(Vec(P, p + ".direction", ep.direction_B), p + ".direction");
    e.vacuum_thrust = P.Get(p + ".vacuum_thrust", ep.vacuum_thrust);
    e.exit_area = P.Get(p + ".exit_area", ep.exit_area);
    e.count = ep.count;
    using Kind = typename CutoffModel<T>::Kind;
    e.cutoff.kind = ep.cutoff == EngineProblem::Cutoff::kExponential ? Kind::kExponential
                    : ep.cutoff == EngineProblem::Cutoff::kLinear    ? Kind::kLinear
                                                                     : Kind::kNone;
    if (e.cutoff.kind != Kind::kNone) {
      // An event-commanded cutoff takes its time from the trigger (no .cutoff.time path).
      if (ep.cutoff_event.empty()) e.cutoff.cutoff_time = P.Get(p + ".cutoff.time", ep.cutoff_time);
      e.cutoff.time_constant = P.Get(p + ".cutoff.time_constant", ep.cutoff_time_constant);
    }
    const std::string err = ValidateEngine(e);
    if (!err.empty()) throw std::invalid_argument(p + ": " + err);
    m.engines.push_back(e);
    m.throttled.push_back(ep.throttled ? 1 : 0);
    m.gimbal.push_back({P.Get(Path(p + ".gimbal", 0), ep.gimbal[0]),
                        P.Get(Path(p + ".gimbal", 1), ep.gimbal[1])});
    m.gimbal_gain.push_back({P.Get(Path(p + ".gimbal_gain", 0), ep.gimbal_gain[0]),
                             P.Get(Path(p + ".gimbal_gain", 1), ep.gimbal_gain[1])});
    m.cutoff_trigger.push_back(-1);
    m.ignition_trigger.push_back(-1);
  }
  // Engines that draw from tanks carry their flow per thrust, 1 / (g0 Isp).
  bool any_tank = false;
  for (const EngineProblem& ep : body.engines) any_tank = any_tank || !ep.tanks.empty();
  if (any_tank) {
    constexpr double kStandardGravity = 9.80665;  // [m/s^2] the definition of Isp
    for (size_t i = 0; i < body.engines.size(); ++i) {
      const EngineProblem& ep = body.engines[i];
      const std::string p = Path(b + ".engines", static_cast<int>(i));
      if (ep.tanks.empty()) {
        m.flow_per_thrust.push_back(T(0.0));
        continue;
      }
      if (ep.mass_flow > 0.0) {  // the flow at full thrust given (a DAVE-ML massDot)
        const T flow = P.Get(p + ".mass_flow", ep.mass_flow);
        if (!(ValueOf(flow) > 0.0)) throw std::invalid_argument(p + ".mass_flow: must be positive");
        if (!(ValueOf(m.engines[i].vacuum_thrust) > 0.0))
          throw std::invalid_argument(p + ".mass_flow: needs a positive vacuum_thrust");
        m.flow_per_thrust.push_back(flow / m.engines[i].vacuum_thrust);
        continue;
      }
      const T isp = P.Get(p + ".isp", ep.isp);
      if (!(ValueOf(isp) > 0.0)) throw std::invalid_argument(p + ".isp: must be positive");
      m.flow_per_thrust.push_back(T(1.0) / (kStandardGravity * isp));
    }
  }
  const ThrottleScheduleProblem& tp = body.throttle;
  if (tp.enabled) {
    const std::string p = b + ".throttle";
    ThrottleSchedule<T>& s = m.throttle;
    m.has_throttle = true;
    s.initial_level = P.Get(p + ".initial_level", tp.initial_level);
    if (tp.start_event.empty()) s.start_time = P.Get(p + ".start_time", tp.start_time);
    if (!tp.command.breakpoints.empty())
      s.command = Table(tp.command, P, p + ".command", Extrapolation::kHold);
    s.rate_limit = P.Get(p + ".rate_limit", tp.rate_limit);
    s.time_constant = P.Get(p + ".time_constant", tp.time_constant);
    s.min_level = P.Get(p + ".min_level", tp.min_level);
    s.max_level = P.Get(p + ".max_level", tp.max_level);
    const std::string err = ValidateThrottleSchedule(s);
    if (!err.empty()) throw std::invalid_argument(p + ": " + err);
  }
  for (size_t j = 0; j < body.thrusters.size(); ++j) {
    const ThrusterProblem& jp = body.thrusters[j];
    const std::string p = Path(b + ".thrusters", static_cast<int>(j));
    ThrusterModel<T> th;
    th.p_CgJ_B = FromReference(Vec(P, p + ".position", jp.position_reference), p_RefCg_Ref);
    th.d_B = UnitDirection(Vec(P, p + ".direction", jp.direction_B), p + ".direction");
    th.thrust = Table(jp.thrust, P, p + ".thrust", Extrapolation::kZero);
    // Event-fired thrusters are armed by the event handler (WIRING.md); timed ones now.
    th.armed = jp.fire_event.empty();
    if (th.armed) th.fire_time = P.Get(p + ".fire_time", jp.fire_time);
    m.thrusters.push_back(th);
    m.fire_trigger.push_back(-1);
  }
  return m;
}

#define SEPSIM_INSTANTIATE_BODY_PROPULSION(T)                                                   \
  template void EvaluateBodyPropulsion(const BodyPropulsionModel<T>&, const T&, const T&,       \
                                       const T&, BodyPropulsionLoads<T>*,                       \
                                       const PropulsionCommands<T>&);                           \
  template T ThrottleLevelRate(const BodyPropulsionModel<T>&, const T&, const T&,               \
                               const TriggerState<T>*, const T*);                               \
  template BodyPropulsionModel<T> BuildBodyPropulsion(const BodyProblem&, const Vector3<T>&,   \
                                                      const Parameters<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_INSTANTIATE_BODY_PROPULSION)
#undef SEPSIM_INSTANTIATE_BODY_PROPULSION

}  // namespace sepsim::sim
