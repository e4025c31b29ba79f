// Test problems with known solutions for the integrator tests (header-only, tests only).
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "sim/integrators/integrator.h"

namespace sepsim::sim::testing {

/// Records every Output call (values only).
struct Recorder {
  std::vector<double> t;
  std::vector<std::vector<double>> x;
  template <typename T>
  void Add(const T& time, const VectorX<T>& state) {
    t.push_back(ValueOf(time));
    std::vector<double> v(state.size());
    for (int i = 0; i < state.size(); ++i) v[i] = ValueOf(state[i]);
    x.push_back(v);
  }
};

/// Kepler problem, μ = 1: x = (r_x, r_y, v_x, v_y). Written with double/T divisions and
/// products only, so a Jet run computes bit-identical values to the double run.
template <typename T>
class Kepler : public OdeSystem<T> {
 public:
  int StateSize() const override { return 4; }
  RhsStatus Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) override {
    using std::sqrt;
    const T r2 = x[0] * x[0] + x[1] * x[1];
    const T k = -1.0 / (r2 * sqrt(r2));
    (*xdot)[0] = x[2];
    (*xdot)[1] = x[3];
    (*xdot)[2] = k * x[0];
    (*xdot)[3] = k * x[1];
    return {};
  }
  void Output(const T& t, const VectorX<T>& x) override { rec.Add(t, x); }
  Recorder rec;
};

/// Periapsis state of the orbit with a = 1, eccentricity e; period 2π.
inline VectorX<double> KeplerStart(double e) {
  VectorX<double> x(4);
  x << 1.0 - e, 0.0, 0.0, std::sqrt((1.0 + e) / (1.0 - e));
  return x;
}

/// Exact Kepler state at time t (a = 1, μ = 1, periapsis at t = 0), by Newton on
/// Kepler's equation M = E − e sin E.
inline VectorX<double> KeplerExact(double e, double t) {
  double E = t;
  for (int i = 0; i < 50; ++i) E -= (E - e * std::sin(E) - t) / (1.0 - e * std::cos(E));
  const double c = std::cos(E), s = std::sin(E), b = std::sqrt(1.0 - e * e);
  const double Edot = 1.0 / (1.0 - e * c);
  VectorX<double> x(4);
  x << c - e, b * s, -s * Edot, b * c * Edot;
  return x;
}

/// Harmonic oscillator x'' = −ω² x, state (x, v).
template <typename T>
class Oscillator : public OdeSystem<T> {
 public:
  explicit Oscillator(double omega = 1.0) : omega_(omega) {}
  int StateSize() const override { return 2; }
  RhsStatus Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) override {
    (*xdot)[0] = x[1];
    (*xdot)[1] = -(omega_ * omega_) * x[0];
    return {};
  }
  void Output(const T& t, const VectorX<T>& x) override { rec.Add(t, x); }
  Recorder rec;
  double omega_;
};

/// Vertical ballistic flight h'' = −g, state (h, v). Events are configurable:
/// g_k = h − level_k with the given directions; action on each event, and an optional
/// restitution (bounce v → −e·v at the event, for a level-0 ground event).
template <typename T>
class Ballistic : public OdeSystem<T> {
 public:
  explicit Ballistic(T gravity = T(9.81)) : g_(gravity) {}
  int StateSize() const override { return 2; }
  RhsStatus Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) override {
    (*xdot)[0] = x[1];
    (*xdot)[1] = -g_;
    return {};
  }
  const std::vector<EventSpec>& Events() const override { return specs; }
  void EventFunctions(const T& t, const VectorX<T>& x, VectorX<T>* g) override {
    for (size_t k = 0; k < specs.size(); ++k) (*g)[k] = x[0] - levels[k];
  }
  EventAction HandleEvent(int k, const T& t, VectorX<T>* x) override {
    if (restitution > 0.0) (*x)[1] = -restitution * (*x)[1];
    handled.push_back(ValueOf(t));
    return action;
  }
  void Output(const T& t, const VectorX<T>& x) override { rec.Add(t, x); }
  void AddEvent(const std::string& name, double level, EventDirection dir) {
    specs.push_back({name, dir});
    levels.push_back(level);
  }

  T g_;
  std::vector<EventSpec> specs;
  std::vector<double> levels;
  EventAction action = EventAction::kStop;
  double restitution = 0.0;
  std::vector<double> handled;
  Recorder rec;
};

/// Time at which h0 + v0 t − g t²/2 reaches `level` on the way down.
inline double FallTime(double h0, double v0, double g, double level = 0.0) {
  return (v0 + std::sqrt(v0 * v0 + 2.0 * g * (h0 - level))) / g;
}

/// x' = (1, −x2) that returns NaN in component `bad` from t ≥ 1 on.
template <typename T>
class NanAtOne : public OdeSystem<T> {
 public:
  explicit NanAtOne(int bad, std::string name = "") : bad_(bad), name_(std::move(name)) {}
  int StateSize() const override { return 3; }
  RhsStatus Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) override {
    (*xdot)[0] = T(1.0);
    (*xdot)[1] = -x[1];
    (*xdot)[2] = T(0.5);
    if (ValueOf(t) >= 1.0) (*xdot)[bad_] = T(std::numeric_limits<double>::quiet_NaN());
    return {};
  }
  std::string StateName(int i) const override {
    return name_.empty() || i != bad_ ? OdeSystem<T>::StateName(i) : name_;
  }
  int bad_;
  std::string name_;
};

/// y' = y², y(0) = 1: y = 1/(1 − t) blows up at t = 1.
template <typename T>
class BlowUp : public OdeSystem<T> {
 public:
  int StateSize() const override { return 1; }
  RhsStatus Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) override {
    (*xdot)[0] = x[0] * x[0];
    return {};
  }
};

/// Fails with a message from t ≥ 0.5 on.
template <typename T>
class FailingRhs : public OdeSystem<T> {
 public:
  int StateSize() const override { return 1; }
  RhsStatus Derivative(const T& t, const VectorX<T>& x, VectorX<T>* xdot) override {
    (*xdot)[0] = T(1.0);
    if (ValueOf(t) >= 0.5) return {false, "atmosphere: altitude below model range"};
    return {};
  }
};

inline double MaxAbsDiff(const VectorX<double>& a, const VectorX<double>& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

}  // namespace sepsim::sim::testing
