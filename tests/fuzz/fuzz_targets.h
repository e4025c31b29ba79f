// In-process fuzz targets: one per kind of input sepsim reads.
//
// A target takes the bytes of one input, hands them to the reader as a user's file or
// command-line text would reach it, and, when the reader accepts them, builds the model and
// runs it for a bounded simulated time (at most 0.2 s and 2,000 steps, so an input costs
// milliseconds). It returns normally when the input was handled: accepted, or rejected with
// a located error. It aborts (a finding, like a crash) when a reader rejects a file with a
// message that does not say where: every error about a file must carry file:line:column.
//
// The same targets run under libFuzzer (fuzz_libfuzzer.cc, clang) and under the mutation
// driver (fuzz_driver.cc, any compiler, the sanitizer build).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace sepsim::fuzz {

/// What the inputs of a target came to, for the driver's figures.
struct Counts {
  uint64_t inputs = 0;
  uint64_t accepted = 0;      ///< read, built and run
  uint64_t rejected = 0;      ///< refused by the reader with a located error
  uint64_t model_errors = 0;  ///< read, then refused by BuildModel (a named body or joint)
};

struct Target {
  const char* name;
  const char* seeds;  ///< the corpus folder under tests/fuzz/corpus
  void (*run)(const std::string& input, Counts* counts);
};

/// Every target, in a fixed order.
const std::vector<Target>& Targets();
/// The target called `name`, or nullptr.
const Target* FindTarget(const std::string& name);

/// A short string that stands for what an input did (the reader's first message with
/// digits removed, or "accepted"); the driver keeps inputs that produce a new one.
const std::string& LastOutcome();

}  // namespace sepsim::fuzz
