// The second paper's proportional-derivative elevon law (POST2/CFE stage separation of
// the LGBB bimese vehicle, its Figure 7 and Table 5):
//
//   δ_cmd = K_α (α_cmd − α) + K_q q + δ_bias,      δ = clamp(δ_cmd, δ_min, δ_max)
// Table 5: booster K_α = −15, K_q = 38, α_cmd = 5°; orbiter K_α = −15, K_q = 28,
// α_cmd = 0°; the elevon range with isolated data is −30° to +20°; δ_bias was not used.
//
// Units of the gains. The paper states α, α_cmd, δ in deg and q in deg/s and gives the
// gains without units, so K_α is deg/deg and K_q deg/(deg/s) = s. Both are unchanged by
// converting degrees to radians: inside, K_α [rad/rad = −] and K_q [rad/(rad/s) = s]
// take Table 5's numbers as they are. (K_q = 38 s saturates the elevon for |q| beyond
// about 0.8 deg/s; the paper tuned the gains "by trial and error".)
//
// Sign of the α error. Figure 7 (the summing junctions) is not in our copy of the text.
// For elevons with the usual sense (trailing edge down positive, C_mδ < 0) and a
// pure-inertia plant I θ̈ = M_δ δ (M_δ < 0, α = θ), the form above gives
//   θ̈ + (−M_δ/I) K_q θ̇ + (−M_δ/I)(−K_α) θ = (−M_δ/I)(−K_α) α_cmd,
// i.e. ω_n² = (M_δ/I) K_α > 0 and 2ζω_n = −(M_δ/I) K_q > 0 with Table 5's signs
// (K_α < 0, K_q > 0): stable, with steady state α = α_cmd. The other form,
// K_α (α − α_cmd) + K_q q, makes one of the two terms destabilising for either sign of
// M_δ with those signs, so we read the junction as α_cmd − α. A user who prefers the
// other reading enters K_α with the opposite sign. (pd_elevon_law_test.cc checks the
// step response against the closed-form second-order response.)
//
// An optional first-order, rate-limited actuator (time constant τ_a > 0) makes δ a state:
//   δ̇ = clamp((δ_cmd − δ)/τ_a, ±δ̇_max), held at the limits (saturation.h)
// With τ_a = 0 (default, as in the paper) the law is algebraic and has no state.
// While `active` is false the surface is held at `held_deflection` (attached vehicle:
// surfaces fixed) and an actuator state is frozen.
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in pd_elevon_law.cc.
#pragma once

#include <string>

#include "sim/core/default_scalars.h"
#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

template <typename T>
struct PdElevonInputs {
  T alpha{0.0};  ///< [rad] angle of attack α
  T q{0.0};      ///< [rad/s] pitch rate
  bool active = true;
};

template <typename T>
struct PdElevonLaw {
  static constexpr int kMaxStateSize = 1;
  using States = Eigen::Matrix<T, kMaxStateSize, 1>;  ///< (δ) when an actuator is modelled

  T k_alpha{0.0};    ///< [rad/rad] K_α (Table 5: deg/deg)
  T k_q{0.0};        ///< [s] K_q (Table 5: deg/(deg/s))
  T alpha_cmd{0.0};  ///< [rad] α_cmd
  T bias{0.0};       ///< [rad] δ_bias
  T min_deflection{-30.0 * M_PI / 180.0};  ///< [rad] δ_min
  T max_deflection{20.0 * M_PI / 180.0};   ///< [rad] δ_max
  T held_deflection{0.0};  ///< [rad] deflection while inactive (and initial actuator state)
  T actuator_time_constant{0.0};  ///< [s] τ_a; 0: no actuator state
  T actuator_rate_limit{1.0};     ///< [rad/s] δ̇_max of the actuator

  /// 0 (algebraic) or 1 (actuator state δ).
  int StateSize() const { return ValueOf(actuator_time_constant) > 0.0 ? 1 : 0; }
  States InitialState() const { return States::Constant(held_deflection); }
  /// Position-limited command δ [rad] from α and q (no actuator).
  T Command(const PdElevonInputs<T>& in) const;
  /// δ̇ [rad/s] of the actuator state (zero-size use: ignore).
  States Derivative(const PdElevonInputs<T>& in, const States& x) const;
  /// Elevon deflection δ [rad].
  T Output(const PdElevonInputs<T>& in, const States& x) const;

  /// Table 5, booster (K_α −15, K_q 38 s, α_cmd 5°, −30°…20°).
  static PdElevonLaw TableFiveBooster();
  /// Table 5, orbiter (K_α −15, K_q 28 s, α_cmd 0°, −30°…20°).
  static PdElevonLaw TableFiveOrbiter();
};

/// Empty string if usable (δ_min ≤ δ_held ≤ δ_max, τ_a ≥ 0, rate limit > 0).
template <typename T>
std::string ValidatePdElevonLaw(const PdElevonLaw<T>& law);

#define SEPSIM_DECLARE_PD_ELEVON_LAW(T) extern template struct PdElevonLaw<T>;
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_PD_ELEVON_LAW)
#undef SEPSIM_DECLARE_PD_ELEVON_LAW

}  // namespace sepsim::sim
