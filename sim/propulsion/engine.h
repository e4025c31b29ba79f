// Rocket engines: thrust with back-pressure loss, gimbal, cutoff transient; force and
// moment about the mass centre in body axes.
//
// Per engine (the first paper, "Thrust Equations": thrust is a function of altitude,
// time from initiation of throttling or cutoff, desired thrust level and number of
// engines; the second paper's nomenclature lists the nozzle exit area A_exit):
//   F      = max(0, m_c(t − t_c) · (T_vac · τ − p_a · A_e))             [N]
//   d_B    = Rz(δ_yaw) · Ry(δ_pitch) · d0_B                             (gimbal)
//   F_B    = n · F · d_B,    M_B = p_CgE_B × F_B                        (about the CG)
// τ ∈ [0, 1] is the throttle level (throttle.h integrates it), p_a the ambient pressure
// at the vehicle (e.g. US 1976), n the number of engines sharing this mount and
// direction (the core's two nozzles of Table 3 are one entry with n = 2 when they are
// side by side on the pitch plane; give them two entries when their moments differ).
// The floor at zero: with the engine throttled low at high back pressure the formula
// would go negative — that is flow separation, not reverse thrust; the floor has zero
// derivative, documented as such.
// Gimbal: δ_pitch rotates the thrust direction about body +y, then δ_yaw about body +z
// (right-handed, active rotations of rotation.h). For an engine aft of the CG on the
// x axis with d0 = +x, M_y = −n F l sin δ_pitch (positive gimbal pitch → nose down):
// the controllers' deflection sense is mapped to gimbal angles with a signed gain in the
// wiring (see sim/control/WIRING.md).
// Cutoff transient m_c(s), s = time since the cutoff command t_c (m_c = 1 for s < 0):
//   kExponential  m_c = exp(−s / τ_d)                 (thrust decay time constant τ_d)
//   kLinear       m_c = max(0, 1 − s / t_tail)        (linear tail-off over t_tail)
//   kNone         m_c = 1                             (no cutoff)
// The pressure term decays with the chamber (the exit pressure follows the chamber
// pressure), hence the factor on the whole bracket.
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in engine.cc.
#pragma once

#include <string>

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

/// Thrust decay after a cutoff command.
template <typename T>
struct CutoffModel {
  enum class Kind { kNone, kExponential, kLinear } kind = Kind::kNone;
  T cutoff_time{0.0};  ///< [s] t_c, simulation time of the cutoff command (may be an event)
  T time_constant{0.1};  ///< [s] τ_d (kExponential) or tail-off duration t_tail (kLinear)
};

template <typename T>
struct EngineModel {
  Vector3<T> p_CgE_B = Vector3<T>::Zero();  ///< [m] gimbal point from the CG, body axes
  Vector3<T> d0_B = Vector3<T>::UnitX();    ///< [-] unit thrust direction at zero gimbal
  T vacuum_thrust{0.0};  ///< [N] per engine at full throttle
  T exit_area{0.0};      ///< [m^2] per engine nozzle exit area A_e
  int count = 1;         ///< [-] engines on this mount
  CutoffModel<T> cutoff;
};

/// The inputs the multibody system supplies at each evaluation.
template <typename T>
struct EngineInputs {
  T time{0.0};              ///< [s] simulation time
  T throttle{1.0};          ///< [-] level τ (0…1)
  T ambient_pressure{0.0};  ///< [Pa] p_a at the vehicle
  T gimbal_pitch{0.0};      ///< [rad] δ_pitch, about body +y
  T gimbal_yaw{0.0};        ///< [rad] δ_yaw, about body +z
};

template <typename T>
struct ThrustLoads {
  T thrust{0.0};                            ///< [N] per engine, F
  Vector3<T> F_B = Vector3<T>::Zero();      ///< [N] all n engines, body axes
  Vector3<T> M_B = Vector3<T>::Zero();      ///< [N m] about the CG, body axes
};

/// Cutoff factor m_c at time `time` [s] (1 before the cutoff, see file comment).
/// @pre cutoff.time_constant > 0.
template <typename T>
T CutoffFactor(const CutoffModel<T>& cutoff, const T& time);

/// Thrust per engine F [N] (see file comment).
template <typename T>
T EngineThrust(const EngineModel<T>& engine, const EngineInputs<T>& in);

/// Force [N] and moment about the CG [N m] of the engine entry, body axes.
template <typename T>
ThrustLoads<T> EvaluateEngine(const EngineModel<T>& engine, const EngineInputs<T>& in);

/// Empty string if the engine is physical (thrust ≥ 0, area ≥ 0, count ≥ 1, |d0| = 1,
/// cutoff time constant > 0); otherwise what is wrong.
template <typename T>
std::string ValidateEngine(const EngineModel<T>& engine);

}  // namespace sepsim::sim
