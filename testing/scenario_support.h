// Helpers shared by the cross-module tests: where the reference data are, loading a
// scenario of problems/, and the sepsim binary for tests of the command line.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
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

/// The sepsim binary: SEPSIM_BINARY_DIR/cli/sepsim (ctest sets it), else the release build.
inline std::filesystem::path SepsimBinary() {
  const char* dir = std::getenv("SEPSIM_BINARY_DIR");
  const std::filesystem::path build =
      dir ? std::filesystem::path(dir) : std::filesystem::path(SEPSIM_SOURCE_DIR) / "build/release";
  return build / "cli/sepsim";
}

/// The whole file, byte for byte ("" when it cannot be read).
inline std::string ReadBytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace sepsim::testing
