// The first paper's three-axis attitude control law (Lanfranco & Hurley, "Control
// Equations" and Figure 5, Control System Schematic), one channel per body axis
// (roll, pitch, yaw):
//
//   e  = −(θ + K_R θ̇)                        error signal       (angle and rate sensed)
//   Ė  = e                                   error integral     (ERRORIR/P/Y)
//   c  = K_D (e + K_I E)                     control command
//   u  = K_s (c − δ)                         "command thrust vector velocity"
//   δ̇  = clamp(u, −δ̇_max, δ̇_max)            "flow" (rate) limited  (DELTA DOT R/P/Y)
//   δ̇  = 0 when δ is at δ_min/δ_max and δ̇ pushes outwards   (position limited)
//   output δ_out = clamp(δ, δ_min, δ_max)
// The paper integrates the difference c − δ directly, so K_s = 1/s (servo_gain default);
// it does not say whether E is limited (no anti-windup here, as in the paper).
// States per body: (δ_roll, δ_pitch, δ_yaw, E_roll, E_pitch, E_yaw) — the paper's six
// control degrees of freedom that join the 12 rigid-body states (its 18-component VI).
// θ is the attitude relative to the body's fixed pointing reference (assumption 18) and
// θ̇ the body rate (p, q, r). The paper's angles are small (assumption 15); here θ is the
// rotation vector of B relative to the reference (sim/core/rotation_vector.h,
// RotationVectorFromRotation), equal to the relative roll, pitch and yaw to first order
// and, unlike 3-2-1 Euler angles, continuous through ±90° of relative pitch (where the
// Euler roll and yaw jump by 180° and their derivatives are infinite): an auxiliary that
// pitches far from its reference sees a pitch error, not sudden roll and yaw errors.
// For a turn about one body axis θ is that turn's angle; |θ| ≤ π.
//
// The deflection's sense: δ > 0 must produce a positive moment about that axis for the
// loop to be stabilising (then e < 0 for θ > 0 drives δ < 0). The effector is the
// core's engine gimbal (assumption 19) or an auxiliary's aerodynamic surfaces
// (assumption 20); the wiring maps δ to gimbal angles or surface deflections with a
// signed gain. While `active` is false the law is frozen: δ̇ = 0, Ė = 0, δ stays at its
// initial (trim) value — an auxiliary's surfaces are fixed while attached (assumption 10)
// and become active after release or after a delay; "booster trimmer at −10° until
// release" (Figure 14) is δ_0 = −10° with the law inactive until release.
// Saturations use sim/control/saturation.h: derivatives finite at the limits.
//
// Linearised pitch loop with a pure-inertia plant I θ̈ = M_δ δ, unsaturated:
//   ẋ = A x,  x = (θ, θ̇, δ, E),
//   A = [[0, 1, 0, 0], [0, 0, M_δ/I, 0], [−K_s K_D, −K_s K_D K_R, −K_s, K_s K_D K_I],
//        [−1, −K_R, 0, 0]]
// (three_axis_law_test.cc compares the nonlinear law with exp(A t) x0).
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in three_axis_law.cc.
#pragma once

#include <array>
#include <string>

#include "sim/core/default_scalars.h"
#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

/// Gains and limits of one axis.
template <typename T>
struct AxisLawGains {
  T kd{0.0};          ///< [rad/rad] K_D displacement gain (deflection per error)
  T kr{0.0};          ///< [s] K_R rate weight
  T ki{0.0};          ///< [1/s] K_I integral weight
  T servo_gain{1.0};  ///< [1/s] K_S, paper: 1
  T rate_limit{1.0};  ///< [rad/s] δ̇_max ("flow" limit)
  T min_deflection{-0.1};  ///< [rad] δ_min
  T max_deflection{0.1};   ///< [rad] δ_max
};

template <typename T>
struct AttitudeLawInputs {
  Vector3<T> angle = Vector3<T>::Zero();  ///< [rad] θ: rotation vector from the reference, body axes
  Vector3<T> rate = Vector3<T>::Zero();   ///< [rad/s] θ̇ (p, q, r)
  bool active = true;                     ///< false: frozen (attached auxiliary)
};

template <typename T>
struct ThreeAxisLaw {
  static constexpr int kStateSize = 6;
  using States = Eigen::Matrix<T, kStateSize, 1>;  ///< (δ_r, δ_p, δ_y, E_r, E_p, E_y)

  std::array<AxisLawGains<T>, 3> axes;  ///< roll, pitch, yaw
  Vector3<T> initial_deflection = Vector3<T>::Zero();  ///< [rad] δ_0 (trim)
  Vector3<T> initial_integral = Vector3<T>::Zero();    ///< [rad s] E_0

  int StateSize() const { return kStateSize; }
  /// (δ_0, E_0).
  States InitialState() const;
  /// (δ̇ [rad/s], Ė [rad]) for the sensed angles and rates.
  States Derivative(const AttitudeLawInputs<T>& in, const States& x) const;
  /// Deflections δ_out [rad] (position-limited), roll/pitch/yaw.
  Vector3<T> Output(const AttitudeLawInputs<T>& in, const States& x) const;
  /// Commands c [rad] (before the servo), for output channels.
  Vector3<T> Command(const AttitudeLawInputs<T>& in, const States& x) const;
};

/// Empty string if gains and limits are usable (rate limit > 0, servo gain > 0,
/// δ_min ≤ δ_0 ≤ δ_max per axis); otherwise what is wrong.
template <typename T>
std::string ValidateThreeAxisLaw(const ThreeAxisLaw<T>& law);

#define SEPSIM_DECLARE_THREE_AXIS_LAW(T) extern template struct ThreeAxisLaw<T>;
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_THREE_AXIS_LAW)
#undef SEPSIM_DECLARE_THREE_AXIS_LAW

}  // namespace sepsim::sim
