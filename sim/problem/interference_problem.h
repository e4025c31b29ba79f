// Proximity (interference) increments of a body's aerodynamics as plain data (the io layer
// fills it; sim/aero/interference.h evaluates it). Scenario keys: io/SCENARIO.md
// "Proximity (interference) increments"; parameter paths:
//   bodies.<b>.aero.interference.<name>.<output>.values[k]   (k: row-major, last axis fastest)
//   bodies.<b>.aero.interference.<name>.reference_length     [m]
//   bodies.<b>.aero.interference.<name>.blend.inner|outer    [body lengths]
//   bodies.<b>.aero.interference.<name>.mate.dx_over_l|dz_over_l|gap_over_l  [-]
#pragma once

#include <memory>
#include <string>

namespace sepsim::sim {

struct TableSet;  // sim/aero/table.h

struct InterferenceProblem {
  std::string name;         ///< entry name (key under aero.interference)
  std::string relative_to;  ///< the other body, whose frame defines the placement
  std::string table_file;   ///< our table format (sim/aero/TABLES.md), resolved path
  /// Axes: dx_over_l, dy_over_l, dz_over_l, distance_over_l, stagger, gap, dalpha, alpha,
  /// mach; outputs: dCA, dCY, dCN, dCl, dCm, dCn (any subset, at least one).
  std::shared_ptr<const TableSet> table;
  double reference_length = 0.0;  ///< [m] L
  double blend_inner = 1.9;       ///< [L] full increments while the distance is ≤ this
  double blend_outer = 2.1;       ///< [L] no increments from this distance on
  double mate_dx_over_l = 0.0;    ///< [-] placement at stagger 0 (stagger/gap axes only)
  double mate_dz_over_l = 0.0;    ///< [-]
  double mate_gap_over_l = 0.0;   ///< [-] gap at the mate position
  int line = 0, column = 0;       ///< where the entry was declared (messages)
};

}  // namespace sepsim::sim
