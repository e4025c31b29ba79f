// Springs between two bodies with a displacement-function force (the first paper's
// "springs (displacement function)" among the separation devices; ejector springs).
//
// Attachment points S_a on body A and S_b on body B; L = |p_Sb − p_Sa|, u = (p_Sb − p_Sa)/L.
// Compression δ = L_0 − L (L_0: the free length, where the spring stops pushing):
//   F(δ) = 0                       δ ≤ 0  (fully extended: contact lost)
//   F(δ) = F_0 + k δ               0 < δ  (kLinear, preload F_0 [N], rate k [N/m])
//   F(δ) = Φ(δ)                    0 < δ  (kTable, piecewise linear δ → N, held at its ends)
// δ beyond the stroke is held at the stroke (the spring is bottomed: a stop, not a spring).
// Force on B: +F u (pushes the bodies apart), on A: −F u; moments about each CG in each
// body's axes. Stored energy (the work the spring does extending from δ to 0):
//   E(δ) = ∫_0^δ F dδ' = F_0 δ + ½ k δ²  (kLinear),   Φ's exact integral (kTable).
// A preload makes F jump to 0 at full extension: the rod reaching its stop.
// u is undefined for coincident points; the loads are zero there (no NaN).
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in spring.cc.
#pragma once

#include <string>

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"
#include "sim/propulsion/piecewise_linear.h"

namespace sepsim::sim {

template <typename T>
struct SpringModel {
  enum class Kind { kLinear, kTable } kind = Kind::kLinear;
  Vector3<T> p_AoSa_A = Vector3<T>::Zero();  ///< [m] attachment on A from A's CG, A axes
  Vector3<T> p_BoSb_B = Vector3<T>::Zero();  ///< [m] attachment on B from B's CG, B axes
  T free_length{0.0};  ///< [m] L_0
  T stroke{0.0};       ///< [m] maximum compression δ_max
  T stiffness{0.0};    ///< [N/m] k (kLinear)
  T preload{0.0};      ///< [N] F_0 (kLinear)
  PiecewiseLinear<T> force;  ///< [m] → [N] Φ(δ) (kTable), breakpoints from 0 to the stroke
};

/// Spring force F(δ) [N] at compression δ [m] (see file comment).
template <typename T>
T SpringForce(const SpringModel<T>& spring, const T& compression);

/// Stored energy E(δ) = ∫_0^δ F [J] at compression δ [m].
template <typename T>
T SpringEnergy(const SpringModel<T>& spring, const T& compression);

template <typename T>
struct SpringLoads {
  T compression{0.0};                     ///< [m] δ
  T force{0.0};                           ///< [N] F
  Vector3<T> F_B_W = Vector3<T>::Zero();  ///< [N] force on B, simulation frame W (on A: −)
  Vector3<T> M_A_A = Vector3<T>::Zero();  ///< [N m] moment on A about its CG, A axes
  Vector3<T> M_B_B = Vector3<T>::Zero();  ///< [N m] moment on B about its CG, B axes
};

/// Loads of the spring for body poses (CG positions p_WAo, p_WBo [m] in W, rotations
/// R_WA, R_WB body → W).
template <typename T>
SpringLoads<T> EvaluateSpring(const SpringModel<T>& spring, const Vector3<T>& p_WAo,
                              const Matrix3<T>& R_WA, const Vector3<T>& p_WBo,
                              const Matrix3<T>& R_WB);

/// Empty string if usable (L_0 > 0, stroke ≥ 0, k ≥ 0, F_0 ≥ 0, table valid).
template <typename T>
std::string ValidateSpring(const SpringModel<T>& spring);

}  // namespace sepsim::sim
