// Summary figures as functions of a simulation for the gradient driver: a figure named as
// Monte Carlo studies name them (SummaryFigures, optimize/montecarlo_study.h) evaluated
// on a double or a Jet8 run, so that its derivatives with respect to any inputs come from
// GradientDriver (optimize/gradient.h).
//
// The figures with derivatives:
//   final_time_s                 the time reached: the stop time (no derivative), or the
//                                time of the stop event that ended the run
//   final.CHANNEL {UNIT}         the channel's last sample in the SI display unit of the
//                                summary (angles in degrees), e.g. "final.aux.theta {deg}",
//                                at that fixed time (FinalAtFixedTime, optimize/design.h:
//                                after an event the samples' times move with the event's)
//   events.NAME.time_s           the time of event NAME (NAME#2 … for a repeated name): the
//                                time of the trajectory's sample at the event, whose
//                                derivative the integrator gives by the implicit function
//                                theorem (docs/ARCHITECTURE.md, section 6)
// Their values are the run summary's (RunSummary, io/run_output.h) of the same run: for a
// Jet run to rounding (its arithmetic takes a few value paths of its own: ~1e-12 relative).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "optimize/gradient.h"
#include "sim/problem/problem.h"

namespace sepsim::optimize {

/// The figures `names` of `problem`'s runs (one output each, in order), checked against the
/// channels and declared events of the problem's nominal model.
/// @throws std::invalid_argument naming each figure that is not one of the forms above,
/// with a did-you-mean among the nominal run's figures of those forms.
std::shared_ptr<const SimulationFunction> SummaryFigureFunction(
    const sim::Problem& problem, const std::vector<std::string>& names);

}  // namespace sepsim::optimize
