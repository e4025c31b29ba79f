// Plume boundaries that follow the ambient pressure, plumes that turn with their engine's
// gimbal, and the clearance of an outline to such a plume.
//
// Boundary model (PlumeBoundaryProblem::Model::kPrandtlMeyer). At the lip of a nozzle whose
// exit pressure p_e exceeds the ambient p_a, the exit flow turns outward through a
// Prandtl–Meyer expansion fan until its pressure is p_a; the jet boundary leaves the lip
// inclined to the nozzle axis by
//   θ_b = ν(M_j) − ν(M_e) + θ_n                                                   (1)
//   1 + (γ−1)/2 M_j² = (1 + (γ−1)/2 M_e²) (p_e/p_a)^((γ−1)/γ)                    (2)
//   ν(M) = √((γ+1)/(γ−1)) atan √((γ−1)/(γ+1) (M² − 1)) − atan √(M² − 1)          (3)
// with M_e the exit Mach number, M_j the Mach number of the exit flow brought isentropically
// to p_a, θ_n the nozzle wall angle at the lip and γ the exhaust's ratio of specific heats.
// This is the "initial inclination of the jet boundary" of E. S. Love, C. E. Grigsby,
// L. P. Lee and M. J. Woodling, "Experimental and theoretical studies of axisymmetric free
// jets", NASA TR R-6, 1959, whose measured boundaries near the lip follow (1) for
// pressure ratios p_e/p_a from 1 to several thousand (their figures); (3) is the
// Prandtl–Meyer function (NACA Report 1135, 1953, eq. 171). In vacuum (p_a ≤ 0) M_j → ∞ and
// ν(M_j) → ν_max = (√((γ+1)/(γ−1)) − 1) π/2.
// We draw the plume as a cone of half-angle θ_b from the exit over the given length. Range
// of validity and use: (1) is the boundary's slope at the lip; downstream the boundary of an
// underexpanded jet bends back towards the axis (the first cell's widest point is a few exit
// diameters downstream for pressure ratios of 10–100, Love et al.), so the cone is exact at
// the lip and wider than the jet beyond: a conservative envelope for clearance near the
// nozzle, the region a separating body's afterbody passes. Continuum flow only (the
// boundary of a rarefied plume is not defined by (1)). For an overexpanded jet (p_e < p_a)
// (1) gives an inward turn — a weak oblique-shock compression in reality; we keep
// θ_b ≥ 0 (the exit cylinder) there, and the cap max_half_angle below 90° (the frustum
// cannot open wider; in near-vacuum (1) exceeds 90° for high-γ exhausts, the plume
// backflow). The clamps have zero derivative.
//
// Engine plumes. A plume of engine i turns with its gimbal about the engine's gimbal point
// g_B: exit(δ) = g + G (exit_0 − g), direction(δ) = G direction_0, G = Rz(δ_yaw) Ry(δ_pitch)
// (the thrust direction's rotation, engine.h).
//
// Clearance to a plume whose shape depends on T (half-angle through p_a, exit and axis
// through the gimbal): solved on the values (a frustum compiled from them, clearance.h),
// then the derivative of the shape enters by the envelope theorem: with b* the witness on
// the plume, written as exit + s·d + w (s along the axis, w radial), the same point of the
// moved surface is b(T) = exit_T + s d_T + (w − (w·d_T) d_T) r_T(s)/r(s), r(s) = r_e + s tan θ,
// and c_T = c + n·R_WB (b(T) − b*) (zero in value). First derivatives are exact wherever
// the clearance is differentiable (as for the poses, clearance.h).
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in plume.cc.
#pragma once

#include <string>

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"
#include "sim/geometry/clearance.h"
#include "sim/geometry/outline.h"

namespace sepsim::sim {

/// ν(M) [rad], eq. (3), for M ≥ 1 (M < 1: 0); γ > 1.
template <typename T>
T PrandtlMeyerAngle(const T& mach, double gamma);

/// M_j [-] of eq. (2) for the pressure ratio p_e/p_a > 0.
template <typename T>
T ExpandedJetMach(double exit_mach, double gamma, const T& pressure_ratio);

/// The boundary half-angle θ [rad] at ambient pressure p_a [Pa]: the fixed half_angle
/// (kFixedCone) or eq. (1) clamped to [0, max_half_angle] (kPrandtlMeyer; p_a ≤ 0 vacuum).
template <typename T>
T PlumeHalfAngle(const PlumeProblem& plume, const T& ambient_pressure);

/// The plume of a firing body at one instant, body axes of the firing body.
template <typename T>
struct PlumeShape {
  Vector3<T> exit_B = Vector3<T>::Zero();           ///< [m] centre of the nozzle exit
  Vector3<T> direction_B = -Vector3<T>::UnitX();    ///< [-] unit exhaust direction
  T half_angle{0.0};                                ///< [rad]
  double exit_radius = 0.0;                         ///< [m]
  double length = 0.0;                              ///< [m]
};

/// The plume (body axes, SI) at ambient pressure p_a [Pa], gimballed by (pitch, yaw) [rad]
/// about g_B [m] (body axes from the CG); a plume of no engine ignores the gimbal.
template <typename T>
PlumeShape<T> PlumeShapeAt(const PlumeProblem& plume, const T& ambient_pressure,
                           const Vector3<T>& gimbal_point_B, const T& gimbal_pitch,
                           const T& gimbal_yaw);

/// The one-frustum outline (firing body's axes) of the shape's values.
template <typename T>
Outline PlumeShapeOutline(const PlumeShape<T>& shape, const std::string& name);

/// Clearance [m] of `other` (posed) to the plume of the firing body (posed), with the
/// shape's derivatives by the envelope theorem (file comment). Witnesses as clearance.h,
/// A = other, B = the plume.
template <typename T>
Clearance<T> PlumeClearance(const Outline& other, const BodyPose<T>& pose_other,
                            const PlumeShape<T>& plume, const BodyPose<T>& pose_firing,
                            const ClearanceOptions& options = {});

/// Empty string if the boundary model's inputs are usable, else what is wrong.
std::string ValidatePlumeBoundary(const PlumeBoundaryProblem& boundary);

}  // namespace sepsim::sim
