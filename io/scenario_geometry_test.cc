// bodies.<b>.geometry and clearance: parsing, units, errors with
// file:line:column, and the resolved JSON round trip.
#include "io/scenario_geometry.h"

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "io/scenario.h"
#include "sim/dynamics/model.h"

namespace sepsim::io {
namespace {

constexpr double kFt = 0.3048;
constexpr double kDeg = M_PI / 180.0;

// Line numbers matter for the error tests.
const char* kScenario =
    "name: g\n"                                                                          // 1
    "bodies:\n"                                                                          // 2
    "  core:\n"                                                                          // 3
    "    mass: 1000 kg\n"                                                                // 4
    "    inertia: {xx: 1 kg*m^2, yy: 1 kg*m^2, zz: 1 kg*m^2}\n"                          // 5
    "    cg: [100 ft, 0 ft, 50 ft]\n"                                                    // 6
    "    geometry:\n"                                                                    // 7
    "      coordinates: reference\n"                                                     // 8
    "      outline:\n"                                                                   // 9
    "        - {name: body, capsule: {from: [60 ft, 0 ft, 50 ft], to: [140 ft, 0 ft, 50 ft], radius: 8 ft}}\n"  // 10
    "        - {name: nose, cone: {from: [60 ft, 0 ft, 50 ft], to: [40 ft, 0 ft, 50 ft], radius_from: 8 ft}}\n"  // 11
    "        - {name: wing, box: {center: [120 ft, 0 ft, 45 ft], half_extents: [10 ft, 30 ft, 1 ft], rounding: 0.5 ft, euler: {yaw: 5 deg}}}\n"  // 12
    "      clearance_points:\n"                                                          // 13
    "        - {name: tail, position: [145 ft, 0 ft, 60 ft]}\n"                          // 14
    "      plumes:\n"                                                                    // 15
    "        - {name: main, exit: [145 ft, 0 ft, 50 ft], direction: [1, 0, 0], exit_radius: 3 ft, half_angle: 12 deg, length: 200 ft}\n"  // 16
    "      pilot_stations:\n"                                                            // 17
    "        - {name: cdr, position: [50 ft, -1 ft, 55 ft]}\n"                           // 18
    "  aux:\n"                                                                           // 19
    "    mass: 100 kg\n"                                                                 // 20
    "    inertia: {xx: 1 kg*m^2, yy: 1 kg*m^2, zz: 1 kg*m^2}\n"                          // 21
    "    initial: {position: [0 m, 20 m, 0 m]}\n"                                        // 22
    "    geometry:\n"                                                                    // 23
    "      outline:\n"                                                                   // 24
    "        - {ellipsoid: {center: [0, 0, 0], semi_axes: [10 ft, 3 ft, 3 ft]}}\n"       // 25
    "        - {sphere: {center: [12 ft, 0, 0], radius: 1 ft}}\n"                        // 26
    "clearance:\n"                                                                       // 27
    "  recontact: {stop: true}\n";                                                       // 28

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string AllErrors(const std::string& text) {
  try {
    LoadScenarioFromString(text, "g.yaml");
  } catch (const LoadError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected errors";
  return "";
}

TEST(ScenarioGeometry, ReadsShapesInUnitsAndConvertsReferenceCoordinates) {
  const sim::Problem p = LoadScenarioFromString(kScenario, "g.yaml");
  ASSERT_EQ(p.bodies.size(), 2u);
  const sim::GeometryProblem& g = p.bodies[0].geometry;
  EXPECT_EQ(g.coordinates, sim::GeometryProblem::Coordinates::kReference);
  ASSERT_EQ(g.shapes.outline.primitives.size(), 3u);
  const auto& cap = g.shapes.outline.primitives[0];
  EXPECT_EQ(cap.kind, sim::PrimitiveProblem::Kind::kCapsule);
  EXPECT_NEAR(cap.radius, 8 * kFt, 1e-15);
  EXPECT_NEAR(cap.end1_B[0], 140 * kFt, 1e-12);
  const auto& cone = g.shapes.outline.primitives[1];
  EXPECT_EQ(cone.kind, sim::PrimitiveProblem::Kind::kFrustum);
  EXPECT_EQ(cone.radius1, 0.0);
  EXPECT_NEAR(g.shapes.outline.primitives[2].euler[2], 5 * kDeg, 1e-15);
  EXPECT_NEAR(g.shapes.plumes[0].half_angle, 12 * kDeg, 1e-15);
  EXPECT_TRUE(p.clearance.defaults);
  EXPECT_TRUE(p.clearance.stop_on_recontact);
  // BuildModel converts to body axes with the cg: x = −(STA − STA_cg), z = −(WL − WL_cg).
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  const sim::BodyGeometryModel& bg = m.geometry.bodies[0];
  EXPECT_NEAR(bg.outline.primitives[0].p0_B.x(), 40 * kFt, 1e-12);   // STA 60 → 40 ft forward
  EXPECT_NEAR(bg.outline.primitives[0].p1_B.x(), -40 * kFt, 1e-12);
  EXPECT_NEAR(bg.points[0].p_B.z(), -10 * kFt, 1e-12);               // WL 60: 10 ft up
  EXPECT_NEAR(bg.stations[0].p_B.x(), 50 * kFt, 1e-12);
  EXPECT_NEAR(bg.stations[0].p_B.y(), -1 * kFt, 1e-12);
  // Default monitors: the pair, the tail point to aux, the plume to aux (aux has no points).
  std::vector<std::string> names;
  for (const auto& mon : m.geometry.monitors) names.push_back(mon.channel);
  EXPECT_EQ(names, (std::vector<std::string>{"core.aux.clearance", "core.tail.aux.clearance",
                                              "core.main.aux.plume_clearance"}));
  ASSERT_EQ(m.events.size(), 1u);
  EXPECT_EQ(m.events[0].name, "recontact.core.aux");
  EXPECT_TRUE(m.events[0].stop);
}

TEST(ScenarioGeometry, ResolvedJsonLoadsToTheSameGeometry) {
  const sim::Problem p = LoadScenarioFromString(kScenario, "g.yaml");
  const std::string json = ResolvedScenarioJson(p);
  const sim::Problem q = LoadScenarioFromString(json, "resolved.json");
  EXPECT_EQ(GeometryJson(q.bodies[0].geometry).dump(), GeometryJson(p.bodies[0].geometry).dump());
  EXPECT_EQ(GeometryJson(q.bodies[1].geometry).dump(), GeometryJson(p.bodies[1].geometry).dump());
  EXPECT_EQ(ClearanceJson(q.clearance).dump(), ClearanceJson(p.clearance).dump());
}

TEST(ScenarioGeometry, ExplicitMonitorsReplaceTheDefaults) {
  const std::string text = Replace(kScenario, "  recontact: {stop: true}\n",
                                   "  points: [{body: core, point: tail, other: aux}]\n");
  const sim::Problem p = LoadScenarioFromString(text, "g.yaml");
  EXPECT_FALSE(p.clearance.defaults);
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  ASSERT_EQ(m.geometry.monitors.size(), 1u);
  EXPECT_EQ(m.geometry.monitors[0].channel, "core.tail.aux.clearance");
  EXPECT_TRUE(m.events.empty());  // recontact events are on pairs only
}

TEST(ScenarioGeometry, ErrorsNameFileLineAndColumn) {
  // A negative radius (line 10).
  std::string e = AllErrors(Replace(kScenario, "radius: 8 ft}}", "radius: -8 ft}}"));
  EXPECT_NE(e.find("g.yaml:10:"), std::string::npos) << e;
  EXPECT_NE(e.find("bodies.core.geometry.outline[0]"), std::string::npos) << e;
  // Two kinds in one element (line 26).
  e = AllErrors(Replace(kScenario, "{sphere: {center: [12 ft, 0, 0], radius: 1 ft}}",
                        "{sphere: {center: [12 ft, 0, 0], radius: 1 ft}, box: {center: [0, 0, 0], half_extents: [1, 1, 1]}}"));
  EXPECT_NE(e.find("g.yaml:26:"), std::string::npos) << e;
  EXPECT_NE(e.find("exactly one of"), std::string::npos) << e;
  // A length where an angle is expected (line 16).
  e = AllErrors(Replace(kScenario, "half_angle: 12 deg", "half_angle: 12 ft"));
  EXPECT_NE(e.find("g.yaml:16:"), std::string::npos) << e;
  // A plume half-angle out of range (line 16).
  e = AllErrors(Replace(kScenario, "half_angle: 12 deg", "half_angle: 95 deg"));
  EXPECT_NE(e.find("g.yaml:16:"), std::string::npos) << e;
  // Unknown body and unknown point in clearance: (line 28).
  e = AllErrors(Replace(kScenario, "  recontact: {stop: true}\n",
                        "  points: [{body: core, point: nose_tip, other: orbiter}]\n"));
  EXPECT_NE(e.find("g.yaml:28:"), std::string::npos) << e;
  EXPECT_NE(e.find("no body 'orbiter'"), std::string::npos) << e;
  // A duplicate name (line 14 repeats 'body' of line 10).
  e = AllErrors(Replace(kScenario, "{name: tail,", "{name: body,"));
  EXPECT_NE(e.find("g.yaml:14:"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate name 'body'"), std::string::npos) << e;
  // Two errors in different elements are both reported (lines 10 and 16).
  e = AllErrors(Replace(Replace(kScenario, "radius: 8 ft}}", "radius: -8 ft}}"), "length: 200 ft",
                        "length: 0 ft"));
  EXPECT_NE(e.find("g.yaml:10:"), std::string::npos) << e;
  EXPECT_NE(e.find("g.yaml:16:"), std::string::npos) << e;
  // An unknown key inside a primitive (line 26).
  e = AllErrors(Replace(kScenario, "radius: 1 ft}}", "radius: 1 ft, colour: red}}"));
  EXPECT_NE(e.find("g.yaml:26:"), std::string::npos) << e;
  EXPECT_NE(e.find("colour"), std::string::npos) << e;
}


// The growing, per-engine, pushing plume: its keys in units, the resolved JSON round trip,
// the impingement channels, and its errors at the plume's line (16).
TEST(ScenarioGeometry, PlumeBoundaryEngineAndImpingementKeys) {
  const std::string plume =
      "{name: main, engine: 0, exit: [145 ft, 0 ft, 50 ft], direction: [1, 0, 0], exit_radius: 3 ft, "
      "length: 200 ft, boundary: {model: prandtl_meyer, exit_mach: 4.7, exit_pressure: 2.7 psi, "
      "gamma: 1.25, nozzle_half_angle: 5 deg}, impingement: {rings: 4, sectors: 8}}";
  const std::string engines =
      "    engines:\n      - {position: [140 ft, 0 ft, 50 ft], direction: [1, 0, 0], vacuum_thrust: 1000 lbf}\n"
      "    geometry:\n";
  std::string text = Replace(kScenario, "{name: main, exit: [145 ft, 0 ft, 50 ft], direction: [1, 0, 0], "
                                        "exit_radius: 3 ft, half_angle: 12 deg, length: 200 ft}", plume);
  text = Replace(text, "    geometry:\n", engines);  // the core's; its lines move down by 2
  const sim::Problem p = LoadScenarioFromString(text, "g.yaml");
  const sim::PlumeProblem& pp = p.bodies[0].geometry.shapes.plumes[0];
  EXPECT_EQ(pp.engine, 0);
  EXPECT_EQ(pp.boundary.model, sim::PlumeBoundaryProblem::Model::kPrandtlMeyer);
  EXPECT_EQ(pp.boundary.exit_mach, 4.7);
  EXPECT_NEAR(pp.boundary.exit_pressure, 2.7 * 6894.757293168361, 1e-9);
  EXPECT_EQ(pp.boundary.gamma, 1.25);
  EXPECT_NEAR(pp.boundary.nozzle_half_angle, 5 * kDeg, 1e-15);
  EXPECT_NEAR(pp.boundary.max_half_angle, 80 * kDeg, 1e-15);
  EXPECT_TRUE(pp.impingement.enabled);
  EXPECT_EQ(pp.impingement.rings, 4);
  EXPECT_EQ(pp.impingement.sectors, 8);
  const sim::Problem q = LoadScenarioFromString(ResolvedScenarioJson(p), "resolved.json");
  EXPECT_EQ(GeometryJson(q.bodies[0].geometry).dump(), GeometryJson(p.bodies[0].geometry).dump());
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  ASSERT_EQ(m.geometry.impingements.size(), 1u);
  EXPECT_EQ(m.geometry.impingements[0].channel, "core.main.aux");
  EXPECT_TRUE(m.geometry.bodies[0].plumes[0].varies);
  // A bool is enough to turn it on; the fixed cone is the default and keeps its keys.
  const sim::Problem b = LoadScenarioFromString(Replace(text, "impingement: {rings: 4, sectors: 8}", "impingement: true"), "g.yaml");
  EXPECT_TRUE(b.bodies[0].geometry.shapes.plumes[0].impingement.enabled);
  const sim::Problem d = LoadScenarioFromString(kScenario, "g.yaml");
  EXPECT_FALSE(d.bodies[0].geometry.shapes.plumes[0].impingement.enabled);
  EXPECT_EQ(d.bodies[0].geometry.shapes.plumes[0].boundary.model, sim::PlumeBoundaryProblem::Model::kFixedCone);
  // Errors, at the plume's line (16 + 2 engine lines).
  std::string e = AllErrors(Replace(text, "exit_mach: 4.7", "exit_mach: 0.8"));
  EXPECT_NE(e.find("g.yaml:18:"), std::string::npos) << e;
  EXPECT_NE(e.find("exit Mach"), std::string::npos) << e;
  e = AllErrors(Replace(text, "engine: 0", "engine: 1"));
  EXPECT_NE(e.find("g.yaml:18:"), std::string::npos) << e;
  EXPECT_NE(e.find("engine 1 does not exist"), std::string::npos) << e;
  e = AllErrors(Replace(text, "exit_pressure: 2.7 psi", "exit_pressure: 2.7 ft"));
  EXPECT_NE(e.find("g.yaml:18:"), std::string::npos) << e;
  e = AllErrors(Replace(text, "model: prandtl_meyer", "model: prandtl"));
  EXPECT_NE(e.find("g.yaml:18:"), std::string::npos) << e;
  e = AllErrors(Replace(text, ", exit_pressure: 2.7 psi", ""));
  EXPECT_NE(e.find("exit_pressure"), std::string::npos) << e;
  // The fixed cone still needs its half-angle.
  e = AllErrors(Replace(kScenario, "half_angle: 12 deg, ", ""));
  EXPECT_NE(e.find("half_angle"), std::string::npos) << e;
}

}  // namespace
}  // namespace sepsim::io
