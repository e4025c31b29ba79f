// Scenario files: YAML → sim::Problem (SI, radians), with units, validation and --set
// overrides; and the resolved problem written back out (JSON, SI) so that a run records
// exactly what it ran. The schema is documented key by key in io/SCENARIO.md.
//
// Loading is all-or-nothing (docs/ARCHITECTURE.md): every error of the file and of the overrides is
// collected and thrown together as a LoadError ("file:line:column: message" per line);
// nothing runs on invalid input.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "io/yaml_reader.h"
#include "sim/problem/problem.h"

namespace sepsim::io {

/// Loads and validates a scenario file.
/// @param path       the YAML file
/// @param overrides  "PATH=VALUE" assignments (--set), applied in order to the YAML tree
///                   before validation; VALUE is YAML with units ("2 slug", "[0, 20 ft/s, 0]")
/// @return the problem in SI units and radians; problem.source_file = path
/// @throws LoadError with every error found (file:line:column, or "--set PATH=VALUE")
sim::Problem LoadScenario(const std::string& path,
                          const std::vector<std::string>& overrides = {});

/// As LoadScenario, from text; `file_name` is used in diagnostics and for the default name.
sim::Problem LoadScenarioFromString(const std::string& text, const std::string& file_name,
                                    const std::vector<std::string>& overrides = {});

/// Reads a parsed tree (overrides already applied through `context`). Errors go to
/// `context`; the returned problem is meaningful only if context->ok().
sim::Problem ReadScenario(const YAML::Node& root, ReadContext* context);

/// Writes the resolved problem as JSON in the scenario schema: every value in SI (angles in
/// radians, marked by "bare_angle_unit": "rad"), every default made explicit. Loading the
/// output again gives the same Problem.
void WriteResolvedScenario(const sim::Problem& problem, std::ostream& out);

/// The resolved problem as a JSON string (WriteResolvedScenario).
std::string ResolvedScenarioJson(const sim::Problem& problem);

}  // namespace sepsim::io
