// The integration methods and their one name table (the scenario's `integrator.method`).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace sepsim::sim {

enum class IntegratorMethod { kDopri5, kMerson, kRk4, kCvode };

/// "dopri5", "merson", "rk4", "cvode".
std::string IntegratorMethodName(IntegratorMethod method);
/// The name table: every method with its name, in declaration order.
const std::vector<std::pair<std::string, IntegratorMethod>>& IntegratorMethodNames();
/// The method named `name`; false for anything else.
bool ParseIntegratorMethod(const std::string& name, IntegratorMethod* method);
/// The method named `name`. @throws std::invalid_argument listing the names.
IntegratorMethod IntegratorMethodFromName(const std::string& name);

}  // namespace sepsim::sim
