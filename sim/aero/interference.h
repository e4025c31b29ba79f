// Proximity (interference) increments: ΔC of a body as gridded tables over its placement
// relative to another body, added to the isolated coefficients.
//
// Placement (body B, the other body O; both CGs; L = reference_length):
//   r_O = R_WOᵀ (p_WB − p_WO)         [m] B's CG from O's CG in O's body axes
//   dx_over_l, dy_over_l, dz_over_l = r_O / L      (the second paper's Δx/L, Δz/L)
//   distance_over_l d = |r_O| / L
//   stagger = −(dx_over_l − mate.dx_over_l)         (first paper: aft of the mate position +)
//   gap     = mate.gap_over_l + s (dz_over_l − mate.dz_over_l), s = sign(mate.dz_over_l)
//             (+1 when 0): the gap opens as B moves away from O across its side
//   dalpha  = α_B − α_O, alpha = α_B, mach = M_B
// The table file (our format, sim/aero/TABLES.md) names which of these are its axes
// (angles in deg or rad by the axis units; the others "nd"/"-"), and its outputs dCA, dCY,
// dCN, dCl, dCm, dCn (body axes of B, about B's moment reference point, like the isolated
// coefficients). Outside the table's axis ranges its out_of_range policy applies.
//
// Proximity domain and blend. The increments are multiplied by a weight w(d):
//   w = 1 for d ≤ inner, 0 for d ≥ outer, else w = s²(3 − 2s), s = (outer − d)/(outer − inner)
// (C¹: w and dw/dd are continuous, dw/dd = 0 at both ends, so the force has no jump and
// no kink in the distance). Defaults inner 1.9, outer 2.1 L: the second paper's proximity
// database ends at 2.1 body lengths. Beyond `outer` the increments are exactly zero.
//
// Every table value, L, the blend band and the mate placement are parameters (Jets), see
// sim/problem/interference_problem.h for the dotted paths.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "sim/aero/aero_model.h"
#include "sim/aero/database_aero.h"  // AeroStatus
#include "sim/aero/table.h"
#include "sim/core/default_scalars.h"
#include "sim/problem/interference_problem.h"
#include "sim/problem/parameters.h"

namespace sepsim::sim {

enum class PlacementCoordinate {
  kDxOverL, kDyOverL, kDzOverL, kDistanceOverL, kStagger, kGap, kDeltaAlpha, kAlpha, kMach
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
  T mate_dx{0.0}, mate_dz{0.0}, mate_gap{0.0};
};

/// What the increments depend on.
template <typename T>
struct InterferencePlacement {
  Vector3<T> r_O = Vector3<T>::Zero();  ///< [m] B's CG from O's CG, O's body axes
  T alpha{0.0}, alpha_other{0.0};       ///< [rad]
  T mach{0.0};                          ///< [-]
};

/// Result of one entry: the blended increments and the weight.
template <typename T>
struct InterferenceResult {
  AeroCoefficients<T> delta;  ///< w · table values
  T weight{0.0};              ///< [-] w(d)
  T distance{0.0};            ///< [L] d
};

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
  extern template InterferenceModel<T> BuildInterference(const InterferenceProblem&,        \
                                                         const std::string&, int,           \
                                                         const Parameters<T>&);             \
  extern template AeroStatus EvaluateInterference(const InterferenceModel<T>&,              \
                                                  const InterferencePlacement<T>&,          \
                                                  InterferenceResult<T>*);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_INTERFERENCE_EXTERN)

}  // namespace sepsim::sim
