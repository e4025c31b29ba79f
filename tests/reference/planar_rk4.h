// Self-contained classical Runge–Kutta (RK4) for the minimal-coordinate references, with
// location of one scalar event by re-taking the last step with a shorter length.
//
// Deliberately independent of sim/integrators: a reference that shares the integrator
// with the code it validates would share its bugs. Fixed step, so the global error is
// O(h⁴) and a halved step must reduce any integrated residual ~16×; the self-check
// tests use that to justify their tolerances.
#pragma once

#include <cmath>

#include <Eigen/Core>

namespace sepsim::reference {

template <int N>
using StateVector = Eigen::Matrix<double, N, 1>;

/// One RK4 step of x' = f(t, x). @param f callable (double t, const StateVector<N>& x)
/// returning StateVector<N>.
template <int N, typename F>
StateVector<N> Rk4Step(const F& f, double t, const StateVector<N>& x, double h) {
  const StateVector<N> k1 = f(t, x);
  const StateVector<N> k2 = f(t + 0.5 * h, StateVector<N>(x + (0.5 * h) * k1));
  const StateVector<N> k3 = f(t + 0.5 * h, StateVector<N>(x + (0.5 * h) * k2));
  const StateVector<N> k4 = f(t + h, StateVector<N>(x + h * k3));
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

/// Finds h* in (0, h] with g(Rk4Step(f, t, x, h*)) = 0, given g(x) < 0 ≤ g(step(h)).
/// The one-step map is smooth in h, so the root is that of the integrator's own solution
/// (no interpolation error). Bracketed secant (Illinois); |g| ≤ tol_g on return.
template <int N, typename F, typename G>
double LocateEventInStep(const F& f, const G& g, double t, const StateVector<N>& x, double h,
                         double tol_g = 1e-14) {
  double a = 0.0, ga = g(x);
  double b = h, gb = g(Rk4Step<N>(f, t, x, h));
  int side = 0;
  for (int it = 0; it < 200; ++it) {
    const double c = (a * gb - b * ga) / (gb - ga);
    const double gc = g(Rk4Step<N>(f, t, x, c));
    if (std::abs(gc) <= tol_g || (b - a) < 1e-15 * h) return c;
    if ((gc < 0.0) == (ga < 0.0)) {
      a = c;
      ga = gc;
      if (side == -1) gb *= 0.5;
      side = -1;
    } else {
      b = c;
      gb = gc;
      if (side == 1) ga *= 0.5;
      side = 1;
    }
  }
  return b;
}

}  // namespace sepsim::reference
