// Joints between bodies: the constant description (MechanismModel) and the workspace
// (MechanismData) of the maximal-coordinate constraint solver (docs/ARCHITECTURE.md; the second
// paper's Constraint Force Equation method; the first paper's mechanisms, Figure 3).
//
// Every joint connects a parent (the core) and a child (an auxiliary) through two frames:
//   Jp  fixed in the parent: origin p_PoJp_P (the core pivot P1), axes R_PJp — the parent
//       axes rolled by AHINGE about parent x (first paper, Figure 4), so x_Jp is the core
//       axis, y_Jp the auxiliary pitch (hinge) axis and +z_Jp points towards the core;
//   Jc  fixed in the child: origin p_CoJc_C (the auxiliary pivot Q1), axes R_CJc (identity
//       for an auxiliary whose body axes are the joint axes, the paper's assumption 3).
// Assembled at hinge angle θ = 0 the two frames coincide (point joints) and the auxiliary
// axes equal the core axes rolled by AHINGE. θ is right-handed about y_Jp: positive turns
// the auxiliary's nose outboard (−z_Jp), the paper's THETA.
//
// The rows of G(x, t) a = γ each joint adds (a = per body [a_W, alpha_B]) are primitives:
//   P(u): u_Jp · d = 0            (translation of the child point along a parent axis)
//   O(u, w): u_Jp · w_Jc = 0      (perpendicular axes: relative rotation)
//   D: |d| − L(t) = 0             (massless link between a parent and a child point)
// with d = p(child point) − p(parent point). Joint types are compositions (RowCount):
//   fixed      P_A O(x,y) O(z,y) O(x,z)                      6 rows
//   revolute   P_A O(x,y) O(z,y)                             5  (axis y_Jp)
//   spherical  P_A                                           3
// (P_A: the three P rows along the parent's body axes instead of its joint axes — the same
// constraint d = 0, formed together; joint_rows_impl.h)
//   prismatic  P(y) P(z) O(x,y) O(z,y) O(x,z)                5  (rail along x_Jp)
//   planar     P(y) O(x,y) O(z,y)                            3  (child in the Jp x–z plane)
//   distance   D(P1→Q1, L1(t))                               1
//   linkage    planar + D(P1→Q1, L1(t)) + D(P2→Q2, L2)       5  (actuated LC = 0,
//              swing-bar LC > 0; P2 = P1 + LC x_Jp, Q2 = Q1 + LA x_Jc)
//   free       none                                          0
// See joint_rows_impl.h for the row formulas, joint_solver.h for the Baumgarte terms and
// sign conventions, and NOTES_JOINTS.md for the mapping of the paper's mechanisms and the
// scenario schema.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"
#include "sim/mechanics/joint_type.h"

namespace sepsim::sim {

/// Which joint load a kLoad condition watches. Forces and moments are those of the
/// parent on the child, at the child joint point Jc, in the parent joint frame Jp
/// (x along the core axis, z towards the core). T1, T2: link axial loads, compression +.
enum class JointLoad { kForceX, kForceY, kForceZ, kMomentX, kMomentY, kMomentZ, kT1, kT2 };

/// A condition that ends a joint phase (the joint moves to its next phase: another type,
/// or free = released). Conditions of a phase are alternatives: the first that fires ends it.
template <typename T>
struct JointCondition {
  enum class Kind {
    kAngle,       ///< hinge angle / relative pitch θ ≥ threshold [rad] (THETAR; 2nd paper 1°)
    kTime,        ///< t ≥ threshold [s]
    kLoad,        ///< `load`·sign falls to ≤ 0 (clevis: stops carrying compression)
    kLinkLength,  ///< L1 ≥ threshold [m] (end of actuator stroke)
    kOnEvent,     ///< when the event named `event` is handled (no function of its own)
    kChannel,     ///< direction·(channel − threshold) ≥ 0: an output channel crosses a value
  } kind = Kind::kAngle;
  T threshold{0.0};
  JointLoad load = JointLoad::kForceX;
  double sign = 1.0;   ///< kLoad: the sign the load has while the joint holds (±1)
  std::string event;   ///< kOnEvent: a model event or "<joint>.released" / "<joint>.phase<k>"
  /// kChannel: the channel's name, its index in the model's channels (set by BuildModel,
  /// which knows them; the mechanism leaves the event value to its owner, see
  /// MechanismModel::has_channel_conditions), and +1 (rising) or −1 (falling).
  std::string channel_name;
  int channel = -1;
  double direction = 1.0;
};

template <typename T>
struct JointPhase {
  JointType type = JointType::kFree;
  std::vector<JointCondition<T>> until;  ///< any of them ends the phase; empty: final
};

/// Prescribed link length L(t) of a distance link or linkage lower link: L(t0) = l0,
/// L̇(t0) = ld0 and L̈ = L1DD(t) piecewise linear through knots (times relative to t0,
/// the first at 0), held at the last value after the last knot; L̈ = 0 without knots.
/// L and L̇ are integrated in closed form (exact, and differentiable in every knot value).
template <typename T>
struct LengthProfile {
  T l0{1.0};                 ///< [m] L1(0)
  T ld0{0.0};                ///< [m/s] L1D(0)
  double t0 = 0.0;           ///< [s] time of l0 (value: the start time)
  std::vector<double> knot_times;  ///< [s] from t0, increasing, first 0
  std::vector<T> knot_accel;       ///< [m/s²] L1DD at the knots
  std::vector<T> knot_l, knot_ld;  ///< L, L̇ at the knots (Finalize)

  void Finalize();
  bool driven() const { return !knot_times.empty() || ValueOf(ld0) != 0.0; }
  /// L, L̇, L̈ at time t. Never allocates.
  void Evaluate(const T& t, T* l, T* ld, T* ldd) const;
};

template <typename T>
struct JointModel {
  std::string name;
  int parent = -1;  ///< body index (the core)
  int child = -1;   ///< body index (the auxiliary)
  Vector3<T> p_PoJp_P = Vector3<T>::Zero();  ///< [m] parent joint point P1 from the parent CG
  Matrix3<T> R_PJp = Matrix3<T>::Identity(); ///< parent axes ← Jp axes (RotX(AHINGE))
  Vector3<T> p_CoJc_C = Vector3<T>::Zero();  ///< [m] child joint point Q1 from the child CG
  Matrix3<T> R_CJc = Matrix3<T>::Identity(); ///< child axes ← Jc axes
  // Links (distance: L1 only; linkage: all).
  LengthProfile<T> l1;  ///< lower link P1–Q1 (driven or fixed)
  T l2{0.0};            ///< [m] upper link P2–Q2, fixed
  T la{0.0};            ///< [m] Q1 → Q2 along x_Jc
  T lc{0.0};            ///< [m] P1 → P2 along x_Jp (0: simple hinge / actuated linkage)
  std::vector<JointPhase<T>> phases;  ///< phase 0 at the start; the last has no conditions
  int max_rows = 0;     ///< max over phases of RowCount (Finalize)
  /// (Finalize) For a Jet: true when the points and axes above carry no derivatives
  /// (the usual case: no joint geometry among the seeded parameters); the row code then
  /// uses their values (Jet × double products). Always false for double.
  bool geometry_is_value = false;
  Vector3<double> p_PoJp_P_value = Vector3<double>::Zero(), p_CoJc_C_value = Vector3<double>::Zero();
  Matrix3<double> R_PJp_value = Matrix3<double>::Identity(), R_CJc_value = Matrix3<double>::Identity();
};

/// One continuous event function of the mechanism: condition `condition` of phase
/// `phase` of joint `joint`; armed only while the joint is in that phase.
struct JointEventRef {
  int joint = -1, phase = -1, condition = -1;
  std::string name;  ///< "<joint>.phase<p>.<kind>"
};

template <typename T>
struct MechanismModel {
  std::vector<JointModel<T>> joints;
  /// Baumgarte stabilisation c̈ + 2α ċ + β² c = 0 of the position-level error c (see
  /// joint_solver.h for the choice α = β = 10 1/s).
  double baumgarte_alpha = 10.0;  ///< [1/s]
  double baumgarte_beta = 10.0;   ///< [1/s]
  /// Drift control by projection after every step instead (mechanism.drift: projection;
  /// the Baumgarte rates are then 0): ProjectOntoJoints.
  bool project = false;
  std::vector<JointEventRef> events;  ///< Finalize: one per non-kOnEvent condition
  int max_rows = 0;                   ///< Σ joints' max_rows (Finalize)
  bool has_load_conditions = false;   ///< some condition needs the joint loads (Finalize)
  /// Some condition watches an output channel (Finalize). MechanismEventFunctions sets its
  /// value to −1; the owner of the channels (sim/dynamics) overwrites it with
  /// direction·(channel − threshold) while the condition is armed.
  bool has_channel_conditions = false;

  /// Computes max_rows, the event list and each length profile's knot states.
  /// @throws std::invalid_argument for an inconsistent joint (names it).
  void Finalize();
  int FindJoint(const std::string& joint_name) const;
};

/// One row of G a = γ: it touches the parent (side 0) and the child (side 1).
template <typename T>
struct ConstraintRow {
  enum class Kind { kTranslation, kRotation, kLink } kind = Kind::kTranslation;
  int body[2] = {-1, -1};
  Vector6<T> G[2];       ///< [a_W (3), alpha_B (3)] coefficients of each body
  /// Structure of the translational parts G[s].head<3>() that the Jet solver uses
  /// (joint_schur_impl.h, RowSideDot, AddRowSide): general (P, D rows) or zero (O rows).
  enum class Head { kGeneral, kZero } head = Head::kGeneral;
  /// M⁻¹ Gᵀ of each body, value only: it forms S = G M⁻¹ Gᵀ (whose value alone is
  /// factored) and, for double, M⁻¹ Gᵀ λ; a Jet forms M⁻¹ Gᵀ λ₀ per body in Jet arithmetic
  /// (mech_detail::MinvGtLambdaPerBody: the derivatives of M⁻¹ and G) and adds this value
  /// times the derivative parts of λ (SolveSchur).
  Eigen::Matrix<double, 6, 1> MinvGt[2];
  T c{0.0};              ///< position-level error [m or -]
  T cdot{0.0};           ///< velocity-level error [m/s or 1/s]
  T gamma{0.0};          ///< right-hand side with the Baumgarte terms
};

/// What the solver reports per joint, at the last evaluation.
template <typename T>
struct JointState {
  int phase = 0;           ///< current phase (the discrete state of the simulation)
  JointType type = JointType::kFree;
  int row_begin = 0, row_count = 0;
  T theta{0.0};            ///< [rad] hinge angle: pitch of Jc relative to Jp about y_Jp
  T theta_dot{0.0};        ///< [rad/s]
  T l1{0.0}, l1_dot{0.0};  ///< [m, m/s] |P1 Q1| and its rate (all types)
  Vector3<T> F_W = Vector3<T>::Zero();   ///< [N] force of the parent on the child, W
  Vector3<T> M_W = Vector3<T>::Zero();   ///< [N m] its moment about Jc, W
  Vector3<T> F_P = Vector3<T>::Zero(), M_P = Vector3<T>::Zero();  ///< parent axes
  Vector3<T> F_C = Vector3<T>::Zero(), M_C = Vector3<T>::Zero();  ///< child axes
  Vector3<T> F_Jp = Vector3<T>::Zero(), M_Jp = Vector3<T>::Zero();  ///< parent joint axes
  T t1{0.0}, t2{0.0};      ///< [N] link axial loads, compression positive
  T drift_position{0.0};   ///< [m] RMS-free Euclidean norm of the P and D row errors
  T drift_angle{0.0};      ///< [rad] norm of the O row errors (sines of small angles)
};

/// Per-body kinematics the solver reads, formed from the state by each reader that needs
/// them (ApplyJointReactions, ProjectOntoJoints, UpdateJointKinematics: all fields);
/// MechanismEventFunctions refreshes only the pose (R_WB, p_W): the rates may be stale.
template <typename T>
struct MechanismBodyKinematics {
  Matrix3<T> R_WB = Matrix3<T>::Identity();
  Vector3<T> p_W = Vector3<T>::Zero(), v_W = Vector3<T>::Zero();
  Vector3<T> w_W = Vector3<T>::Zero();  ///< [rad/s] angular velocity in W
  Vector3<T> w_B = Vector3<T>::Zero();  ///< [rad/s] the same in body axes (the state's)
};

template <typename T>
struct MechanismData {
  MechanismData() = default;
  MechanismData(const MechanismModel<T>& model, std::size_t num_bodies)
      : joints(model.joints.size()),
        bodies(num_bodies),
        rows(static_cast<std::size_t>(model.max_rows)),
        rhs(model.max_rows),
        lambda(model.max_rows),
        factor(model.max_rows, model.max_rows),
        diagonal(model.max_rows),
        lambda_value(model.max_rows),
        minv_gt_lambda(num_bodies),
        y_lambda0(num_bodies),
        event_values(model.events.size()),
        body_fresh(num_bodies, 0),
        body_in_rows(num_bodies, 0) {
    Reset(model);
  }
  /// Every joint back to phase 0.
  void Reset(const MechanismModel<T>& model) {
    for (std::size_t j = 0; j < joints.size(); ++j) {
      joints[j] = JointState<T>();
      joints[j].type = model.joints[j].phases.empty() ? JointType::kFree
                                                      : model.joints[j].phases[0].type;
    }
    num_rows = 0;
  }

  std::vector<JointState<T>> joints;
  std::vector<MechanismBodyKinematics<T>> bodies;
  std::vector<ConstraintRow<T>> rows;  ///< the first num_rows are active
  int num_rows = 0;
  VectorX<T> rhs;     ///< γ − G a_free (a Jet's derivative parts: γ's; those of −G a_free are formed in SolveSchur)
  VectorX<T> lambda;  ///< multipliers (joint reactions in row coordinates)
  // LDLᵀ of the value part of S (joint_schur_impl.h, step 4): L below the
  // diagonal, D on it; the value of S's diagonal (pivot test); the value part of λ.
  Eigen::MatrixXd factor;
  Eigen::VectorXd diagonal;
  Eigen::VectorXd lambda_value;
  /// Per body M⁻¹ Gᵀ λ (mech_detail::MinvGtLambdaPerBody): scratch of the Jet solve (S λ₀
  /// with λ₀ held constant), the Jet accelerations and the projection's corrections.
  std::vector<Vector6<T>> minv_gt_lambda;
  /// Jet solve scratch: per body a_free + M⁻¹ Gᵀ λ₀ (SolveSchur).
  std::vector<Vector6<T>> y_lambda0;
  VectorX<T> event_values;  ///< mechanism event functions (MechanismEventFunctions)
  /// MechanismEventFunctions: which bodies' poses it has computed in this call.
  std::vector<unsigned char> body_fresh;
  /// MinvGtLambdaPerBody: which bodies the active rows touch.
  std::vector<unsigned char> body_in_rows;
};

}  // namespace sepsim::sim
