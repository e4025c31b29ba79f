// The propulsion of one body as the multibody system uses it: its engines (with an
// optional throttle schedule whose level is a state of the simulation) and its thrusters,
// summed into one force and moment about the CG in body axes; and the builder from the
// scenario (BodyProblem::engines, throttle, thrusters) through dotted parameter paths.
//
//   F_B = Σ_engines n_i F_i d_i + Σ_thrusters F_j d_j,   M_B = Σ p_i × F_i   (engine.h,
//   thruster.h), F_i = max(0, m_c (T_vac τ − p_a A_e)) with τ the body's throttle level
//   for throttled engines and 1 for the others, p_a the ambient pressure at the CG.
// Propellant flow of an engine that draws from a tank (EngineProblem::isp, tanks):
//   ṁ_i = n_i m_c τ T_vac / (g0 Isp),   g0 = 9.80665 m/s² (the definition of Isp)
// — the vacuum thrust sets the flow; the back-pressure loss p_a A_e lowers the thrust, not
// the flow. An engine given its flow at full thrust (EngineProblem::mass_flow, e.g. a DAVE-ML
// model's massDot) has ṁ_i = n_i m_c τ mass_flow instead. An engine with an ignition event
// (EngineProblem::start_event) gives no thrust and no flow until its trigger is active. An engine whose tanks are all dry (or cut off by a released cross-feed) is
// starved: no thrust and no flow (PropulsionCommands::engine_fed; sim/dynamics decides).
// Ambient pressure at the CG rather than at the nozzle: the nozzles are within tens of
// metres of the CG, where the pressure differs by < 1 % at any separation altitude.
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in body_propulsion.cc.
#pragma once

#include <array>
#include <vector>

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"
#include "sim/core/trigger.h"
#include "sim/problem/parameters.h"
#include "sim/problem/problem.h"
#include "sim/propulsion/engine.h"
#include "sim/propulsion/throttle.h"
#include "sim/propulsion/thruster.h"

namespace sepsim::sim {

template <typename T>
struct BodyPropulsionModel {
  std::vector<EngineModel<T>> engines;
  std::vector<char> throttled;              ///< per engine: follows the throttle level
  std::vector<std::array<T, 2>> gimbal;     ///< [rad] per engine: fixed (pitch, yaw)
  /// [rad/rad] per engine: gimbal (pitch, yaw) per controller deflection (pitch, yaw)
  std::vector<std::array<T, 2>> gimbal_gain;
  std::vector<ThrusterModel<T>> thrusters;
  bool has_throttle = false;
  ThrottleSchedule<T> throttle;
  int throttle_state = -1;  ///< index of the level τ in the system state (−1: none)
  // Event-started parts: indices into the model's triggers (−1: timed, sim/core/trigger.h).
  std::vector<int> cutoff_trigger;  ///< per engine: cutoff commanded by a trigger
  std::vector<int> ignition_trigger;  ///< per engine: off (no thrust, no flow) until a trigger
  std::vector<int> fire_trigger;    ///< per thruster: fired by a trigger
  int start_trigger = -1;           ///< throttle schedule started by a trigger
  /// Index into the model's controllers of the acceleration limit on this body's throttle
  /// (sim/control/acceleration_limit.h), −1: none.
  int acceleration_limit = -1;
  /// [kg/(N s)] per engine: 1 / (g0 Isp), 0 for an engine without a tank; empty when no
  /// engine of the body has one (then nothing of the flow is computed).
  std::vector<T> flow_per_thrust;

  bool empty() const { return engines.empty() && thrusters.empty(); }
};

template <typename T>
struct BodyPropulsionLoads {
  T throttle{1.0};                      ///< [-] level τ used
  T engine_thrust{0.0};                 ///< [N] Σ n_i F_i
  T thruster_thrust{0.0};               ///< [N] Σ F_j
  Vector3<T> F_B = Vector3<T>::Zero();  ///< [N] body axes
  Vector3<T> M_B = Vector3<T>::Zero();  ///< [N m] about the CG, body axes
  /// [kg/s] per engine entry (all n engines of it), when the body's engines draw from tanks
  /// (sized on first use: Data<T> sizes it up front); and their sum.
  std::vector<T> mass_flow;
  T total_mass_flow{0.0};
  /// Per engine entry, when sized to the number of engines (Data<T> sizes it up front; not
  /// sized: not written): thrust per engine F [N] (0 while starved) and gimbal (pitch, yaw)
  /// [rad] — what the engine's plume follows (sim/geometry/plume.h).
  std::vector<T> thrust_each;
  std::vector<std::array<T, 2>> gimbal_each;
};

/// What the rest of the simulation supplies to the propulsion at each evaluation.
template <typename T>
struct PropulsionCommands {
  /// The model's trigger states (Data<T>::triggers), or nullptr: event-started parts off.
  const TriggerState<T>* triggers = nullptr;
  /// [rad] the body's controller deflections (pitch, yaw) for the gimbal (sim/control/
  /// WIRING.md); each engine adds gimbal_gain · deflection to its fixed gimbal.
  T gimbal_pitch{0.0}, gimbal_yaw{0.0};
  /// Per engine: 1 fed, 0 starved (its tanks dry); nullptr: every engine fed.
  const char* engine_fed = nullptr;
};

/// Sum of the body's engine and thruster loads at time t [s], throttle level τ [-] (1 when
/// the body has no schedule) and ambient pressure p_a [Pa]. Allocates nothing.
template <typename T>
void EvaluateBodyPropulsion(const BodyPropulsionModel<T>& model, const T& t, const T& throttle,
                            const T& ambient_pressure, BodyPropulsionLoads<T>* out,
                            const PropulsionCommands<T>& commands = PropulsionCommands<T>());

/// τ̇ [1/s] of the body's throttle level (its schedule, started by its trigger if any).
/// With `limit_command` (an acceleration limit's c_lim [-]) the level follows
/// min(C(t), c_lim) instead of C(t).
template <typename T>
T ThrottleLevelRate(const BodyPropulsionModel<T>& model, const T& t, const T& level,
                    const TriggerState<T>* triggers, const T* limit_command = nullptr);

/// Builds the body's propulsion from the scenario. Positions are given in the body's
/// reference coordinates (station aft, butt line right, waterline up) and become body
/// axes from the CG p_RefCg_Ref. Paths (prefix bodies.<name>.):
///   engines[i].position[k], .direction[k], .vacuum_thrust, .exit_area, .gimbal[k],
///   .cutoff.time, .cutoff.time_constant; throttle.initial_level, .start_time,
///   .command.values[k], .rate_limit, .time_constant, .min_level, .max_level;
///   thrusters[j].position[k], .direction[k], .thrust.values[k], .fire_time;
///   engines[i].isp for an engine with tanks.
/// throttle_state is left −1 (the caller assigns state indices).
/// @throws std::invalid_argument naming the path of an unusable entry.
template <typename T>
BodyPropulsionModel<T> BuildBodyPropulsion(const BodyProblem& body, const Vector3<T>& p_RefCg_Ref,
                                           const Parameters<T>& params);

}  // namespace sepsim::sim
