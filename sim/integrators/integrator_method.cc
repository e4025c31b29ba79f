#include "sim/integrators/integrator_method.h"

#include <stdexcept>

#include "sim/core/name_table.h"


namespace sepsim::sim {

const std::vector<std::pair<std::string, IntegratorMethod>>& IntegratorMethodNames() {
  static const std::vector<std::pair<std::string, IntegratorMethod>> names = {
      {"dopri5", IntegratorMethod::kDopri5},
      {"merson", IntegratorMethod::kMerson},
      {"rk4", IntegratorMethod::kRk4},
      {"cvode", IntegratorMethod::kCvode},
  };
  return names;
}

std::string IntegratorMethodName(IntegratorMethod method) {
  return NameOf(IntegratorMethodNames(), method, "unknown");
}

bool ParseIntegratorMethod(const std::string& name, IntegratorMethod* method) {
  return ParseName(IntegratorMethodNames(), name, method);
}

IntegratorMethod IntegratorMethodFromName(const std::string& name) {
  IntegratorMethod method;
  if (ParseIntegratorMethod(name, &method)) return method;
  throw std::invalid_argument("unknown integrator method '" + name + "' (choose " +
                              NameList(IntegratorMethodNames()) + ")");
}

}  // namespace sepsim::sim
