// Aerodynamic model interface of a body.
//
// An aero model maps the flight condition (AeroInputs: Mach, α, β, airspeed, dynamic
// pressure, body rates relative to the air, control deflections) to body-axis
// coefficients about the moment reference point (AeroCoefficients). AeroLoads turns them
// into force and moment about the mass centre:
//   F_B = q̄ S [−CA, CY, −CN],  M_ref_B = q̄ S [b Cl, c̄ Cm, b Cn],
//   M_cg_B = M_ref_B + p_CgRef_B × F_B.
// Wind-axis sets (CD, CL, CY_w) are rotated to body axes with α, β:
//   x_w = [cosα cosβ, sinβ, sinα cosβ], z_w = [−sinα, 0, cosα], y_w = z_w × x_w,
//   F_B = q̄ S (−CD x_w + CYw y_w − CL z_w).
// The constant-coefficient model with damping derivatives (NESC check-case vehicles):
//   Cl = Clp p b/(2V), Cm = Cmq q c̄/(2V), Cn = Cnr r b/(2V), V floored (0.5 ft/s in the
//   check-cases) so the damping stays finite at rest.
// Table and DAVE-ML models: sim/aero/database_aero.h (same inputs and outputs, plus a
// workspace); proximity increments: sim/aero/interference.h.
#pragma once

#include "sim/core/eigen_types.h"

namespace sepsim::sim {

inline constexpr int kMaxAeroControls = 8;  ///< control deflections an aero model can read

template <typename T>
struct AeroInputs {
  T mach;         ///< [-]
  T alpha;        ///< [rad] angle of attack, atan2(w, u)
  T beta;         ///< [rad] sideslip, asin(v / V)
  T airspeed;     ///< [m/s] |v_air|
  T qbar;         ///< [Pa] ½ ρ V²
  Vector3<T> v_air_B;   ///< [m/s] air-relative velocity of the CG, body axes
  Vector3<T> w_air_B;   ///< [rad/s] body rates relative to the air mass (p, q, r)
  // Inputs of table / DAVE-ML models (sim/aero/database_aero.h).
  T altitude{0.0};      ///< [m] geodetic altitude of the CG (DAVE-ML height inputs)
  /// [rad] control deflections in the order of AeroProblem::controls (written by the
  /// control laws; zero when nothing drives them).
  Eigen::Matrix<T, kMaxAeroControls, 1> delta = Eigen::Matrix<T, kMaxAeroControls, 1>::Zero();
};

/// Body-axis coefficients about the moment reference point (wind-axis force
/// coefficients are converted by the model before returning).
template <typename T>
struct AeroCoefficients {
  T CA{0.0}, CY{0.0}, CN{0.0};  ///< [-] axial (aft +), side (right +), normal (up +)
  T Cl{0.0}, Cm{0.0}, Cn{0.0};  ///< [-] roll, pitch, yaw about the reference point
};

template <typename T>
struct AeroReference {
  T area{0.0};   ///< [m^2] S
  T span{0.0};   ///< [m] b
  T chord{0.0};  ///< [m] c̄
  Vector3<T> p_CgRef_B = Vector3<T>::Zero();  ///< [m] moment reference point from the CG
};

/// Constant coefficients plus linear damping (the check-case vehicles).
template <typename T>
struct ConstantAeroModel {
  bool enabled = false;
  T CA{0.0}, CY{0.0}, CN{0.0};  ///< body-axis force coefficients
  T CD{0.0}, CL{0.0}, CYw{0.0}; ///< wind-axis force coefficients
  T Cl{0.0}, Cm{0.0}, Cn{0.0};
  T Clp{0.0}, Cmq{0.0}, Cnr{0.0};
  double min_airspeed = 0.1524;  ///< [m/s] floor of V in the damping terms
};

template <typename T>
AeroCoefficients<T> EvaluateConstantAero(const ConstantAeroModel<T>& model,
                                         const AeroReference<T>& ref, const AeroInputs<T>& in);

/// Force [N] and moment [N m] about the CG, body axes.
template <typename T>
void AeroLoads(const AeroCoefficients<T>& c, const AeroReference<T>& ref, const T& qbar,
               Vector3<T>* F_B, Vector3<T>* M_B);

}  // namespace sepsim::sim
