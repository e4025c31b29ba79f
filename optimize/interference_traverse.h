// The traverse model of a proximity (interference) entry: the modelled increment at a
// traverse point is the entry's table (sim/aero/interference.h) at the point's
// coordinates, scaled and biased by the entry's scale and bias of that output, times the
// blend weight, with the table values, scale, bias and blend band read as parameters
// (bodies.<b>.aero.interference.<entry>.<output>.values[k], ….scale.<output>,
// ….bias.<output>, ….blend.inner|outer).
//
// The point must have a column for every table axis (by the axis name: dx_over_l,
// dz_over_l, stagger, gap, dalpha, alpha, droll, mach, …; SI, angles in rad after the data file's
// units). The weight uses the distance from dx_over_l, dy_over_l, dz_over_l when at least
// one of them is a column (absent ones are 0), else distance_over_l, else 1. Channels are
// the table outputs (dCN, dCm, …). The increment is linear in the table values, so a
// traverse-only calibration of values is a linear least-squares problem.
#pragma once

#include <memory>
#include <string>

#include "optimize/calibrate.h"
#include "sim/problem/problem.h"

namespace sepsim::optimize {

/// @throws std::invalid_argument naming the body or entry when the scenario has none
std::shared_ptr<const TraverseModel> MakeInterferenceTraverseModel(const sim::Problem& problem,
                                                                   const std::string& body,
                                                                   const std::string& entry);

}  // namespace sepsim::optimize
