// Test-only helpers of the propulsion and control unit tests: a self-contained classical
// RK4 (so the tests depend on nothing but the functions they test), the matrix
// exponential of a small matrix (closed-form response of a linear loop), and central
// differences. No .cc, not in the library.
#pragma once

#include <cmath>
#include <functional>

#include <Eigen/Dense>

#include "sim/core/scalar.h"

namespace sepsim::sim::testing {

/// One classical RK4 step of x' = f(t, x), for any fixed- or dynamic-size vector type.
template <typename Vec, typename S, typename F>
Vec Rk4Step(const F& f, const S& t, const Vec& x, double h) {
  const Vec k1 = f(t, x);
  const Vec k2 = f(S(t + 0.5 * h), Vec(x + (0.5 * h) * k1));
  const Vec k3 = f(S(t + 0.5 * h), Vec(x + (0.5 * h) * k2));
  const Vec k4 = f(S(t + h), Vec(x + h * k3));
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

/// exp(A) by scaling and squaring with a 24-term Taylor series: for ‖A‖/2^s ≤ 0.5 the
/// truncation error is below 0.5^25/25! — far below double round-off.
template <int N>
Eigen::Matrix<double, N, N> MatrixExp(const Eigen::Matrix<double, N, N>& A) {
  using M = Eigen::Matrix<double, N, N>;
  const double norm = A.cwiseAbs().rowwise().sum().maxCoeff();
  int s = 0;
  while (norm / std::pow(2.0, s) > 0.5) ++s;
  const M B = A / std::pow(2.0, s);
  M term = M::Identity(), sum = M::Identity();
  for (int k = 1; k <= 24; ++k) {
    term = term * B / static_cast<double>(k);
    sum += term;
  }
  for (int i = 0; i < s; ++i) sum = sum * sum;
  return sum;
}

/// Central difference (f(x + h) − f(x − h)) / 2h of a scalar function.
inline double CentralDiff(const std::function<double(double)>& f, double x, double h) {
  return (f(x + h) - f(x - h)) / (2.0 * h);
}

/// A Jet with value v and derivative 1 in slot i.
inline Jet8 Seeded(double v, int i) {
  Jet8 j(v);
  j.v[i] = 1.0;
  return j;
}

}  // namespace sepsim::sim::testing
