// A controller of one body as the multibody system uses it: one of the two laws
// (three_axis_law.h, pd_elevon_law.h), what it senses, which effector its deflections
// drive, when it is active, and where its states sit in the system state. The order of
// evaluation and the state layout are in sim/control/WIRING.md.
//
// Sensed: three_axis — θ = 3-2-1 Euler angles of R_RefB = R_WRefᵀ R_WB (attitude from a
// reference fixed in the inertial frame W: the initial attitude, or given Euler angles
// w.r.t. the local NED axes at the start), θ̇ = the body rates (p, q, r) (the paper's small
// angles, assumptions 15 and 18); pd_elevon — α of the air data and the body pitch rate q.
// Driven: `surfaces` — AeroInputs::delta entries (AeroProblem::controls names) per axis;
// `gimbal` — the body's engines: gimbal (pitch, yaw) += gimbal_gain · (δ_pitch, δ_yaw)
// (body_propulsion.h). Roll has no gimbal effector (a single gimbal makes no roll moment).
// acceleration_limit — the sensed acceleration |a − g| after the joint reactions, in the
// state derivative (sim/dynamics); it drives the body's throttle level.
// Inactive (before its enable trigger's time): the law is frozen (states constant,
// deflection at the initial / held value; acceleration_limit: no limit).
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in controller.cc.
#pragma once

#include <array>
#include <string>

#include "sim/aero/aero_model.h"
#include "sim/control/acceleration_limit.h"
#include "sim/control/pd_elevon_law.h"
#include "sim/control/three_axis_law.h"
#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"
#include "sim/problem/parameters.h"
#include "sim/problem/problem.h"

namespace sepsim::sim {

template <typename T>
struct ControllerModel {
  std::string name;
  int body = -1;  ///< index of the controlled body
  ControllerProblem::Law law = ControllerProblem::Law::kThreeAxis;
  ControllerProblem::Effector effector = ControllerProblem::Effector::kGimbal;
  ThreeAxisLaw<T> three_axis;
  PdElevonLaw<T> pd;
  AccelerationLimitLaw<T> acceleration_limit;
  Matrix3<T> R_WRef = Matrix3<T>::Identity();  ///< attitude reference, fixed in W
  bool reference_from_initial = true;
  Vector3<T> reference_euler = Vector3<T>::Zero();  ///< [rad] w.r.t. NED (if not initial)
  /// AeroInputs::delta index driven by (roll, pitch, yaw); pd_elevon: entry [1]. −1: none.
  std::array<int, 3> surface{-1, -1, -1};
  int enable_trigger = -1;  ///< index into the model's triggers; −1: active from the start
  int state = -1;           ///< index of the first state in the system state (−1: none)

  int StateSize() const {
    if (law == ControllerProblem::Law::kAccelerationLimit) return 0;  // drives the throttle state
    return law == ControllerProblem::Law::kThreeAxis ? ThreeAxisLaw<T>::kStateSize
                                                     : pd.StateSize();
  }
};

/// What a controller computed at the last evaluation (for its rates and channels).
template <typename T>
struct ControllerData {
  bool active = false;
  AttitudeLawInputs<T> attitude;  ///< three_axis: θ, θ̇
  PdElevonInputs<T> pd_in;        ///< pd_elevon: α, q
  Vector3<T> deflection = Vector3<T>::Zero();  ///< [rad] (roll, pitch, yaw); pd: [1]
  Vector3<T> error = Vector3<T>::Zero();       ///< [rad] e per axis; pd: [1] = α_cmd − α
  /// acceleration_limit (sim/dynamics computes them after the accelerations):
  T sensed_acceleration{0.0};  ///< [m/s^2] a_s = |a − g|
  T throttle_command{1.0};     ///< [-] c_lim (the maximum level while inactive)
};

/// Senses and computes the deflections at one evaluation. `states` points at the
/// controller's states in the system state (unused when it has none).
template <typename T>
void EvaluateController(const ControllerModel<T>& c, bool active, const Matrix3<T>& R_WB,
                        const Vector3<T>& w_B, const AeroInputs<T>& air, const T* states,
                        ControllerData<T>* out);

/// Rates of the controller's states (StateSize() of them) into `rates`.
template <typename T>
void ControllerRates(const ControllerModel<T>& c, const ControllerData<T>& d, const T* states,
                     T* rates);

/// Initial values of the controller's states into `states`.
template <typename T>
void ControllerInitialStates(const ControllerModel<T>& c, T* states);

/// Builds the law, gains and effector mapping from the problem (paths control.<name>.…,
/// propulsion_problem.h). `body` is the controlled body (its aero controls name the
/// surfaces). body, state, enable_trigger and R_WRef are set by BuildModel.
/// @throws std::invalid_argument naming the path of an unusable entry.
template <typename T>
ControllerModel<T> BuildController(const ControllerProblem& cp, const BodyProblem& body,
                                   const Parameters<T>& params);

}  // namespace sepsim::sim
