// libFuzzer entry point of one fuzz target (fuzz_targets.h), chosen at compile time by
// SEPSIM_FUZZ_TARGET. Built by the CMake option SEPSIM_FUZZ_LIBFUZZER with clang
// (README "Fuzzing").
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "tests/fuzz/fuzz_targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const sepsim::fuzz::Target* target = [] {
    const sepsim::fuzz::Target* t = sepsim::fuzz::FindTarget(SEPSIM_FUZZ_TARGET);
    if (!t) {
      std::fprintf(stderr, "no fuzz target '%s'\n", SEPSIM_FUZZ_TARGET);
      std::abort();
    }
    return t;
  }();
  sepsim::fuzz::Counts counts;
  target->run(std::string(reinterpret_cast<const char*>(data), size), &counts);
  return 0;
}
