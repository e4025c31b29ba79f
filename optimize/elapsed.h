// Wall time of a run, for the reports' timing fields.
#pragma once

#include <chrono>

namespace sepsim::optimize {

/// Seconds of wall time since `start` (steady clock).
inline double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace sepsim::optimize
