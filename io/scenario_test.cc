#include "io/scenario.h"
#include "io/text.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include <gtest/gtest.h>

namespace sepsim::io {
namespace {

constexpr double kFt = 0.3048;
constexpr double kSlug = 14.593902937206364;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// A minimal valid scenario; the error tests edit one line of it. Line numbers matter.
const char* kBase =
    "name: t\n"                                                  // 1
    "bodies:\n"                                                  // 2
    "  ball:\n"                                                  // 3
    "    mass: 2 kg\n"                                           // 4
    "    inertia: {xx: 1 kg*m^2, yy: 1 kg*m^2, zz: 1 kg*m^2}\n"  // 5
    "    initial:\n"                                             // 6
    "      altitude: 1000 m\n"                                   // 7
    "wind:\n"                                                    // 8
    "  steady_ned: [0, 0, 0]\n"                                  // 9
    "integrator:\n"                                              // 10
    "  rtol: 1e-9\n";                                            // 11

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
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

// The one error of a scenario that should have exactly one.
std::string OnlyError(const std::string& text, const std::vector<std::string>& overrides = {}) {
  std::vector<std::string> errors = Errors(text, overrides);
  EXPECT_EQ(errors.size(), 1u);
  std::string all;
  for (const std::string& e : errors) all += e + "\n";
  return errors.size() == 1 ? errors[0] : all;
}

bool Contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

std::string NescFile(int n) {
  static const char* kNames[] = {"",
                                 "atmos_01_dropped_sphere",
                                 "atmos_02_tumbling_brick_no_damping",
                                 "atmos_03_tumbling_brick_damping",
                                 "atmos_04_sphere_round_nonrotating",
                                 "atmos_05_sphere_round_rotating",
                                 "atmos_06_sphere_ellipsoidal_no_wind",
                                 "atmos_07_sphere_steady_wind",
                                 "atmos_08_sphere_wind_shear",
                                 "atmos_09_eastward_cannonball",
                                 "atmos_10_northward_cannonball"};
  return std::string(SEPSIM_SOURCE_DIR) + "/problems/nesc/" + kNames[n] + ".yaml";
}

// ------------------------------------------------------------------------ valid input

TEST(Scenario, BaseLoadsWithDefaults) {
  sim::Problem p = LoadScenarioFromString(kBase, "dir/base.yaml");
  EXPECT_EQ(p.name, "t");
  EXPECT_EQ(p.source_file, "dir/base.yaml");
  ASSERT_EQ(p.bodies.size(), 1u);
  EXPECT_EQ(p.bodies[0].name, "ball");
  EXPECT_EQ(p.bodies[0].mass, 2.0);
  EXPECT_EQ(p.bodies[0].Izz, 1.0);
  EXPECT_EQ(p.bodies[0].Ixy, 0.0);
  EXPECT_EQ(p.earth.shape, sim::EarthProblem::Shape::kFlat);
  EXPECT_EQ(p.gravity.model, sim::GravityProblem::Model::kConstant);
  EXPECT_EQ(p.bodies[0].aero.model, sim::AeroProblem::Model::kNone);
  // Flat Earth: altitude and position_W (z down) agree.
  EXPECT_EQ(p.bodies[0].initial.altitude, 1000.0);
  EXPECT_EQ(p.bodies[0].initial.position_W[2], -1000.0);
  EXPECT_EQ(p.integrator.rtol, 1e-9);
  EXPECT_EQ(p.stop_time, 30.0);
  // The name defaults to the file's stem.
  sim::Problem q = LoadScenarioFromString(Replace(kBase, "name: t\n", ""), "dir/base.yaml");
  EXPECT_EQ(q.name, "base");
}

TEST(Scenario, BareAnglesAreDegreesAndRatesRadPerSecond) {
  std::string text = Replace(kBase, "      altitude: 1000 m\n",
                             "      altitude: 1000 m\n"
                             "      euler: {roll: 10, pitch: 20 deg, yaw: 0.5 rad}\n"
                             "      rates: {p: 0.1, q: 10 deg/s}\n");
  sim::Problem p = LoadScenarioFromString(text, "test.yaml");
  const sim::InitialStateProblem& s = p.bodies[0].initial;
  EXPECT_DOUBLE_EQ(s.euler[0], 10 * kDeg);
  EXPECT_DOUBLE_EQ(s.euler[1], 20 * kDeg);
  EXPECT_DOUBLE_EQ(s.euler[2], 0.5);
  EXPECT_DOUBLE_EQ(s.rate_B[0], 0.1);
  EXPECT_DOUBLE_EQ(s.rate_B[1], 10 * kDeg);
}

TEST(Scenario, EveryNescFileLoads) {
  for (int n = 1; n <= 10; ++n) {
    SCOPED_TRACE(NescFile(n));
    sim::Problem p;
    try {
      p = LoadScenario(NescFile(n));
    } catch (const LoadError& e) {
      ADD_FAILURE() << e.what();
      continue;
    }
    ASSERT_EQ(p.bodies.size(), 1u);
    const sim::BodyProblem& b = p.bodies[0];
    EXPECT_EQ(p.stop_time, 30.0);
    EXPECT_DOUBLE_EQ(p.output.interval, 0.1);
    EXPECT_EQ(p.output.units, sim::OutputProblem::Units::kUs);
    EXPECT_EQ(p.integrator.method, sim::IntegratorMethod::kDopri5);
    EXPECT_EQ(p.integrator.rtol, 1e-10);
    EXPECT_EQ(p.atmosphere.model, sim::AtmosphereProblem::Model::kUs1976);
    EXPECT_DOUBLE_EQ(p.earth.mu, 3.986004418e14);
    EXPECT_DOUBLE_EQ(p.earth.omega, 7.292115e-5);
    if (n == 4 || n == 5) {
      EXPECT_EQ(p.earth.shape, sim::EarthProblem::Shape::kSphere);
      EXPECT_EQ(p.earth.rotating, n == 5);
      EXPECT_DOUBLE_EQ(p.earth.equatorial_radius, 20902254.5305 * kFt);
      EXPECT_EQ(p.gravity.model, sim::GravityProblem::Model::kInverseSquare);
    } else {
      EXPECT_EQ(p.earth.shape, sim::EarthProblem::Shape::kWgs84);
      EXPECT_TRUE(p.earth.rotating);
      // 20925646.32546 ft is the TM's rounding of 6378137 m (to 1e-5 ft).
      EXPECT_NEAR(p.earth.equatorial_radius, 6378137.0, 1e-5 * kFt);
      EXPECT_EQ(p.gravity.model, sim::GravityProblem::Model::kJ2);
      EXPECT_DOUBLE_EQ(p.gravity.j2, 0.00108262982);
    }
    EXPECT_EQ(b.aero.model, sim::AeroProblem::Model::kConstant);
    if (n == 2 || n == 3) {
      EXPECT_EQ(b.name, "brick");
      EXPECT_DOUBLE_EQ(b.mass, 0.155404754 * kSlug);
      EXPECT_DOUBLE_EQ(b.Ixx, 0.00189422 * kSlug * kFt * kFt);
      EXPECT_DOUBLE_EQ(b.aero.reference_span, 0.33333 * kFt);
      EXPECT_EQ(b.aero.CD, 0.0);
      EXPECT_EQ(b.aero.Clp, n == 3 ? -1.0 : 0.0);
      EXPECT_DOUBLE_EQ(b.aero.min_airspeed_for_damping, 0.5 * kFt);
    } else {
      EXPECT_EQ(b.name, "ball");
      EXPECT_DOUBLE_EQ(b.mass, kSlug);
      EXPECT_DOUBLE_EQ(b.Iyy, 3.6 * kSlug * kFt * kFt);
      EXPECT_DOUBLE_EQ(b.aero.reference_area, 0.1963495 * kFt * kFt);
      EXPECT_EQ(b.aero.CD, n == 1 ? 0.0 : 0.1);
    }
    const sim::InitialStateProblem& s = b.initial;
    EXPECT_EQ(s.latitude, 0.0);
    EXPECT_EQ(s.longitude, 0.0);
    EXPECT_DOUBLE_EQ(s.altitude, n >= 9 ? 0.0 : 30000 * kFt);
    EXPECT_EQ(s.rate_relative_to_earth, n >= 9);
    const bool tumbling = n >= 2 && n <= 5;
    EXPECT_DOUBLE_EQ(s.rate_B[0], tumbling ? 10 * kDeg : 0.0);
    EXPECT_DOUBLE_EQ(s.rate_B[2], tumbling ? 30 * kDeg : 0.0);
    EXPECT_DOUBLE_EQ(s.euler[2], n == 9 ? 90 * kDeg : 0.0);
    EXPECT_DOUBLE_EQ(s.velocity_ned[0], n == 10 ? 1000 * kFt : 0.0);
    EXPECT_DOUBLE_EQ(s.velocity_ned[1], n == 9 ? 1000 * kFt : 0.0);
    EXPECT_DOUBLE_EQ(s.velocity_ned[2], n >= 9 ? -1000 * kFt : 0.0);
    EXPECT_DOUBLE_EQ(p.wind.steady_ned[1], n == 7 ? 20 * kFt : n == 8 ? -20 * kFt : 0.0);
    EXPECT_DOUBLE_EQ(p.wind.shear_ned[1], n == 8 ? 0.003 : 0.0);
    ASSERT_EQ(p.events.size(), 1u);
    EXPECT_EQ(p.events[0].channel, b.name + ".altitude");
    EXPECT_EQ(p.events[0].direction, sim::EventProblem::Direction::kFalling);
    EXPECT_TRUE(p.events[0].stop);
  }
}

TEST(Scenario, ResolvedOutputRoundTrips) {
  for (int n = 1; n <= 10; ++n) {
    SCOPED_TRACE(n);
    const sim::Problem p = LoadScenario(NescFile(n));
    const std::string json = ResolvedScenarioJson(p);
    // JSON is YAML: the resolved problem loads again, to the same numbers.
    const sim::Problem q = LoadScenarioFromString(json, p.source_file);
    EXPECT_EQ(ResolvedScenarioJson(q), json);
  }
  const sim::Problem flat = LoadScenarioFromString(kBase, "base.yaml");
  const std::string json = ResolvedScenarioJson(flat);
  EXPECT_EQ(ResolvedScenarioJson(LoadScenarioFromString(json, "base.yaml")), json);
  EXPECT_NE(json.find("\"bare_angle_unit\": \"rad\""), std::string::npos);
}

TEST(Scenario, OverridesApplyBeforeValidation) {
  sim::Problem p = LoadScenarioFromString(
      kBase, "test.yaml",
      {"bodies.ball.mass=2 slug", "wind.steady_ned[1]=20 ft/s", "integrator.atol=1e-12",
       "output.units=us", "bodies.ball.initial.euler.yaw=90"});
  EXPECT_DOUBLE_EQ(p.bodies[0].mass, 2 * kSlug);
  EXPECT_DOUBLE_EQ(p.wind.steady_ned[1], 20 * kFt);
  EXPECT_EQ(p.integrator.atol, 1e-12);  // a key absent from the file
  EXPECT_EQ(p.output.units, sim::OutputProblem::Units::kUs);  // a section absent from the file
  EXPECT_DOUBLE_EQ(p.bodies[0].initial.euler[2], 90 * kDeg);
  sim::Problem q = LoadScenarioFromString(kBase, "test.yaml", {"wind.steady_ned=[1, 2 ft/s, 3]"});
  EXPECT_DOUBLE_EQ(q.wind.steady_ned[1], 2 * kFt);

  YAML::Node root = YAML::Load(kBase);
  ApplyOverride(root, "bodies.ball.mass", "7 lbm");
  EXPECT_EQ(root["bodies"]["ball"]["mass"].as<std::string>(), "7 lbm");
  EXPECT_THROW(ApplyOverride(root, "wind.steady_ned[5]", "1"), LoadError);
}

// ------------------------------------------------------------- one test per error class

TEST(ScenarioErrors, UnknownKeyWithSuggestion) {
  std::vector<std::string> e = Errors(Replace(kBase, "    mass: 2 kg", "    mas: 2 kg"));
  EXPECT_TRUE(Contains(e, "test.yaml:4:5: unknown key 'mas' in bodies.ball (did you mean 'mass'?)"))
      << e[0];
  EXPECT_TRUE(Contains(e, "test.yaml:4:5: missing required key 'mass' in bodies.ball"));
  EXPECT_EQ(OnlyError(Replace(kBase, "integrator:", "integrater:")),
            "test.yaml:10:1: unknown key 'integrater' in the top level (did you mean "
            "'integrator'?)");
  EXPECT_EQ(OnlyError(Replace(kBase, "  rtol: 1e-9", "  rtol: 1e-9\n  colour: red")),
            "test.yaml:12:3: unknown key 'colour' in integrator");
}

TEST(ScenarioErrors, MissingRequiredKey) {
  EXPECT_EQ(OnlyError(Replace(kBase, "    mass: 2 kg\n", "")),
            "test.yaml:4:5: missing required key 'mass' in bodies.ball");
  EXPECT_EQ(OnlyError(Replace(kBase, "zz: 1 kg*m^2", "xy: 0 kg*m^2")),
            "test.yaml:5:14: missing required key 'zz' in bodies.ball.inertia");
  EXPECT_EQ(OnlyError("name: nothing\n"), "test.yaml:1:1: missing required key 'bodies' in the top level");
  // A required section that is absent: its keys are reported where its parent is (they had
  // no line: the fuzzer's first find). An empty file is located at its start.
  const std::vector<std::string> no_inertia =
      Errors(Replace(kBase, "    inertia: {xx: 1 kg*m^2, yy: 1 kg*m^2, zz: 1 kg*m^2}\n", ""));
  ASSERT_FALSE(no_inertia.empty());
  EXPECT_EQ(no_inertia[0], "test.yaml:4:5: missing required key 'inertia' in bodies.ball");
  for (const std::string& e : no_inertia) EXPECT_EQ(e.rfind("test.yaml:4:5: ", 0), 0u) << e;
  EXPECT_EQ(OnlyError(""), "test.yaml:1:1: the scenario must be a section of key: value pairs");
}

TEST(ScenarioErrors, WrongType) {
  EXPECT_EQ(OnlyError(Replace(kBase, "mass: 2 kg", "mass: heavy")),
            "test.yaml:4:11: bodies.ball.mass: expected a mass (a number with an optional unit), "
            "got 'heavy'");
  EXPECT_EQ(OnlyError(Replace(kBase, "mass: 2 kg", "mass: [1, 2]")),
            "test.yaml:4:11: bodies.ball.mass: expected a mass, got a list");
  EXPECT_EQ(OnlyError(Replace(kBase, "  rtol: 1e-9", "  rtol: 1e-9\n  max_steps: many")),
            "test.yaml:12:14: integrator.max_steps: expected an integer, got 'many'");
  EXPECT_EQ(OnlyError(Replace(kBase, "  rtol: 1e-9", "  method: dopri")),
            "test.yaml:11:11: integrator.method: unknown method 'dopri' (choose dopri5, merson, "
            "rk4, cvode; did you mean 'dopri5'?)");
  EXPECT_EQ(OnlyError(Replace(kBase, "wind:\n  steady_ned: [0, 0, 0]", "wind: 3")),
            "test.yaml:8:7: wind: expected a section (key: value pairs), got '3'");
}

TEST(ScenarioErrors, WrongDimension) {
  EXPECT_EQ(OnlyError(Replace(kBase, "mass: 2 kg", "mass: 2 ft")),
            "test.yaml:4:11: bodies.ball.mass: expected a mass, got 'ft' (length)");
  EXPECT_EQ(OnlyError(Replace(kBase, "steady_ned: [0, 0, 0]", "steady_ned: [0, 3 ft, 0]")),
            "test.yaml:9:19: wind.steady_ned[1]: expected a velocity, got 'ft' (length)");
  EXPECT_EQ(OnlyError(Replace(kBase, "mass: 2 kg", "mass: 2 slg")),
            "test.yaml:4:11: bodies.ball.mass: unknown unit 'slg' (did you mean 'slug'?)");
}

TEST(ScenarioErrors, NegativeMass) {
  EXPECT_EQ(OnlyError(Replace(kBase, "mass: 2 kg", "mass: -2 kg")),
            "test.yaml:4:11: bodies.ball.mass: mass must be positive, got '-2 kg'");
}

TEST(ScenarioErrors, BadInertia) {
  EXPECT_EQ(OnlyError(Replace(kBase, "zz: 1 kg*m^2", "zz: 3 kg*m^2")),
            "test.yaml:5:14: bodies.ball.inertia: inertia violates the triangle inequality "
            "(need Ixx + Iyy >= Izz, Iyy + Izz >= Ixx, Izz + Ixx >= Iyy; got 1, 1, 3 kg*m^2)");
  EXPECT_EQ(OnlyError(Replace(kBase, "zz: 1 kg*m^2", "zz: 1 kg*m^2, xy: 2 kg*m^2")),
            "test.yaml:5:14: bodies.ball.inertia: inertia is not positive definite (principal "
            "moments -1, 1, 3 kg*m^2)");
  EXPECT_EQ(OnlyError(Replace(kBase, "xx: 1 kg*m^2", "xx: -1 kg*m^2")),
            "test.yaml:5:19: bodies.ball.inertia.xx: a moment of inertia must be positive, got "
            "-1 kg*m^2");
  // A thin disc sits exactly on the bound (Ixx + Iyy = Izz) and is accepted.
  LoadScenarioFromString(Replace(kBase, "zz: 1 kg*m^2", "zz: 2 kg*m^2"), "test.yaml");
}

TEST(ScenarioErrors, ListOfWrongLength) {
  EXPECT_EQ(OnlyError(Replace(kBase, "steady_ned: [0, 0, 0]", "steady_ned: [0, 0]")),
            "test.yaml:9:15: wind.steady_ned: expected a list of 3 values (velocity), got 2 "
            "elements");
  EXPECT_EQ(OnlyError(Replace(kBase, "steady_ned: [0, 0, 0]", "steady_ned: 5")),
            "test.yaml:9:15: wind.steady_ned: expected a list of 3 values (velocity), got '5'");
}

TEST(ScenarioErrors, BadSetPath) {
  EXPECT_EQ(OnlyError(kBase, {"bodies.ball.mas=3 kg"}),
            "--set bodies.ball.mas=3 kg: unknown key 'mas' in bodies.ball (did you mean 'mass'?)");
  EXPECT_EQ(OnlyError(kBase, {"bodies.bal.mass=3 kg"}),
            "--set bodies.bal.mass=3 kg: no body 'bal' in bodies (did you mean 'ball'?)");
  EXPECT_EQ(OnlyError(kBase, {"integrater.rtol=1e-6"}),
            "--set integrater.rtol=1e-6: unknown key 'integrater' in the top level (did you mean "
            "'integrator'?)");
  EXPECT_EQ(OnlyError(kBase, {"wind.steady_ned[3]=1"}),
            "--set wind.steady_ned[3]=1: index 3 is out of range: 'wind.steady_ned' has 3 "
            "elements");
  EXPECT_EQ(OnlyError(kBase, {"bodies.ball.mass.value=1"}),
            "--set bodies.ball.mass.value=1: 'bodies.ball.mass' is '2 kg', not a section: cannot "
            "set 'bodies.ball.mass.value'");
  EXPECT_EQ(OnlyError(kBase, {"wind.shear_ned[0]=1"}),
            "--set wind.shear_ned[0]=1: 'wind.shear_ned' is not in the scenario, so "
            "'wind.shear_ned[0]' cannot be set; set the whole list (--set 'wind.shear_ned=[...]')");
  EXPECT_EQ(OnlyError(kBase, {"mass"}), "--set mass: expected PATH=VALUE, got 'mass'");
  EXPECT_EQ(OnlyError(kBase, {"bodies..mass=1"}),
            "--set bodies..mass=1: bad path 'bodies..mass': expected a key name at character 8");
  // A valid path with a bad value is reported at the override, not at the file.
  EXPECT_EQ(OnlyError(kBase, {"bodies.ball.mass=-1 kg"}),
            "--set bodies.ball.mass=-1 kg: bodies.ball.mass: mass must be positive, got '-1 kg'");
  EXPECT_EQ(OnlyError(kBase, {"bodies.ball.inertia.zz=5"}),
            "--set bodies.ball.inertia.zz=5: bodies.ball.inertia: inertia violates the triangle "
            "inequality (need Ixx + Iyy >= Izz, Iyy + Izz >= Ixx, Izz + Ixx >= Iyy; got 1, 1, 5 "
            "kg*m^2)");
}

TEST(ScenarioErrors, NonPhysicalValues) {
  EXPECT_EQ(OnlyError(Replace(kBase, "rtol: 1e-9", "rtol: 0")),
            "test.yaml:11:9: integrator.rtol: must be positive");
  EXPECT_EQ(OnlyError(Replace(kBase, "    initial:",
                              "    aero:\n      reference: {area: 0 m^2}\n    initial:")),
            "test.yaml:7:25: bodies.ball.aero.reference.area: the reference area must be "
            "positive when aero is on, got 0 m^2");
  EXPECT_EQ(OnlyError(Replace(kBase, "    initial:",
                              "    aero:\n      coefficients: {CD: 0.1}\n    initial:")),
            "test.yaml:7:7: missing required key 'reference' in bodies.ball.aero");
  EXPECT_EQ(OnlyError(Replace(kBase, "name: t", "name: t\nstop_time: -1 s")),
            "test.yaml:2:12: stop_time: must be later than start_time (0 s)");
}

TEST(ScenarioErrors, AllErrorsOfAFileAreCollected) {
  std::string text = kBase;
  text = Replace(text, "mass: 2 kg", "mass: -2 kg");                 // line 4
  text = Replace(text, "zz: 1 kg*m^2", "zz: 3 kg*m^2");              // line 5
  text = Replace(text, "steady_ned: [0, 0, 0]", "steady_ned: [0]");  // line 9
  text = Replace(text, "rtol: 1e-9", "rtl: 1e-9");                   // line 11
  std::vector<std::string> e = Errors(text, {"bodies.bal.mass=1"});
  ASSERT_EQ(e.size(), 5u);
  // File order, then the overrides.
  EXPECT_EQ(e[0].rfind("test.yaml:4:11: bodies.ball.mass: mass must be positive", 0), 0u) << e[0];
  EXPECT_EQ(e[1].rfind("test.yaml:5:14: bodies.ball.inertia: inertia violates", 0), 0u) << e[1];
  EXPECT_EQ(e[2].rfind("test.yaml:9:15: wind.steady_ned: expected a list of 3", 0), 0u) << e[2];
  EXPECT_EQ(e[3], "test.yaml:11:3: unknown key 'rtl' in integrator (did you mean 'rtol'?)");
  EXPECT_EQ(e[4].rfind("--set bodies.bal.mass=1: no body 'bal'", 0), 0u) << e[4];
  try {
    LoadScenarioFromString(text, "test.yaml");
    FAIL();
  } catch (const LoadError& error) {
    // what() lists every error, one per line.
    const std::string what = error.what();
    EXPECT_EQ(std::count(what.begin(), what.end(), '\n'), 3);
  }
}

TEST(ScenarioErrors, SyntaxAndDuplicates) {
  EXPECT_EQ(OnlyError("bodies: [1, 2\n"),
            "test.yaml:2:1: YAML syntax error: end of sequence flow not found");
  EXPECT_EQ(OnlyError(Replace(kBase, "    mass: 2 kg\n", "    mass: 2 kg\n    mass: 3 kg\n")),
            "test.yaml:5:5: duplicate key 'mass' in bodies.ball (first at line 4)");
  EXPECT_EQ(OnlyError(Replace(kBase, "altitude: 1000 m", "latitude: 10 deg")),
            "test.yaml:7:17: bodies.ball.initial.latitude: 'latitude' needs a round Earth "
            "(earth.shape sphere or wgs84); on a flat Earth give position or altitude");
  try {
    LoadScenario("/nonexistent/x.yaml");
    FAIL();
  } catch (const LoadError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/x.yaml: cannot open the scenario file");
  }
}

TEST(ScenarioErrors, Events) {
  const std::string events =
      "events:\n"
      "  - {name: ground, channel: bal.altitude, threshold: 0 deg, direction: down}\n";
  std::vector<std::string> e = Errors(std::string(kBase) + events);
  ASSERT_EQ(e.size(), 3u);
  EXPECT_TRUE(Contains(e, "test.yaml:13:29: events[0].channel: no body 'bal' for channel "
                          "'bal.altitude' (did you mean 'ball'?)"));
  EXPECT_TRUE(Contains(e, "test.yaml:13:54: events[0].threshold: expected a length, got 'deg' "
                          "(angle)"));
  EXPECT_TRUE(Contains(e, "test.yaml:13:72: events[0].direction: unknown direction 'down' "
                          "(choose rising, falling, either)"));
}

}  // namespace
}  // namespace sepsim::io

namespace sepsim::io {
namespace {

// ------------------------------------------------------------------------ bytes and ranges
TEST(Utf8, WellFormedTextPassesAndEachKindOfFaultIsLocated) {
  EXPECT_FALSE(FindInvalidUtf8("plain ascii\nline two\n"));
  EXPECT_FALSE(FindInvalidUtf8("name: \xC3\xA9tage \xE2\x82\xAC \xF0\x9F\x9A\x80\n"));  // é € 🚀
  struct Case {
    std::string text;
    int line, column;
    unsigned char byte;
  };
  const Case cases[] = {
      {"a\nbc\xFF", 2, 3, 0xFF},                 // never valid
      {"\xC0\x80", 1, 1, 0xC0},                  // overlong NUL
      {"x\xE0\x80\x80", 1, 2, 0xE0},             // overlong 3-byte form
      {"\xED\xA0\x80", 1, 1, 0xED},              // a surrogate (U+D800)
      {"\xF4\x90\x80\x80", 1, 1, 0xF4},          // above U+10FFFF
      {"ok\n\xE2\x82", 2, 1, 0xE2},              // cut short by the end of the text
      {"\xC3(", 1, 1, 0xC3},                     // a lead byte without its continuation
  };
  for (const Case& c : cases) {
    const std::optional<Utf8Fault> f = FindInvalidUtf8(c.text);
    ASSERT_TRUE(f) << c.text;
    EXPECT_EQ(f->line, c.line) << c.text;
    EXPECT_EQ(f->column, c.column) << c.text;
    EXPECT_EQ(f->byte, c.byte) << c.text;
  }
  EXPECT_EQ((Utf8Fault{1, 1, 0xFF}.Message("a scenario file")),
            "invalid UTF-8 (byte 0xFF): a scenario file must be UTF-8 text");
}

TEST(ScenarioErrors, TextThatIsNotUtf8IsRefusedWhereItStands) {
  // A name with bytes that are not UTF-8 would reach summary.json, which must be UTF-8.
  EXPECT_EQ(OnlyError(Replace(kBase, "name: t\n", "name: t\xFF\xFE\n")),
            "test.yaml:1:8: invalid UTF-8 (byte 0xFF): a scenario file must be UTF-8 text");
  EXPECT_EQ(OnlyError(Replace(kBase, "  ball:\n", "  ba\xC3ll:\n")),
            "test.yaml:3:5: invalid UTF-8 (byte 0xC3): a scenario file must be UTF-8 text")
      << "a body name (a map key) too";
  const std::vector<std::string> e = Errors(kBase, {"name=t\xFF"});
  ASSERT_EQ(e.size(), 1u);
  EXPECT_NE(e[0].find("invalid UTF-8 (byte 0xFF): an override must be UTF-8 text"),
            std::string::npos)
      << e[0];
  EXPECT_EQ(e[0].rfind("--set name=t", 0), 0u) << e[0];
}

TEST(ScenarioErrors, AltitudeBeyondTheModelsIsRefused) {
  // 1e308 ft used to overflow the atmosphere's table index (a crash); anything past
  // 100,000 km is outside what the Earth, gravity and atmosphere models are for.
  const std::string flat = OnlyError(Replace(kBase, "altitude: 1000 m", "altitude: 1e308 ft"));
  EXPECT_EQ(flat.rfind("test.yaml:7:17: bodies.ball.initial.altitude: is above 100,000 km", 0), 0u)
      << flat;
  const std::string round = OnlyError(
      Replace(kBase, "altitude: 1000 m", "altitude: 2e8 m\nearth:\n  shape: sphere"));
  EXPECT_EQ(round.rfind("test.yaml:7:17: bodies.ball.initial.altitude: is above 100,000 km", 0),
            0u)
      << round;
  const std::string position =
      OnlyError(Replace(kBase, "altitude: 1000 m", "position: [0, 1e300 m, -1000 m]"));
  EXPECT_NE(position.find("bodies.ball.initial.position[1]: is beyond 100,000 km"),
            std::string::npos)
      << position;
  EXPECT_NO_THROW(LoadScenarioFromString(Replace(kBase, "altitude: 1000 m", "altitude: 99999 km"),
                                         "test.yaml"));
}

// Numbers inside their type but outside what the models can use are refused where they
// stand, with the range. Each of these ran before (a body of 1e300 kg, a step size that
// collapses, an output of 1e13 samples) and ended in a non-finite state, a failed step or
// a run that did not end.
TEST(ScenarioErrors, NumbersOutsideTheModelsRangeNameTheRange) {
  EXPECT_EQ(OnlyError(Replace(kBase, "mass: 2 kg", "mass: 1e300 kg")),
            "test.yaml:4:11: bodies.ball.mass: must be within [1e-06, 1e+10] kg (a body, "
            "from a milligram to ten Saturn Vs), got 1e+300 kg");
  // A huge moment was called "not positive definite": the tolerance scaled with it.
  EXPECT_EQ(OnlyError(Replace(kBase, "xx: 1 kg*m^2", "xx: 1e300 kg*m^2")),
            "test.yaml:5:19: bodies.ball.inertia.xx: must be within [1e-12, 1e+15] kg*m^2 (a "
            "body, from a gram to a launcher), got 1e+300 kg*m^2");
  EXPECT_NE(OnlyError(Replace(kBase, "rtol: 1e-9", "rtol: 1e-17"))
                .find("test.yaml:11:9: integrator.rtol: must be within [1e-14, 1)"),
            std::string::npos);
  EXPECT_NE(OnlyError(Replace(kBase, "rtol: 1e-9", "rtol: 1e-9\n  max_steps: 1e12"))
                .find("integrator.max_steps: must be within [1, 1000000000], got 1000000000000"),
            std::string::npos);
  EXPECT_NE(OnlyError(Replace(kBase, "rtol: 1e-9", "rtol: 1e-9\n  fixed_step: 1e-300 s"))
                .find("integrator.fixed_step: must be within [1e-09, 10000] s"),
            std::string::npos);
  EXPECT_NE(OnlyError(kBase + std::string("gravity:\n  g0: 1e300 m/s^2\n"))
                .find("test.yaml:13:7: gravity.g0: must be within [0, 1000] m/s^2 (Earth 9.80665)"),
            std::string::npos);
  EXPECT_NE(OnlyError(kBase + std::string("earth:\n  shape: sphere\n  mu: 1e300\n"))
                .find("earth.mu: must be within [1000, 1e+18] m^3/s^2"),
            std::string::npos);
  EXPECT_NE(OnlyError(Replace(kBase, "altitude: 1000 m", "altitude: 1000 m\n      rates: {q: 1e300 deg/s}"))
                .find("bodies.ball.initial.rates.q: must be within [-10000, 10000] rad/s"),
            std::string::npos);
  EXPECT_NE(OnlyError(Replace(kBase, "steady_ned: [0, 0, 0]", "steady_ned: [0, 1e300, 0]"))
                .find("wind.steady_ned[1]: must be within [-1000, 1000] m/s"),
            std::string::npos);
  // Output samples: the interval where it is written, else the stop time that asks for them.
  EXPECT_NE(OnlyError(kBase + std::string("output:\n  interval: 1e-9 s\n"))
                .find("test.yaml:13:13: output.interval: at most 10000000 output samples: "
                      "output.interval must be at least (stop_time - start_time)/10000000 = 3e-06 s"),
            std::string::npos);
  EXPECT_NE(OnlyError(kBase + std::string("stop_time: 1e8 s\n"))
                .find("test.yaml:12:12: stop_time: at most 10000000 output samples"),
            std::string::npos);
  EXPECT_NE(OnlyError(kBase + std::string("stop_time: 1e300 s\n"))
                .find("stop_time: must be within [-1000000000, 1000000000] s"),
            std::string::npos);
  // The limits are far from any real case: a launcher-sized body loads.
  EXPECT_NO_THROW(LoadScenarioFromString(
      Replace(Replace(kBase, "mass: 2 kg", "mass: 3e6 kg"), "xx: 1 kg*m^2, yy: 1 kg*m^2, zz: 1 kg*m^2",
              "xx: 1e7 kg*m^2, yy: 1e9 kg*m^2, zz: 1e9 kg*m^2"),
      "test.yaml"));
}

// Overrides that create sections and then write under them again: each lookup walks
// the tree the previous override built (found by the fuzzer: the second lookup crashed).
TEST(Overrides, RepeatedWritesUnderCreatedSectionsKeepTheTreeWhole) {
  YAML::Node root = YAML::Load("x: 1\ny: {z: 1}");
  ApplyOverride(root, "a.b.c", "1");
  ApplyOverride(root, "a.b.c", "2");
  ApplyOverride(root, "a.b.d.e", "3");
  ApplyOverride(root, "a.b.d.e", "4");
  ApplyOverride(root, "y.w.q", "5");
  EXPECT_EQ(root["a"]["b"]["c"].as<int>(), 2);
  EXPECT_EQ(root["a"]["b"]["d"]["e"].as<int>(), 4);
  EXPECT_EQ(root["y"]["z"].as<int>(), 1);
  EXPECT_EQ(root["y"]["w"]["q"].as<int>(), 5);
  EXPECT_EQ(root["x"].as<int>(), 1);
  // Through the scenario reader: an unknown section set twice is one located error.
  try {
    LoadScenarioFromString("name: t\nstop_time: 1 s\nbodies: []\n", "t.yaml",
                           {"odies.aux.inertia={xx: 1}", "odies.aux.inertia={xx: 2}"});
    FAIL() << "expected an error";
  } catch (const LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("odies"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sepsim::io
