// Proximity (interference) increments of a body's aerodynamics as plain data (the io layer
// fills it; sim/aero/interference.h evaluates it). Scenario keys: io/SCENARIO.md
// "Proximity (interference) increments"; parameter paths:
//   bodies.<b>.aero.interference.<name>.<output>.values[k]   (k: row-major, last axis fastest)
//   bodies.<b>.aero.interference.<name>.reference_length     [m]
//   bodies.<b>.aero.interference.<name>.blend.inner|outer    [body lengths]
//   bodies.<b>.aero.interference.<name>.mate.dx_over_l|dz_over_l|gap_over_l  [-]
//   bodies.<b>.aero.interference.<name>.axis_radius           [body lengths]
//   bodies.<b>.aero.interference.<name>.scale.<output>        [-] (outputs of the table)
//   bodies.<b>.aero.interference.<name>.bias.<output>         [-] (any of dCA … dCn)
#pragma once

#include <memory>
#include <string>

namespace sepsim::sim {

struct TableSet;  // sim/aero/table.h

struct InterferenceProblem {
  std::string name;         ///< entry name (key under aero.interference)
  std::string relative_to;  ///< the other body, whose frame defines the placement
  std::string table_file;   ///< our table format (sim/aero/TABLES.md), resolved path
  /// Axes (the pair's frame, sim/aero/interference.h): dx_over_l, dz_over_l,
  /// distance_over_l, stagger, gap, dalpha, alpha, droll, mach; outputs: dCA, dCY, dCN,
  /// dCl, dCm, dCn (any subset, at least one).
  std::shared_ptr<const TableSet> table;
  double reference_length = 0.0;  ///< [m] L
  double blend_inner = 1.9;       ///< [L] full increments while the distance is ≤ this
  double blend_outer = 2.1;       ///< [L] no increments from this distance on
  double mate_dx_over_l = 0.0;    ///< [-] placement at stagger 0 (stagger/gap axes only)
  double mate_dz_over_l = 0.0;    ///< [-]
  double mate_gap_over_l = 0.0;   ///< [-] gap at the mate position
  double axis_radius = 0.05;      ///< [L] increments fade to 0 within this of O's axis
  bool mirror_roll = false;       ///< the table covers droll ≥ 0; droll < 0 is its mirror image
  /// Per output in the order dCA, dCY, dCN, dCl, dCm, dCn: scale (table outputs only) and
  /// bias (any output); ΔC = w a (scale · table + bias).
  double scale[6] = {1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  double bias[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  int line = 0, column = 0;       ///< where the entry was declared (messages)
};

}  // namespace sepsim::sim
