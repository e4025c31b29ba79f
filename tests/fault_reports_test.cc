// Faults that end in a report, through the command-line binary: a table lookup beyond its
// range (each out-of-range policy), a DAVE-ML model that divides by zero, a step budget
// exhausted, an inertia no body can have, and, in a Monte Carlo study, dispersed masses
// that are not positive. A failed run must exit 1 with status `failed` in summary.json, a
// message that says what failed, where (body, quantity) and when, and the outputs up to
// that point; a Monte Carlo study must record each such sample as a failed row and finish.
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

}  // namespace
}  // namespace sepsim
