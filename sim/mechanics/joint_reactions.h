// Joint reactions of the maximal-coordinate constraint solver (DESIGN.md §3; the second
// paper's Constraint Force Equation method): solve for the multipliers λ and add M⁻¹ Gᵀ λ
// to the bodies' accelerations. Called by the equations of motion after the unconstrained
// accelerations are known (sim/dynamics/multibody_system.h, step 6).
//
// EQUATIONS. Per body the accelerations a_b = [a_W (3), alpha_B (3)] and the block-diagonal
// mass M_b = diag(m I₃, I_B). Newton–Euler with the constraint forces:
//     M a = f + Gᵀ λ,    G a = γ      (G: one row per scalar constraint, rows × 6·bodies)
// so with a_free = M⁻¹ f (what the dynamics computed):
//     (G M⁻¹ Gᵀ) λ = γ − G a_free,    a = a_free + M⁻¹ Gᵀ λ.
// G M⁻¹ Gᵀ is only rows × rows (≤ 6 per joint) and is factored densely (LDLᵀ of its value
// part; Jet derivatives of λ by substitution, joint_reactions_impl.h step 4);
// the whole system is never factored. Each row touches two bodies.
//
// ROWS (A = parent, B = child; vectors in W; r_P = R_A p_AoP_A, r_Q = R_B p_BoQ_B;
// d = p_B + r_Q − p_A − r_P, ḋ = v_B + ω_B × r_Q − v_A − ω_A × r_P,
// κ = ω_B × (ω_B × r_Q) − ω_A × (ω_A × r_P), r_AQ = d + r_P; u fixed in A, w fixed in B):
//   P(u)   c = u·d          ċ = u·ḋ + (ω_A×u)·d
//          G_A = [−uᵀ, −(r_AQ × u)ᵀ R_A],  G_B = [uᵀ, (r_Q × u)ᵀ R_B]
//          c̈ − G a = u·κ + 2 (ω_A×u)·ḋ + (ω_A×(ω_A×u))·d
//   P_A    the three P rows of coincident points (fixed, revolute, spherical): P(u_i) for
//          the parent's body axes u_i = R_A e_i (the same constraint d = 0 as along the
//          joint axes, and the same Baumgarte dynamics), formed together in A's axes:
//          c = R_Aᵀ d,  ċ = R_Aᵀ ḋ + c × ω_A,  G_A tail_i = −(c + p_AoP_A) × e_i,
//          G_B tail_i = p_BoQ_B × (R_Bᵀ u_i),  c̈ − G a = R_Aᵀ κ + 2 (R_Aᵀ ḋ) × ω_A
//          − |ω_A|² c + ω_A (ω_A·c)   (ω_A in A's axes; R_Aᵀ(a × b) = R_Aᵀa × R_Aᵀb)
//   O(u,w) c = u·w          ċ = (u×w)·(ω_A − ω_B)
//          G_A = [0, (u×w)ᵀ R_A],  G_B = [0, −(u×w)ᵀ R_B]
//          c̈ − G a = ((ω_A×u)×w + u×(ω_B×w))·δω,  δω = ω_A − ω_B
//                  = (u×w)·(δω×ω_A) − |δω|² c + (u·δω)(w·δω)   (what is computed: the
//                    Jacobi identity and (a×b)×c = b(a·c) − a(b·c); δω shared per joint)
//          formed in A's axes: u_A = R_PJp e_k (constant), w_A = R_BAᵀ R_CJc e_m with
//          R_BA = R_Bᵀ R_A (one per joint, shared with P_A in fixed and revolute joints),
//          G_A tail = u_A × w_A, G_B tail = −R_BA (u_A × w_A),
//          δω_A = ω_A − R_BAᵀ ω_B (body rates); the dot products are the same in any axes
//   D      n = d/|d|, c = |d| − L(t)     ċ = n·ḋ − L̇
//          G_A = [−nᵀ, −(r_P × n)ᵀ R_A],  G_B = [nᵀ, (r_Q × n)ᵀ R_B]
//          c̈ − G a = n·κ + (|ḋ|² − (n·ḋ)²)/|d| − L̈     (rheonomic: the L̈ = L1DD term)
// and γ = −(c̈ − G a) − 2α ċ − β² c (Baumgarte).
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
// rtol 1e-8 (h ≈ 0.017 s), 161 at ω_n = 2 1/s, 88 at 1 1/s (BENCHMARKS.md, session 4).
//
// PROJECTION (mechanism.drift: projection; what the default `auto` means with the explicit
// integrators — Baumgarte is then used with CVODE only, or on request). The alternative
// DESIGN.md §3 names: no feedback terms (α = β = 0), and after every accepted step the integrator lets the system
// put the state back on the constraints (ProjectOntoJoints, through OdeSystem::Project):
// the drift never accumulates beyond one step's error, and the error estimate sees only
// the motion, so a vacuum or captive phase takes the steps its motion needs. The cost is
// one right-hand side per attached step (f at the projected state) and two factorizations
// of G M⁻¹ Gᵀ. Explicit integrators only.
#pragma once

#include <string>
#include <vector>

#include "sim/dynamics/model.h"
#include "sim/integrators/ode_system.h"

namespace sepsim::sim {

/// Steps the equations of motion call: G, γ, the Schur complement, λ, and a += M⁻¹Gᵀλ.
/// Fills data->mechanism (body kinematics — none once every joint is free —, rows, λ,
/// and with `loads` the per-joint
/// reactions and drift, JointLoadsFromMultipliers); not the joints' θ, θ̇, L1, L̇1
/// (UpdateJointKinematics, for outputs). Never allocates. The equations of motion pass
/// loads = false: only outputs and load conditions read the reactions.
/// @pre data->bodies[b].a_W [m/s²] and alpha_B [rad/s²] hold the unconstrained
///      accelerations and R_WB the attitude of x (EvaluateBody); x is the state (13 per
///      body).
/// @return !ok with a message naming the joint when G M⁻¹ Gᵀ is singular (redundant
///      joints, a linkage at a dead point) or the kinematics is not finite.
template <typename T>
RhsStatus ApplyJointReactions(const Model<T>& model, const T& t, const VectorX<T>& x,
                              Data<T>* data, bool loads = true);

/// Per joint: the resultant reaction (JointState F_*, M_*), link loads t1, t2 and drift,
/// from the rows and λ the last ApplyJointReactions left in data->mechanism.
template <typename T>
void JointLoadsFromMultipliers(const Model<T>& model, Data<T>* data);

/// Drift control by projection (mechanism.drift: projection; DESIGN.md §3): moves the
/// state x onto the constraints of the joints in their current phases — first positions
/// and attitudes (c = 0, one Gauss–Newton step), then, at the corrected positions,
/// velocities and rates (ċ = 0, exact: ċ is linear in them). Each correction is the
/// smallest in the bodies' kinetic-energy metric, δ = −M⁻¹ Gᵀ (G M⁻¹ Gᵀ)⁻¹ c, i.e. made of
/// the joints' own reaction pairs (equal and opposite at a common point, or couples): the
/// velocity step keeps linear and angular momentum exactly, the position step keeps the
/// centre of mass (it moves the angular momentum by O(|δp| |v|), δp ~ the drift).
/// Differentiable: a Jet state gets the derivatives of the projection. The
/// integrators call it after every accepted step (OdeSystem::Project). *changed is false
/// when no joint has rows (x untouched). Allocates nothing; uses data->mechanism.
/// @return !ok naming the joint when G M⁻¹ Gᵀ is singular.
template <typename T>
RhsStatus ProjectOntoJoints(const Model<T>& model, const T& t, VectorX<T>* x, Data<T>* data,
                            bool* changed);

/// Kinematic outputs only (θ, θ̇, L1, L̇1 per joint) from the state; no loads.
/// bodies_evaluated: data->bodies[b].R_WB are those of x (EvaluateBody ran for every body
/// at x), so the attitudes are not formed from the quaternions again.
template <typename T>
void UpdateJointKinematics(const Model<T>& model, const T& t, const VectorX<T>& x,
                           Data<T>* data, bool bodies_evaluated);

/// Mechanism event functions into data->mechanism.event_values (one per
/// model.mechanism.events entry; −1 while not armed). Updates θ, L1 of the joints whose
/// armed conditions read them (not of the others).
/// @pre when model.mechanism.has_load_conditions, ApplyJointReactions ran at (t, x).
template <typename T>
void MechanismEventFunctions(const Model<T>& model, const T& t, const VectorX<T>& x,
                             Data<T>* data);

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
/// (and L1(t0), L̇1(t0) of the profile): position, attitude, velocity and rate of the
/// child in *x so that the joint's phase-0 rows hold at position and velocity level.
/// @return empty, or a message (linkage without assembly, singular velocity system).
template <typename T>
std::string AssembleJointChild(const Model<T>& model, int j, const T& theta0,
                               const T& theta_dot0, VectorX<T>* x);

/// Relative placement of body j seen from body i, from their positions p_W [m] and
/// attitudes R_WB: p = R_iᵀ (p_j − p_i) [m] in body-i axes, and the 3-2-1 Euler angles
/// (roll, pitch, yaw) [rad] of R_iᵀ R_j.
template <typename T>
void RelativePlacement(const Vector3<T>& p_i_W, const Matrix3<T>& R_WI, const Vector3<T>& p_j_W,
                       const Matrix3<T>& R_WJ, Vector3<T>* p_IJ_I, Vector3<T>* euler_IJ);

#define SEPSIM_DECLARE_JOINT_REACTIONS(T)                                                    \
  extern template RhsStatus ApplyJointReactions(const Model<T>&, const T&, const VectorX<T>&, \
                                                Data<T>*, bool);                              \
  extern template void JointLoadsFromMultipliers(const Model<T>&, Data<T>*);                  \
  extern template RhsStatus ProjectOntoJoints(const Model<T>&, const T&, VectorX<T>*,          \
                                              Data<T>*, bool*);                                \
  extern template void UpdateJointKinematics(const Model<T>&, const T&, const VectorX<T>&,    \
                                             Data<T>*, bool);                                 \
  extern template void MechanismEventFunctions(const Model<T>&, const T&, const VectorX<T>&,  \
                                               Data<T>*);                                     \
  extern template T JointLoadComponent(const JointState<T>&, JointLoad);                      \
  extern template bool AdvanceJointPhase(const MechanismModel<T>&, int, MechanismData<T>*,    \
                                         std::vector<std::string>*);                          \
  extern template std::string AssembleJointChild(const Model<T>&, int, const T&, const T&,    \
                                                 VectorX<T>*);                                \
  extern template void RelativePlacement(const Vector3<T>&, const Matrix3<T>&,                \
                                         const Vector3<T>&, const Matrix3<T>&, Vector3<T>*,   \
                                         Vector3<T>*);                                        \
  extern template struct MechanismModel<T>;                                                   \
  extern template struct LengthProfile<T>;

SEPSIM_DECLARE_JOINT_REACTIONS(double)
SEPSIM_DECLARE_JOINT_REACTIONS(Jet8)

}  // namespace sepsim::sim
