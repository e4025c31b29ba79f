// Faults that end in a report, through the command-line binary: a table lookup beyond its
// range (each out-of-range policy), a DAVE-ML model that divides by zero, a step budget
// exhausted, an inertia no body can have, a step size that collapses at a pole of the
// model, a state that overflows, a linkage driven to its dead point, and, in a Monte Carlo
// study, dispersed masses that are not positive and dispersed empty inertias that turn the
// inertia indefinite as the tank drains (the sample replayed as a run too). A failed run
// must exit 1 with status `failed` in summary.json, a message that says what failed, where
// (body, quantity) and when, and the outputs up to that point; a Monte Carlo study must
// record each such sample as a failed row and finish.
//
// The scenario: a ball dropped from 30,000 ft over a non-rotating WGS-84 Earth (US 1976),
// whose drag is given by a table or a DAVE-ML model written here.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "testing/scenario_support.h"

namespace sepsim {
namespace {

namespace fs = std::filesystem;

fs::path TempRoot() {
  return fs::temp_directory_path() / ("sepsim_fault_reports_test_" + std::to_string(::getpid()));
}

class RemoveTempRoot : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(TempRoot()); }
};
::testing::Environment* const kRemoveTempRoot = ::testing::AddGlobalTestEnvironment(new RemoveTempRoot);

fs::path TempDir(const std::string& name) {
  const fs::path dir = TempRoot() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void Write(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

struct CliRun {
  int exit_code = -1;
  std::string stderr_text;
};

CliRun Sepsim(const std::string& args, const fs::path& dir) {
  const fs::path err = dir / "stderr.txt";
  const std::string command =
      testing::SepsimBinary().string() + " " + args + " > /dev/null 2> " + err.string();
  const int status = std::system(command.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.stderr_text = testing::ReadBytes(err);
  return r;
}

// The ball's scenario with `aero` as its aerodynamics block.
std::string Scenario(const std::string& aero) {
  return R"(name: fault_drop
earth: {shape: wgs84, rotating: false}
gravity: {model: j2}
atmosphere: {model: us1976}
bodies:
  ball:
    mass: 1 slug
    inertia: {xx: 3.6 slug*ft^2, yy: 3.6 slug*ft^2, zz: 3.6 slug*ft^2}
    cg: [0 ft, 0 ft, 0 ft]
    aero: )" + aero + R"(
    initial:
      latitude: 0 deg
      longitude: 0 deg
      altitude: 30000 ft
      velocity_ned: [0 ft/s, 0 ft/s, 0 ft/s]
      euler: {roll: 0 deg, pitch: 0 deg, yaw: 0 deg}
      rates: {p: 0 deg/s, q: 0 deg/s, r: 0 deg/s}
stop_time: 40 s
output: {interval: 0.5 s}
)";
}

const char kReference[] = "reference: {area: 0.1963495 ft^2, span: 0.5 ft, chord: 0.5 ft}";

// Drag defined only up to Mach 0.3 (the ball passes it at about 8 s).
std::string Table(const std::string& policy) {
  return R"(format: sepsim-table 1
name: "fault"
description: "drag known only up to Mach 0.3"
provenance: {source: "fault_reports_test", method: "written by hand"}
interpolation: linear
out_of_range: )" + policy + R"(
axes:
  - {name: mach, units: nd, breakpoints: [0, 0.3]}
outputs:
  - {name: CD, units: nd, values: [0.1, 0.1]}
)";
}

// CD = 0.1 / (altitude > 8000 m): infinite below 8,000 m.
const char kDividingModel[] = R"(<?xml version="1.0"?>
<DAVEfunc xmlns="http://daveml.org/2010/DAVEML">
  <fileHeader name="divide"><author name="fault_reports_test"/><fileCreationDate date="2026-01-01"/></fileHeader>
  <variableDef name="altitude" varID="altitudeMSL" units="m"><isInput/></variableDef>
  <variableDef name="cd" varID="totalCoefficientOfDrag" units="nd">
    <calculation><math xmlns="http://www.w3.org/1998/Math/MathML">
      <apply><divide/><cn>0.1</cn><apply><gt/><ci>altitudeMSL</ci><cn>8000</cn></apply></apply>
    </math></calculation>
    <isOutput/>
  </variableDef>
</DAVEfunc>
)";

nlohmann::json Summary(const fs::path& out) {
  std::ifstream in(out / "summary.json");
  return nlohmann::json::parse(in);
}

// Times of the history rows (first column).
std::vector<double> HistoryTimes(const fs::path& out) {
  std::ifstream in(out / "history.csv");
  std::string line;
  std::vector<double> t;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 't') continue;
    t.push_back(std::stod(line.substr(0, line.find(','))));
  }
  return t;
}

// The time the message names ("... at t = 7.9 s ..."); NaN when it names none.
double MessageTime(const std::string& message) {
  const size_t at = message.find(" at t = ");
  return at == std::string::npos ? std::nan("") : std::stod(message.substr(at + 8));
}

// A failed run: exit 1, the failure said on stderr, status and message in the summary,
// and the history up to the last accepted step.
void ExpectFailedWithOutputs(const CliRun& r, const fs::path& out, const nlohmann::json& s) {
  EXPECT_EQ(r.exit_code, 1) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("run failed: "), std::string::npos) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("outputs up to the failure are in"), std::string::npos) << r.stderr_text;
  EXPECT_EQ(s["status"], "failed");
  const std::vector<double> t = HistoryTimes(out);
  ASSERT_GE(t.size(), 2u);
  EXPECT_EQ(t.front(), 0.0);
  EXPECT_LE(t.back(), s["final_time_s"].get<double>() + 1e-9);
  EXPECT_TRUE(fs::exists(out / "resolved.json"));
}

TEST(FaultReports, TableBeyondItsRangeFailsWithBodyAxisAndTimeUnderError) {
  const fs::path dir = TempDir("table_error");
  Write(dir / "table.yaml", Table("error"));
  Write(dir / "drop.yaml", Scenario("{model: table, file: table.yaml, " + std::string(kReference) + "}"));
  const CliRun r = Sepsim("run " + (dir / "drop.yaml").string() + " -o " + (dir / "out").string(), dir);
  const nlohmann::json s = Summary(dir / "out");
  ExpectFailedWithOutputs(r, dir / "out", s);
  const std::string m = s["message"];
  EXPECT_NE(m.find("body 'ball' aerodynamics"), std::string::npos) << m;
  EXPECT_NE(m.find("axis 'mach'"), std::string::npos) << m;
  EXPECT_NE(m.find("outside [0, 0.3]"), std::string::npos) << m;
  // Mach 0.3 (≈ 91 m/s at 9 km) after about 9.3 s of free fall; drag (CD 0.1 on a 3 in
  // ball of 1 slug) delays it a little. The failing evaluation is inside the step that
  // crosses it, so the time is bracketed, not exact.
  const double t = MessageTime(m);
  EXPECT_GT(t, 7.0) << m;
  EXPECT_LT(t, 11.0) << m;
  EXPECT_GT(HistoryTimes(dir / "out").back(), 6.0);
}

TEST(FaultReports, TableBeyondItsRangeIsClampedWithOneWarningUnderClamp) {
  const fs::path dir = TempDir("table_clamp");
  Write(dir / "table.yaml", Table("clamp"));
  Write(dir / "drop.yaml", Scenario("{model: table, file: table.yaml, " + std::string(kReference) + "}"));
  const CliRun r = Sepsim("run " + (dir / "drop.yaml").string() + " -o " + (dir / "out").string(), dir);
  EXPECT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_EQ(Summary(dir / "out")["status"], "reached_end");
  EXPECT_DOUBLE_EQ(HistoryTimes(dir / "out").back(), 40.0);
}

TEST(FaultReports, DavemlDivisionByZeroFailsWithTheStateAndTime) {
  const fs::path dir = TempDir("daveml");
  Write(dir / "divide.dml", kDividingModel);
  Write(dir / "drop.yaml", Scenario("{model: daveml, file: divide.dml, " + std::string(kReference) + "}"));
  const CliRun r = Sepsim("run " + (dir / "drop.yaml").string() + " -o " + (dir / "out").string(), dir);
  const nlohmann::json s = Summary(dir / "out");
  ExpectFailedWithOutputs(r, dir / "out", s);
  const std::string m = s["message"];
  EXPECT_NE(m.find("non-finite derivative of ball."), std::string::npos) << m;
  // The ball falls 1,144 m to 8,000 m: 15.3 s in vacuum, a little more with drag (its
  // terminal speed at 8 km is about 240 m/s against 150 m/s reached). Bracketed, as above.
  const double t = MessageTime(m);
  EXPECT_GT(t, 15.2) << m;
  EXPECT_LT(t, 18.0) << m;
  EXPECT_GT(HistoryTimes(dir / "out").back(), 13.0);
}

TEST(FaultReports, StepBudgetExhaustedFailsWithTheCountAndTime) {
  const fs::path dir = TempDir("steps");
  Write(dir / "table.yaml", Table("clamp"));
  Write(dir / "drop.yaml", Scenario("{model: table, file: table.yaml, " + std::string(kReference) + "}"));
  const CliRun r = Sepsim("run " + (dir / "drop.yaml").string() + " --set integrator.max_steps=10 -o " +
                           (dir / "out").string(),
                       dir);
  const nlohmann::json s = Summary(dir / "out");
  ExpectFailedWithOutputs(r, dir / "out", s);
  const std::string m = s["message"];
  EXPECT_EQ(m.rfind("too many steps (10) at t = ", 0), 0u) << m;
  EXPECT_GT(MessageTime(m), 0.0) << m;
}

TEST(FaultReports, InertiaNoBodyCanHaveIsRefusedBeforeTheRun) {
  const fs::path dir = TempDir("inertia");
  Write(dir / "table.yaml", Table("clamp"));
  Write(dir / "drop.yaml", Scenario("{model: table, file: table.yaml, " + std::string(kReference) + "}"));
  const CliRun r = Sepsim("run " + (dir / "drop.yaml").string() + " --set 'bodies.ball.inertia.xx=10 slug*ft^2' -o " +
                           (dir / "out").string(),
                       dir);
  EXPECT_EQ(r.exit_code, 2) << r.stderr_text;
  EXPECT_NE(r.stderr_text.find("bodies.ball.inertia: inertia violates the triangle inequality"),
            std::string::npos)
      << r.stderr_text;
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

TEST(FaultReports, MonteCarloRecordsNonPositiveDispersedMassesAsFailedRowsAndFinishes) {
  const fs::path dir = TempDir("montecarlo");
  Write(dir / "table.yaml", Table("clamp"));
  Write(dir / "drop.yaml", Scenario("{model: table, file: table.yaml, " + std::string(kReference) + "}"));
  // 1 slug ± 1 slug (1σ): about one sample in six has a mass ≤ 0.
  Write(dir / "study.yaml", R"(scenario: drop.yaml
set: ["stop_time=5 s"]
seed: 7
samples: 60
dispersions:
  bodies.ball.mass: {normal: {mean_delta: 0 slug, sigma: 1 slug}}
)");
  const CliRun r = Sepsim("montecarlo " + (dir / "study.yaml").string() + " --threads 2 --out " +
                           (dir / "mc").string(),
                       dir);
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  std::ifstream table(dir / "mc" / "samples.csv");
  std::string line;
  std::getline(table, line);  // header
  int rows = 0, failed = 0;
  while (std::getline(table, line)) {
    ++rows;
    if (line.find(",failed,") != std::string::npos) {
      ++failed;
      EXPECT_NE(line.find("mass"), std::string::npos) << line;
      EXPECT_NE(line.find("is not positive"), std::string::npos) << line;
    }
  }
  EXPECT_EQ(rows, 60);
  EXPECT_GT(failed, 0);
  EXPECT_LT(failed, 30);
  std::ifstream stats_in(dir / "mc" / "statistics.json");
  const nlohmann::json stats = nlohmann::json::parse(stats_in);
  EXPECT_EQ(stats["failed"], failed);
  EXPECT_EQ(stats["ok"], 60 - failed);
}

// CD = −100 / (altitude − 8000 m): a thrust along the velocity that grows without bound as
// the ball falls towards 8,000 m. With s = h − 8000 m the speed grows like a power of 1/s
// and s reaches 0 in finite time: the solution blows up, the step size collapses.
const char kPoleModel[] = R"(<?xml version="1.0"?>
<DAVEfunc xmlns="http://daveml.org/2010/DAVEML">
  <fileHeader name="pole"><author name="fault_reports_test"/><fileCreationDate date="2026-01-01"/></fileHeader>
  <variableDef name="altitude" varID="altitudeMSL" units="m"><isInput/></variableDef>
  <variableDef name="cd" varID="totalCoefficientOfDrag" units="nd">
    <calculation><math xmlns="http://www.w3.org/1998/Math/MathML">
      <apply><divide/><cn>-100</cn><apply><minus/><ci>altitudeMSL</ci><cn>8000</cn></apply></apply>
    </math></calculation>
    <isOutput/>
  </variableDef>
</DAVEfunc>
)";

// The number after `key` in the message (NaN when absent).
double NumberAfter(const std::string& message, const std::string& key) {
  const size_t at = message.find(key);
  return at == std::string::npos ? std::nan("") : std::stod(message.substr(at + key.size()));
}

TEST(FaultReports, StepSizeCollapseAtAPoleOfTheModelFailsNamingTheStateAndTime) {
  const fs::path dir = TempDir("pole");
  Write(dir / "pole.dml", kPoleModel);
  Write(dir / "drop.yaml", Scenario("{model: daveml, file: pole.dml, " + std::string(kReference) + "}"));
  const CliRun r = Sepsim("run " + (dir / "drop.yaml").string() + " -o " + (dir / "out").string(), dir);
  const nlohmann::json s = Summary(dir / "out");
  ExpectFailedWithOutputs(r, dir / "out", s);
  const std::string m = s["message"];
  EXPECT_EQ(m.rfind("step size underflow at t = ", 0), 0u) << m;
  EXPECT_NE(m.find("min_step = 1e-12 s"), std::string::npos) << m;
  // The component whose error stopped the step: the ball's velocity along the vertical
  // (ECEF x at latitude 0, longitude 0).
  EXPECT_NE(m.find("largest error estimate in ball.vx"), std::string::npos) << m;
  // The pole is reached before the vacuum fall time to 8,000 m (15.3 s: the model pushes
  // the ball down) and after 11.7 s: the thrust is (v / 150 m/s)² · 738 m²/s² / (h − 8000 m),
  // below 2.5 m/s² (0.25 g) above 8,300 m, so with at most 1.25 g the ball needs
  // √(2 · 844 m / 12.3 m/s²) = 11.7 s to fall from 9,144 m to 8,300 m.
  const double t = MessageTime(m);
  EXPECT_GT(t, 11.7) << m;
  EXPECT_LT(t, 15.3) << m;
  EXPECT_NEAR(s["final_time_s"].get<double>(), t, 1e-6) << m;
  EXPECT_GT(HistoryTimes(dir / "out").back(), 11.0);
}

TEST(FaultReports, StepSizeCollapseUnderCvodeNamesTheStateAndTime) {
  // The same pole flown by CVODE (Adams, its own error test): it also fails between the
  // bounds above, and its message names the component of its largest weighted local error
  // estimate — the vertical velocity again.
  const fs::path dir = TempDir("pole_cvode");
  Write(dir / "pole.dml", kPoleModel);
  Write(dir / "drop.yaml", Scenario("{model: daveml, file: pole.dml, " + std::string(kReference) + "}"));
  const CliRun r = Sepsim("run " + (dir / "drop.yaml").string() + " --set integrator.method=cvode -o " +
                              (dir / "out").string(),
                          dir);
  const nlohmann::json s = Summary(dir / "out");
  ExpectFailedWithOutputs(r, dir / "out", s);
  const std::string m = s["message"];
  EXPECT_NE(m.find("CVODE"), std::string::npos) << m;
  EXPECT_NE(m.find("largest error estimate in ball.vx"), std::string::npos) << m;
  const double t = MessageTime(m);
  EXPECT_GT(t, 11.7) << m;
  EXPECT_LT(t, 15.3) << m;
}

// CD = [h < 8000 m] · 1e307 / (q̄ + 1 Pa) on a 14.59 m² reference: a drag of 1.46e308 N
// (finite) on a ball of 1.459 kg below 8,000 m, an acceleration of 1e308 m/s².
const char kOverflowModel[] = R"(<?xml version="1.0"?>
<DAVEfunc xmlns="http://daveml.org/2010/DAVEML">
  <fileHeader name="overflow"><author name="fault_reports_test"/><fileCreationDate date="2026-01-01"/></fileHeader>
  <variableDef name="altitude" varID="altitudeMSL" units="m"><isInput/></variableDef>
  <variableDef name="qbar" varID="dynamicPressure" units="Pa"><isInput/></variableDef>
  <variableDef name="cd" varID="totalCoefficientOfDrag" units="nd">
    <calculation><math xmlns="http://www.w3.org/1998/Math/MathML">
      <apply><times/>
        <apply><lt/><ci>altitudeMSL</ci><cn>8000</cn></apply>
        <apply><divide/><cn>1e307</cn><apply><plus/><ci>dynamicPressure</ci><cn>1</cn></apply></apply>
      </apply>
    </math></calculation>
    <isOutput/>
  </variableDef>
</DAVEfunc>
)";

TEST(FaultReports, NonFiniteStateFailsNamingTheStateAndTime) {
  const fs::path dir = TempDir("overflow");
  Write(dir / "over.dml", kOverflowModel);
  std::string scenario =
      Scenario("{model: daveml, file: over.dml, reference: {area: 14.59 m^2, span: 0.5 ft, chord: 0.5 ft}}");
  scenario.replace(scenario.find("mass: 1 slug"), 12, "mass: 1.459 kg");
  Write(dir / "drop.yaml", scenario);
  // RK4 with 10 s steps. Step 10 s → 20 s: the ball is at 8,654 m falling at 98 m/s; the
  // second stage (t = 15 s, x + 5 s · k1) is at 8,164 m, the third (x + 5 s · k2, 147 m/s)
  // at 7,919 m, below 8,000 m: its acceleration is 1e308 m/s², and the fourth stage's
  // state x + 10 s · k3 has a speed of 1e309 m/s, beyond a double: at t = 20 s.
  const CliRun r = Sepsim("run " + (dir / "drop.yaml").string() +
                              " --set integrator.method=rk4 --set 'integrator.fixed_step=10 s' -o " +
                              (dir / "out").string(),
                          dir);
  const nlohmann::json s = Summary(dir / "out");
  ExpectFailedWithOutputs(r, dir / "out", s);
  const std::string m = s["message"];
  EXPECT_EQ(m, "non-finite state ball.vx at t = 20 s") << m;
  EXPECT_DOUBLE_EQ(s["final_time_s"].get<double>(), 10.0);  // the last accepted step
  EXPECT_DOUBLE_EQ(HistoryTimes(dir / "out").back(), 10.0);
}

// An actuated linkage (LC = 0: one core pivot P) whose lower link L1 shortens at 2 ft/s
// from 8 ft: the triangle P, Q1, Q2 of sides L1, L2 = 18 ft, LA = 20 ft is flat at
// L1 = LA − L2 = 2 ft, at t = 3 s exactly: the two link rows are then dependent and the
// linkage cannot be driven further (its angle would have to move infinitely fast).
TEST(FaultReports, LinkageDrivenToItsDeadPointFailsNamingTheJointAndTime) {
  const fs::path dir = TempDir("linkage");
  Write(dir / "link.yaml", R"(name: link_dead
stop_time: 6 s
earth: {shape: flat}
gravity: {model: constant}
atmosphere: {model: none}
bodies:
  core:
    mass: 485397 lbm
    inertia: {xx: 429000 slug*ft^2, yy: 10020000 slug*ft^2, zz: 10000000 slug*ft^2}
    cg: [53.0 ft, 0 ft, 0 ft]
    initial:
      altitude: 163000 ft
      velocity_ned: [6883 ft/s, 0 ft/s, 0 ft/s]
  aux:
    mass: 94860 lbm
    inertia: {xx: 190500 slug*ft^2, yy: 4920000 slug*ft^2, zz: 4910000 slug*ft^2}
    cg: [68.3 ft, 0 ft, 0 ft]
joints:
  - name: aux_link
    parent: core
    child: aux
    parent_point: [100 ft, 0 ft, -8 ft]
    child_point: [100 ft, 0 ft, 5 ft]
    l1: 8 ft
    l1_rate: -2 ft/s
    l2: 18 ft
    la: 20 ft
    lc: 0 ft
    phases:
      - {type: linkage, until: [{angle: 80 deg}]}
      - {type: free}
output: {interval: 0.1 s}
)");
  const CliRun r = Sepsim("run " + (dir / "link.yaml").string() + " -o " + (dir / "out").string(), dir);
  const nlohmann::json s = Summary(dir / "out");
  ExpectFailedWithOutputs(r, dir / "out", s);
  const std::string m = s["message"];
  EXPECT_NE(m.find("joint 'aux_link' (linkage between 'core' and 'aux') is at its dead point: "
                   "its links are in line"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("the joint rows are dependent"), std::string::npos) << m;
  // At the last accepted state L1 is 2 ft (0.6096 m) to the step left before the dead
  // point (the steps shrink to 1e-12 s there).
  EXPECT_NEAR(NumberAfter(m, "L1 = "), 0.6096, 1e-6) << m;
  EXPECT_NEAR(NumberAfter(m, "LA = "), 6.096, 1e-9) << m;
  EXPECT_NEAR(MessageTime(m), 3.0, 1e-6) << m;
  EXPECT_NEAR(s["final_time_s"].get<double>(), 3.0, 1e-6) << m;
  EXPECT_NEAR(HistoryTimes(dir / "out").back(), 2.9, 1e-9);  // the last output before it
}

// A stage burning 800 kg of its 1,000 kg in 23.5 s (100 kN, Isp 300 s), its inertia
// linear in the propellant between full (yy 8,000 kg m²) and empty (yy dispersed about
// 2,000 kg m², σ 2,000): an empty yy below 0 makes the inertia indefinite once
//   P < P* = 800 kg · (−yy_e) / (8000 − yy_e),  at t* = (800 kg − P*) / ṁ.
const char kStage[] = R"(name: stage_burn
stop_time: 30 s
atmosphere: {model: none}
gravity: {g0: 0}
bodies:
  stage:
    mass: 1000 kg
    cg: [5 m, 0 m, 0 m]
    inertia: {xx: 400 kg*m^2, yy: 8000 kg*m^2, zz: 8000 kg*m^2}
    tanks:
      - {name: main, capacity: 800 kg}
    empty:
      inertia: {xx: 100 kg*m^2, yy: 2000 kg*m^2, zz: 2000 kg*m^2}
    initial:
      altitude: 100 km
      rates: {p: 0 deg/s, q: 1 deg/s, r: 0 deg/s}
    engines:
      - {vacuum_thrust: 100000 N, isp: 300 s, tank: main, position: [9 m, 0 m, 0 m], direction: [1, 0, 0]}
integrator: {max_step: 0.1 s}
output: {interval: 0.5 s}
)";

// ṁ = T / (g0 Isp) [kg/s] and the time the inertia stops being positive definite.
constexpr double kStageFlow = 100000.0 / (9.80665 * 300.0);
double IndefiniteInertiaTime(double yy_empty) {
  const double p_star = 800.0 * -yy_empty / (8000.0 - yy_empty);
  return (800.0 - p_star) / kStageFlow;
}

TEST(FaultReports, MonteCarloSamplesWhoseInertiaTurnsIndefiniteAsTheTankDrainsAreFailedRows) {
  const fs::path dir = TempDir("inertia_in_run");
  Write(dir / "stage.yaml", kStage);
  Write(dir / "study.yaml", R"(scenario: stage.yaml
seed: 3
samples: 20
dispersions:
  bodies.stage.empty.inertia.yy: {normal: {mean_delta: 0 kg*m^2, sigma: 2000 kg*m^2}}
)");
  const CliRun r = Sepsim("montecarlo " + (dir / "study.yaml").string() + " --threads 2 --out " +
                           (dir / "mc").string(),
                       dir);
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  std::ifstream table(dir / "mc" / "samples.csv");
  std::string line;
  std::getline(table, line);  // header: index, status, the dispersed yy, figures, reason
  ASSERT_EQ(line.rfind("index,status,bodies.stage.empty.inertia.yy,", 0), 0u) << line;
  int rows = 0, failed = 0, first_failed = -1;
  while (std::getline(table, line)) {
    ++rows;
    std::stringstream cells(line);
    std::string index, status, yy;
    std::getline(cells, index, ',');
    std::getline(cells, status, ',');
    std::getline(cells, yy, ',');
    const double yy_empty = std::stod(yy);
    // Every sample with an empty yy below 0 fails (at P = 0 the inertia is the empty one),
    // every other one completes.
    EXPECT_EQ(status == "failed", yy_empty < 0.0) << line;
    if (status != "failed") continue;
    ++failed;
    if (first_failed < 0) first_failed = std::stoi(index);
    EXPECT_NE(line.find("body 'stage': its mass properties with "), std::string::npos) << line;
    EXPECT_NE(line.find("inertia not positive definite: principal moments -"), std::string::npos)
        << line;
    // Found at the end of the step (≤ 0.1 s, max_step) in which it happens.
    const double t = MessageTime(line);
    EXPECT_GE(t, IndefiniteInertiaTime(yy_empty) - 1e-9) << line;
    EXPECT_LE(t, IndefiniteInertiaTime(yy_empty) + 0.1 + 1e-9) << line;
  }
  EXPECT_EQ(rows, 20);
  EXPECT_GT(failed, 0);
  EXPECT_LT(failed, 20);
  std::ifstream stats_in(dir / "mc" / "statistics.json");
  const nlohmann::json stats = nlohmann::json::parse(stats_in);
  EXPECT_EQ(stats["failed"], failed);
  EXPECT_EQ(stats["ok"], 20 - failed);

  // The first failed sample replayed as a run: status failed, the same report, and the
  // history up to it.
  ASSERT_GE(first_failed, 0);
  const CliRun replay = Sepsim("run " + (dir / "mc" / "study.yaml").string() + " --sample " +
                                   std::to_string(first_failed) + " -o " + (dir / "replay").string(),
                               dir);
  const nlohmann::json s = Summary(dir / "replay");
  ExpectFailedWithOutputs(replay, dir / "replay", s);
  const std::string m = s["message"];
  EXPECT_NE(m.find("body 'stage': its mass properties with "), std::string::npos) << m;
  EXPECT_NE(m.find("kg of propellant on board are not those of a rigid body (inertia not "
                   "positive definite"),
            std::string::npos)
      << m;
  EXPECT_NEAR(s["final_time_s"].get<double>(), MessageTime(m), 1e-6) << m;
  EXPECT_GT(HistoryTimes(dir / "replay").back(), MessageTime(m) - 0.5 - 1e-9);
}

}  // namespace
}  // namespace sepsim
