// Scenario keys of propulsion, springs and control: parsing with units, the resolved
// output, dotted paths seen by BuildModel, and errors with file:line:column.
#include "io/scenario_propulsion.h"

#include <cmath>

#include <gtest/gtest.h>

#include "io/run_output.h"
#include "io/scenario.h"
#include "sim/dynamics/model.h"
#include "sim/dynamics/simulate.h"

namespace sepsim::io {
namespace {

constexpr double kFt = 0.3048;
constexpr double kLbf = 4.4482216152605;
constexpr double kDeg = M_PI / 180.0;

// Line numbers matter: the error tests edit single lines.
const char* kBase =
    "name: prop\n"                                                         // 1
    "atmosphere: {model: none}\n"                                          // 2
    "gravity: {g0: 0}\n"                                                   // 3
    "bodies:\n"                                                            // 4
    "  core:\n"                                                            // 5
    "    mass: 2.2e5 kg\n"                                                 // 6
    "    inertia: {xx: 1e6 kg*m^2, yy: 1.36e7 kg*m^2, zz: 1.36e7 kg*m^2}\n"  // 7
    "    initial: {altitude: 10 km}\n"                                     // 8
    "    engines:\n"                                                       // 9
    "      - position: [60 ft, 0 ft, -2 ft]\n"                             // 10
    "        direction: [1, 0, 0]\n"                                       // 11
    "        vacuum_thrust: 400400 lbf\n"                                  // 12
    "        exit_area: 45 ft^2\n"                                         // 13
    "        count: 2\n"                                                   // 14
    "        cutoff: {type: linear, event: sep, time_constant: 0.5 s}\n"   // 15
    "    throttle:\n"                                                      // 16
    "      start_time: 1 s\n"                                              // 17
    "      command: {times: [0 s, 2 s], values: [100 %, 10 %]}\n"          // 18
    "      rate_limit: 35 %/s\n"                                           // 19
    "  aux:\n"                                                             // 20
    "    mass: 4.3e4 kg\n"                                                 // 21
    "    inertia: {xx: 1e6 kg*m^2, yy: 6.7e6 kg*m^2, zz: 6.7e6 kg*m^2}\n"  // 22
    "    initial: {position: [0, 0, -10 km]}\n"                            // 23
    "    thrusters:\n"                                                     // 24
    "      - position: [0 ft, 0 ft, 0 ft]\n"                               // 25
    "        direction: [0, 0, -1]\n"                                      // 26
    "        thrust: {times: [0 s, 0.05 s, 0.3 s], values: [0, 10000 lbf, 0]}\n"  // 27
    "        fire_event: sep\n"                                            // 28
    "springs:\n"                                                           // 29
    "  ejector:\n"                                                         // 30
    "    body_a: core\n"                                                   // 31
    "    body_b: aux\n"                                                    // 32
    "    point_a: [50 ft, 0 ft, 10 ft]\n"                                  // 33
    "    point_b: [50 ft, 0 ft, -10 ft]\n"                                 // 34
    "    free_length: 2 ft\n"                                              // 35
    "    stroke: 1 ft\n"                                                   // 36
    "    stiffness: 1000 lbf/ft\n"                                         // 37
    "    preload: 500 lbf\n"                                               // 38
    "control:\n"                                                           // 39
    "  tvc:\n"                                                             // 40
    "    body: core\n"                                                     // 41
    "    law: three_axis\n"                                                // 42
    "    effector: gimbal\n"                                               // 43
    "    pitch: {kd: 2, kr: 0.5 s, ki: 0.1 1/s, rate_limit: 10 deg/s, min: -8, max: 8}\n"  // 44
    "    enable_event: sep\n"                                              // 45
    "    enable_delay: 0.5 s\n"                                            // 46
    "events:\n"                                                            // 47
    "  - {name: sep, channel: time, threshold: 2 s, stop: false}\n"   // 48
    "  - {name: big_delta, channel: tvc.delta_pitch, threshold: 5 deg}\n"  // 49
    "  - {name: spring_out, channel: ejector.compression, threshold: 0 ft, direction: falling, stop: false}\n";  // 50

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::vector<std::string> Errors(const std::string& text) {
  try {
    LoadScenarioFromString(text, "test.yaml");
  } catch (const LoadError& e) {
    std::vector<std::string> out;
    for (const Diagnostic& d : e.diagnostics()) out.push_back(d.ToString());
    return out;
  }
  ADD_FAILURE() << "expected errors";
  return {};
}

std::string OnlyError(const std::string& text) {
  const std::vector<std::string> e = Errors(text);
  EXPECT_EQ(e.size(), 1u);
  std::string all;
  for (const std::string& s : e) all += s + "\n";
  return e.size() == 1 ? e[0] : all;
}

TEST(ScenarioPropulsion, ParsesWithUnits) {
  const sim::Problem p = LoadScenarioFromString(kBase, "test.yaml");
  ASSERT_EQ(p.bodies.size(), 2u);
  const sim::BodyProblem& core = p.bodies[0];
  ASSERT_EQ(core.engines.size(), 1u);
  const sim::EngineProblem& e = core.engines[0];
  EXPECT_DOUBLE_EQ(e.position_reference[0], 60 * kFt);
  EXPECT_DOUBLE_EQ(e.position_reference[2], -2 * kFt);
  EXPECT_DOUBLE_EQ(e.vacuum_thrust, 400400 * kLbf);
  EXPECT_DOUBLE_EQ(e.exit_area, 45 * kFt * kFt);
  EXPECT_EQ(e.count, 2);
  EXPECT_EQ(e.cutoff, sim::EngineProblem::Cutoff::kLinear);
  EXPECT_EQ(e.cutoff_event, "sep");
  EXPECT_DOUBLE_EQ(e.cutoff_time_constant, 0.5);
  EXPECT_TRUE(core.throttle.enabled);
  EXPECT_DOUBLE_EQ(core.throttle.rate_limit, 0.35);
  EXPECT_EQ(core.throttle.command.breakpoints, (std::vector<double>{0.0, 2.0}));
  EXPECT_DOUBLE_EQ(core.throttle.command.values[1], 0.1);
  const sim::ThrusterProblem& j = p.bodies[1].thrusters.at(0);
  EXPECT_EQ(j.fire_event, "sep");
  EXPECT_DOUBLE_EQ(j.thrust.values[1], 10000 * kLbf);
  ASSERT_EQ(p.springs.size(), 1u);
  EXPECT_EQ(p.springs[0].body_b, "aux");
  EXPECT_DOUBLE_EQ(p.springs[0].stiffness, 1000 * kLbf / kFt);
  EXPECT_DOUBLE_EQ(p.springs[0].preload, 500 * kLbf);
  EXPECT_EQ(p.springs[0].law, sim::SpringProblem::Law::kLinear);
  ASSERT_EQ(p.controllers.size(), 1u);
  const sim::ControllerProblem& c = p.controllers[0];
  EXPECT_EQ(c.body, "core");
  EXPECT_DOUBLE_EQ(c.axes[1].kd, 2.0);
  EXPECT_DOUBLE_EQ(c.axes[1].kr, 0.5);
  EXPECT_DOUBLE_EQ(c.axes[1].rate_limit, 10 * kDeg);
  EXPECT_DOUBLE_EQ(c.axes[1].min_deflection, -8 * kDeg);  // bare angles are degrees
  EXPECT_EQ(c.enable_event, "sep");
  EXPECT_DOUBLE_EQ(c.enable_delay, 0.5);
  EXPECT_DOUBLE_EQ(p.events[1].threshold, 5 * kDeg);  // channel dimension: angle
  EXPECT_DOUBLE_EQ(p.events[2].threshold, 0.0);
}

TEST(ScenarioPropulsion, BuildsAModelWithEveryPathKnown) {
  const sim::Problem p = LoadScenarioFromString(kBase, "test.yaml");
  sim::Parameters<double> P;
  P.Set("control.tvc.pitch.kd", 3.0);
  P.Set("springs.ejector.stiffness", 5.0e4);
  P.Set("bodies.aux.thrusters[0].thrust.values[1]", 1.0e4);
  const sim::Model<double> m = sim::BuildModel(p, P);
  EXPECT_TRUE(P.Unused().empty());
  EXPECT_EQ(m.extra_state_size, 1 + 6);  // throttle level, three-axis law
  EXPECT_EQ(m.triggers.size(), 3u);      // cutoff, thruster, controller (all "sep")
  EXPECT_EQ(m.delayed_triggers.size(), 1u);
  EXPECT_DOUBLE_EQ(m.controllers[0].three_axis.axes[1].kd, 3.0);
  EXPECT_DOUBLE_EQ(m.springs[0].spring.stiffness, 5.0e4);
  for (const char* path : {"bodies.core.engines[0].vacuum_thrust", "bodies.core.throttle.rate_limit",
                           "springs.ejector.point_a[2]", "control.tvc.enable_delay",
                           "control.tvc.roll.max"})
    EXPECT_TRUE(P.Known().count(path)) << path;
  // An event-commanded cutoff has no time path (the event gives it).
  EXPECT_FALSE(P.Known().count("bodies.core.engines[0].cutoff.time"));
}

TEST(ScenarioPropulsion, ResolvedOutputRoundTrips) {
  const sim::Problem p = LoadScenarioFromString(kBase, "test.yaml");
  const std::string json = ResolvedScenarioJson(p);
  const sim::Problem q = LoadScenarioFromString(json, "test.yaml");
  EXPECT_EQ(ResolvedScenarioJson(q), json);
  EXPECT_NE(json.find("\"springs\""), std::string::npos);
  EXPECT_NE(json.find("\"fire_event\": \"sep\""), std::string::npos);
  EXPECT_DOUBLE_EQ(q.controllers[0].axes[1].min_deflection, -8 * kDeg);
  // A table spring and a PD law on a gimbal round-trip too.
  std::string t = Replace(kBase, "    stiffness: 1000 lbf/ft\n    preload: 500 lbf\n",
                          "    force: {compression: [0 ft, 1 ft], values: [500 lbf, 1500 lbf]}\n");
  t = Replace(t, "    law: three_axis\n", "    law: pd_elevon\n    k_alpha: -15\n    k_q: 28\n");
  t = Replace(t, "    pitch: {kd: 2, kr: 0.5 s, ki: 0.1 1/s, rate_limit: 10 deg/s, min: -8, max: 8}\n",
              "    actuator: {time_constant: 0.05 s, rate_limit: 60 deg/s}\n");
  t = Replace(t, "channel: tvc.delta_pitch", "channel: tvc.delta");
  const sim::Problem r = LoadScenarioFromString(t, "test.yaml");
  EXPECT_EQ(r.springs[0].law, sim::SpringProblem::Law::kTable);
  EXPECT_EQ(r.controllers[0].law, sim::ControllerProblem::Law::kPdElevon);
  EXPECT_DOUBLE_EQ(r.controllers[0].k_q, 28.0);
  const std::string rj = ResolvedScenarioJson(r);
  EXPECT_EQ(ResolvedScenarioJson(LoadScenarioFromString(rj, "test.yaml")), rj);
  EXPECT_EQ(sim::BuildModel(r, sim::Parameters<double>()).extra_state_size, 1 + 1);
}

TEST(ScenarioPropulsionErrors, BodyNamesWithSuggestion) {
  EXPECT_EQ(OnlyError(Replace(kBase, "    body_b: aux\n", "    body_b: axu\n")),
            "test.yaml:32:13: springs.ejector.body_b: no body 'axu' (did you mean 'aux'?)");
  EXPECT_EQ(OnlyError(Replace(kBase, "    body: core\n", "    body: cor\n")),
            "test.yaml:41:11: control.tvc.body: no body 'cor' (did you mean 'core'?)");
  EXPECT_EQ(OnlyError(Replace(kBase, "    body_b: aux\n", "    body_b: core\n")),
            "test.yaml:32:13: springs.ejector: a spring needs two different bodies");
  const std::vector<std::string> e = Errors(Replace(kBase, "  ejector:\n", "  aux:\n"));
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(e[0], "test.yaml:30:3: spring name 'aux' is a body's name (channels are named "
                  "<name>.<quantity>: choose another)");
}

TEST(ScenarioPropulsionErrors, EventNamesChecked) {
  EXPECT_EQ(OnlyError(Replace(kBase, "        fire_event: sep\n", "        fire_event: sepp\n")),
            "test.yaml:28:21: bodies.aux.thrusters[0].fire_event: no event 'sepp' (model events "
            "by name, <joint>.released, <joint>.phase<k>, <tank>.depleted) (did you mean 'sep'?)");
  EXPECT_EQ(OnlyError(Replace(kBase, "    enable_event: sep\n", "    enable_event: hinge.released\n")),
            "test.yaml:45:19: control.tvc.enable_event: no event 'hinge.released' (model events "
            "by name, <joint>.released, <joint>.phase<k>, <tank>.depleted)");
}

TEST(ScenarioPropulsionErrors, DirectionsTablesAndValues) {
  EXPECT_EQ(OnlyError(Replace(kBase, "direction: [0, 0, -1]", "direction: [0, 0, 0]")),
            "test.yaml:26:20: bodies.aux.thrusters[0].direction: a direction must not be zero");
  EXPECT_EQ(OnlyError(Replace(kBase, "times: [0 s, 0.05 s, 0.3 s]", "times: [0 s, 0.3 s, 0.3 s]")),
            "test.yaml:27:38: bodies.aux.thrusters[0].thrust.times[2]: breakpoints must be "
            "strictly increasing (0.3 then 0.3)");
  EXPECT_EQ(OnlyError(Replace(kBase, "values: [0, 10000 lbf, 0]", "values: [0, 10000 lbf]")),
            "test.yaml:27:55: bodies.aux.thrusters[0].thrust.values: 2 values for 3 breakpoints");
  EXPECT_EQ(OnlyError(Replace(kBase, "values: [0, 10000 lbf, 0]", "values: [0, 10000 ft, 0]")),
            "test.yaml:27:59: bodies.aux.thrusters[0].thrust.values[1]: expected a force, got "
            "'ft' (length)");
  EXPECT_EQ(OnlyError(Replace(kBase, "rate_limit: 35 %/s", "rate_limit: 0 %/s")),
            "test.yaml:19:19: bodies.core.throttle.rate_limit: must be positive, got 0");
  EXPECT_EQ(OnlyError(Replace(kBase, "free_length: 2 ft", "free_length: -2 ft")),
            "test.yaml:35:18: springs.ejector.free_length: must be positive, got -0.6096");
  EXPECT_EQ(OnlyError(Replace(kBase, "min: -8, max: 8", "min: 8, max: -8")),
            "test.yaml:44:12: control.tvc.pitch: need min <= initial <= max deflection");
  EXPECT_EQ(OnlyError(Replace(kBase, "rate_limit: 10 deg/s", "rate_limit: 10 deg")),
            "test.yaml:44:56: control.tvc.pitch.rate_limit: expected an angular rate, got 'deg' "
            "(angle)");
  EXPECT_EQ(OnlyError(Replace(kBase, "    effector: gimbal\n", "    effector: gimble\n")),
            "test.yaml:43:15: control.tvc.effector: unknown effector 'gimble' (choose gimbal, "
            "surfaces, throttle; did you mean 'gimbal'?)");
  EXPECT_EQ(OnlyError(Replace(kBase, "        count: 2\n", "        count: 2\n        colour: red\n")),
            "test.yaml:15:9: unknown key 'colour' in bodies.core.engines[0]");
}

TEST(ScenarioPropulsionErrors, EffectorsAndTriggers) {
  // Surfaces must be aero controls of the body.
  std::string s = Replace(kBase, "    effector: gimbal\n",
                          "    effector: surfaces\n    surfaces: {pitch: elevon}\n");
  EXPECT_EQ(OnlyError(s),
            "test.yaml:44:23: control.tvc.surfaces.pitch: body 'core' has no aero control "
            "'elevon' (its aero model names no controls)");
  // A gimbal needs engines.
  EXPECT_EQ(OnlyError(Replace(kBase, "    body: core\n", "    body: aux\n")),
            "test.yaml:43:15: control.tvc.effector: body 'aux' has no engines to gimbal");
  // Timed and event-fired at once.
  EXPECT_EQ(OnlyError(Replace(kBase, "        fire_event: sep\n",
                              "        fire_event: sep\n        fire_time: 1 s\n")),
            "test.yaml:28:21: bodies.aux.thrusters[0]: give either fire_time or fire_event, not both");
  EXPECT_EQ(OnlyError(Replace(kBase, "    enable_event: sep\n", "")),
            "test.yaml:45:19: control.tvc.enable_delay: needs an enable_event");
}

// The acceleration limit: keys, units, the resolved output, the path of a_max, the
// default throttle state it gets, and its errors at their lines.
TEST(ScenarioPropulsion, AccelerationLimitKeysAndErrors) {
  const std::string limit = Replace(
      kBase,
      "    law: three_axis\n    effector: gimbal\n"
      "    pitch: {kd: 2, kr: 0.5 s, ki: 0.1 1/s, rate_limit: 10 deg/s, min: -8, max: 8}\n",
      "    law: acceleration_limit\n    a_max: 3 g0\n\n\n");
  std::string good = Replace(limit, "channel: tvc.delta_pitch, threshold: 5 deg",
                             "channel: tvc.sensed_acceleration, threshold: 96.5 ft/s^2");
  good = Replace(good, "    throttle:\n      start_time: 1 s\n"
                       "      command: {times: [0 s, 2 s], values: [100 %, 10 %]}\n"
                       "      rate_limit: 35 %/s\n",
                 "\n\n\n\n");
  const sim::Problem p = LoadScenarioFromString(good, "test.yaml");
  ASSERT_EQ(p.controllers.size(), 1u);
  const sim::ControllerProblem& c = p.controllers[0];
  EXPECT_EQ(c.law, sim::ControllerProblem::Law::kAccelerationLimit);
  EXPECT_EQ(c.effector, sim::ControllerProblem::Effector::kThrottle);
  EXPECT_DOUBLE_EQ(c.acceleration_limit, 3 * 9.80665);
  EXPECT_DOUBLE_EQ(p.events[1].threshold, 96.5 * kFt);  // checked as an acceleration
  const std::string json = ResolvedScenarioJson(p);
  EXPECT_EQ(ResolvedScenarioJson(LoadScenarioFromString(json, "test.yaml")), json);
  sim::Parameters<double> P;
  P.Set("control.tvc.a_max", 25.0);
  const sim::Model<double> m = sim::BuildModel(p, P);
  EXPECT_TRUE(P.Unused().empty());
  EXPECT_DOUBLE_EQ(m.controllers[0].acceleration_limit.a_max, 25.0);
  // No throttle section: the body gets the default schedule's level as a state.
  EXPECT_EQ(m.extra_state_size, 1);
  EXPECT_EQ(m.bodies[0].propulsion.acceleration_limit, 0);
  EXPECT_TRUE(m.bodies[0].propulsion.has_throttle);

  EXPECT_EQ(OnlyError(Replace(good, "a_max: 3 g0", "a_max: 3 g")),
            "test.yaml:43:12: control.tvc.a_max: expected an acceleration, got 'g' (mass)");
  EXPECT_EQ(OnlyError(Replace(good, "a_max: 3 g0", "a_max: -3 g0")),
            "test.yaml:43:12: control.tvc.a_max: must be positive, got -29.41995");
  EXPECT_EQ(OnlyError(Replace(good, "    a_max: 3 g0\n", "\n")),
            "test.yaml:41:5: missing required key 'a_max' in control.tvc");
  EXPECT_EQ(OnlyError(Replace(good, "    a_max: 3 g0\n", "    a_max: 3 g0\n    effector: gimbal\n")),
            "test.yaml:44:15: control.tvc.effector: an acceleration_limit drives the body's "
            "throttle (effector: throttle, the default)");
  EXPECT_EQ(OnlyError(Replace(good, "    body: core\n", "    body: aux\n")),
            "test.yaml:41:11: control.tvc.body: body 'aux' has no throttled engine for the "
            "acceleration limit to throttle (engines with throttled: true)");
  EXPECT_EQ(OnlyError(Replace(good, "        count: 2\n", "        count: 2\n        throttled: false\n")),
            "test.yaml:42:11: control.tvc.body: body 'core' has no throttled engine for the "
            "acceleration limit to throttle (engines with throttled: true)");
  EXPECT_EQ(OnlyError(Replace(good, "    enable_delay: 0.5 s\n",
                              "    enable_delay: 0.5 s\n"
                              "  tvc2: {body: core, law: acceleration_limit, a_max: 4 g0}\n")),
            "test.yaml:48:16: control.tvc2.body: body 'core' already has an acceleration limit ('tvc')");
  // The gains of another law are unknown keys here.
  EXPECT_EQ(OnlyError(Replace(good, "    a_max: 3 g0\n", "    a_max: 3 g0\n    k_alpha: 2\n")),
            "test.yaml:44:5: unknown key 'k_alpha' in control.tvc");
  // A surface or gimbal law cannot take the throttle.
  EXPECT_EQ(OnlyError(Replace(kBase, "    effector: gimbal\n", "    effector: throttle\n")),
            "test.yaml:43:15: control.tvc.effector: only an acceleration_limit drives the throttle");
}

}  // namespace
}  // namespace sepsim::io

namespace sepsim::io {
namespace {

// The example scenario loads, builds and runs: the loop holds pitch near zero, the throttle
// reaches 60 %, and the thrust is cut at the burnout event.
TEST(ScenarioPropulsion, ExampleGimbalPitchHoldRuns) {
  const sim::Problem p = LoadScenario(std::string(SEPSIM_SOURCE_DIR) +
                                      "/problems/examples/gimbal_pitch_hold.yaml");
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const auto& tr = r.trajectory;
  auto channel = [&](const std::string& n) {
    for (size_t c = 0; c < tr.channels.size(); ++c)
      if (tr.channels[c].name == n) return static_cast<int>(c);
    ADD_FAILURE() << n;
    return 0;
  };
  double at_24 = -1.0;
  for (const auto& row : tr.samples)
    if (std::abs(row[0] - 24.0) < 1e-9) at_24 = row[channel("core.throttle")];
  EXPECT_NEAR(at_24, 0.6, 1e-6);  // 35 %/s ramp done by 6.2 s
  EXPECT_EQ(tr.samples.back()[channel("core.thrust")], 0.0);  // tail-off of 0.5 s after 25 s
  // Pitch held: the moment steps with the throttle; 19 s after it the loop has settled.
  double worst = 0.0;
  for (const auto& row : tr.samples)
    if (row[0] > 20.0 && row[0] < 25.0) worst = std::max(worst, std::abs(row[channel("core.pitch")]));
  EXPECT_LT(worst, 1e-4);
  ASSERT_EQ(r.integration.events.size(), 1u);
  EXPECT_NEAR(r.integration.events[0].time, 25.0, 1e-9);
}

// Bad tank input: located errors (file:line:column), nothing runs.
const char* kTankScenario =
    "name: tanks\n"                                                         // 1
    "atmosphere: {model: none}\n"                                           // 2
    "gravity: {g0: 0}\n"                                                    // 3
    "bodies:\n"                                                             // 4
    "  stage:\n"                                                            // 5
    "    mass: 10000 kg\n"                                                  // 6
    "    inertia: {xx: 2e4 kg*m^2, yy: 5e4 kg*m^2, zz: 5e4 kg*m^2}\n"        // 7
    "    tanks:\n"                                                          // 8
    "      - {name: main, capacity: 6000 kg, propellant: 6000 kg}\n"        // 9
    "    empty: {cg: [0 m, 0 m, 0 m], inertia: {xx: 1e4 kg*m^2, yy: 2e4 kg*m^2, zz: 2e4 kg*m^2}}\n"  // 10
    "    engines:\n"                                                        // 11
    "      - {vacuum_thrust: 2e5 N, isp: 300 s, tank: main}\n"              // 12
    "stop_time: 100 s\n";                                                   // 13

std::vector<std::string> TankErrors(const std::string& text) {
  std::vector<std::string> out;
  try {
    LoadScenarioFromString(text, "test.yaml");
  } catch (const LoadError& e) {
    for (const Diagnostic& d : e.diagnostics()) out.push_back(d.ToString());
  }
  return out;
}

std::string ReplaceOnce(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

// Burnout: P g0 Isp / T (tests/variable_mass_test.cc proves the model).
TEST(ScenarioTanks, BadTankInputGivesLocatedErrors) {
  // The good file loads and runs to the burnout.
  const sim::Problem p = LoadScenarioFromString(kTankScenario, "test.yaml");
  ASSERT_EQ(p.bodies[0].tanks.size(), 1u);
  EXPECT_EQ(p.bodies[0].engines[0].tanks, std::vector<std::string>{"main"});
  EXPECT_DOUBLE_EQ(p.bodies[0].engines[0].isp, 300.0);
  const auto r = sim::Simulate(sim::BuildModel(p, sim::Parameters<double>()));
  ASSERT_TRUE(r.ok()) << r.integration.message;
  ASSERT_EQ(r.integration.events.size(), 1u);
  EXPECT_NEAR(r.integration.events[0].time, 6000.0 * 9.80665 * 300.0 / 2.0e5, 1e-9);

  struct Bad {
    std::string from, to, expected;
  };
  const Bad bad[] = {
      {"propellant: 6000 kg}", "propellant: 7000 kg}",
       "test.yaml:9:"},  // more than the capacity
      {"capacity: 6000 kg", "capacity: 6000 s", "test.yaml:9:"},  // wrong unit
      {"tank: main}", "tank: mian}", "test.yaml:12:"},            // unknown tank
      {"isp: 300 s, tank: main", "tank: main", "test.yaml:12:"},   // no isp
      {"isp: 300 s", "isp: -300 s", "test.yaml:12:"},              // negative isp
      {"capacity: 6000 kg, propellant: 6000 kg", "capacity: 12000 kg, propellant: 6000 kg",
       "test.yaml:9:"},  // no empty mass left
      {"name: main,", "name: stage,", "test.yaml:9:"},  // a body's name
      {"yy: 2e4 kg*m^2, zz: 2e4", "yy: -2e4 kg*m^2, zz: 2e4", "test.yaml:10:"},  // not pos. def.
  };
  for (const Bad& b : bad) {
    const std::vector<std::string> errors = TankErrors(ReplaceOnce(kTankScenario, b.from, b.to));
    ASSERT_FALSE(errors.empty()) << b.to;
    EXPECT_EQ(errors[0].rfind(b.expected, 0), 0u) << b.to << " → " << errors[0];
    std::printf("%s → %s\n", b.to.c_str(), errors[0].c_str());
  }
  // A cross-feed without a joint between the bodies.
  const std::string two = ReplaceOnce(kTankScenario, "stop_time: 100 s\n",
                                  "  upper:\n"
                                  "    mass: 1000 kg\n"
                                  "    inertia: {xx: 1e3 kg*m^2, yy: 1e3 kg*m^2, zz: 1e3 kg*m^2}\n"
                                  "    engines:\n"
                                  "      - {vacuum_thrust: 1e4 N, isp: 300 s, tank: main}\n"
                                  "stop_time: 100 s\n");
  const std::vector<std::string> errors = TankErrors(two);
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].rfind("test.yaml:17:", 0), 0u) << errors[0];
  EXPECT_NE(errors[0].find("cross-feed needs a joint"), std::string::npos) << errors[0];
}

// The example burns the LGBB booster's propellant to depletion: the burnout in the summary
// at P Isp / T_vac (English units: lbm · s / lbf, g0 cancels), the final mass the dry mass.
TEST(ScenarioTanks, ExampleBoosterBurnReportsBurnout) {
  const sim::Problem p = LoadScenario(std::string(SEPSIM_SOURCE_DIR) +
                                      "/problems/examples/lgbb_booster_vacuum_burn.yaml");
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const nlohmann::json s = RunSummary(m, r, "test");
  ASSERT_TRUE(s.contains("burnout"));
  ASSERT_EQ(s["burnout"].size(), 1u);
  const nlohmann::json& b = s["burnout"][0];
  EXPECT_EQ(b["tank"], "main");
  EXPECT_EQ(b["body"], "booster");
  EXPECT_TRUE(b["depleted"].get<bool>());
  const double t_b = 2319994.0 * 453.5 / 4446469.0;  // 236.6 s
  EXPECT_NEAR(b["burnout_time_s"].get<double>(), t_b, 1e-8);
  EXPECT_EQ(b["propellant_final_kg"].get<double>(), 0.0);
  EXPECT_NEAR(b["propellant_initial_kg"].get<double>(), 2319994.0 * 0.45359237, 1e-6);
  EXPECT_NEAR(s["final"]["booster.mass {kg}"].get<double>(), 435728.0 * 0.45359237, 1e-6);
  // Δv = Isp g0 ln(GLOW / dry) along the axis (attitude zero: body x = W x). The file
  // runs at the default rtol = atol = 1e-9, whose global error over the burn is ~1e-8
  // relative (1.2e-8 measured): 1e-7 (tests/variable_mass_test.cc holds 1e-9 at 1e-11).
  const double dv = 453.5 * 9.80665 * std::log(2755722.0 / 435728.0);
  EXPECT_NEAR(r.integration.x_final[3], dv, 1e-7 * dv);
}

// The 3 g example: the limit engages where T/m = 3 g0, m = T_vac/(3 g0) (in lbm: T in lbf
// over 3), at (GLOW − m)/ṁ with ṁ = T_vac/Isp lbm/s; then the burnout, and Δv from the
// rocket equation whatever the throttle did (rtol 1e-9 of the file: 1e-7 as above).
TEST(ScenarioTanks, ExampleOrbiterThreeGLimit) {
  const sim::Problem p = LoadScenario(std::string(SEPSIM_SOURCE_DIR) +
                                      "/problems/examples/lgbb_orbiter_3g_limit.yaml");
  const sim::SimulationResult<double> r = sim::Simulate(sim::BuildModel(p, sim::Parameters<double>()));
  ASSERT_TRUE(r.ok()) << r.integration.message;
  ASSERT_EQ(r.integration.events.size(), 2u);
  EXPECT_EQ(r.integration.events[0].name, "three_g.engaged");
  EXPECT_EQ(r.integration.events[1].name, "orbiter_main.depleted");
  const double t_e = (2896596.0 - 4446469.0 / 3.0) / (4446469.0 / 453.5);  // 144.26 s
  EXPECT_NEAR(r.integration.events[0].time, t_e, 1e-7 * t_e);
  const double dv = 453.5 * 9.80665 * std::log(2896596.0 / 576602.0);
  EXPECT_NEAR(r.integration.x_final[3], dv, 1e-7 * dv);
}

// The insertion example: the cutoff event where the inertial speed reaches 25,855 ft/s, its
// threshold a parameter path; after the linear tail-off the propellant left gives the
// final speed by the rocket equation from the start (rtol 1e-9 of the file: 1e-7).
TEST(ScenarioTanks, ExampleOrbiterInsertionCutoff) {
  const sim::Problem p = LoadScenario(std::string(SEPSIM_SOURCE_DIR) +
                                      "/problems/examples/lgbb_orbiter_insertion.yaml");
  sim::Parameters<double> P;
  const sim::Model<double> m = sim::BuildModel(p, P);
  EXPECT_TRUE(P.Known().count("events[0].threshold"));
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  // The limit lets go during the tail-off, as the thrust decays below 3 g.
  ASSERT_EQ(r.integration.events.size(), 3u);
  EXPECT_EQ(r.integration.events[0].name, "three_g.engaged");
  EXPECT_EQ(r.integration.events[1].name, "insertion");
  EXPECT_EQ(r.integration.events[2].name, "three_g.disengaged");
  const double t_c = r.integration.events[1].time;
  EXPECT_GT(r.integration.events[2].time, t_c);
  EXPECT_LT(r.integration.events[2].time, t_c + 0.1);
  std::printf("insertion cutoff at %.6f s\n", t_c);
  EXPECT_GT(t_c, 270.0);
  EXPECT_LT(t_c, 275.0);
  const double v0 = 3741.0 * kFt, c = 453.5 * 9.80665;
  const double m_final = r.integration.x_final[m.tanks[0].state] + 576602.0 * 0.45359237;
  const double v_final = r.integration.x_final.segment<3>(3).norm();
  EXPECT_NEAR(v_final, v0 + c * std::log(2896596.0 * 0.45359237 / m_final), 1e-7 * v_final);
  // Past the target by the tail-off only: a few ft/s.
  EXPECT_GT(v_final, 25855.0 * kFt);
  EXPECT_LT(v_final, 25855.0 * kFt + 10.0 * kFt);
}

}  // namespace
}  // namespace sepsim::io
