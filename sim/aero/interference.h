// Proximity (interference) increments: ΔC of a body B as gridded tables over its placement
// relative to another body O, added to the isolated coefficients.
//
// THE PAIR'S FRAME. The placement is measured in the plane through O's axis that contains
// B's CG (the line of centres), so one table serves B at any clock position around O. With
// r = R_WOᵀ (p_WB − p_WO) [m] (B's CG from O's CG in O's body axes) and
// ρ = √(r_y² + r_z²) (B's distance from O's axis):
//   clock angle φ of the plane, from O's 12 o'clock (−z_O), right-handed about +x_O:
//     sin φ = r_y/ρ, cos φ = −r_z/ρ        (the joint's `roll` while B sits at the joint's clock)
//   pair axes P = O's axes rolled by φ: x_P = x_O, z_P = (0, −sin φ, cos φ) points from B
//     towards O's axis, so in P, B's CG is at (r_x, 0, −ρ): B is always "above" O, as in
//     the reference position (an auxiliary at 12 o'clock), and Δy is 0 by construction;
//   B's pair axes Q = B's axes rolled about x_B until y_Q lies along y_P:
//     y_Q = (y_P − (y_P·x_B) x_B)/|…|, z_Q = x_B × y_Q; B's roll in the plane
//     droll = ψ with cos ψ = y_B·y_Q, sin ψ = y_B·z_Q (0 when B pitches in the pair's plane).
// Coordinates (L = reference_length):
//   dx_over_l = r_x/L,  dz_over_l = −ρ/L  (the second paper's Δx/L, Δz/L for a pair rolled
//   into the reference position), distance_over_l d = |r|/L,
//   stagger = −(dx_over_l − mate.dx_over_l), gap = mate.gap_over_l − (dz_over_l − mate.dz_over_l)
//   (mate.dz_over_l ≤ 0: the gap opens as B moves away from O's axis),
//   alpha = α_B in Q: atan2(v_B·z_Q, v_B·x_B) with v_B B's air-relative velocity,
//   dalpha = α_B − α_O, α_O = atan2(v_O·z_P, v_O·x_O) O's angle of attack in the plane
//   (so Δα is the relative pitch in the pair's plane at a common velocity, for any roll),
//   droll (B's roll in the plane, above), mach = M_B.
// Outputs dCA, dCY, dCN, dCl, dCm, dCn are in Q (about B's moment reference point) and
// are rotated into B's body axes by ψ:
//   CY_B = cos ψ CY_Q − sin ψ CN_Q,  CN_B = sin ψ CY_Q + cos ψ CN_Q,
//   Cm_B = cos ψ Cm_Q + sin ψ Cn_Q,  Cn_B = −sin ψ Cm_Q + cos ψ Cn_Q,  CA, Cl unchanged,
// so a side force or a yawing moment measured in the plane stays in the plane. A table
// without a droll axis thus treats B as if it were rolled into the plane.
//
// MIRROR (`mirror: roll`): a table given for droll ≥ 0 only serves droll < 0 as its mirror
// image through the pair's plane: it is read at |droll| and dCY, dCl, dCn change sign (a
// reflection y → −y flips the side force and the moments about x and z).
//
// O's AXIS. On O's axis (ρ = 0) the plane, and so every coordinate but dx, dz and d, is
// undefined (no definition continuous everywhere exists: the clock angle winds once around
// the axis). Within axis_radius·L of it the increments fade to zero with the C¹ smoothstep
// a(ρ) = t²(3 − 2t), t = ρ/(axis_radius L), like the distance blend below: a body there is
// ahead of or behind O, not beside it, outside what side-by-side data describe.
//
// Proximity domain and blend. The increments are multiplied by a weight w(d):
//   w = 1 for d ≤ inner, 0 for d ≥ outer, else w = s²(3 − 2s), s = (outer − d)/(outer − inner)
// (C¹: w and dw/dd are continuous, dw/dd = 0 at both ends, so the force has no jump and
// no kink in the distance). Defaults inner 1.9, outer 2.1 L: the second paper's proximity
// database ends at 2.1 body lengths. Beyond `outer` the increments are exactly zero.
//
// Uncertainty: each output has a scale k and a bias b (defaults 1, 0), so the increment is
//   ΔC = w a (k · table + b),
// and a bias may be given for an output the table lacks (its table value is then 0).
//
// Every table value, L, the blend band, the axis radius, the mate placement and each scale
// and bias are parameters (Jets), see sim/problem/interference_problem.h for the dotted paths.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/aero/aero_model.h"
#include "sim/aero/database_aero.h"  // AeroStatus
#include "sim/aero/table.h"
#include "sim/core/default_scalars.h"
#include "sim/core/eigen_types.h"
#include "sim/problem/interference_problem.h"
#include "sim/problem/parameters.h"

namespace sepsim::sim {

enum class PlacementCoordinate {
  kDxOverL, kDzOverL, kDistanceOverL, kStagger, kGap, kDeltaAlpha, kAlpha, kMach, kDeltaRoll
};
/// Axis name → coordinate ("dx_over_l", …); false when unknown.
bool ParsePlacementCoordinate(const std::string& name, PlacementCoordinate* out);
/// The accepted axis names, comma-separated (messages).
std::string PlacementCoordinateNames();
/// Output name (dCA … dCn) → index 0..5 in (CA, CY, CN, Cl, Cm, Cn); −1 when unknown.
int InterferenceOutputIndex(const std::string& name);

template <typename T>
struct InterferenceModel {
  std::string name;
  std::string path;   ///< bodies.<b>.aero.interference.<name>
  int other = -1;     ///< index of the other body in the model
  std::shared_ptr<const TableSet> set;
  std::vector<PlacementCoordinate> coordinates;  ///< per table axis
  std::vector<double> axis_scale;                ///< SI → axis units (deg for angles)
  struct Output {
    int coefficient = 0;  ///< 0..5: CA, CY, CN, Cl, Cm, Cn
    int table = 0;        ///< index into set->outputs
    std::vector<T> values;
  };
  std::vector<Output> outputs;
  T length{1.0}, inner{1.9}, outer{2.1};
  T axis_radius{0.05};  ///< [L] fade radius around O's axis
  T mate_dx{0.0}, mate_dz{0.0}, mate_gap{0.0};
  bool mirror_roll = false;  ///< table given for droll ≥ 0 only (see the header comment)
  T scale[6] = {T(1.0), T(1.0), T(1.0), T(1.0), T(1.0), T(1.0)};  ///< [-] per output (CA … Cn)
  T bias[6] = {T(0.0), T(0.0), T(0.0), T(0.0), T(0.0), T(0.0)};   ///< [-] per output
};

/// What the increments depend on.
template <typename T>
struct InterferencePlacement {
  Vector3<T> r_O = Vector3<T>::Zero();              ///< [m] B's CG from O's CG, O's body axes
  Matrix3<T> R_OB = Matrix3<T>::Identity();         ///< B's attitude in O's axes (v_O = R_OB v_B)
  Vector3<T> v_air_B = Vector3<T>(T(1.0), T(0.0), T(0.0));  ///< [m/s] B's air-relative velocity, B axes
  Vector3<T> v_air_O = Vector3<T>(T(1.0), T(0.0), T(0.0));  ///< [m/s] O's air-relative velocity, O axes
  T mach{0.0};                                      ///< [-] B's Mach number
};

/// The placement in the pair's frame (the header comment).
template <typename T>
struct PairCoordinates {
  T dx_over_l{0.0}, dz_over_l{0.0};  ///< [-] B's CG in P over L (dz ≤ 0)
  T distance{0.0};                    ///< [L] d
  T clock{0.0};                       ///< [rad] φ, the plane's roll from O's 12 o'clock
  T droll{0.0};                       ///< [rad] ψ, B's roll in the plane
  T cos_droll{1.0}, sin_droll{0.0};
  T alpha{0.0}, alpha_other{0.0};     ///< [rad] α_B in Q, α_O in P
  T axis_weight{1.0};                 ///< [-] a(ρ)
};

/// Result of one entry: the blended increments and the weight.
template <typename T>
struct InterferenceResult {
  AeroCoefficients<T> delta;  ///< w a (k · table + b), B's body axes
  T weight{0.0};              ///< [-] w(d) a(ρ)
  T distance{0.0};            ///< [L] d
  PairCoordinates<T> pair;    ///< the coordinates the tables were read at
};

/// The pair's coordinates of a placement (header comment); axis_radius in L.
template <typename T>
PairCoordinates<T> ComputePairCoordinates(const InterferencePlacement<T>& pl, const T& length,
                                          const T& axis_radius);

/// C¹ smoothstep weight of the proximity domain (see the header comment).
template <typename T>
T InterferenceWeight(const T& d, const T& inner, const T& outer);

/// Builds an entry (validates axes and outputs; reads every number through P).
/// @param other index of p.relative_to in the model
/// @throws std::invalid_argument naming the entry and the offending axis / output
template <typename T>
InterferenceModel<T> BuildInterference(const InterferenceProblem& p, const std::string& body,
                                       int other, const Parameters<T>& P);

/// Evaluates an entry. !ok when a table with out_of_range: error is left.
template <typename T>
AeroStatus EvaluateInterference(const InterferenceModel<T>& m, const InterferencePlacement<T>& pl,
                                InterferenceResult<T>* out);

/// Adds b to a, coefficient by coefficient.
template <typename T>
void AddCoefficients(const AeroCoefficients<T>& b, AeroCoefficients<T>* a) {
  a->CA += b.CA; a->CY += b.CY; a->CN += b.CN;
  a->Cl += b.Cl; a->Cm += b.Cm; a->Cn += b.Cn;
}

#define SEPSIM_INTERFERENCE_EXTERN(T)                                                       \
  extern template T InterferenceWeight(const T&, const T&, const T&);                       \
  extern template PairCoordinates<T> ComputePairCoordinates(const InterferencePlacement<T>&, \
                                                            const T&, const T&);            \
  extern template InterferenceModel<T> BuildInterference(const InterferenceProblem&,        \
                                                         const std::string&, int,           \
                                                         const Parameters<T>&);             \
  extern template AeroStatus EvaluateInterference(const InterferenceModel<T>&,              \
                                                  const InterferencePlacement<T>&,          \
                                                  InterferenceResult<T>*);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_INTERFERENCE_EXTERN)

}  // namespace sepsim::sim
