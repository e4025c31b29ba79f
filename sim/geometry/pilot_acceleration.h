// Specific force at a crew station (the first paper's "acceptable level of acceleration
// to the pilots"), in g, body axes.
//
// Model. For a point P fixed in the rigid body B at r = p_BcmP_B from the CG,
//   a_P = a_cm + α × r + ω × (ω × r)            (rigid-body kinematics, body axes)
// with a_cm = R_WB^T a_WBcm_W the CG's inertial acceleration, ω = w_WB_B the body rates
// and α = ẇ_WB_B their derivative (body-frame and inertial derivatives of ω agree because
// ω × ω = 0). What an accelerometer (and the pilot) feels is the specific force
//   f = a_P − g = a_cm + α × r + ω × (ω × r) − R_WB^T g_W,
// reported in units of g0 = 9.80665 m/s² (standard gravity). At rest on the ground
// f = −g: the pilot reads 1 g "up" (f_z = −1 in x-forward, z-down body axes).
// Source: any rigid-body dynamics text, e.g. B. Etkin, "Dynamics of Atmospheric Flight",
// 1972, §4.5 (acceleration of a point of a rigid body); specific force as in JSBSim
// FGAccelerations / FGAuxiliary "pilot acceleration" (Nlf, the Pilot's accelerometer).
#pragma once

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"
#include "sim/environment/atmosphere.h"  // kStandardGravity

namespace sepsim::sim {

// kStandardGravity [m/s²] (9.80665, the unit of PilotSpecificForce) is the one of
// sim/environment/atmosphere.h.

/// Specific force at a body-fixed point, in g, body axes.
/// @param a_WBcm_W inertial acceleration of the CG [m/s²], frame W (dim 3)
/// @param alpha_WB_B angular acceleration [rad/s²], body axes (dim 3)
/// @param w_WB_B angular velocity [rad/s], body axes (dim 3)
/// @param g_W gravitational acceleration at the body [m/s²], frame W (dim 3)
/// @param R_WB rotation body → W
/// @param p_BcmP_B station position from the CG [m], body axes (dim 3)
/// @return f / g0 [g], body axes
/// @tparam T double or Jet8
template <typename T>
Vector3<T> PilotSpecificForce(const Vector3<T>& a_WBcm_W, const Vector3<T>& alpha_WB_B,
                              const Vector3<T>& w_WB_B, const Vector3<T>& g_W,
                              const Matrix3<T>& R_WB, const Vector3<double>& p_BcmP_B);

}  // namespace sepsim::sim
