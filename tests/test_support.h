// Helpers shared by the cross-module tests: where the reference data are, and loading a
// scenario of problems/.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/scenario.h"
#include "sim/dynamics/simulate.h"

namespace sepsim::testing {

/// ../shared/data beside the project, or empty when it is absent.
inline std::filesystem::path SharedDataDir() {
  const std::filesystem::path dir(SEPSIM_SHARED_DATA_DIR);
  return std::filesystem::is_directory(dir) ? dir : std::filesystem::path();
}

#define SEPSIM_REQUIRE_SHARED_DATA()                                                         \
  if (::sepsim::testing::SharedDataDir().empty())                                            \
  GTEST_SKIP() << "reference data absent: " SEPSIM_SHARED_DATA_DIR                           \
               << " (../shared/data beside the project) is needed for this check"

inline std::filesystem::path ProblemPath(const std::string& relative) {
  return std::filesystem::path(SEPSIM_SOURCE_DIR) / "problems" / relative;
}

inline sim::Problem LoadProblem(const std::string& relative,
                                const std::vector<std::string>& overrides = {}) {
  return io::LoadScenario(ProblemPath(relative).string(), overrides);
}

}  // namespace sepsim::testing
