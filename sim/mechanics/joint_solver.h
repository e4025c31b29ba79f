// The joint solver of the maximal-coordinate bodies (docs/ARCHITECTURE.md; the second paper's
// Constraint Force Equation method): solve for the multipliers λ and add M⁻¹ Gᵀ λ to the
// bodies' accelerations. Called by the equations of motion after the unconstrained
// accelerations are known (sim/dynamics/multibody_system.h, step 6, through the Model/Data
// adapters of sim/dynamics/joints.h).
//
// It reads the mechanism's own model and workspace (MechanismModel, MechanismData,
// mechanism.h) and the bodies through JointBodies below: views of the caller's per-body
// storage (mass, inverse inertia, attitude, accelerations) and the state vector, nothing
// copied. Its parts, one translation unit per part and scalar type:
//   joint_rows_impl.h    the rows G, c, ċ, γ of every joint type (the row formulas);
//   joint_schur_impl.h   S = G M⁻¹ Gᵀ, its factor and solve (the Jet derivatives of λ),
//                        a += M⁻¹ Gᵀ λ, the joint loads, and the projection;
//   joint_phases_impl.h  model setup, joint kinematics outputs, event functions, phase
//                        changes and the assembly of the initial state.
// joint_kinematics.h holds what they share (body kinematics, the point pair, θ).
//
// EQUATIONS. Per body the accelerations a_b = [a_W (3), alpha_B (3)] and the block-diagonal
// mass M_b = diag(m I₃, I_B). Newton–Euler with the constraint forces:
//     M a = f + Gᵀ λ,    G a = γ      (G: one row per scalar constraint, rows × 6·bodies)
// so with a_free = M⁻¹ f (what the dynamics computed):
//     (G M⁻¹ Gᵀ) λ = γ − G a_free,    a = a_free + M⁻¹ Gᵀ λ.
// G M⁻¹ Gᵀ is only rows × rows (≤ 6 per joint) and is factored densely (LDLᵀ of its value
// part; Jet derivatives of λ by substitution, joint_schur_impl.h step 4); the whole system
// is never factored. Each row touches two bodies.
//
// SIGN CONVENTIONS. Gᵀλ is the generalised force of the joint on each body, so λ of a P
// row is the force of the parent on the child along u [N] (the parent gets the opposite
// force at the same point Q: action and reaction are collinear, momentum is conserved
// exactly); λ of an O row is a couple; λ of a D row is the link's axial load, positive when
// it pushes the child away from the parent: compression positive, the paper's T1, T2.
// Reported (JointState): the resultant force of the parent on the child and its moment
// about the child joint point Jc, in W, parent axes, child axes and parent joint axes.
//
// BAUMGARTE. c̈ + 2α ċ + β² c = 0 with α = β = ω_n = 10 1/s (critically damped, error
// time constant 0.1 s): ten times faster than the mechanisms' own motion (the hinge
// pendulum ω ≈ 1 1/s of the Table 3 cases, releases over 1–3 s), so integration error
// cannot accumulate into drift, yet slow enough that an explicit integrator is not made
// stiff (|h λ| = 10 h stays inside DOPRI5's stability region, |hλ| < 3.3, for every step
// h < 0.3 s that the motion itself allows). The position error is monitored
// (JointState::drift_position, drift_angle; channels <joint>.drift_*) and bounded by test.
// Stable, but not free: the error estimate grows with ω_n, so where nothing else limits the
// step (vacuum, no aero) two hinged auxiliaries take 588 steps for 10 s attached at
// rtol 1e-8 (h ≈ 0.017 s), 161 at ω_n = 2 1/s, 88 at 1 1/s (BENCHMARKS.md).
//
// PROJECTION (mechanism.drift: projection; what the default `auto` means with the explicit
// integrators — Baumgarte is then used with CVODE only, or on request). The alternative
// docs/ARCHITECTURE.md names: no feedback terms (α = β = 0), and after every accepted step the
// integrator lets the system put the state back on the constraints (ProjectOntoJoints,
// through OdeSystem::Project): the drift never accumulates beyond one step's error, and the
// error estimate sees only the motion, so a vacuum or captive phase takes the steps its
// motion needs. The cost is one right-hand side per attached step (f at the projected
// state) and two factorizations of G M⁻¹ Gᵀ. Explicit integrators only.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sim/core/default_scalars.h"
#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"
#include "sim/integrators/ode_system.h"
#include "sim/mechanics/mechanism.h"

namespace sepsim::sim {

/// Body b's state in the state vector: kJointBodyStateSize numbers from
/// kJointBodyStateSize·b, p_W [m] (3), v_W [m/s] (3), q_WB (4, w x y z), w_B [rad/s] (3)
/// (the layout of sim/dynamics/model.h, which checks that it is this one).
inline constexpr int kJointBodyStateSize = 13;
inline int JointBodyOffset(int body) { return kJointBodyStateSize * body; }

/// The mass properties of a body that the joint solver reads (sim/dynamics' BodyModel is
/// one).
template <typename T>
struct RigidBodyInertia {
  T mass{1.0};         ///< [kg]
  Matrix3<T> I_inv_B;  ///< [1/(kg m^2)] inverse inertia about the CG, body axes
  /// No products of inertia (values and derivatives exactly 0): I_B v and I_B⁻¹ v per axis.
  bool inertia_diagonal = false;
};

/// A body's attitude and accelerations as the joint solver reads and writes them
/// (sim/dynamics' BodyData is one).
template <typename T>
struct RigidBodyMotion {
  Matrix3<T> R_WB;     ///< rotation body → W
  Vector3<T> a_W;      ///< [m/s^2] acceleration of the CG (joint reactions included)
  Vector3<T> alpha_B;  ///< [rad/s^2] angular acceleration, body axes
};

/// One body as the joint solver sees it: its records in the caller's storage.
template <typename T>
struct JointBody {
  const std::string* name = nullptr;  ///< for messages
  const RigidBodyInertia<T>* inertia = nullptr;
  RigidBodyMotion<T>* motion = nullptr;
};

/// The bodies as the joint solver sees them: the caller's own records, read and written in
/// place, nothing copied (sim/dynamics/joints.h: a Model's BodyModel and a Data's
/// BodyData). Each function says which fields it reads.
template <typename T>
class JointBodies {
 public:
  JointBodies() = default;
  JointBodies(const JointBody<T>* bodies, int count) : bodies_(bodies), count_(count) {}

  int count() const { return count_; }
  const std::string& name(int b) const { return *bodies_[b].name; }
  const T& mass(int b) const { return bodies_[b].inertia->mass; }  ///< [kg]
  /// [1/(kg m²)] inverse inertia, body axes.
  const Matrix3<T>& I_inv_B(int b) const { return bodies_[b].inertia->I_inv_B; }
  bool inertia_diagonal(int b) const { return bodies_[b].inertia->inertia_diagonal; }
  /// Attitude of the state, where a function says so.
  const Matrix3<T>& R_WB(int b) const { return bodies_[b].motion->R_WB; }
  /// [m/s²], [rad/s²]: in, the unconstrained accelerations; out, with the reactions.
  Vector3<T>& a_W(int b) const { return bodies_[b].motion->a_W; }
  Vector3<T>& alpha_B(int b) const { return bodies_[b].motion->alpha_B; }

 private:
  const JointBody<T>* bodies_ = nullptr;
  int count_ = 0;
};

/// G, γ, the Schur complement, λ, and a += M⁻¹Gᵀλ. Fills *md (body kinematics — none once
/// every joint is free —, rows, λ, and with `loads` the per-joint reactions and drift,
/// JointLoadsFromMultipliers); not the joints' θ, θ̇, L1, L̇1 (UpdateJointKinematics, for
/// outputs). Never allocates. The equations of motion pass loads = false: only outputs and
/// load conditions read the reactions.
/// @pre bodies.a_W [m/s²] and alpha_B [rad/s²] hold the unconstrained accelerations and
///      bodies.R_WB the attitude of x; x is the state (kJointBodyStateSize per body).
///      Reads every field of `bodies`.
/// @return !ok with a message naming the joint when G M⁻¹ Gᵀ is singular (redundant
///      joints, a linkage at a dead point) or the kinematics is not finite.
template <typename T>
RhsStatus ApplyJointReactions(const MechanismModel<T>& mech, const JointBodies<T>& bodies,
                              const T& t, const VectorX<T>& x, MechanismData<T>* md,
                              bool loads = true);

/// Per joint: the resultant reaction (JointState F_*, M_*), link loads t1, t2 and drift,
/// from the rows and λ the last ApplyJointReactions left in *md.
template <typename T>
void JointLoadsFromMultipliers(const MechanismModel<T>& mech, MechanismData<T>* md);

/// Drift control by projection (mechanism.drift: projection; docs/ARCHITECTURE.md): moves the
/// state x onto the constraints of the joints in their current phases — first positions
/// and attitudes (c = 0, one Gauss–Newton step), then, at the corrected positions,
/// velocities and rates (ċ = 0, exact: ċ is linear in them). Each correction is the
/// smallest in the bodies' kinetic-energy metric, δ = −M⁻¹ Gᵀ (G M⁻¹ Gᵀ)⁻¹ c, i.e. made of
/// the joints' own reaction pairs (equal and opposite at a common point, or couples): the
/// velocity step keeps linear and angular momentum exactly, the position step keeps the
/// centre of mass (it moves the angular momentum by O(|δp| |v|), δp ~ the drift).
/// Differentiable: a Jet state gets the derivatives of the projection. The
/// integrators call it after every accepted step (OdeSystem::Project). *changed is false
/// when no joint has rows (x untouched). Allocates nothing; uses *md. Reads the bodies'
/// mass and inverse inertia only.
/// @return !ok naming the joint when G M⁻¹ Gᵀ is singular.
template <typename T>
RhsStatus ProjectOntoJoints(const MechanismModel<T>& mech, const JointBodies<T>& bodies,
                            const T& t, VectorX<T>* x, MechanismData<T>* md, bool* changed);

/// Kinematic outputs only (θ, θ̇, L1, L̇1 per joint) from the state; no loads.
/// bodies_evaluated: bodies.R_WB are those of x, so the attitudes are not formed from the
/// quaternions again (the only field read, and only then).
template <typename T>
void UpdateJointKinematics(const MechanismModel<T>& mech, const JointBodies<T>& bodies,
                           const T& t, const VectorX<T>& x, MechanismData<T>* md,
                           bool bodies_evaluated);

/// Mechanism event functions into md->event_values (one per mech.events entry; −1 while
/// not armed). Updates θ, L1 of the joints whose armed conditions read them (not of the
/// others), from the state alone.
/// @pre when mech.has_load_conditions, ApplyJointReactions ran at (t, x).
template <typename T>
void MechanismEventFunctions(const MechanismModel<T>& mech, const T& t, const VectorX<T>& x,
                             MechanismData<T>* md);

/// The load a kLoad condition watches.
template <typename T>
T JointLoadComponent(const JointState<T>& s, JointLoad load);

/// Moves joint j to its next phase; appends the names it emits ("<joint>.phase<k>", and
/// "<joint>.released" when the new phase is free). Returns false at the last phase.
template <typename T>
bool AdvanceJointPhase(const MechanismModel<T>& mech, int j, MechanismData<T>* md,
                       std::vector<std::string>* emitted);

/// Applies event `names` (kOnEvent conditions) and every armed condition already
/// satisfied (value ≥ 0), repeatedly, until nothing changes. `evaluate` must fill
/// md->event_values for the current phases. Returns the number of phase changes.
template <typename T, typename Evaluate>
int SettleMechanism(const MechanismModel<T>& mech, MechanismData<T>* md,
                    std::vector<std::string> names, Evaluate&& evaluate) {
  int changes = 0;
  const int bound = 1 + [&] {
    int n = 0;
    for (const JointModel<T>& j : mech.joints) n += static_cast<int>(j.phases.size());
    return n;
  }();
  for (int iter = 0; iter < bound; ++iter) {
    bool changed = false;
    while (!names.empty()) {
      const std::string name = names.back();
      names.pop_back();
      for (int j = 0; j < static_cast<int>(mech.joints.size()); ++j) {
        const int p = md->joints[j].phase;
        for (const JointCondition<T>& c : mech.joints[j].phases[p].until) {
          if (c.kind == JointCondition<T>::Kind::kOnEvent && c.event == name) {
            if (AdvanceJointPhase(mech, j, md, &names)) {
              ++changes;
              changed = true;
            }
            break;
          }
        }
      }
    }
    if (!mech.events.empty()) {
      evaluate();
      for (int e = 0; e < static_cast<int>(mech.events.size()); ++e) {
        const JointEventRef& ref = mech.events[e];
        if (md->joints[ref.joint].phase != ref.phase) continue;
        if (ValueOf(md->event_values[e]) >= 0.0 &&
            AdvanceJointPhase(mech, ref.joint, md, &names)) {
          ++changes;
          changed = true;
          break;  // re-evaluate with the new phase
        }
      }
    }
    if (!changed && names.empty()) break;
  }
  return changes;
}

/// Places the child of joint j from the parent's state at hinge angle θ0 and rate θ̇0
/// (and L1(t0), L̇1(t0) of the profile, t0 the start time): position, attitude, velocity
/// and rate of the child in *x so that the joint's phase-0 rows hold at position and
/// velocity level.
/// @return empty, or a message (linkage without assembly, singular velocity system).
template <typename T>
std::string AssembleJointChild(const MechanismModel<T>& mech, const T& t0, int j,
                               const T& theta0, const T& theta_dot0, VectorX<T>* x);

/// Relative placement of body j seen from body i, from their positions p_W [m] and
/// attitudes R_WB: p = R_iᵀ (p_j − p_i) [m] in body-i axes, and the 3-2-1 Euler angles
/// (roll, pitch, yaw) [rad] of R_iᵀ R_j.
template <typename T>
void RelativePlacement(const Vector3<T>& p_i_W, const Matrix3<T>& R_WI, const Vector3<T>& p_j_W,
                       const Matrix3<T>& R_WJ, Vector3<T>* p_IJ_I, Vector3<T>* euler_IJ);

// Instantiated per scalar type: the rows part (joint_rows_*.cc) LengthProfile; the Schur
// part (joint_schur_*.cc) ApplyJointReactions, JointLoadsFromMultipliers,
// ProjectOntoJoints; the phases part (joint_phases_*.cc) the rest.
#define SEPSIM_DECLARE_JOINT_SOLVER(T)                                                        \
  extern template RhsStatus ApplyJointReactions(const MechanismModel<T>&,                     \
                                                const JointBodies<T>&, const T&,              \
                                                const VectorX<T>&, MechanismData<T>*, bool);  \
  extern template void JointLoadsFromMultipliers(const MechanismModel<T>&, MechanismData<T>*); \
  extern template RhsStatus ProjectOntoJoints(const MechanismModel<T>&, const JointBodies<T>&, \
                                              const T&, VectorX<T>*, MechanismData<T>*,       \
                                              bool*);                                         \
  extern template void UpdateJointKinematics(const MechanismModel<T>&, const JointBodies<T>&, \
                                             const T&, const VectorX<T>&, MechanismData<T>*,  \
                                             bool);                                           \
  extern template void MechanismEventFunctions(const MechanismModel<T>&, const T&,            \
                                               const VectorX<T>&, MechanismData<T>*);         \
  extern template T JointLoadComponent(const JointState<T>&, JointLoad);                      \
  extern template bool AdvanceJointPhase(const MechanismModel<T>&, int, MechanismData<T>*,    \
                                         std::vector<std::string>*);                          \
  extern template std::string AssembleJointChild(const MechanismModel<T>&, const T&, int,     \
                                                 const T&, const T&, VectorX<T>*);            \
  extern template void RelativePlacement(const Vector3<T>&, const Matrix3<T>&,                \
                                         const Vector3<T>&, const Matrix3<T>&, Vector3<T>*,   \
                                         Vector3<T>*);                                        \
  extern template struct MechanismModel<T>;                                                   \
  extern template struct LengthProfile<T>;

SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_JOINT_SOLVER)

}  // namespace sepsim::sim
