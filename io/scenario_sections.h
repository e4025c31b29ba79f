// Readers of scenario sections that live outside io/scenario.cc (one file per concern),
// called by ReadScenario / LoadScenarioFromString / ResolvedScenarioJson. Each reads one
// section into the Problem with units, validation and file:line:column diagnostics, and
// writes it back in the resolved JSON. Schema: io/SCENARIO.md.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "io/units.h"
#include "io/yaml_reader.h"
#include "sim/problem/problem.h"

namespace sepsim::io {

// ------------------------------------------------------------ joints and mechanisms
// io/scenario_joints.cc; schema in io/SCENARIO.md, "Joints and mechanisms".

/// Reads the top-level `mechanism:` section and the `joints:` list into problem->mechanism
/// and problem->joints. Call after the bodies are read (parent/child must name them) and
/// before the events (whose channels may name joints). `top` is the top-level section; the
/// `events` list is only looked at for the names that `event:` conditions may use.
void ReadJoints(MapReader& top, sim::Problem* problem);

/// Prepares the tree for --set overrides of joints, before they are applied: joints are
/// addressed by name (joints.aux1_hinge.roll), and a joint written with the `release_angle`
/// shorthand is expanded to its phases when an override addresses them
/// (joints.<j>.phases[0].until[0].threshold, the parameter path of the release angle).
void PrepareJointOverrides(YAML::Node& root, const std::vector<std::string>& overrides,
                           ReadContext* context);

/// `mechanism` and `joints` of the resolved output (SI, radians) into *json; nothing when
/// the problem has no joints and default mechanism settings.
void WriteJointsJson(const sim::Problem& problem, nlohmann::ordered_json* json);

/// The quantities of a joint's output channels (`<joint>.<quantity>`, as
/// sim/dynamics/channels_impl.h ModelChannels lists them).
const std::vector<std::string>& JointChannelQuantities();

/// Dimension of a joint or body-pair channel quantity (theta: angle, t1: force, dx: length,
/// …); nullopt for other names.
std::optional<Dimension> JointChannelDimension(const std::string& quantity);

/// Dimension of any channel's value (`aux.alpha`: angle, `core.qbar`: pressure,
/// `hinge.theta`: angle, …) from its quantity name; nullopt for names not known here
/// (a threshold is then read in any unit, as SI). io/scenario.cc.
std::optional<Dimension> ChannelDimension(const std::string& channel);

}  // namespace sepsim::io
