// Linkage constraint geometry of the first paper (Lanfranco & Hurley, Appendix A,
// "Derivation of Linkage Constraint Equations"; Figure 3 and Figure A-1).
//
// The swing-bar linkage (Figure 3, right) joins a core and one auxiliary in the
// auxiliary's pitch plane. Planar frame K: the core frame rolled by AHINGE about core x
// (Figure 4), so x_K is the core axis (forward), y_K the auxiliary pitch axis and z_K
// points from the auxiliary towards the core centreline; "outboard" is −z_K. Angles are
// right-handed about +y, so a positive angle tilts +x towards −z (outboard).
//
//   P1  lower core pivot (origin),        P2 = P1 + LC x_K        (core pivot spacing LC)
//   Q1  lower auxiliary pivot,            Q2 = Q1 + LA x_A        (auxiliary pivot spacing LA)
//   L1 = |Q1 − P1| at angle β from x_K,   L2 = |Q2 − P2| at angle γ from x_K
//   θ   auxiliary pitch relative to the core (x_A = RotY(θ) x_K)
//
// Loop closure (derived from the figure; the OCR agrees):
//   L2 sin γ      = L1 sin β + LA sin θ                                  
//   LC + L2 cos γ = L1 cos β + LA cos θ                                  
//   L2² = L1² + LA² + LC² + 2 L1 LA cos(β−θ) − 2 LC (L1 cos β + LA cos θ) 
// A-4 is linear in (cos β, sin β):  P cos β + Q sin β = R  with
//   P = L1 (LA cos θ − LC),  Q = L1 LA sin θ,  R = (L2² − L1² − LA² − LC²)/2 + LA LC cos θ.
// Dividing by Q gives the paper's  −A cos β + B = −sin β  with
//   A = (LC − LA cos θ)/(LA sin θ) = −P/Q,
//   B = [(L1² + LA² + LC² − L2²) − 2 LA LC cos θ]/(2 L1 LA sin θ) = −R/Q,
// and squaring, cos β = (AB ± √(A² + 1 − B²))/(A² + 1)                  
// with the minus radical for the desired branch (Figure A-1). Note A² + 1 − B² =
// (P² + Q² − R²)/Q², so the radical is negative exactly when |R| > ρ = √(P² + Q²).
// At θ = 0:  cos β = (L1² + LA² + LC² − L2² − 2 LA LC)/(2 L1 (LC − LA))   
//            cos γ = (L1 cos β + LA cos θ − LC)/L2                      
// LC = 0 (simple hinge, actuated linkage):
//            cos(β − θ) = (L2² − L1² − LA²)/(2 L1 LA)                   
//
// What we compute. Eq. A-6 divides by sin θ (cancellation near θ = 0, a case switch to
// A-7 at θ = 0, and a Jet derivative dβ/dθ that A-7 cannot give). We use the identical
// closed form
//   β = atan2(Q, P) + σ atan2(√(P² + Q² − R²), R),   σ = +1 for the minus radical,
// which equals A-6 (minus radical) for 0 < θ < π — there sin atan2(Q, P) > 0, so σ = +1
// makes cos β the smaller root — equals A-7 (the root β ≥ 0 when LA > LC) at θ = 0, and is
// smooth through θ = 0. With LC = 0 it is exactly A-9 (β = θ + acos(…)), which we then
// use directly, as the paper does. γ = atan2(A-2, A-8) keeps its sign and derivative
// where acos would not (γ = 0 in the check geometry).
//
// Degenerate cases (reported through LinkageStatus, never a crash or NaN):
// * parallelogram: LA = LC at θ = 0 makes P = Q = 0 — the denominator of A-7 vanishes;
//   with L1 = L2 every β closes the loop, otherwise none does.
// * no assembly: P² + Q² < R² (negative radical of A-6): the links cannot close the loop.
// * dead point: P² + Q² = R² — links L1 and L2 are parallel (L1 L2 sin(β−γ) = ρ sin α with
//   α the second atan2 above), the two branches of A-6 meet and θ is at the end of its
//   travel; dβ/dθ is unbounded or two-valued. The Figure A-1 check geometry at θ = 0 is
//   such a point (all four pivots collinear, 8 + 20 = 10 + 18, a Grashof change point).
//   There the Jet derivative of β is finite (SafeSqrt: the mean of the two branch slopes)
//   but belongs to neither branch.
//
// Instead of the paper's "increment θ until a solution results" (prototype program, one
// degree at a time up to +90°) we reject such geometries when the problem is loaded
// (CheckLinkageAssembly, message naming the lengths), and during a run losing the
// assembly is a failure of the right-hand side with that message: silently moving θ
// would change the physical initial condition and break derivatives.
#pragma once

#include <string>

#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"

namespace sepsim::mechanics {

/// Constant lengths and the auxiliary pivot location of one linkage (Figure 3).
/// @tparam T double or Jet (geometry may be a design variable).
template <typename T>
struct LinkageGeometry {
  T l2;    ///< [m] L2, fixed link from core pivot P2 to auxiliary pivot Q2; > 0
  T la;    ///< [m] LA, Q1 → Q2 along auxiliary +x (the auxiliary pivot spacing); > 0
  T lc;    ///< [m] LC, P1 → P2 along core +x (core pivot spacing); 0 = simple hinge/actuated
  T x_q1;  ///< [m] Q1 from the auxiliary mass centre along auxiliary x (forward +)
  T z_q1;  ///< [m] Q1 from the auxiliary mass centre along auxiliary z (towards core +)
};

/// Which root of Eq. A-6. The paper uses the minus radical (its Figure A-1 shows the plus
/// radical starts with decreasing β over a limited range). Careful: with LA < LC the
/// minus-radical branch has β(0) < 0 (Q1 inboard of the core pivot line); choose the
/// branch at load by looking at the initial assembly.
enum class LinkageBranch { kMinusRadical, kPlusRadical };

enum class LinkageStatus {
  kOk,
  kInvalidLength,  ///< L1, L2 or LA ≤ 0, or LC < 0 (the paper's program restriction)
  kParallelogram,  ///< LA = LC at θ = 0: A-7's denominator vanishes
  kNoAssembly,     ///< negative radical in A-6: the loop cannot close
  kDeadPoint,      ///< zero radical: links L1 ∥ L2, branches meet, dβ/dθ undefined
};

/// Relative tolerances of the classification, with their reasons.
/// Radical: P² + Q² − R² is formed from terms of size ρ² with relative rounding error of a
/// few ε ≈ 1e-15; |(ρ² − R²)/ρ²| ≤ 1e-12 is therefore "zero" with a 1000× margin, and an
/// assembly that close to a dead point (sin α < 1e-6) would make the constraint solver's
/// Schur complement ill-conditioned by ~1/sin²α = 1e12 anyway.
inline constexpr double kLinkageRadicalTolerance = 1e-12;
/// Parallelogram: ρ/(L1 max(LA, LC)) ≤ 1e-9. β's rounding error is ~ε/(that ratio), so at
/// the threshold β is still good to ~1e-7 rad; closer, P and Q carry no information.
inline constexpr double kLinkageParallelogramTolerance = 1e-9;

/// Solution of the loop closure for given θ and L1.
template <typename T>
struct LinkageSolution {
  LinkageStatus status = LinkageStatus::kOk;
  T beta;    ///< [rad] β, angle of L1 from core +x towards outboard
  T gamma;   ///< [rad] γ, angle of L2 from core +x towards outboard
  T xhi;     ///< [m] XHI: auxiliary mass centre from P1 along auxiliary +x
  T zhi;     ///< [m] ZHI: auxiliary mass centre from P1 is −ZHI along auxiliary +z (> 0 outboard)
  Vector3<T> p_P1P2_K;  ///< [m] upper core pivot
  Vector3<T> p_P1Q1_K;  ///< [m] lower auxiliary pivot
  Vector3<T> p_P1Q2_K;  ///< [m] upper auxiliary pivot
  Vector3<T> p_P1Ao_K;  ///< [m] auxiliary mass centre
  /// sin α ∈ [0, 1]: 0 at a dead point (links parallel), value only. A margin to report.
  double assembly_margin = 0.0;
};

/// Loop closure of Appendix A for the auxiliary pitch θ and lower link length L1.
/// Never allocates; on a status other than kOk the numbers are finite but meaningless
/// (except kDeadPoint, where the geometry is exact and only derivatives are ambiguous).
/// @param theta [rad] θ, auxiliary pitch relative to the core (hinge angle)
/// @param l1 [m] L1 > 0
/// @tparam T double or Jet8.
template <typename T>
LinkageSolution<T> SolveLinkage(const T& theta, const T& l1, const LinkageGeometry<T>& g,
                                LinkageBranch branch = LinkageBranch::kMinusRadical);

/// Eq. A-6 literally (A, B of Eq. A-5; sin β from A-5, which fixes the quadrant). For
/// tests and comparison only. @pre sin θ ≠ 0 and a non-negative radical.
template <typename T>
T BetaByEqA6(const T& theta, const T& l1, const LinkageGeometry<T>& g,
             LinkageBranch branch = LinkageBranch::kMinusRadical);

/// Eq. A-7 (θ = 0), the root β ∈ [0, π]. @pre LA ≠ LC, |cos β| ≤ 1.
template <typename T>
T BetaByEqA7(const T& l1, const LinkageGeometry<T>& g);

/// Eq. A-9 (LC = 0), β = θ + acos((L2² − L1² − LA²)/(2 L1 LA)) for the minus radical.
template <typename T>
T BetaByEqA9(const T& theta, const T& l1, const T& l2, const T& la,
             LinkageBranch branch = LinkageBranch::kMinusRadical);

/// cos γ of Eq. A-8.
template <typename T>
T CosGammaByEqA8(const T& theta, const T& l1, const T& beta, const LinkageGeometry<T>& g);

/// Residuals [m, m, m²] of Eq., A-4 (zero for an assembled linkage).
template <typename T>
Vector3<T> LoopClosureResiduals(const T& theta, const T& l1, const T& beta, const T& gamma,
                                const LinkageGeometry<T>& g);

/// Load-time verdict with a message naming the lengths.
struct LinkageCheck {
  LinkageStatus status = LinkageStatus::kOk;
  std::string message;  ///< empty when ok
  bool ok() const { return status == LinkageStatus::kOk; }
};

/// Checks that the linkage assembles for every θ in [theta_lo, theta_hi] with L1 fixed
/// (e.g. [θ(0), THETAR] for a linkage whose L1 is not driven, or θ_lo = θ_hi = θ(0)).
/// Exact, not sampled: P² + Q² − R² is a concave quadratic in cos θ (its cos²θ coefficient
/// is −LA² LC²), so on 0 ≤ θ_lo ≤ θ_hi ≤ π its minimum is at an end of the interval; and
/// ρ vanishes only at θ = 0 with LA = LC. Dead points at either end are rejected too.
/// @param l1 [m]  @param theta_lo, theta_hi [rad], 0 ≤ theta_lo ≤ theta_hi ≤ π
LinkageCheck CheckLinkageAssembly(const LinkageGeometry<double>& g, double l1, double theta_lo,
                                  double theta_hi);

/// The message for a status, naming θ and all lengths (for run-time failures too).
std::string DescribeLinkageStatus(LinkageStatus status, double theta, double l1,
                                  const LinkageGeometry<double>& g);

}  // namespace sepsim::mechanics
