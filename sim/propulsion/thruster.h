// Thrusters with a time-function thrust (the first paper's nose jet "fired at release",
// Figure 14; its lateral thrusters, "auxiliary-mounted thrust motors").
//
//   F(t)  = Φ(t − t_f)  for an armed thruster, 0 otherwise          [N]
//   F_B   = F · d_B,    M_B = p_CgJ_B × F_B                          (about the CG)
// Φ is a piecewise-linear table (s → N) that is zero outside its breakpoints (so a
// pulse is given by its own points, e.g. 0 at s = 0, F_max at s = 0.05, …, 0 at the end),
// t_f the firing time. A thruster fired by an event (release) is armed by the event
// handler, which sets t_f to the event time — a Jet event time gives the thrust history
// its derivatives. Thrust is along d_B regardless of ambient pressure (a table of
// delivered thrust).
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in thruster.cc.
#pragma once

#include <string>

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"
#include "sim/propulsion/engine.h"
#include "sim/propulsion/piecewise_linear.h"

namespace sepsim::sim {

template <typename T>
struct ThrusterModel {
  Vector3<T> p_CgJ_B = Vector3<T>::Zero();  ///< [m] application point from the CG, body axes
  Vector3<T> d_B = Vector3<T>::UnitZ();     ///< [-] unit direction of the force on the body
  PiecewiseLinear<T> thrust;                ///< [s] → [N] Φ(t − t_f), zero outside
  bool armed = false;                       ///< fired (t_f known)
  T fire_time{0.0};                         ///< [s] t_f
};

/// Thrust F [N] at time [s].
template <typename T>
T ThrusterThrust(const ThrusterModel<T>& thruster, const T& time);

/// Force [N] and moment about the CG [N m], body axes, at time [s].
template <typename T>
ThrustLoads<T> EvaluateThruster(const ThrusterModel<T>& thruster, const T& time);

/// As EvaluateThruster, with the firing given from outside (an event-fired thruster: armed
/// once its trigger fired, fire_time [s] the trigger's time, which may carry derivatives).
template <typename T>
ThrustLoads<T> EvaluateThruster(const ThrusterModel<T>& thruster, const T& time, bool armed,
                                const T& fire_time);

/// Total impulse ∫Φ ds [N s] of the table (exact for the piecewise-linear law).
template <typename T>
T ThrusterImpulse(const ThrusterModel<T>& thruster);

}  // namespace sepsim::sim
