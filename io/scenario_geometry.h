// Scenario keys bodies.<b>.geometry and clearance: (io/SCENARIO.md, "Geometry
// and clearance") → sim::GeometryProblem / sim::ClearanceProblem, and back to resolved JSON.
#pragma once

#include <vector>

#include <nlohmann/json.hpp>

#include "io/yaml_reader.h"
#include "sim/problem/problem.h"

namespace sepsim::io {

/// Reads bodies.<b>.geometry (absent: no geometry). Shapes are validated here
/// (CompilePrimitive / PlumeOutline) so that errors carry file:line:col; a plume's
/// `engine` index is checked against the body's engine_count engines.
void ReadBodyGeometry(MapReader m, sim::GeometryProblem* geometry,
                      size_t engine_count = static_cast<size_t>(-1));

/// Reads clearance: (absent: the defaults). Checks body, point and plume names against
/// the bodies read before.
void ReadClearance(MapReader m, const std::vector<sim::BodyProblem>& bodies,
                   sim::ClearanceProblem* clearance);

/// Resolved JSON of a body's geometry (SI, radians) in the scenario schema.
nlohmann::ordered_json GeometryJson(const sim::GeometryProblem& geometry);
/// Resolved JSON of clearance:.
nlohmann::ordered_json ClearanceJson(const sim::ClearanceProblem& clearance);

}  // namespace sepsim::io
