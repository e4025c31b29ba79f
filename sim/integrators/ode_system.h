// The interface between the integrators and what they integrate.
//
// An OdeSystem<T> is x' = f(t, x) with event functions g_k(t, x) whose sign changes the
// integrator locates on dense output, and an observer called at output times. The
// simulator (sim/dynamics) implements it; the integrators know nothing of bodies.
//
// Time is T: after an event located at t_e the event time carries derivatives with
// respect to the parameters (implicit-function theorem), so everything after it does too.
// Step sizes are double: step control reads values only.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "sim/core/eigen_types.h"

namespace sepsim::sim {

/// Which sign changes of an event function count.
enum class EventDirection { kRising, kFalling, kEither };

/// What the integrator does once an event has been located and handled.
enum class EventAction {
  kContinue,  ///< keep integrating with the (possibly modified) state
  kRestart,   ///< the system changed (e.g. a joint released): restart the step sequence
  kStop,      ///< end the run here
};

struct EventSpec {
  std::string name;
  EventDirection direction = EventDirection::kEither;
};

/// Status of the right-hand side evaluation.
struct RhsStatus {
  bool ok = true;
  std::string message;  ///< names time, body and quantity when !ok
};

template <typename T>
class OdeSystem {
 public:
  virtual ~OdeSystem() = default;

  /// Length of the state vector.
  virtual int StateSize() const = 0;

  /// x' = f(t, x). Must not allocate. Returns !ok (with a message) when the state or
  /// the model is invalid (NaN, out of a model's domain with policy error, …).
  virtual RhsStatus Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) = 0;

  /// Event functions active now (may change after an event). Default: none.
  virtual const std::vector<EventSpec>& Events() const { return no_events_; }

  /// g_k(t, x) for every k in Events(); g must be continuous in t along a solution.
  virtual void EventFunctions(const T& t, const VectorX<T>& x, VectorX<T>* g) {}

  /// Called once the integrator has located event k at time t with state x (both carry
  /// derivatives). The system may change x (impulses, re-projection) and its own mode
  /// (release a joint). Returns what to do next.
  virtual EventAction HandleEvent(int k, const T& t, VectorX<T>* x) { return EventAction::kStop; }

  /// Projection onto an invariant manifold of the system (joint constraints), called by
  /// the integrators after every accepted step and after every handled event: the system
  /// may move x to the nearest consistent state and sets *changed when it did (the
  /// stepper then re-evaluates f at the new x and keeps its step size). Outputs, event
  /// location and the event values the next step compares with are the step's own (dense
  /// output, step end). Default: nothing.
  virtual RhsStatus Project(const T& t, VectorX<T>* x, bool* changed) {
    *changed = false;
    return RhsStatus{};
  }

  /// Observer: called at t0, at every output time, at every event (before and after
  /// handling), and at the end, in increasing time.
  virtual void Output(const T& t, const VectorX<T>& x) {}

  /// Time value of the first known discontinuity of f in time strictly after t — a knot
  /// of a time schedule (prescribed link acceleration, thrust history, throttle command),
  /// where f or one of its derivatives jumps. The adaptive explicit methods end a step
  /// exactly there and take the next step's first derivative from the right side, instead
  /// of stepping across it and rejecting steps until the step is small enough (CVODE
  /// restarts there). +∞: none known (the default).
  virtual double NextDiscontinuity(double t) const {
    return std::numeric_limits<double>::infinity();
  }

  /// Weighting of the state components in the error norm; default all ones. A system
  /// can exclude components (e.g. accumulated quantities) by giving them weight 0.
  virtual double ErrorWeight(int i) const { return 1.0; }

  /// Name of state component i, used in failure messages ("non-finite state vz_core at
  /// t = … s"). Default "x[i]".
  virtual std::string StateName(int i) const { return "x[" + std::to_string(i) + "]"; }

 private:
  std::vector<EventSpec> no_events_;
};

}  // namespace sepsim::sim
