#include "optimize/design_study.h"

#include "io/design_study_reader.h"
#include "optimize/dispersion.h"

namespace sepsim::optimize {

DesignStudy LoadDesignStudy(const std::string& file, const std::vector<std::string>& scenario_overrides) {
  return io::ReadDesignStudy(file, scenario_overrides, DrawRules());
}

DesignStudy LoadDesignStudyFromString(const std::string& text, const std::string& file,
                                      const std::vector<std::string>& scenario_overrides) {
  return io::ReadDesignStudyFromString(text, file, scenario_overrides, DrawRules());
}

}  // namespace sepsim::optimize
