// Design studies as optimize/ runs them: the study file read by io/design_study_reader.h
// (format there) with the sampler's dispersion rules (optimize/dispersion.h).
#pragma once

#include <string>
#include <vector>

#include "optimize/design.h"

namespace sepsim::optimize {

/// Loads a study and its scenario (with the study's `set` and then `scenario_overrides`).
/// @throws io::LoadError listing every problem (study and scenario).
DesignStudy LoadDesignStudy(const std::string& file,
                            const std::vector<std::string>& scenario_overrides = {});

/// As LoadDesignStudy, from text (`file` names it in messages and resolves `scenario`).
DesignStudy LoadDesignStudyFromString(const std::string& text, const std::string& file,
                                      const std::vector<std::string>& scenario_overrides = {});

}  // namespace sepsim::optimize
