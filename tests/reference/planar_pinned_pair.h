// Minimal-coordinate reference models of a core and one auxiliary in the pitch plane,
// derived by hand with Lagrange's equations; independent of the maximal-coordinate
// constraint solver they are meant to validate.
//
// (a) Simple hinge: the auxiliary pinned at a point H fixed in both bodies (the first
//     paper's aft hinge; Figure 3 left with L1 fixed: the L1, L2, LA triangle is rigid).
// (b) Actuated linkage, LC = 0: links L1(t) (prescribed, L1DD constant) and L2 (fixed)
//     from one core pivot P to auxiliary pivots Q1 and Q2 = Q1 + LA x_A.
// Both are "a point P of the core coincides with a point of the auxiliary", the point
// being fixed in the auxiliary for (a) and moving in the auxiliary frame for (b) — so one
// rheonomic derivation covers both.
//
// ASSUMPTIONS. Planar (pitch plane x–z of an inertial frame N; x forward, z down, angles
// right-handed about +y, so a positive angle turns +x towards −z). Vacuum, no gravity, no
// aerodynamics. Thrust F along the core +x axis through the core mass centre. The core is
// a free rigid body in the plane (CoreAttitude::kFree) or its pitch is held constant by an
// ideal control torque τ that we output (kHeld, the paper's assumptions 8 and 18). Links
// are massless; pins frictionless. Constant masses and inertias (assumption 13).
//
// NOTATION. R(φ) = [[cos φ, sin φ], [−sin φ, cos φ]] maps body (x, z) components to N
// (the x–z block of RotY(φ)); S = [[0, 1], [−1, 0]]: dR/dφ = R S, S² = −I, and for a
// planar angular rate ω the velocity ω × v is ω S v. Planar cross product (moment about
// +y): a × b = a_z b_x − a_x b_z. Core: mass Mc, pitch inertia Ic, CG r_c, pitch φc.
// Auxiliary: Ma, Ia, r_a, φa = φc + θ (θ = hinge angle, the paper's THETA).
// c  = p_CoP_C: core pivot P from the core CG, core axes (constant).
// a(t) = p_AoP_A: the same point P from the auxiliary CG, auxiliary axes.
//        (a) constant (the hinge); (b) a = q1 − (X(L1), −Z(L1)) with q1 = p_AoQ1_A and
//        X = L1 cos η = (L2² − L1² − LA²)/(2 LA), Z = L1 sin η = √(L1² − X²) > 0, where
//        η = β − θ is the L1-to-auxiliary-axis angle of Eq. A-9 (minus radical).
//
// DERIVATION.
// 1. Coordinates q = (xc, zc, φc, θ). Closure at P:  r_a = r_c + R(φc) c − R(φa) a(t).
// 2. Velocities: ṙ_a = ṙ_c + R(φc) S c φ̇c − R(φa) S a φ̇a − R(φa) ȧ  =  J_a q̇ − R(φa) ȧ,
//       J_a = ∂r_a/∂q = [ I₂ | R(φc) S c − R(φa) S a | −R(φa) S a ]   (2 × 4).
//    Angular: φ̇c = (0,0,1,0)·q̇,  φ̇a = (0,0,1,1)·q̇.
// 3. T = ½ Mc |ṙ_c|² + ½ Ic φ̇c² + ½ Ma |ṙ_a|² + ½ Ia φ̇a².
// 4. Generalised forces from virtual work: thrust F e(φc), e = R(φc)(1, 0)ᵀ, at r_c:
//    δW = F e·δr_c → Q = (F e_x, F e_z, τ, 0) (τ: holding torque, kHeld only). The
//    linkage reactions do no virtual work (δq respects the closure at fixed t).
// 5. Lagrange, d/dt ∂T/∂q̇_j − ∂T/∂q_j = Q_j. For positions r(q, t) (rheonomic allowed)
//    the identities ∂ṙ/∂q̇_j = ∂r/∂q_j and d/dt(∂r/∂q_j) = ∂ṙ/∂q_j turn the left side of
//    each body's ½ m |ṙ|² into m (∂r/∂q_j)·r̈ (same for ½ I φ̇²), so
//       Mc r̈_c·∂r_c/∂q_j + Ic φ̈c ∂φc/∂q_j + Ma r̈_a·J_a,j + Ia φ̈a ∂φa/∂q_j = Q_j.
// 6. Accelerations: r̈_a = J_a q̈ + b_a with the bias
//       b_a = −R(φc) c φ̇c² + R(φa) (a φ̇a² − 2 S ȧ φ̇a − ä)
//    (centripetal terms from S² = −I; −2 S ȧ φ̇a is the Coriolis term of the moving point).
// 7. Hence  M(q, t) q̈ = Q − Ma J_aᵀ b_a,  with
//       M = diag(Mc, Mc, Ic, 0) + Ma J_aᵀ J_a + Ia (0,0,1,1)ᵀ(0,0,1,1).
//    Written out with u = R(φc) S c, w = R(φa) S a (|u| = |c|, |w| = |a|,
//    u·w = cᵀ R(θ) a):  M11 = M22 = Mc + Ma, M12 = 0, M13 = Ma (u − w)_x,
//    M23 = Ma (u − w)_z, M14 = −Ma w_x, M24 = −Ma w_z,
//    M33 = Ic + Ia + Ma (|c|² + |a|² − 2 cᵀR(θ)a), M34 = Ia + Ma (|a|² − cᵀR(θ)a),
//    M44 = Ia + Ma |a|².
//    kHeld: φ̈c = φ̇c = 0; rows/columns 1, 2, 4 give q̈ and row 3 gives τ.
// 8. One equation in θ (kHeld, simple hinge, φc = 0; verified against 7 in the tests):
//    rows 1–2 give M r̈_c = F e₁ + Ma (w θ̈ − R(θ) a θ̇²) with M = Mc + Ma; row 4 gives
//    (Ia + Ma|a|²) θ̈ = Ma w·r̈_c (w·R(θ)a = 0). Eliminating r̈_c:
//       (Ia + μ |a|²) θ̈ = (Ma F / M) (a_z cos θ − a_x sin θ),   μ = Mc Ma / M,
//    an inverted pendulum θ̈ = ω² sin(θ + δ), ω² = Ma F |a| / (M (Ia + μ|a|²)),
//    tan δ = a_z / (−a_x) (hinge aft, a_x < 0, and towards the core, a_z > 0: δ > 0).
//    From rest at θ = 0: θ̇² = 2 ω² (cos δ − cos(θ + δ)) exactly, and for small δ and θ,
//    θ ≈ δ (cosh ωt − 1).
// 9. Reactions. The only force on the auxiliary is the joint's, so the force of the core
//    on the auxiliary at P is F_P = Ma r̈_a (in N; F_P_C = R(φc)ᵀ F_P in core axes). Link
//    loads (b): F_P = T1 u1 + T2 u2 with u_i the unit vector from P to Q_i — a compressed
//    link pushes the auxiliary away from P, so compression is positive (paper's T1, T2).
//    The actuator in L1 delivers power T1 L̇1.
// 10. Release at θ ≥ θR (interlocking hinge; for (b) the links are sheared at P): the
//    joint vanishes, state continuous; afterwards r̈_a = 0, φ̈a = 0 (ballistic) and
//    r̈_c = F e(φc) / Mc, φ̈c = 0 (thrust through the CG needs no holding torque).
#pragma once

#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace sepsim::reference {

using Vector2 = Eigen::Vector2d;

struct PlanarBody {
  double mass;     ///< [kg]
  double inertia;  ///< [kg m²] pitch moment of inertia about the mass centre
};

enum class CoreAttitude { kFree, kHeld };

/// Case (b): lower link L1(t) = L1(0) + L1D(0) t + ½ L1DD t², upper link L2 fixed, both
/// from the one core pivot P (LC = 0).
struct ActuatedLinkage {
  double l1_0;   ///< [m] L1 at t = 0
  double l1d_0;  ///< [m/s] L1 rate at t = 0
  double l1dd;   ///< [m/s²] L1DD, constant
  double l2;     ///< [m]
  double la;     ///< [m] Q1 → Q2 along auxiliary +x
  Vector2 p_AoQ1_A;  ///< [m] lower auxiliary pivot Q1 from the auxiliary CG, aux (x, z)
};

struct PinnedPairModel {
  PlanarBody core;
  PlanarBody aux;
  Vector2 p_CoP_C;   ///< [m] core pivot (hinge) from the core CG, core (x, z)
  Vector2 p_AoH_A;   ///< [m] hinge from the auxiliary CG, aux (x, z) — case (a) only
  std::optional<ActuatedLinkage> linkage;  ///< set: case (b); p_AoH_A is then unused
  double thrust = 0.0;  ///< [N] F along core +x through the core CG
  CoreAttitude core_attitude = CoreAttitude::kFree;
  double release_angle = std::numeric_limits<double>::infinity();  ///< [rad] θR
};

/// Point P in auxiliary axes and its first two time derivatives (aux axes), plus L1.
struct AuxAttachment {
  Vector2 a, a_dot, a_ddot;  ///< [m], [m/s], [m/s²]
  double l1 = 0.0, l1_dot = 0.0;
};
AuxAttachment AttachmentAt(const PinnedPairModel& model, double t);

/// Everything at one instant (inertial axes N unless the name says _C).
struct PairSample {
  double t = 0.0;
  bool attached = true;
  Vector2 r_c, v_c, a_c;  ///< core CG [m, m/s, m/s²]
  double phi_c = 0, w_c = 0, alpha_c = 0;
  Vector2 r_a, v_a, a_a;  ///< auxiliary CG
  double phi_a = 0, w_a = 0, alpha_a = 0;
  double theta = 0, theta_dot = 0, theta_ddot = 0;  ///< hinge angle θ = φa − φc
  Vector2 r_p = Vector2::Zero();     ///< [m] core pivot P
  Vector2 f_joint = Vector2::Zero();    ///< [N] force of the core on the aux at P
  Vector2 f_joint_C = Vector2::Zero();  ///< [N] the same in core axes
  double core_torque = 0.0;  ///< [N m] holding torque τ (kHeld)
  double l1 = 0, l1_dot = 0;
  double t1 = 0, t2 = 0;  ///< [N] link loads, compression positive (case b, attached)
  double kinetic_energy = 0;        ///< [J]
  Vector2 momentum;                 ///< [kg m/s]
  double angular_momentum = 0;      ///< [kg m²/s] about the origin of N, +y
  // Integrals since t = 0, carried as extra states of the same RK4 steps:
  double thrust_work = 0;           ///< [J] ∫ F e·v_c dt
  double actuator_work = 0;         ///< [J] ∫ T1 L̇1 dt
  Vector2 thrust_impulse = Vector2::Zero();  ///< [N s] ∫ F e dt
  double external_angular_impulse = 0;       ///< [N m s] ∫ (r_c × F e + τ) dt
};

/// Initial state, attached.
struct PairInitialState {
  Vector2 r_c = Vector2::Zero(), v_c = Vector2::Zero();
  double phi_c = 0, w_c = 0, theta = 0, theta_dot = 0;
};

struct PairRun {
  std::vector<PairSample> samples;  ///< t = 0, h, 2h, …; the release instant is included
  double release_time = std::numeric_limits<double>::quiet_NaN();
};

/// Integrates with fixed-step RK4 (step h) from t = 0 to t_end, releasing at θ = θR.
PairRun SimulatePinnedPair(const PinnedPairModel& model, const PairInitialState& x0,
                           double t_end, double h);

/// Closed forms of derivation step 8 (kHeld, simple hinge; uses p_AoH_A).
double HeldHingeOmegaSquared(const PinnedPairModel& model);  ///< ω² [1/s²]
double HeldHingeDelta(const PinnedPairModel& model);         ///< δ [rad]
double HeldHingeThetaDdot(const PinnedPairModel& model, double theta);  ///< θ̈ [rad/s²]
/// θ̇ [rad/s] reached at θ from rest at θ = 0 (energy integral).
double HeldHingeRateFromRest(const PinnedPairModel& model, double theta);

}  // namespace sepsim::reference
