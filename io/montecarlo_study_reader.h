// The reader of Monte Carlo study files (format: optimize/montecarlo_study.h): the study's
// keys, its scenario (loaded with the study's `set` overrides) and its dispersions (paths
// checked against the scenario's parameters, units against its values), as the plain
// io::MonteCarloStudySpec (io/study_specs.h). optimize::LoadStudy then checks the figures
// and probabilities against the nominal run and builds the study it runs.
#pragma once

#include <string>

#include "io/dispersion_reader.h"
#include "io/study_specs.h"
#include "io/yaml_reader.h"

namespace sepsim::io {

/// Reads a Monte Carlo study file. Errors are collected in *context (created for `file`)
/// and left there for the caller's checks, except those after which nothing more can be
/// read (no scenario, a scenario with errors), which are thrown with all collected so far.
/// @param rules  the sampler's rules for the dispersions (optimize::DrawRules())
/// @throws LoadError ("file:line:column: message" each)
MonteCarloStudySpec ReadMonteCarloStudy(ReadContext* context, const std::string& file,
                                        const MonteCarloStudyOptions& options,
                                        const DispersionDrawRules& rules);

/// The absolute, normalized path of `file` relative to `base_dir` (unchanged if absolute).
std::string ResolveStudyPath(const std::string& base_dir, const std::string& file);

}  // namespace sepsim::io
