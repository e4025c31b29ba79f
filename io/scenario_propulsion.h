// Scenario keys for propulsion, springs and control (io/SCENARIO.md, "Propulsion, springs
// and control"): bodies.<b>.engines (list), bodies.<b>.throttle, bodies.<b>.thrusters (list),
// springs: (map by name), control: (map by name). Called by io/scenario.cc; errors go to
// the ReadContext as file:line:column diagnostics.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "io/yaml_reader.h"
#include "sim/problem/problem.h"

namespace sepsim::io {

/// Reads tanks, empty mass properties, engines, throttle and thrusters of one body section (ReadBody, before its
/// CheckUnknownKeys).
void ReadBodyPropulsion(MapReader& body, sim::BodyProblem* b);

/// Reads the top-level springs: and control: sections (after the bodies, before the
/// events: event channels may name springs and controllers).
void ReadSpringsAndControl(MapReader& top, sim::Problem* problem);

/// Names that may prefix an event channel besides the bodies: springs and controllers.
std::vector<std::string> PropulsionChannelPrefixes(const sim::Problem& problem);

/// Checks the event names that start things (cutoff.event, fire_event, start_event,
/// enable_event) against the model events and the joints' emitted names
/// (<joint>.released, <joint>.phase<k>). Call after events and joints are read.
void CheckPropulsionEvents(const YAML::Node& root, const sim::Problem& problem,
                           ReadContext* context);

/// Checks the tanks against the whole scenario: names unique and distinct from bodies,
/// springs and controllers; every engine's tanks known; a tank on another body reachable
/// through a joint (cross-feed); a moving CG only on a body without joints, springs or
/// geometry. Call after joints, springs and control are read.
void CheckTanks(const YAML::Node& root, const sim::Problem& problem, ReadContext* context);

/// Resolved output (SI, radians): the body's engines / throttle / thrusters keys, added to
/// `body`; the springs and control sections (empty objects when there are none).
void AddBodyPropulsionJson(const sim::BodyProblem& b, nlohmann::ordered_json* body);
nlohmann::ordered_json SpringsJson(const sim::Problem& problem);
nlohmann::ordered_json ControlJson(const sim::Problem& problem);

}  // namespace sepsim::io
