#include "io/scenario_parameters.h"

#include <cstdlib>
#include <memory>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "io/text.h"
#include "io/yaml_reader.h"
#include "sim/dynamics/model.h"

namespace sepsim::io {

namespace {

// The YAML value at a parameter path ("bodies.ball.mass", "wind.steady_ned[1]"), or an
// undefined node.
YAML::Node NodeAtPath(const YAML::Node& root, const std::string& path) {
  YAML::Node node = root;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '.')) {
    std::vector<int> indices;
    std::string key = part;
    const auto bracket = part.find('[');
    if (bracket != std::string::npos) {
      key = part.substr(0, bracket);
      std::string rest = part.substr(bracket);
      while (!rest.empty() && rest[0] == '[') {
        const auto close = rest.find(']');
        if (close == std::string::npos) return YAML::Node(YAML::NodeType::Undefined);
        indices.push_back(std::atoi(rest.substr(1, close - 1).c_str()));
        rest = rest.substr(close + 1);
      }
    }
    if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& current = node;  // const: operator[] must not insert
    YAML::Node next = current[key];
    if (!next.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    node.reset(next);
    for (int k : indices) {
      if (!node.IsSequence() || k < 0 || static_cast<size_t>(k) >= node.size())
        return YAML::Node(YAML::NodeType::Undefined);
      const YAML::Node& current = node;
      YAML::Node element = current[static_cast<size_t>(k)];
      node.reset(element);
    }
  }
  return node;
}

// True if the text is a bare number (no unit).
bool IsBareNumber(const std::string& text) {
  const std::string t = TrimBlanks(text);
  if (t.empty()) return false;
  char* end = nullptr;
  std::strtod(t.c_str(), &end);
  return end != t.c_str() && *end == '\0';
}

}  // namespace

std::map<std::string, double> KnownParameters(const sim::Problem& problem) {
  sim::Parameters<double> params;
  sim::BuildModel(problem, params);
  return params.Known();
}

std::string SuggestParameterPath(const std::map<std::string, double>& known,
                                 const std::string& path) {
  std::vector<std::string> names;
  names.reserve(known.size());
  for (const auto& [name, value] : known) names.push_back(name);
  // Typos first (edit distance ≤ 2); then a path whose last component differs but whose
  // prefix (the object) exists, e.g. a key under the right body.
  std::string best = ClosestMatch(path, names);
  if (!best.empty()) return best;
  const auto dot = path.rfind('.');
  if (dot == std::string::npos) return "";
  const std::string prefix = path.substr(0, dot + 1), leaf = path.substr(dot + 1);
  std::vector<std::string> leaves;
  for (const std::string& n : names)
    if (n.compare(0, prefix.size(), prefix) == 0) leaves.push_back(n.substr(prefix.size()));
  const std::string leaf_match = ClosestMatch(leaf, leaves);
  return leaf_match.empty() ? "" : prefix + leaf_match;
}

PathLookup ScenarioPathLookup(const std::string& scenario_file,
                              const std::vector<std::string>& overrides,
                              const sim::Problem& problem) {
  auto known = std::make_shared<const std::map<std::string, double>>(KnownParameters(problem));
  auto root = std::make_shared<YAML::Node>(YAML::LoadFile(scenario_file));
  for (const std::string& text : overrides) {
    std::string error;
    if (std::optional<Override> o = ParseOverride(text, &error))
      ApplyOverride(*root, o->path, o->value);
  }
  return [known, root](const std::string& path) -> std::optional<PathInfo> {
    const auto it = known->find(path);
    if (it == known->end()) return std::nullopt;
    PathInfo info;
    info.nominal = it->second;
    const YAML::Node node = NodeAtPath(*root, path);
    if (node.IsDefined() && node.IsScalar() && !IsBareNumber(node.Scalar())) {
      std::string error;
      if (std::optional<Quantity> q = ParseAnyQuantity(node.Scalar(), &error))
        info.dimension = q->dimension;
    }
    return info;
  };
}

}  // namespace sepsim::io
