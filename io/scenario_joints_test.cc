// The `mechanism:` and `joints:` sections (io/scenario_joints.cc): every key in SI, the
// release_angle shorthand, --set by joint name and index, the resolved JSON round trip,
// the parameter paths BuildModel reads, and each error with its file:line:column.
#include <algorithm>
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "io/scenario.h"
#include "sim/dynamics/model.h"

namespace sepsim::io {
namespace {

constexpr double kFt = 0.3048;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Three bodies; a hinge in shorthand and an actuated linkage with every key. The error
// tests edit one piece of it (Replace) and locate the message by a needle (Loc).
const std::string kBase = R"(name: t
earth: {shape: flat}
atmosphere: {model: none}
bodies:
  core:
    mass: 1000 kg
    inertia: {xx: 100 kg*m^2, yy: 2000 kg*m^2, zz: 2000 kg*m^2}
    cg: [10 m, 0 m, 0 m]
  aux1:
    mass: 200 kg
    inertia: {xx: 20 kg*m^2, yy: 400 kg*m^2, zz: 400 kg*m^2}
    cg: [5 m, 0 m, 0 m]
  aux2:
    mass: 200 kg
    inertia: {xx: 20 kg*m^2, yy: 400 kg*m^2, zz: 400 kg*m^2}
mechanism:
  stabilization: 12 1/s
joints:
  - name: hinge
    parent: core
    child: aux1
    parent_point: [18 m, 0 m, 1 m]
    child_point: [9 m, 0 m, -0.6 m]
    type: revolute
    release_angle: 20 deg
  - name: link2
    parent: core
    child: aux2
    roll: 180 deg
    parent_point: [16 ft, 0 ft, -3 ft]
    child_point: [7 ft, 0 ft, 2 ft]
    theta: 1 deg
    theta_rate: 2 deg/s
    assemble: true
    l1: 8 ft
    l1_rate: 0.5 ft/s
    l1dd: {times: [0 s, 0.5 s, 1 s], values: [2 ft/s^2, 3 ft/s^2, 0 ft/s^2]}
    l2: 18 ft
    la: 20 ft
    lc: 0 ft
    phases:
      - type: linkage
        until:
          - {angle: 30 deg}
          - {time: 3 s}
          - {link_length: 12 ft}
          - {load: t1, sign: -1}
          - {event: hinge.released}
          - {event: stop_here}
          - {channel: aux2.pitch, threshold: -45 deg, direction: falling}
      - type: free
events:
  - {name: stop_here, channel: link2.theta, threshold: 40 deg}
)";

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// "test.yaml:line:column" of the first occurrence of `needle` in `text` (1-based).
std::string Loc(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
  const size_t bol = text.rfind('\n', at);
  const int column = static_cast<int>(at - (bol == std::string::npos ? 0 : bol + 1)) + 1;
  return "test.yaml:" + std::to_string(line) + ":" + std::to_string(column);
}

std::vector<std::string> Errors(const std::string& text,
                                const std::vector<std::string>& overrides = {}) {
  try {
    LoadScenarioFromString(text, "test.yaml", overrides);
  } catch (const LoadError& e) {
    std::vector<std::string> out;
    for (const Diagnostic& d : e.diagnostics()) out.push_back(d.ToString());
    return out;
  }
  ADD_FAILURE() << "expected errors";
  return {};
}

std::string OnlyError(const std::string& text, const std::vector<std::string>& overrides = {}) {
  std::vector<std::string> errors = Errors(text, overrides);
  std::string all;
  for (const std::string& e : errors) all += e + "\n";
  EXPECT_EQ(errors.size(), 1u) << all;
  return errors.size() == 1 ? errors[0] : all;
}

sim::Problem Load(const std::string& text, const std::vector<std::string>& overrides = {}) {
  return LoadScenarioFromString(text, "test.yaml", overrides);
}

// ------------------------------------------------------------------------ valid input

TEST(ScenarioJoints, EveryKeyInSi) {
  const sim::Problem p = Load(kBase);
  EXPECT_DOUBLE_EQ(p.mechanism.stabilization, 12.0);
  ASSERT_EQ(p.joints.size(), 2u);
  const sim::JointProblem& h = p.joints[0];
  EXPECT_EQ(h.name, "hinge");
  EXPECT_EQ(h.parent, "core");
  EXPECT_EQ(h.child, "aux1");
  EXPECT_EQ(h.roll, 0.0);
  EXPECT_EQ(h.parent_point, (std::array<double, 3>{18.0, 0.0, 1.0}));
  EXPECT_EQ(h.child_point, (std::array<double, 3>{9.0, 0.0, -0.6}));
  EXPECT_TRUE(h.assemble);
  EXPECT_EQ(h.theta, 0.0);
  EXPECT_EQ(h.theta_rate, 0.0);

  const sim::JointProblem& l = p.joints[1];
  EXPECT_EQ(l.child, "aux2");
  EXPECT_DOUBLE_EQ(l.roll, 180.0 * kDeg);
  EXPECT_DOUBLE_EQ(l.parent_point[0], 16 * kFt);
  EXPECT_DOUBLE_EQ(l.parent_point[2], -3 * kFt);
  EXPECT_DOUBLE_EQ(l.child_point[0], 7 * kFt);
  EXPECT_DOUBLE_EQ(l.child_point[2], 2 * kFt);
  EXPECT_DOUBLE_EQ(l.theta, 1.0 * kDeg);
  EXPECT_DOUBLE_EQ(l.theta_rate, 2.0 * kDeg);  // deg/s → rad/s
  EXPECT_DOUBLE_EQ(l.l1, 8 * kFt);
  EXPECT_DOUBLE_EQ(l.l1_rate, 0.5 * kFt);
  EXPECT_EQ(l.l1dd_times, (std::vector<double>{0.0, 0.5, 1.0}));
  ASSERT_EQ(l.l1dd_values.size(), 3u);
  EXPECT_DOUBLE_EQ(l.l1dd_values[1], 3 * kFt);
  EXPECT_DOUBLE_EQ(l.l2, 18 * kFt);
  EXPECT_DOUBLE_EQ(l.la, 20 * kFt);
  EXPECT_EQ(l.lc, 0.0);
  ASSERT_EQ(l.phases.size(), 2u);
  EXPECT_STREQ(sim::JointTypeName(l.phases[0].type), "linkage");
  EXPECT_STREQ(sim::JointTypeName(l.phases[1].type), "free");
  EXPECT_TRUE(l.phases[1].until.empty());
  const std::vector<sim::JointConditionProblem>& u = l.phases[0].until;
  ASSERT_EQ(u.size(), 7u);
  using K = sim::JointConditionProblem::Kind;
  EXPECT_EQ(u[0].kind, K::kAngle);
  EXPECT_DOUBLE_EQ(u[0].threshold, 30 * kDeg);
  EXPECT_EQ(u[1].kind, K::kTime);
  EXPECT_DOUBLE_EQ(u[1].threshold, 3.0);
  EXPECT_EQ(u[2].kind, K::kLinkLength);
  EXPECT_DOUBLE_EQ(u[2].threshold, 12 * kFt);
  EXPECT_EQ(u[3].kind, K::kLoad);
  EXPECT_EQ(u[3].load, "t1");
  EXPECT_EQ(u[3].sign, -1.0);
  EXPECT_EQ(u[4].kind, K::kEvent);
  EXPECT_EQ(u[4].event, "hinge.released");
  EXPECT_EQ(u[5].event, "stop_here");
  EXPECT_EQ(u[6].kind, K::kChannel);
  EXPECT_EQ(u[6].channel, "aux2.pitch");
  EXPECT_DOUBLE_EQ(u[6].threshold, -45 * kDeg);  // in the channel's dimension: an angle
  EXPECT_EQ(u[6].direction, -1.0);
  EXPECT_EQ(u[0].direction, 1.0);
  // The event on a joint channel got its threshold unit-checked as an angle.
  ASSERT_EQ(p.events.size(), 1u);
  EXPECT_DOUBLE_EQ(p.events[0].threshold, 40 * kDeg);
}

TEST(ScenarioJoints, ReleaseAngleShorthandExpands) {
  const sim::JointProblem h = Load(kBase).joints[0];
  ASSERT_EQ(h.phases.size(), 2u);
  EXPECT_STREQ(sim::JointTypeName(h.phases[0].type), "revolute");
  ASSERT_EQ(h.phases[0].until.size(), 1u);
  EXPECT_EQ(h.phases[0].until[0].kind, sim::JointConditionProblem::Kind::kAngle);
  EXPECT_DOUBLE_EQ(h.phases[0].until[0].threshold, 20 * kDeg);
  EXPECT_STREQ(sim::JointTypeName(h.phases[1].type), "free");
  EXPECT_TRUE(h.phases[1].until.empty());
  // The same joint written out in full gives the same problem.
  const std::string full = Replace(kBase, "    type: revolute\n    release_angle: 20 deg\n",
                                   "    phases:\n      - type: revolute\n        until: [{angle: 20 deg}]\n"
                                   "      - type: free\n");
  EXPECT_EQ(ResolvedScenarioJson(Load(full)), ResolvedScenarioJson(Load(kBase)));
  // type alone: one permanent phase (hinge.released no longer exists for link2 to wait on).
  const sim::JointProblem fixed =
      Load(Replace(Replace(kBase, "    type: revolute\n    release_angle: 20 deg\n", "    type: fixed\n"),
                   "{event: hinge.released}", "{time: 4 s}"))
          .joints[0];
  ASSERT_EQ(fixed.phases.size(), 1u);
  EXPECT_STREQ(sim::JointTypeName(fixed.phases[0].type), "fixed");
}

TEST(ScenarioJoints, DefaultsWithoutMechanismSection) {
  const sim::Problem p = Load(Replace(kBase, "mechanism:\n  stabilization: 12 1/s\n", ""));
  EXPECT_EQ(p.mechanism.stabilization, 10.0);
}

// ---------------------------------------------------------------------- --set

TEST(ScenarioJoints, OverrideThetaRByNameAndIndex) {
  // Full phases: the threshold path is the parameter path of THETAR.
  sim::Problem p = Load(kBase, {"joints.link2.phases[0].until[0].threshold=25deg"});
  EXPECT_DOUBLE_EQ(p.joints[1].phases[0].until[0].threshold, 25 * kDeg);
  // The shorthand joint: the same path works (it is expanded before the override) ...
  p = Load(kBase, {"joints.hinge.phases[0].until[0].threshold=25deg"});
  EXPECT_DOUBLE_EQ(p.joints[0].phases[0].until[0].threshold, 25 * kDeg);
  EXPECT_STREQ(sim::JointTypeName(p.joints[0].phases[1].type), "free");
  // ... and so does the shorthand key itself.
  p = Load(kBase, {"joints.hinge.release_angle=0.5 rad"});
  EXPECT_DOUBLE_EQ(p.joints[0].phases[0].until[0].threshold, 0.5);
  // Other keys by name; a whole condition; l1dd knots by index.
  p = Load(kBase, {"joints.hinge.roll=90 deg", "joints.link2.phases[0].until[1]={time: 4 s}",
                   "joints.link2.l1dd.values[2]=1 ft/s^2", "mechanism.stabilization=5 1/s"});
  EXPECT_DOUBLE_EQ(p.joints[0].roll, 90 * kDeg);
  EXPECT_DOUBLE_EQ(p.joints[1].phases[0].until[1].threshold, 4.0);
  EXPECT_DOUBLE_EQ(p.joints[1].l1dd_values[2], 1 * kFt);
  EXPECT_DOUBLE_EQ(p.mechanism.stabilization, 5.0);
}

TEST(ScenarioJoints, OverrideErrorsAreLocatedAtSet) {
  // Expanding the shorthand for an override keeps the file locations of its values.
  const std::string t = Replace(kBase, "type: revolute", "type: revolut");
  EXPECT_EQ(OnlyError(t, {"joints.hinge.phases[0].until[0].threshold=25deg"}),
            Loc(t, "revolut") + ": joints.hinge.phases[0].type: unknown type 'revolut' (choose "
                                "fixed, revolute, spherical, prismatic, planar, distance, linkage, "
                                "free; did you mean 'revolute'?)");
  EXPECT_EQ(OnlyError(kBase, {"joints.hinj.roll=1 deg"}),
            "--set joints.hinj.roll=1 deg: no element named 'hinj' in joints, so "
            "'joints.hinj.roll' cannot be set (did you mean 'joints.hinge'?)");
  EXPECT_EQ(OnlyError(kBase, {"joints.link2.phases[0].until[0].threshold=25 s"}),
            "--set joints.link2.phases[0].until[0].threshold=25 s: "
            "joints.link2.phases[0].until[0].threshold: expected an angle, got 's' (time)");
  EXPECT_EQ(OnlyError(kBase, {"joints.hinge.rol=1 deg"}),
            "--set joints.hinge.rol=1 deg: unknown key 'rol' in joints.hinge (did you mean "
            "'roll'?)");
  EXPECT_EQ(OnlyError(kBase, {"joints.link2.phases[0].until[3].threshold=1"}),
            "--set joints.link2.phases[0].until[3].threshold=1: "
            "joints.link2.phases[0].until[3].threshold: only angle, time, link_length and "
            "channel conditions have a threshold");
  // A channel condition's threshold is its value key, in the channel's dimension.
  EXPECT_DOUBLE_EQ(Load(kBase, {"joints.link2.phases[0].until[6].threshold=-30 deg"})
                       .joints[1].phases[0].until[6].threshold, -30 * kDeg);
  EXPECT_EQ(OnlyError(kBase, {"joints.link2.phases[0].until[6].threshold=3 s"}),
            "--set joints.link2.phases[0].until[6].threshold=3 s: "
            "joints.link2.phases[0].until[6].threshold: expected an angle, got 's' (time)");
}

// ------------------------------------------------------------ resolved output, params

TEST(ScenarioJoints, ResolvedJsonRoundTrips) {
  const sim::Problem p = Load(kBase);
  const std::string json = ResolvedScenarioJson(p);
  EXPECT_NE(json.find("\"joints\""), std::string::npos);
  EXPECT_NE(json.find("\"mechanism\""), std::string::npos);
  const sim::Problem q = LoadScenarioFromString(json, "test.yaml");
  EXPECT_EQ(ResolvedScenarioJson(q), json);
  ASSERT_EQ(q.joints.size(), p.joints.size());
  EXPECT_EQ(q.mechanism.stabilization, p.mechanism.stabilization);
  for (size_t i = 0; i < p.joints.size(); ++i) {
    const sim::JointProblem &a = p.joints[i], &b = q.joints[i];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.parent, b.parent);
    EXPECT_EQ(a.child, b.child);
    EXPECT_EQ(a.roll, b.roll);
    EXPECT_EQ(a.parent_point, b.parent_point);
    EXPECT_EQ(a.child_point, b.child_point);
    EXPECT_EQ(a.theta, b.theta);
    EXPECT_EQ(a.theta_rate, b.theta_rate);
    EXPECT_EQ(a.assemble, b.assemble);
    EXPECT_EQ(a.l1, b.l1);
    EXPECT_EQ(a.l1_rate, b.l1_rate);
    EXPECT_EQ(a.l2, b.l2);
    EXPECT_EQ(a.la, b.la);
    EXPECT_EQ(a.lc, b.lc);
    EXPECT_EQ(a.l1dd_times, b.l1dd_times);
    EXPECT_EQ(a.l1dd_values, b.l1dd_values);
    ASSERT_EQ(a.phases.size(), b.phases.size());
    for (size_t k = 0; k < a.phases.size(); ++k) {
      EXPECT_EQ(a.phases[k].type, b.phases[k].type);
      ASSERT_EQ(a.phases[k].until.size(), b.phases[k].until.size());
      for (size_t c = 0; c < a.phases[k].until.size(); ++c) {
        const sim::JointConditionProblem &x = a.phases[k].until[c], &y = b.phases[k].until[c];
        EXPECT_EQ(x.kind, y.kind);
        EXPECT_EQ(x.threshold, y.threshold);
        EXPECT_EQ(x.load, y.load);
        EXPECT_EQ(x.sign, y.sign);
        EXPECT_EQ(x.event, y.event);
        EXPECT_EQ(x.channel, y.channel);
        EXPECT_EQ(x.direction, y.direction);
      }
    }
  }
  // A scenario without joints writes neither section (resolved files of older runs stay).
  const std::string no_joints = ResolvedScenarioJson(
      Load(Replace(kBase.substr(0, kBase.find("joints:\n")), "mechanism:\n  stabilization: 12 1/s\n", "")));
  EXPECT_EQ(no_joints.find("\"joints\""), std::string::npos);
  EXPECT_EQ(no_joints.find("\"mechanism\""), std::string::npos);
}

// Every joint number BuildModel reads is a path a --set can change, with the same meaning:
// set each to a new value on the resolved (SI) file and BuildModel reads that value there.
TEST(ScenarioJoints, ParameterPathsAreScenarioPaths) {
  const sim::Problem p = Load(kBase);
  sim::Parameters<double> params;
  sim::BuildModel(p, params);
  std::map<std::string, double> joints;
  for (const auto& [path, value] : params.Known())
    if (path.rfind("joints.", 0) == 0) joints[path] = value;
  for (const char* expected :
       {"joints.hinge.roll", "joints.hinge.parent_point[0]", "joints.hinge.child_point[2]",
        "joints.hinge.theta", "joints.hinge.theta_rate", "joints.hinge.phases[0].until[0].threshold",
        "joints.link2.l1", "joints.link2.l1_rate", "joints.link2.l1dd.values[2]", "joints.link2.l2",
        "joints.link2.la", "joints.link2.lc", "joints.link2.phases[0].until[2].threshold"})
    EXPECT_EQ(joints.count(expected), 1u) << expected;
  // A load or event condition has no threshold, so no parameter.
  EXPECT_EQ(joints.count("joints.link2.phases[0].until[3].threshold"), 0u);
  EXPECT_DOUBLE_EQ(joints.at("joints.hinge.phases[0].until[0].threshold"), 20 * kDeg);

  const std::string resolved = ResolvedScenarioJson(p);
  for (const auto& [path, nominal] : joints) {
    // Small enough to keep the linkage assembled and every threshold valid.
    const double changed = nominal * 1.001 + 1e-3;
    std::ostringstream assignment;
    assignment.precision(17);
    assignment << path << "=" << changed;
    sim::Problem q;
    try {
      q = LoadScenarioFromString(resolved, "resolved.json", {assignment.str()});
    } catch (const LoadError& e) {
      ADD_FAILURE() << assignment.str() << ": " << e.what();
      continue;
    }
    sim::Parameters<double> read;
    sim::BuildModel(q, read);
    EXPECT_DOUBLE_EQ(read.Known().at(path), changed) << path;
  }
}

// ------------------------------------------------------------------------- errors

TEST(ScenarioJointsErrors, UnknownKeysWithSuggestions) {
  std::string t = Replace(kBase, "    roll: 180 deg\n", "    rol: 180 deg\n");
  EXPECT_EQ(OnlyError(t), Loc(t, "rol:") + ": unknown key 'rol' in joints.link2 (did you mean 'roll'?)");
  t = Replace(kBase, "      - type: free\n", "      - type: free\n        unitl: []\n");
  EXPECT_EQ(OnlyError(t),
            Loc(t, "unitl") + ": unknown key 'unitl' in joints.link2.phases[1] (did you mean 'until'?)");
  t = Replace(kBase, "{load: t1, sign: -1}", "{load: t1, sing: -1}");
  EXPECT_EQ(OnlyError(t), Loc(t, "sing") +
                              ": unknown key 'sing' in joints.link2.phases[0].until[3] (did you "
                              "mean 'sign'?)");
  t = Replace(kBase, "  stabilization: 12 1/s", "  stabilisation: 12 1/s");
  EXPECT_EQ(OnlyError(t), Loc(t, "stabilisation") +
                              ": unknown key 'stabilisation' in mechanism (did you mean "
                              "'stabilization'?)");
}

TEST(ScenarioJointsErrors, Names) {
  // (Renaming link2 also orphans the event on link2.theta: the joint error comes first.)
  std::string t = Replace(kBase, "name: link2", "name: 2link");
  EXPECT_EQ(Errors(t)[0], Loc(t, "2link") + ": joints[1].name: joint name '2link' must be letters, "
                                            "digits and '_' (not first a digit)");
  t = Replace(kBase, "name: link2", "name: hinge");
  EXPECT_EQ(Errors(t)[0], Loc(t, "hinge\n    parent: core\n    child: aux2") +
                              ": joints[1].name: duplicate joint name 'hinge'");
  t = Replace(kBase, "name: link2", "name: aux2");
  EXPECT_EQ(Errors(t)[0], Loc(t, "aux2\n    parent") +
                              ": joints.aux2.name: 'aux2' is a body; a joint needs its own name "
                              "(its channels are aux2.theta, ...)");
  t = Replace(kBase, "  - name: link2\n    parent", "  - parent");
  EXPECT_EQ(Errors(t)[0], Loc(t, "parent: core\n    child: aux2") +
                              ": missing required key 'name' in joints[1]");
}

TEST(ScenarioJointsErrors, BodiesOfAJoint) {
  std::string t = Replace(kBase, "child: aux2", "child: aux3");
  EXPECT_EQ(OnlyError(t),
            Loc(t, "aux3") + ": joints.link2.child: no body 'aux3' in bodies (did you mean 'aux1'?)");
  t = Replace(kBase, "parent: core\n    child: aux2", "parent: cor\n    child: aux2");
  EXPECT_EQ(OnlyError(t),
            Loc(t, "cor\n") + ": joints.link2.parent: no body 'cor' in bodies (did you mean 'core'?)");
  t = Replace(kBase, "child: aux2", "child: core");
  const std::vector<std::string> e = Errors(t);
  const std::string same = Loc(t, "core\n    roll") +
                           ": joints.link2.child: a joint connects two different bodies (parent "
                           "and child are both 'core')";
  EXPECT_NE(std::find(e.begin(), e.end(), same), e.end()) << same;
  t = Replace(kBase, "    child_point: [7 ft, 0 ft, 2 ft]\n", "");
  EXPECT_EQ(OnlyError(t), Loc(t, "name: link2") + ": missing required key 'child_point' in joints.link2");
}

TEST(ScenarioJointsErrors, TypesAndPhases) {
  std::string t = Replace(kBase, "type: revolute", "type: revolut");
  EXPECT_EQ(OnlyError(t), Loc(t, "revolut") +
                              ": joints.hinge.type: unknown type 'revolut' (choose fixed, "
                              "revolute, spherical, prismatic, planar, distance, linkage, free; "
                              "did you mean 'revolute'?)");
  t = Replace(kBase, "      - type: free\n", "      - type: free\n        until: [{time: 9 s}]\n");
  EXPECT_EQ(OnlyError(t), Loc(t, "[{time: 9 s}]") +
                              ": joints.link2.phases[1].until: the last phase has conditions but "
                              "no phase follows it (add a phase, e.g. - {type: free})");
  t = Replace(kBase, "      - type: free\n", "      - type: spherical\n      - type: free\n");
  EXPECT_EQ(OnlyError(t), Loc(t, "type: spherical") +
                              ": joints.link2.phases[1]: only the last phase may have no "
                              "conditions (until: [...]); the phases after it would never start");
  t = Replace(kBase, "      - type: free\n", "      - {type: fixed, until: [{time: 5 s}]}\n      - type: free\n");
  EXPECT_EQ(OnlyError(t), Loc(t, "fixed") +
                              ": joints.link2.phases[1].type: a fixed phase (6 constraints) cannot "
                              "follow a linkage phase (5): joints may only loosen (tightening "
                              "would need an impulse)");
  t = Replace(kBase, "    type: revolute\n", "    phases: [{type: free}]\n    type: revolute\n");
  EXPECT_EQ(OnlyError(t), Loc(t, "revolute\n    release") +
                              ": joints.hinge: give either phases or type (with an optional "
                              "release_angle), not both");
  t = Replace(kBase, "    type: revolute\n    release_angle: 20 deg\n", "");
  EXPECT_EQ(OnlyError(t), Loc(t, "name: hinge") +
                              ": missing required key 'phases' (or 'type' for a one-phase joint) "
                              "in joints.hinge");
  t = Replace(kBase, "    type: revolute\n", "    type: free\n");
  EXPECT_EQ(OnlyError(t), Loc(t, "20 deg") +
                              ": joints.hinge.release_angle: a free joint holds nothing, so there "
                              "is nothing to release");
  t = kBase.substr(0, kBase.find("joints:")) + "joints:\n  hinge: {parent: core}\n" +
      kBase.substr(kBase.find("events:"));
  EXPECT_EQ(Errors(t)[0], Loc(t, "hinge: {parent") +
                              ": joints: expected a list of joints (- name: ..., parent: ..., "
                              "child: ...), got a section");
}

TEST(ScenarioJointsErrors, Conditions) {
  std::string t = Replace(kBase, "{angle: 30 deg}", "{angle: 30 s}");
  EXPECT_EQ(OnlyError(t), Loc(t, "30 s") +
                              ": joints.link2.phases[0].until[0].angle: expected an angle, got "
                              "'s' (time)");
  t = Replace(kBase, "{load: t1, sign: -1}", "{load: force_q}");
  EXPECT_EQ(OnlyError(t), Loc(t, "force_q") +
                              ": joints.link2.phases[0].until[3].load: unknown load 'force_q' "
                              "(choose force_x, force_y, force_z, moment_x, moment_y, moment_z, "
                              "t1, t2; did you mean 'force_x'?)");
  t = Replace(kBase, "{load: t1, sign: -1}", "{load: t1, sign: 3}");
  EXPECT_EQ(OnlyError(t), Loc(t, "3}") +
                              ": joints.link2.phases[0].until[3].sign: must be +1 or -1 (the sign "
                              "of the load while the joint holds), got 3");
  t = Replace(kBase, "{time: 3 s}", "{time: 3 s, sign: 1}");
  EXPECT_EQ(OnlyError(t), Loc(t, "1}") +
                              ": joints.link2.phases[0].until[1].sign: only load conditions have a sign");
  t = Replace(kBase, "{time: 3 s}", "{time: 3 s, angle: 5 deg}");
  EXPECT_EQ(OnlyError(t), Loc(t, "3 s, angle") +
                              ": joints.link2.phases[0].until[1]: one condition per list element "
                              "(got 'angle' and 'time'); alternatives are separate elements of until");
  t = Replace(kBase, "{time: 3 s}", "{tme: 3 s}");
  std::vector<std::string> e = Errors(t);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0], Loc(t, "{tme") + ": joints.link2.phases[0].until[1]: a condition needs one of "
                                    "angle, time, link_length, load, event, channel");
  EXPECT_EQ(e[1], Loc(t, "tme") + ": unknown key 'tme' in joints.link2.phases[0].until[1] (did "
                                   "you mean 'time'?)");
  t = Replace(kBase, "{angle: 30 deg}", "{angle: 30 deg, threshold: 31 deg}");
  EXPECT_EQ(OnlyError(t), Loc(t, "31 deg") +
                              ": joints.link2.phases[0].until[0].threshold: the threshold is "
                              "already given by 'angle:' (threshold is what --set "
                              "joints.link2.phases[0].until[0].threshold=... changes)");
  t = Replace(kBase, "{event: hinge.released}", "{event: hinge.relased}");
  EXPECT_EQ(OnlyError(t), Loc(t, "hinge.relased") +
                              ": joints.link2.phases[0].until[4].event: no event 'hinge.relased' (a "
                              "name of events, <tank>.depleted, or <joint>.released / <joint>.phase<k> of a joint "
                              "that has that phase) (did you mean 'hinge.released'?)");
  t = Replace(kBase, "{event: stop_here}", "{event: link2.phase2}");
  EXPECT_EQ(OnlyError(t), Loc(t, "link2.phase2") +
                              ": joints.link2.phases[0].until[5].event: no event 'link2.phase2' (a "
                              "name of events, <tank>.depleted, or <joint>.released / <joint>.phase<k> of a joint "
                              "that has that phase) (did you mean 'link2.phase1'?)");
  // Channel conditions: the owner of the channel, the threshold, the direction.
  t = Replace(kBase, "{channel: aux2.pitch,", "{channel: aux3.pitch,");
  EXPECT_EQ(OnlyError(t), Loc(t, "aux3.pitch") +
                              ": joints.link2.phases[0].until[6].channel: no body, joint, controller "
                              "or spring 'aux3' for channel 'aux3.pitch' (did you mean 'aux1'?)");
  t = Replace(kBase, "{channel: aux2.pitch,", "{channel: hinge.thetta,");
  EXPECT_EQ(OnlyError(t), Loc(t, "hinge.thetta") +
                              ": joints.link2.phases[0].until[6].channel: joint 'hinge' has no "
                              "channel 'thetta' (did you mean 'hinge.theta'?)");
  t = Replace(kBase, "threshold: -45 deg, direction: falling}", "direction: falling}");
  EXPECT_EQ(OnlyError(t), Loc(t, "{channel: aux2") +
                              ": missing required key 'threshold' in joints.link2.phases[0].until[6]");
  t = Replace(kBase, "direction: falling}", "direction: down}");
  EXPECT_NE(OnlyError(t).find(Loc(t, "down}") + ": joints.link2.phases[0].until[6].direction"),
            std::string::npos) << OnlyError(t);
  t = Replace(kBase, "{time: 3 s}", "{time: 3 s, direction: rising}");
  EXPECT_EQ(OnlyError(t), Loc(t, "rising}") +
                              ": joints.link2.phases[0].until[1].direction: only channel "
                              "conditions have a direction");
  // A link condition on a joint without links.
  t = Replace(kBase, "release_angle: 20 deg", "phases_placeholder");
  t = Replace(t, "    type: revolute\n    phases_placeholder\n",
              "    phases:\n      - {type: revolute, until: [{link_length: 2 m}]}\n      - {type: free}\n");
  EXPECT_EQ(OnlyError(t), Loc(t, "{link_length: 2 m}") +
                              ": joints.hinge.phases[0].until[0]: a link_length condition needs a "
                              "distance or linkage phase (this phase is revolute)");
}

TEST(ScenarioJointsErrors, LinksAndAssembly) {
  std::string t = Replace(kBase, "    release_angle: 20 deg\n", "    release_angle: 20 deg\n    l2: 3 m\n");
  EXPECT_EQ(OnlyError(t), Loc(t, "3 m\n") + ": joints.hinge.l2: only used by linkage phases, and "
                                            "this joint has none (it would be ignored)");
  t = Replace(kBase, "    la: 20 ft\n", "");
  EXPECT_EQ(OnlyError(t), Loc(t, "name: link2") + ": missing required key 'la' in joints.link2");
  t = Replace(kBase, "    l1: 8 ft\n", "    l1: -8 ft\n");
  EXPECT_EQ(OnlyError(t), Loc(t, "-8 ft") + ": joints.link2.l1: must be positive, got -2.4384 m");
  // No assembly: L1 + LA < L2, the links cannot close the loop (triangle inequality).
  t = Replace(kBase, "    l2: 18 ft\n", "    l2: 30 ft\n");
  std::string e = OnlyError(t);
  EXPECT_EQ(e.substr(0, e.find(": ", e.find("yaml:") + 5) + 2), Loc(t, "8 ft\n    l1_rate") + ": ");
  EXPECT_NE(e.find("joints.link2: linkage has no assembly"), std::string::npos) << e;
  EXPECT_NE(e.find("the radical of Appendix A Eq. A-6 is negative"),
            std::string::npos) << e;
  EXPECT_NE(e.find("L1 = 2.4384 m, L2 = 9.144 m, LA = 6.096 m, LC = 0 m"), std::string::npos) << e;
  // Parallelogram: LA = LC at THETA = 0.
  t = Replace(kBase, "    lc: 0 ft\n", "    lc: 20 ft\n");
  t = Replace(t, "    theta: 1 deg\n", "    theta: 0 deg\n");
  e = OnlyError(t);
  EXPECT_NE(e.find("linkage is a parallelogram at THETA = 0"), std::string::npos) << e;
  // Fixed L1 (no l1dd, no rate): the assembly is checked over THETA(0) … the release angle.
  // Swing bar L1 = 8, L2 = 13, LA = 20, LC = 10 ft: with P, Q, R of linkage_geometry.h the
  // radical P² + Q² − R² is +6394 ft⁴ at 1°, +6494 at 5° and −7006 at 90°: it assembles
  // near θ = 0 and not at 90°.
  t = Replace(kBase, "    l1_rate: 0.5 ft/s\n    l1dd: {times: [0 s, 0.5 s, 1 s], values: [2 ft/s^2, 3 ft/s^2, 0 ft/s^2]}\n", "");
  t = Replace(t, "    lc: 0 ft\n", "    lc: 10 ft\n");
  t = Replace(t, "    l2: 18 ft\n", "    l2: 13 ft\n");
  t = Replace(t, "{angle: 30 deg}", "{angle: 90 deg}");
  e = OnlyError(t);
  EXPECT_NE(e.find("(checked for THETA from 1 to 90 deg)"), std::string::npos) << e;
  EXPECT_NE(e.find("THETA = 90 deg"), std::string::npos) << e;
  // The same geometry up to 5 deg assembles.
  EXPECT_NO_THROW(Load(Replace(t, "{angle: 90 deg}", "{angle: 5 deg}")));
}

TEST(ScenarioJointsErrors, PlacementOfChildren) {
  std::string t = Replace(kBase, "child: aux2", "child: aux1");
  std::vector<std::string> e = Errors(t);
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(e[0], Loc(t, "aux1\n    roll") + ": joints.link2.child: body 'aux1' is already placed "
                                            "by joint 'hinge'; set assemble: false on one of them");
  t = Replace(kBase, "parent: core\n    child: aux1", "parent: aux2\n    child: aux1");
  EXPECT_EQ(OnlyError(t), Loc(t, "aux2\n    child: aux1") +
                              ": joints.hinge.parent: body 'aux2' is placed by joint 'link2', which "
                              "comes later; list 'link2' first (children are placed in joint order)");
  t = Replace(kBase, "    assemble: true\n", "    assemble: false\n");
  EXPECT_EQ(OnlyError(t), Loc(t, "1 deg") + ": joints.link2.theta: only used to place the child "
                                            "(assemble: true); with assemble: false the child's "
                                            "own initial state is used");
}

TEST(ScenarioJointsErrors, L1ddAndMechanism) {
  std::string t = Replace(kBase, "values: [2 ft/s^2, 3 ft/s^2, 0 ft/s^2]", "values: [2 ft/s^2, 3 ft/s^2]");
  EXPECT_EQ(OnlyError(t), Loc(t, "[2 ft/s^2, 3") + ": joints.link2.l1dd.values: 2 values for 3 times");
  t = Replace(kBase, "times: [0 s, 0.5 s, 1 s]", "times: [0 s, 0.5 s, 0.5 s]");
  EXPECT_EQ(OnlyError(t), Loc(t, "0.5 s]") + ": joints.link2.l1dd.times: must increase strictly "
                                             "(0.5 s then 0.5 s)");
  t = Replace(kBase, "times: [0 s, 0.5 s, 1 s]", "times: [0.1 s, 0.5 s, 1 s]");
  EXPECT_EQ(OnlyError(t), Loc(t, "[0.1 s") + ": joints.link2.l1dd.times: the first knot must be at "
                                             "0 s (times count from the start)");
  t = Replace(kBase, "values: [2 ft/s^2", "values: [2 ft/s");
  EXPECT_EQ(OnlyError(t), Loc(t, "2 ft/s,") + ": joints.link2.l1dd.values[0]: expected an "
                                              "acceleration, got 'ft/s' (velocity)");
  t = Replace(kBase, "stabilization: 12 1/s", "stabilization: -1 1/s");
  EXPECT_EQ(OnlyError(t), Loc(t, "-1 1/s") + ": mechanism.stabilization: must not be negative (0: "
                                             "no Baumgarte stabilisation)");
}

TEST(ScenarioJoints, DriftControlByProjection) {
  const sim::Problem b = Load(kBase);  // a Baumgarte rate without `drift:` asks for Baumgarte
  EXPECT_EQ(b.mechanism.drift, sim::DriftControl::kBaumgarte);
  // No mechanism section: auto (projection with an explicit integrator, BuildModel).
  const std::string no_mech = Replace(kBase, "mechanism:\n  stabilization: 12 1/s\n", "");
  const sim::Problem a = Load(no_mech);
  EXPECT_EQ(a.mechanism.drift, sim::DriftControl::kAuto);
  const std::string json_auto = ResolvedScenarioJson(a);
  EXPECT_NE(json_auto.find("\"drift\": \"auto\""), std::string::npos) << json_auto;
  EXPECT_EQ(LoadScenarioFromString(json_auto, "test.yaml").mechanism.drift, sim::DriftControl::kAuto);
  EXPECT_EQ(Load(Replace(kBase, "stabilization: 12 1/s", "drift: baumgarte")).mechanism.drift,
            sim::DriftControl::kBaumgarte);
  const std::string t = Replace(kBase, "stabilization: 12 1/s", "drift: projection");
  const sim::Problem p = Load(t);
  EXPECT_EQ(p.mechanism.drift, sim::DriftControl::kProjection);
  const std::string json = ResolvedScenarioJson(p);
  EXPECT_NE(json.find("\"drift\": \"projection\""), std::string::npos) << json;
  EXPECT_EQ(json.find("stabilization"), std::string::npos) << json;
  const sim::Problem q = LoadScenarioFromString(json, "test.yaml");
  EXPECT_EQ(q.mechanism.drift, sim::DriftControl::kProjection);
  EXPECT_EQ(ResolvedScenarioJson(q), json);
  // --set reaches it too.
  EXPECT_EQ(Load(kBase.substr(0, kBase.find("mechanism:")) + kBase.substr(kBase.find("joints:")),
                 {"mechanism.drift=projection"})
                .mechanism.drift,
            sim::DriftControl::kProjection);
}

TEST(ScenarioJointsErrors, DriftControl) {
  std::string t = Replace(kBase, "stabilization: 12 1/s", "drift: projektion");
  EXPECT_NE(OnlyError(t).find("mechanism.drift"), std::string::npos) << OnlyError(t);
  EXPECT_NE(OnlyError(t).find("projection"), std::string::npos) << OnlyError(t);
  t = Replace(kBase, "stabilization: 12 1/s", "drift: projection\n  stabilization: 12 1/s");
  EXPECT_EQ(OnlyError(t), Loc(t, "12 1/s") + ": mechanism.stabilization: is the Baumgarte rate, "
                                             "not used with drift: projection (remove one of "
                                             "the two)");
}

TEST(ScenarioJointsErrors, EventsOnJointChannels) {
  std::string t = Replace(kBase, "channel: link2.theta, threshold: 40 deg",
                          "channel: link2.theta, threshold: 40 s");
  EXPECT_EQ(OnlyError(t), Loc(t, "40 s") + ": events[0].threshold: expected an angle, got 's' (time)");
  t = Replace(kBase, "channel: link2.theta,", "channel: link2.thetta,");
  EXPECT_EQ(OnlyError(t), Loc(t, "link2.thetta") + ": events[0].channel: joint 'link2' has no "
                                                   "channel 'thetta' (did you mean 'link2.theta'?)");
  t = Replace(kBase, "channel: link2.theta,", "channel: lnk2.theta,");
  EXPECT_EQ(OnlyError(t), Loc(t, "lnk2.theta") + ": events[0].channel: no body or joint 'lnk2' for "
                                                 "channel 'lnk2.theta' (did you mean 'link2'?)");
  // Units of the other joint and pair channels.
  for (const auto& [channel, threshold, si] :
       {std::tuple<const char*, const char*, double>{"link2.t1", "2 klbf", 2000 * 4.4482216152605},
        {"link2.theta_rate", "10 deg/s", 10 * kDeg},
        {"link2.l1", "9 ft", 9 * kFt},
        {"link2.moment_joint_y", "1 kN*m", 1000.0},
        {"link2.force_child_z", "1 kN", 1000.0},
        {"core.aux2.dz", "3 ft", 3 * kFt},
        {"core.aux2.dtheta", "2 deg", 2 * kDeg}}) {
    const sim::Problem p = Load(Replace(kBase, "channel: link2.theta, threshold: 40 deg",
                                        std::string("channel: ") + channel + ", threshold: " + threshold));
    EXPECT_DOUBLE_EQ(p.events[0].threshold, si) << channel;
  }
}

}  // namespace
}  // namespace sepsim::io
