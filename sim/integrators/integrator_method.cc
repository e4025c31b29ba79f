#include "sim/integrators/integrator_method.h"

#include <stdexcept>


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
  for (const auto& [name, m] : IntegratorMethodNames())
    if (m == method) return name;
  return "unknown";
}

bool ParseIntegratorMethod(const std::string& name, IntegratorMethod* method) {
  for (const auto& [n, m] : IntegratorMethodNames())
    if (name == n) {
      *method = m;
      return true;
    }
  return false;
}

IntegratorMethod IntegratorMethodFromName(const std::string& name) {
  IntegratorMethod method;
  if (ParseIntegratorMethod(name, &method)) return method;
  std::string list;
  for (const auto& [n, m] : IntegratorMethodNames()) list += (list.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown integrator method '" + name + "' (choose " + list + ")");
}

}  // namespace sepsim::sim
