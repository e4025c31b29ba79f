// Design study files (`sepsim optimize STUDY.yaml`): YAML → io::DesignStudySpec, with every
// error collected as "file:line:column: message" and did-you-mean on parameter paths, channels,
// keys and algorithm names. Schema: README "Design optimization" and the example
// problems/examples/design_hinge.yaml.
//
//   scenario: simple_hinge.yaml          # relative to the study file
//   set: ["bodies.aux1.mass=40000 kg"]   # optional --set overrides of the scenario
//   variables:                           # path: {lower, upper, initial}; bare numbers are SI
//     joints.aux1_hinge.phases[0].until[0].threshold: {lower: 10 deg, upper: 30 deg}
//     joints.J1.l1: {lower: 7 ft, upper: 9 ft, also: [joints.J2.l1]}  # one value for both paths
//   objective: {maximize: CHANNEL, measure: max|min|final|value_at|time_to, time: 2 s,
//               value: 30 deg, direction: rising|falling|either, from: 0 s, to: 5 s,
//               rho: 200, statistic: mean|percentile, percentile: 5, scale: 1 m}
//   (max/min figures: `also: [CHANNEL, …]` takes the max/min over several channels)
//   constraints:                         # figure keys as above, and upper (≤) or lower (≥)
//     - {name: alpha, channel: aux1.alpha, measure: max, upper: 60 deg}
//   algorithm: slsqp                     # mma cobyla nelder_mead direct_l isres multistart
//   options: {local: slsqp, starts: 4, seed: 1, max_evaluations: 200, xtol_rel: 1e-6,
//             ftol_rel: 1e-10, constraint_tolerance: 1e-6, active_tolerance: 1e-3,
//             penalty: 1e3, max_time: 0 s, phase1: true}
//   robust: {samples: 20, seed: 1, dispersions: {...}}   # optimize/dispersion.h
//
// Values of figures (bounds, `value`, `scale`) carry the channel's dimension (a bound on a
// time_to figure is a time); bare numbers are in the channel's display unit for angles
// (deg) and SI otherwise. `rho` is in 1/(SI unit of the channel), e.g. 1/rad.
#pragma once

#include <string>
#include <vector>

#include "io/design_study_spec.h"
#include "io/dispersion_reader.h"

namespace sepsim::io {

/// Reads a design study and loads its scenario (with the study's `set` and then
/// `scenario_overrides`); the scenario's model is built once to check parameter paths and
/// channel names.
/// @param rules  the sampler's rules for `robust.dispersions` (optimize::DrawRules())
/// @throws LoadError listing every problem (study and scenario).
DesignStudySpec ReadDesignStudy(const std::string& file,
                                const std::vector<std::string>& scenario_overrides,
                                const DispersionDrawRules& rules);

/// As ReadDesignStudy, from text (`file` names it in messages and resolves `scenario`).
DesignStudySpec ReadDesignStudyFromString(const std::string& text, const std::string& file,
                                          const std::vector<std::string>& scenario_overrides,
                                          const DispersionDrawRules& rules);

}  // namespace sepsim::io
