// Model<T> (constant description) and Data<T> (workspace) of a multibody simulation,
// after Pinocchio's Model/Data split. BuildModel<T> makes a Model from the Problem and the
// parameters; algorithms take (model, data, …) and never modify the model.
//
// State layout (maximal coordinates, 13 numbers per body, in body order):
//   p_WBo_W [m] (3)   position of the mass centre in the simulation frame W
//   v_WBo_W [m/s] (3) its velocity in W
//   q_WB (4)          unit quaternion (w, x, y, z), v_W = R_WB v_B
//   w_WB_B [rad/s] (3) inertial angular velocity, body axes
// W is inertial: the flat non-rotating local frame (x north, y east, z down, origin at
// altitude 0) or ECI (coincident with ECEF at t = 0) for round Earths.
// After the bodies' states: the throttle levels, then the controllers' states, then the
// tanks' propellant masses [kg] (extra_state_size in all; sim/control/WIRING.md).
//
// VARIABLE MASS (bodies with tanks; Model::tanks, MassPropertiesModel). Per tank k the
// propellant mass m_k is a state, ṁ_k = −Σ ṁ_i over the engines i it feeds now
// (sim/propulsion/body_propulsion.h). A body with tanks has, at each evaluation,
//   m   = m_empty + P,                       P = Σ m_k over its tanks, f = P / P_full
//   c   = c_empty + f (c_full − c_empty)     (CG, reference coordinates)
//   I   = I_empty + f (I_full − I_empty)     (about the current CG, body axes)
// with m_empty = m_full − P_full. The body's reference frame (the structure) is fixed; the
// CG moves in it, and the state's position and velocity are those of the current CG. The
// equations of motion are those of an instantaneous rigid body with the current mass
// properties and the thrust as an external force:
//   m v̇ = F + m g,     I ω̇ = M − ω × I ω        (M about the current CG)
// Kept: the thrust (which already contains the exhaust momentum flux: the Isp is the
// effective exhaust velocity / g0), the mass-flow bookkeeping and the current m, c, I in
// every right-hand side (and in the joint solver, which reads them through its views of the
// bodies, sim/dynamics/joints.h). Dropped: jet damping (−ṁ r_e × (ω × r_e), r_e the nozzle
// from the CG), the İ ω term, the Coriolis and relative-acceleration terms of the
// propellant's flow inside the body (2 ω × ṁ ċ-type terms and m c̈). These are of order
// ṁ l² ω against I ω̇ and vanish at zero rate; İ ω and jet damping are of the same order and
// opposite sense (keeping İ ω alone would spin up a burning body whose exhaust carries its
// angular momentum away — unphysical), so both are left out together; at the rates of an
// ascent or a separation (a few deg/s) their moment is below 1 % of the control moments.
// A body with a DAVE-ML mass model (MassPropertiesModel::daveml, sim/dynamics/daveml_mass.h)
// takes m, c and I from the model instead, as functions of each tank's propellant used and
// of configuration flags (mass switches) set at events; the aerodynamic moments are then
// about the model's moment reference centre, carried to the CG with −p_MrcCg × F. When a
// flag switches (staging), the CG jumps in the structure and the state's position and
// velocity move with it (MultibodySystem::SwitchMassModels); ω is unchanged.
// A depletion is an event (<tank>.depleted): the tank's mass is set to exactly 0 and it
// feeds nothing more. A moving CG (c_empty ≠ c_full) is refused on a body with joints,
// springs or geometry (their attachment points are held relative to the full CG).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/aero/aero_model.h"
#include "sim/aero/database_aero.h"
#include "sim/control/controller.h"
#include "sim/core/trigger.h"          // event-started parts
#include "sim/aero/interference.h"
#include "sim/environment/atmosphere.h"
#include "sim/environment/earth.h"
#include "sim/environment/gravity.h"
#include "sim/environment/wind.h"
#include "sim/core/default_scalars.h"
#include "sim/core/eigen_types.h"
#include "sim/core/rotation.h"
#include "sim/core/scalar.h"
#include "sim/integrators/integrator.h"
#include "sim/mechanics/joint_solver.h"
#include "sim/mechanics/mechanism.h"
#include "sim/problem/parameters.h"
#include "sim/problem/problem.h"
#include "sim/propulsion/body_propulsion.h"
#include "sim/propulsion/spring.h"           // springs
#include "sim/dynamics/geometry_model.h"
#include "sim/dynamics/daveml_mass.h"

namespace sepsim::sim {

inline constexpr int kBodyStateSize = 13;

/// Offsets of a body's state components.
struct BodyStateIndex {
  int p = 0, v = 3, q = 6, w = 10;
};

/// The environment's constants. Plain double: Earth, gravity, atmosphere and wind
/// constants are not differentiated (a Jet run treats them as exact).
struct EnvironmentModel {
  EarthProblem::Shape shape = EarthProblem::Shape::kFlat;
  bool rotating = false;
  EarthParams earth;  ///< ellipsoid or sphere; rotation_rate = 0 when not rotating
  GravityProblem::Model gravity = GravityProblem::Model::kConstant;
  double g0 = 9.80665;  ///< [m/s^2] constant gravity
  ZonalGravityParams zonal;
  CentrifugalReliefGravityParams relief;
  AtmosphereProblem::Model atmosphere = AtmosphereProblem::Model::kUs1976;
  ExponentialAtmosphereParams exponential;
  WindParams wind;
};

/// A body: mass, inverse inertia and whether it is diagonal (BuildBody; I_B v and I_B⁻¹ v
/// per axis then, InertiaTimes, InverseInertiaTimes) in RigidBodyInertia, the joint
/// solver's view of it (sim/mechanics/joint_solver.h).
/// A propellant tank: its mass [kg] is the state x[state] (Model::tanks).
template <typename T>
struct TankModel {
  std::string name;      ///< events <name>.depleted, channel <name>.propellant
  int body = -1;         ///< the body that carries it
  int state = -1;        ///< index of its propellant mass in the state
  T capacity{0.0};       ///< [kg] full
  T initial{0.0};        ///< [kg] at the start
};

/// Where an engine draws from, in order of use (BodyModel::engine_feeds): a tank, and for a
/// tank on another body the joints between the two bodies; the cross-feed line is open
/// while one of them is attached (in a phase other than free). Released, it is cut for
/// good: the engine draws from its next tank, or is starved.
struct EngineFeed {
  int tank = -1;            ///< index into Model::tanks
  std::vector<int> joints;  ///< cross-feed: joints linking the engine's and the tank's body
};

/// The variable mass properties of a body with tanks (model.h file comment).
template <typename T>
struct MassPropertiesModel {
  bool enabled = false;        ///< the body has tanks
  bool cg_moves = false;       ///< c_empty ≠ c_full (values)
  std::vector<int> tanks;      ///< indices into Model::tanks
  T empty_mass{0.0};           ///< [kg] m_full − P_full
  T capacity{0.0};             ///< [kg] P_full
  Matrix3<T> I_full_B, I_empty_B;  ///< [kg m^2] about the respective CGs, body axes
  Vector3<T> cg_empty_B = Vector3<T>::Zero();  ///< [m] empty CG from the full CG, body axes
  bool inertia_diagonal = false;   ///< both inertias diagonal
  /// A DAVE-ML mass model instead of the interpolation (sim/dynamics/daveml_mass.h), or
  /// null. Its inputs' sources: per input, the tank (index into Model::tanks) of a
  /// .consumed/.propellant input, or the switch (index into Model::mass_switches) of a
  /// .happened input (−1 for constants).
  std::shared_ptr<const DavemlMassModel> daveml;
  std::vector<int> daveml_source;
};

/// A configuration flag of a DAVE-ML mass model (an input bound to "<event>.happened"):
/// 0 until the event is handled, 1 from then on (Data::mass_switch_on). When it switches,
/// the body's CG moves in its structure at once (staging: the first stage is dropped):
/// the state's position and velocity follow the CG (multibody_system_impl.h).
struct MassSwitchModel {
  int body = -1;
  int trigger = -1;  ///< index into Model::triggers (the event and its delay)
};

template <typename T>
struct BodyModel : RigidBodyInertia<T> {
  std::string name;
  Matrix3<T> I_B;               ///< [kg m^2] inertia about the CG, body axes
  Vector3<T> p_RefCg_Ref;       ///< [m] CG in the vehicle reference coords (station, BL, WL)
  BodyPropulsionModel<T> propulsion;  ///< engines, throttle, thrusters
  AeroReference<T> aero_ref;
  ConstantAeroModel<T> aero;
  DatabaseAeroModel aero_db;  ///< table / DAVE-ML model (enabled instead of aero)
  DatabaseAeroAdjustment<T> aero_adjust;  ///< its scale, bias and table values by path
  std::vector<InterferenceModel<T>> interference;  ///< proximity increments
  /// Variable mass (tanks); when enabled the current values are in BodyData (mass_now).
  MassPropertiesModel<T> mass_model;
  /// Per engine, its feeds in order of use (empty: no engine of the body draws from a tank;
  /// an engine without tanks has no feed and is always fed).
  std::vector<std::vector<EngineFeed>> engine_feeds;
};

/// I_B v and I_B⁻¹ v of a body (body axes). A diagonal inertia takes one product per
/// axis: the same values, bit for bit (the general product only adds exact zeros).
/// Flattened: for a Jet, g++ otherwise calls out of line for each Jet product here.
template <typename T>
SEPSIM_FLATTEN Vector3<T> InertiaTimes(const BodyModel<T>& body, const Vector3<T>& v) {
  if (body.inertia_diagonal)
    return Vector3<T>(body.I_B(0, 0) * v[0], body.I_B(1, 1) * v[1], body.I_B(2, 2) * v[2]);
  return body.I_B * v;
}
template <typename T>
SEPSIM_FLATTEN Vector3<T> InverseInertiaTimes(const BodyModel<T>& body, const Vector3<T>& v) {
  if (body.inertia_diagonal)
    return Vector3<T>(body.I_inv_B(0, 0) * v[0], body.I_inv_B(1, 1) * v[1], body.I_inv_B(2, 2) * v[2]);
  return body.I_inv_B * v;
}

/// A continuous event on an output channel.
struct EventModel {
  std::string name;
  int channel = -1;       ///< index into the channel list
  double threshold = 0.0; ///< [SI]
  EventDirection direction = EventDirection::kEither;
  bool stop = true;
  int recontact_monitor = -1;  ///< armed only after this pair's release (else −1)
};

/// A sequence event (EventProblem::after): at its trigger's time (the event it follows plus
/// its delay) the name is emitted, as a model event's would be.
struct SequenceEventModel {
  std::string name;
  int trigger = -1;  ///< index into Model::triggers (a delayed one)
};

/// A spring between two bodies (sim/propulsion/spring.h).
template <typename T>
struct BodySpringModel {
  std::string name;
  int body_a = -1, body_b = -1;  ///< body indices (A, B)
  SpringModel<T> spring;
};

template <typename T>
struct Model {
  std::string name;
  EnvironmentModel env;
  std::vector<BodyModel<T>> bodies;
  std::vector<EventModel> events;
  MechanismModel<T> mechanism;  ///< joints between the bodies (sim/mechanics)
  GeometryModel geometry;       ///< outlines, clearance monitors, pilot stations
  T start_time{0.0};       ///< [s]
  double stop_time = 0.0;  ///< [s]
  VectorX<T> x0;           ///< initial state
  IntegratorOptions integrator;
  OutputProblem::Units output_units = OutputProblem::Units::kSi;
  /// Performance penalty (PerformanceProblem): the core and its undisturbed reference
  /// (the last body), or −1 without one; channel <core>.delta_v_loss.
  int performance_core = -1, performance_reference = -1;

  /// States after the bodies': throttle levels, then controller
  /// states (sim/control/WIRING.md), at indices kBodyStateSize·bodies.size() + k.
  int extra_state_size = 0;
  std::vector<BodySpringModel<T>> springs;       ///< [propulsion]
  std::vector<ControllerModel<T>> controllers;   ///< [control]
  /// Named events that start cutoffs, thrusters, throttle schedules
  /// and controllers; Data<T>::triggers holds their state.
  std::vector<TriggerModel<T>> triggers;
  /// Trigger events with a delay (t = event time + delay) get an event function each, so
  /// the integrator steps exactly to them: indices into triggers.
  std::vector<int> delayed_triggers;
  /// Propellant tanks (states after the controllers'); their depletion events follow the
  /// delayed triggers' in the event list.
  std::vector<TankModel<T>> tanks;
  std::vector<SequenceEventModel> sequence_events;
  /// Configuration flags of DAVE-ML mass models (MassSwitchModel).
  std::vector<MassSwitchModel> mass_switches;
  /// [SI] per event (index of events): its threshold, the scenario's events at their
  /// paths events[i].threshold (an insertion target carries derivatives).
  std::vector<T> event_threshold;

  int StateSize() const {
    return kBodyStateSize * static_cast<int>(bodies.size()) + extra_state_size;
  }
  int BodyOffset(int body) const { return kBodyStateSize * body; }
  int FindBody(const std::string& body_name) const;
};

/// Rescales the bodies' attitude quaternions in x that drifted beyond
/// QuaternionNormTolerance(integrator.rtol) (sim/core/rotation.h: the equations of motion
/// carry no norm-restoring term); returns whether any was. For OdeSystem::Project.
template <typename T>
bool NormalizeDriftedAttitudes(const Model<T>& model, VectorX<T>* x) {
  const double tolerance = QuaternionNormTolerance(model.integrator.rtol);
  bool normalized = false;
  for (int b = 0; b < static_cast<int>(model.bodies.size()); ++b) {
    Vector4<T> q = x->template segment<4>(model.BodyOffset(b) + 6);
    if (!NormalizeDriftedQuaternion(&q, tolerance)) continue;
    x->template segment<4>(model.BodyOffset(b) + 6) = q;
    normalized = true;
  }
  return normalized;
}

/// Per-body quantities computed by the right-hand side (and by the output functions).
/// R_WB (rotation body → W), a_W [m/s^2] (acceleration of the CG, joint reactions
/// included) and alpha_B [rad/s^2] (angular acceleration, body axes) are in
/// RigidBodyMotion, the joint solver's view of a body (sim/mechanics/joint_solver.h).
template <typename T>
struct BodyData : RigidBodyMotion<T> {
  Vector3<T> p_E;             ///< [m] position in Earth-fixed axes (W for flat)
  T latitude{0}, longitude{0}, altitude{0};  ///< [rad, rad, m] geodetic
  Matrix3<T> R_WN;            ///< rotation local NED → W
  Vector3<T> v_rel_W;         ///< [m/s] Earth-relative velocity in W
  Vector3<T> wind_W;          ///< [m/s] air velocity in W
  Vector3<T> g_W;             ///< [m/s^2] gravitation (plus relief for the Appendix B model)
  T density{0}, pressure{0}, temperature{0}, speed_of_sound{1};
  /// Whether EvaluateEnvironment wrote the parts its environment keeps constant (flat
  /// Earth's R_WN, latitude, longitude; calm air's wind; a flat Earth's constant g; no
  /// atmosphere's air state): it writes them on the first evaluation only. By convention a
  /// BodyData serves one model's environment (Data(model); nothing links them otherwise).
  bool environment_constants = false;
  AeroInputs<T> aero_in;
  AeroCoefficients<T> aero_coeff;
  AeroWorkspace<T> aero_ws;  ///< DAVE-ML slots, allocated once
  Vector3<T> F_aero_B, M_aero_B;  ///< [N], [N m] about the CG
  T interference_weight{0.0};     ///< Σ blend weights of the entries [-]
  int interference_active = 0;    ///< 1-based entry of largest weight, 0: none
  /// Per interference entry: its pair coordinates at the last evaluation (channels).
  std::vector<PairCoordinates<T>> interference_pair;
  BodyPropulsionLoads<T> propulsion;  ///< engines + thrusters, body axes
  /// Variable mass (BodyModel::mass_model enabled): current mass and inverse inertia (the
  /// joint solver's view of such a body), inertia, CG from the full CG in body axes, and
  /// propellant on board.
  RigidBodyInertia<T> mass_now;
  Matrix3<T> I_B_now;
  Vector3<T> cg_shift_B = Vector3<T>::Zero();
  T propellant{0.0};                ///< [kg] Σ of its tanks
  /// DAVE-ML mass model: its workspace, its inputs (SI) and the CG from the aerodynamic
  /// moment reference centre the model gives (body axes; the aerodynamic moments are
  /// carried from that centre to the CG with −p_MrcCg_B × F).
  DavemlWorkspace<T> mass_ws;
  std::vector<T> mass_inputs;
  Vector3<T> p_MrcCg_B = Vector3<T>::Zero();
  /// Per engine (BodyModel::engine_feeds non-empty): the tank it draws from now (−1:
  /// starved, or no tank) and whether it is fed (PropulsionCommands::engine_fed).
  std::vector<int> engine_tank;
  std::vector<char> engine_fed;
  Vector3<T> F_total_W;           ///< [N] non-gravitational force, W
  Vector3<T> M_total_B;           ///< [N m] about the CG, body axes
};

/// The current mass properties of a body with tanks carrying `propellant` [kg] on board
/// (model.h, VARIABLE MASS): linear in the propellant fraction f = P / P_full.
template <typename T>
SEPSIM_FLATTEN void SetMassProperties(const MassPropertiesModel<T>& mm, const T& propellant,
                                      BodyData<T>* bd) {
  bd->propellant = propellant;
  const T f = propellant / mm.capacity;
  bd->mass_now.mass = mm.empty_mass + propellant;
  bd->mass_now.inertia_diagonal = mm.inertia_diagonal;
  if (mm.inertia_diagonal) {
    bd->I_B_now.setZero();
    bd->mass_now.I_inv_B.setZero();
    for (int i = 0; i < 3; ++i) {
      bd->I_B_now(i, i) = mm.I_empty_B(i, i) + f * (mm.I_full_B(i, i) - mm.I_empty_B(i, i));
      bd->mass_now.I_inv_B(i, i) = T(1.0) / bd->I_B_now(i, i);
    }
  } else {
    bd->I_B_now = mm.I_empty_B + f * (mm.I_full_B - mm.I_empty_B);
    bd->mass_now.I_inv_B = bd->I_B_now.inverse();
  }
  // c − c_full = (1 − f)(c_empty − c_full), body axes.
  if (mm.cg_moves) bd->cg_shift_B = (T(1.0) - f) * mm.cg_empty_B;
}

/// The current mass properties of a body with a DAVE-ML mass model (daveml_mass.h) at state
/// x and switches `switch_on`: mass, inertia, the CG from the body's CG at the start
/// (cg_shift_B; BodyModel::p_RefCg_Ref is that CG) and from the moment reference centre.
template <typename T>
DavemlStatus SetDavemlMassProperties(const Model<T>& model, const BodyModel<T>& body,
                                     const VectorX<T>& x, const std::vector<char>& switch_on,
                                     BodyData<T>* bd) {
  const MassPropertiesModel<T>& mm = body.mass_model;
  const DavemlMassModel& dm = *mm.daveml;
  for (size_t i = 0; i < dm.inputs.size(); ++i) {
    const int src = mm.daveml_source[i];
    switch (dm.inputs[i].kind) {
      case DavemlMassInput::Kind::kConstant: break;
      case DavemlMassInput::Kind::kEvent:
        bd->mass_inputs[i] = T(switch_on[src] ? 1.0 : 0.0);
        break;
      case DavemlMassInput::Kind::kPropellant:
        bd->mass_inputs[i] = x[model.tanks[src].state];
        break;
      case DavemlMassInput::Kind::kConsumed:
        bd->mass_inputs[i] = model.tanks[src].capacity - x[model.tanks[src].state];
        break;
    }
  }
  DavemlMassValues<T> v;
  const DavemlStatus s = EvaluateDavemlMass(dm, bd->mass_inputs, &bd->mass_ws, &v);
  if (!s.ok) return s;
  T propellant(0.0);
  for (const int k : mm.tanks) propellant += x[model.tanks[k].state];
  bd->propellant = propellant;
  bd->mass_now.mass = v.mass;
  bd->mass_now.inertia_diagonal = v.inertia_diagonal;
  bd->I_B_now = v.I_B;
  if (v.inertia_diagonal) {
    bd->mass_now.I_inv_B.setZero();
    for (int i = 0; i < 3; ++i) bd->mass_now.I_inv_B(i, i) = T(1.0) / v.I_B(i, i);
  } else {
    bd->mass_now.I_inv_B = v.I_B.inverse();
  }
  const Vector3<T> d = v.p_RefCg_Ref - body.p_RefCg_Ref;  // reference → body axes
  bd->cg_shift_B = Vector3<T>(-d[0], d[1], -d[2]);
  bd->p_MrcCg_B = v.p_MrcCg_B;
  return s;
}

/// The bodies of a Model and a Data as the joint solver sees them (JointBodiesOf,
/// sim/dynamics/joints.h), and the storage those views were formed from: formed again
/// only when that changes (another model, a copied Data).
template <typename T>
struct JointBodiesCache {
  std::vector<JointBody<T>> records;  ///< one per body (room made by Data's constructor)
  JointBodies<T> bodies;
  const BodyModel<T>* model_bodies = nullptr;
  std::size_t count = 0;
  const BodyData<T>* data_bodies = nullptr;
};

/// Workspace: everything the right-hand side writes, allocated once.
template <typename T>
struct Data {
  explicit Data(const Model<T>& model)
      : bodies(model.bodies.size()),
        mechanism(model.mechanism, model.bodies.size()),
        springs(model.springs.size()),
        controllers(model.controllers.size()),
        triggers(model.triggers.size()) {
    joint_bodies.records.reserve(model.bodies.size());
    for (size_t b = 0; b < bodies.size(); ++b) {
      if (model.bodies[b].aero_db.enabled) bodies[b].aero_ws.Init(model.bodies[b].aero_db);
      const size_t n_engines = model.bodies[b].propulsion.engines.size();
      bodies[b].propulsion.thrust_each.assign(n_engines, T(0.0));
      bodies[b].propulsion.gimbal_each.assign(n_engines, {T(0.0), T(0.0)});
      bodies[b].interference_pair.resize(model.bodies[b].interference.size());
      const size_t ne = model.bodies[b].engine_feeds.size();
      if (ne > 0) {
        bodies[b].engine_tank.assign(ne, -1);
        bodies[b].engine_fed.assign(ne, 1);
        bodies[b].propulsion.mass_flow.assign(ne, T(0.0));
      }
    }
    tank_dry.resize(model.tanks.size());
    for (size_t k = 0; k < model.tanks.size(); ++k)
      tank_dry[k] = ValueOf(model.tanks[k].initial) <= 0.0 ? 1 : 0;
    // Bodies with tanks: their mass properties at the tanks' initial loads, for whatever
    // reads them before the first evaluation (the joint solver's assembly and settling).
    mass_switch_on.assign(model.mass_switches.size(), 0);
    for (size_t b = 0; b < bodies.size(); ++b) {
      const MassPropertiesModel<T>& mm = model.bodies[b].mass_model;
      if (!mm.enabled) continue;
      if (mm.daveml) {
        bodies[b].mass_ws = DavemlWorkspace<T>(*mm.daveml->daveml);
        bodies[b].mass_inputs.assign(mm.daveml->inputs.size(), T(0.0));
        if (model.x0.size() == model.StateSize())
          (void)SetDavemlMassProperties(model, model.bodies[b], model.x0, mass_switch_on, &bodies[b]);
        continue;
      }
      T propellant(0.0);
      for (const int k : mm.tanks) propellant += model.tanks[k].initial;
      SetMassProperties(mm, propellant, &bodies[b]);
    }
  }
  std::vector<BodyData<T>> bodies;
  MechanismData<T> mechanism;  ///< joint rows, multipliers, Schur complement workspace
  JointBodiesCache<T> joint_bodies;  ///< the joint solver's views of the bodies
  std::vector<SpringLoads<T>> springs;          ///< per spring, last evaluation
  std::vector<ControllerData<T>> controllers;   ///< per controller
  /// Per trigger: fired, and its time (a Jet time carries the event's
  /// derivatives). The discrete state of the run, like the joint phases.
  std::vector<TriggerState<T>> triggers;
  /// Per tank: it ran dry (its depletion event was handled, or it started empty).
  std::vector<char> tank_dry;
  /// Per mass switch (Model::mass_switches): its event was handled.
  std::vector<char> mass_switch_on;
};

/// The first trigger listening for `event`, or −1.
template <typename T>
int FindTrigger(const Model<T>& model, const std::string& event) {
  for (size_t k = 0; k < model.triggers.size(); ++k)
    if (model.triggers[k].event == event) return static_cast<int>(k);
  return -1;
}

/// Build the model from the problem. Every number is read through `params` by its path
/// (bodies.<name>.mass, …), so set parameters replace the Problem's values.
/// @throws std::invalid_argument on an inconsistent problem (the loader validates first).
template <typename T>
Model<T> BuildModel(const Problem& problem, const Parameters<T>& params);

#define SEPSIM_DECLARE_BUILD_MODEL(T) \
  extern template Model<T> BuildModel(const Problem&, const Parameters<T>&);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_BUILD_MODEL)

}  // namespace sepsim::sim
