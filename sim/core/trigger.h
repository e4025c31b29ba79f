// Triggers: named events that start something at a time the simulation finds (an engine
// cutoff, a thruster firing, a throttle schedule's start, a controller's activation).
//
// A trigger listens for one event name — a model event (EventProblem::name) or a name a
// joint phase change emits ("<joint>.released", "<joint>.phase<k>") — and fires the first
// time that event is handled, at the event's time t_e plus its delay: time = t_e + delay.
// The time is T: the integrator gives t_e the derivatives of the event (implicit-function
// theorem), so everything that starts at a trigger carries them (sim/control/WIRING.md).
// The model lists the triggers (Model<T>::triggers); their state lives in Data<T>.
#pragma once

#include <string>

#include "sim/core/scalar.h"

namespace sepsim::sim {

template <typename T>
struct TriggerModel {
  std::string event;  ///< the event name listened for
  T delay{0.0};       ///< [s] added to the event time
};

template <typename T>
struct TriggerState {
  bool fired = false;  ///< the event happened (time is known)
  T time{0.0};         ///< [s] event time + delay, the time the triggered thing starts

  /// Fired and `t` at or after its time (values only).
  bool Active(const T& t) const { return fired && ValueOf(t) >= ValueOf(time); }
};

}  // namespace sepsim::sim
