// The equations of motion of the bodies as an OdeSystem for the integrators.
//
// Order of evaluation in Derivative() (written once, here, because later models read
// what earlier ones computed):
//   1. kinematics: R_WB from the quaternion; Earth-fixed position, geodetic
//      latitude/longitude/altitude, local NED axes, Earth-relative velocity;
//   2. environment at the body: atmosphere (needs altitude), wind (needs altitude and
//      NED axes), gravitation (needs position; Appendix B relief needs velocity);
//   3. air data: air-relative velocity and rates in body axes, α, β, Mach, q̄;
//   3b. the body's controllers: sensed attitude, rates, α → deflections, written
//      to AeroInputs::delta (surfaces) or to the engines' gimbal (sim/control/WIRING.md);
//   4. force and moment contributions, summed in this order: aerodynamics (needs the air
//      data and the deflections), propulsion (ambient pressure, throttle state, gimbal,
//      triggers), springs (need every body's pose: after all bodies), joint reactions;
//   5. Newton–Euler: v̇ = F/m + g, ω̇ = I⁻¹(M − ω × Iω), q̇ = ½ q ⊗ ω, ṗ = v;
//   7. state derivative, then throttle levels and controller states.
// Nothing here allocates: Data<T> holds every buffer.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "sim/dynamics/model.h"
#include "sim/dynamics/sample_table.h"
#include "sim/integrators/ode_system.h"

namespace sepsim::sim {

/// Steps 1–4 for one body: fills data->bodies[b]. Returns !ok for a non-finite input.
/// The air data (bd.aero_in: airspeed, q̄, Mach, α, β, air-relative rates) only when the
/// body's models read them (aerodynamics, interference, a controller); EvaluateAirData
/// completes them for readers such as the output channels.
template <typename T>
RhsStatus EvaluateBody(const Model<T>& model, int b, const T& t, const VectorX<T>& x,
                       Data<T>* data);

/// Step 3 of EvaluateBody for body b: bd->aero_in's airspeed, q̄, Mach, α, β and
/// air-relative rates, from what EvaluateBody left in *bd at the same x.
template <typename T>
void EvaluateAirData(const Model<T>& model, int b, const VectorX<T>& x, BodyData<T>* bd);

/// Steps 1–6 of the equations of motion at (t, x): every body's loads and the
/// accelerations data->bodies[b].a_W, alpha_B including the joint reactions (which are
/// left in data->mechanism, with their per-joint loads when `joint_loads`). Used by
/// Derivative (without the loads) and by the joint-load channels and events.
template <typename T>
RhsStatus EvaluateAccelerations(const Model<T>& model, const T& t, const VectorX<T>& x,
                                Data<T>* data, bool joint_loads = true);

/// An acceleration limit (controller c, law acceleration_limit) at (t, x), after the
/// accelerations of EvaluateAccelerations at the same (t, x): its sensed acceleration
/// |a − g| at the body's CG, joint reactions included, and its throttle command c_lim
/// (sim/control/acceleration_limit.h; the maximum level while inactive) into
/// data->controllers[c].
template <typename T>
void UpdateAccelerationLimit(const Model<T>& model, int c, const T& t, const VectorX<T>& x,
                             Data<T>* data) {
  const ControllerModel<T>& cm = model.controllers[c];
  ControllerData<T>& cd = data->controllers[c];
  const BodyData<T>& bd = data->bodies[cm.body];
  const BodyPropulsionModel<T>& prop = model.bodies[cm.body].propulsion;
  cd.active = cm.enable_trigger < 0 || data->triggers[cm.enable_trigger].Active(t);
  cd.sensed_acceleration = SafeNorm(Vector3<T>(bd.a_W - bd.g_W));
  cd.throttle_command = cd.active ? cm.acceleration_limit.Command(T(x[prop.throttle_state]),
                                                                 cd.sensed_acceleration,
                                                                 prop.throttle.max_level)
                                  : prop.throttle.max_level;
}

/// Loads of every spring at state x into data->springs (needs every body's
/// R_WB in data->bodies, i.e. EvaluateBody for all bodies first). Allocates nothing.
template <typename T>
void EvaluateSprings(const Model<T>& model, const VectorX<T>& x, Data<T>* data) {
  for (size_t s = 0; s < model.springs.size(); ++s) {
    const BodySpringModel<T>& sm = model.springs[s];
    data->springs[s] = EvaluateSpring(
        sm.spring, Vector3<T>(x.template segment<3>(model.BodyOffset(sm.body_a))),
        data->bodies[sm.body_a].R_WB, Vector3<T>(x.template segment<3>(model.BodyOffset(sm.body_b))),
        data->bodies[sm.body_b].R_WB);
  }
}

/// An output channel. Values are computed in SI (angles in rad); when written they are
/// scaled to the display unit of the chosen system (angles in deg in both).
struct Channel {
  std::string name;         ///< "ball.altitude"
  std::string si_unit;      ///< display unit in SI output, e.g. "m", "deg"
  double si_scale = 1.0;    ///< display = value · si_scale
  std::string us_unit;      ///< display unit in US output, e.g. "ft", "deg"
  double us_scale = 1.0;    ///< display = value · us_scale
};

/// The channel list of a model (time first).
template <typename T>
std::vector<Channel> ModelChannels(const Model<T>& model);

/// Evaluate every channel at (t, x) into out (size = ModelChannels().size()).
template <typename T>
void ComputeChannels(const Model<T>& model, const T& t, const VectorX<T>& x, Data<T>* data,
                     T* out);

/// Samples recorded by the observer.
template <typename T>
struct Trajectory {
  std::vector<Channel> channels;
  SampleTable<T> samples;  ///< samples[k][c]: channel c at output k (sample_table.h)
};

template <typename T>
class MultibodySystem final : public OdeSystem<T> {
 public:
  explicit MultibodySystem(const Model<T>& model);

  int StateSize() const override { return model_.StateSize(); }
  RhsStatus Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) override;
  const std::vector<EventSpec>& Events() const override { return event_specs_; }
  void EventFunctions(const T& t, const VectorX<T>& x, VectorX<T>* g) override;
  EventAction HandleEvent(int k, const T& t, VectorX<T>* x) override;
  void Output(const T& t, const VectorX<T>& x) override;
  /// Attitude quaternions back to unit norm once they drift beyond
  /// QuaternionNormTolerance(rtol) (any drift mode; rare); and with
  /// mechanism.drift: projection, the attached joints' constraints (ProjectOntoJoints).
  RhsStatus Project(const T& t, VectorX<T>* x, bool* changed) override;
  std::string StateName(int i) const override;
  /// The next knot after t of a time schedule: L1DD(t) profiles,
  /// throttle commands, thruster histories (once fired) and engine cutoffs (once
  /// commanded), each at its start time plus its table's times.
  double NextDiscontinuity(double t) const override;

  const Trajectory<T>& trajectory() const { return trajectory_; }
  /// Moves the recorded trajectory out (Simulate: no copy of every Jet sample).
  Trajectory<T> TakeTrajectory() { return std::move(trajectory_); }
  Data<T>& data() { return data_; }

 private:
  const Model<T>& model_;
  Data<T> data_;
  std::vector<EventSpec> event_specs_;
  Trajectory<T> trajectory_;
  std::vector<T> channel_buffer_;
  // Per model event, the pair/point clearance monitor its channel is (−1: any
  // other channel); all_events_are_clearances_: EventFunctions needs no other channel.
  std::vector<int> event_monitor_;
  bool all_events_are_clearances_ = false;
  // Joint phases: apply the named events and every armed condition that
  // already holds at (t, x); returns the number of joint phase changes.
  // Snapshot: record the phases first (false: the caller did, before
  // advancing a joint itself); the names of every phase change since fire triggers.
  int SettleJoints(const T& t, const VectorX<T>& x, std::vector<std::string> names,
                   bool snapshot = true);
  void JointEventValues(const T& t, const VectorX<T>& x);
  // Fires the triggers listening for `name` at event time t; returns
  // how many fired.
  int FireTriggers(const std::string& name, const T& t);
  // HandleEvent without the mass switches.
  EventAction HandleEventAt(int k, const T& t, VectorX<T>* x);
  // DAVE-ML mass-model switches whose event has been handled at event k: switched on, the
  // body's position and velocity moved to the new CG; returns whether any switched.
  bool SwitchMassModels(int k, VectorX<T>* x);
  std::vector<int> phases_before_;  ///< joint phases before SettleJoints (names it emitted)
};

#define SEPSIM_DECLARE_MULTIBODY_SYSTEM(T) extern template class MultibodySystem<T>;
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_MULTIBODY_SYSTEM)

}  // namespace sepsim::sim
