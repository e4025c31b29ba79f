// Scalar types of the simulator and the few helpers that touch the value part of a Jet.
//
// Every physics function in sim/ is templated on T, which is double or
// ceres::Jet<double, N>. Comparisons, step-size control and event location read the
// value part only (ValueOf), so a Jet run takes exactly the steps of the double run.
// Functions that are singular for autodiff (a norm at zero, |x| at 0) live here, in one
// place, and their derivatives are tested for NaN at the singular point.
#pragma once

#include <cmath>
#include <type_traits>

#include <ceres/jet.h>

#include "sim/core/eigen_types.h"

// Inlining of Jet arithmetic. GCC keeps ceres' Jet operators (plain `inline`) out of
// line in functions past its growth limits: a call per Jet multiply, ≈ 1/6 of a Jet8
// cluster run. SEPSIM_FLATTEN on a small function of pure arithmetic inlines
// everything it calls; SEPSIM_ALWAYS_INLINE forces one helper into its callers;
// SEPSIM_NOINLINE keeps a small kernel called many times out of line (code size: the
// level-1 instruction cache, sim/mechanics/joint_rows_impl.h). SEPSIM_NO_FORCED_INLINING (set by
// the sanitizer build, which is for finding faults, not for speed) leaves every inlining
// decision to the compiler: forced inlining multiplies the instrumented code and its
// compile time and memory, and changes no result.
#if defined(__GNUC__) && !defined(SEPSIM_NO_FORCED_INLINING)
#define SEPSIM_FLATTEN __attribute__((flatten))
#define SEPSIM_ALWAYS_INLINE inline __attribute__((always_inline))
#define SEPSIM_NOINLINE __attribute__((noinline))
#elif defined(__GNUC__)
#define SEPSIM_FLATTEN
#define SEPSIM_ALWAYS_INLINE inline
#define SEPSIM_NOINLINE __attribute__((noinline))
#else
#define SEPSIM_FLATTEN
#define SEPSIM_ALWAYS_INLINE inline
#define SEPSIM_NOINLINE
#endif

namespace sepsim {

/// The Jet sizes the library is instantiated for. Gradient drivers run ceil(P/N) passes.
inline constexpr int kJetSize = 8;
using Jet8 = ceres::Jet<double, kJetSize>;
/// A narrower Jet, instantiated only when the SEPSIM_JET4 option adds it to the scalar list
/// (sim/core/default_scalars.h).
using Jet4 = ceres::Jet<double, 4>;

template <typename T>
struct IsJet : std::false_type {};
template <typename S, int N>
struct IsJet<ceres::Jet<S, N>> : std::true_type {};

/// Value part of a scalar (the scalar itself for double).
inline double ValueOf(double x) { return x; }
template <int N>
inline double ValueOf(const ceres::Jet<double, N>& x) { return x.a; }

/// Value part of a fixed- or dynamic-size Eigen object.
template <typename Derived>
auto ValuesOf(const Eigen::MatrixBase<Derived>& m) {
  return m.unaryExpr([](const typename Derived::Scalar& s) { return ValueOf(s); }).eval();
}

/// A scalar with the same value as x and no derivative (a constant of type T).
template <typename T>
inline T Constant(double x) { return T(x); }

/// True when the value and every derivative are finite.
inline bool IsFiniteScalar(double x) { return std::isfinite(x); }
template <int N>
inline bool IsFiniteScalar(const ceres::Jet<double, N>& x) {
  return std::isfinite(x.a) && x.v.allFinite();  // (vectorised: ≈ 2 % of a Jet8 cluster run before)
}

/// True when the value and every derivative are exactly zero (a structural zero).
inline bool IsExactlyZero(double x) { return x == 0.0; }
template <int N>
inline bool IsExactlyZero(const ceres::Jet<double, N>& x) {
  return x.a == 0.0 && x.v.isZero(0.0);
}

/// Euclidean norm whose derivative at v = 0 is zero instead of NaN: sqrt(|v|² + ε²) − ε
/// would bias small norms, so we branch on the value and return the exact norm elsewhere.
template <typename T, int N>
T SafeNorm(const Eigen::Matrix<T, N, 1>& v) {
  using std::sqrt;
  const T sq = v.squaredNorm();
  if (ValueOf(sq) <= 0.0) return T(0.0);
  return sqrt(sq);
}

/// sqrt with a zero derivative at 0 (instead of an infinite one).
template <typename T>
T SafeSqrt(const T& x) {
  using std::sqrt;
  if (ValueOf(x) <= 0.0) return T(0.0);
  return sqrt(x);
}

/// Smooth |x| (exact for |x| ≥ width, quadratic inside), derivative 0 at 0.
template <typename T>
T SmoothAbs(const T& x, double width) {
  const double v = ValueOf(x);
  if (std::abs(v) >= width) return v >= 0 ? x : T(-x);
  return x * x / (2.0 * width) + T(0.5 * width);
}

/// Clamp by value; the derivative passes through inside the interval, zero outside.
template <typename T>
T Clamp(const T& x, double lo, double hi) {
  const double v = ValueOf(x);
  if (v < lo) return T(lo);
  if (v > hi) return T(hi);
  return x;
}

}  // namespace sepsim

