// Scenario keys bodies.<b>.aero.interference.<name> (io/SCENARIO.md
// "Proximity (interference) increments"): reading, checks after all bodies are read, and
// the resolved JSON. Hooked into io/scenario.cc by one call each.
#pragma once

#include <nlohmann/json.hpp>

#include "io/yaml_reader.h"
#include "sim/problem/problem.h"

namespace sepsim::io {

/// Reads aero.interference (a map of named entries) into a->interference and loads each
/// entry's table file (relative to the scenario's folder). Errors go to the context.
void ReadInterference(MapReader section, sim::AeroProblem* a);

/// Checks relative_to against the bodies (did-you-mean), after ReadBodies.
void CheckInterference(ReadContext* context, const std::vector<sim::BodyProblem>& bodies);

/// The resolved entries (SI; the table by its resolved file name).
nlohmann::ordered_json InterferenceJson(const sim::AeroProblem& a);

}  // namespace sepsim::io
