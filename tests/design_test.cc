// `sepsim optimize` end to end: a study file on a simple scenario
// (NESC check-case 9, the eastward cannonball), its outputs, and study-file errors with
// file:line and did-you-mean. The cannonball problem: choose the initial east and up
// velocity to maximise the range subject to an initial speed ≤ 1414.2 ft/s; with drag the
// best angle is below 45° and the speed constraint is active.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "testing/scenario_support.h"

namespace sepsim {
namespace {

namespace fs = std::filesystem;

std::string Binary() {
  const char* dir = std::getenv("SEPSIM_BINARY_DIR");
  return dir ? (fs::path(dir) / "cli" / "sepsim").string() : "sepsim";
}

struct CommandRun {
  int status = 0;
  std::string output;
};

CommandRun Sepsim(const std::string& args) {
  const fs::path log = fs::temp_directory_path() / ("sepsim_design_test_" + std::to_string(::getpid()) + ".log");
  const std::string cmd = Binary() + " " + args + " > " + log.string() + " 2>&1";
  CommandRun r;
  const int s = std::system(cmd.c_str());
  r.status = WIFEXITED(s) ? WEXITSTATUS(s) : -1;
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

fs::path WriteStudy(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("sepsim_design_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

std::string CannonballStudy(const std::string& extra_variable_key = "") {
  return "scenario: " + testing::ProblemPath("nesc/atmos_09_eastward_cannonball.yaml").string() +
         "\n"
         "set: ['integrator.rtol=1e-9', 'integrator.atol=1e-9', 'stop_time=80 s']\n"
         "variables:\n"
         "  bodies.ball.initial.velocity_ned[1]: {lower: 500 ft/s, upper: 1400 ft/s}\n"
         "  bodies.ball.initial.velocity_ned[2" +
         extra_variable_key +
         "]: {lower: -1400 ft/s, upper: -500 ft/s}\n"
         "objective: {maximize: ball.longitude, measure: final}\n"
         "constraints:\n"
         "  - {name: speed, channel: ball.airspeed, measure: value_at, time: 0 s, upper: 1414.2136 ft/s}\n"
         "algorithm: slsqp\n"
         "options: {max_evaluations: 40}\n";
}

TEST(OptimizeCommand, HelpAnswersWithAnExample) {
  const CommandRun r = Sepsim("optimize --help");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("sepsim optimize problems/examples/design_hinge.yaml"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ln(N)/rho"), std::string::npos) << r.output;
}

TEST(OptimizeCommand, CannonballRangeUnderASpeedLimit) {
  const fs::path study = WriteStudy("cannonball.yaml", CannonballStudy());
  const fs::path out = study.parent_path() / "out";
  const CommandRun r = Sepsim("optimize " + study.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::printf("%s\n", r.output.c_str());
  ASSERT_TRUE(fs::exists(out / "history.csv"));
  ASSERT_TRUE(fs::exists(out / "optimum_overrides.txt"));
  ASSERT_TRUE(fs::exists(out / "optimized_scenario.json"));  // the paths are scenario keys
  std::ifstream in(out / "result.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_TRUE(j["feasible"].get<bool>());
  const double ve = j["variables"][0]["optimum"], vd = j["variables"][1]["optimum"];
  const double speed = std::hypot(ve, vd), vmax = 1414.2136 * 0.3048;
  // The speed constraint is active (more speed always gives more range) …
  EXPECT_TRUE(j["constraints"][0]["active"].get<bool>());
  EXPECT_NEAR(speed, vmax, 1e-3 * vmax);
  // … and with drag the best flight-path angle is below 45° (CD = 0.1, 1 slug ball: the
  // drag is about 1.4 times the weight at the start, 430 m/s at sea level).
  const double gamma = std::atan2(-vd, ve) * 180 / M_PI;
  std::printf("optimum: %.3f m/s at %.3f deg\n", speed, gamma);
  EXPECT_LT(gamma, 45.0);
  EXPECT_GT(gamma, 25.0);
  // Better than the check-case's 45° throw.
  EXPECT_GT(j["objective"]["optimum_smooth"].get<double>(), j["objective"]["initial_smooth"].get<double>());
}

TEST(OptimizeCommand, StudyErrorsNameFileLineAndSuggest) {
  std::string text = CannonballStudy();
  const std::string bad_channel = "ball.airsped";
  text.replace(text.find("ball.airspeed"), 13, bad_channel);
  text.replace(text.find("velocity_ned[1]"), 15, "velocty_ned[1]");
  const fs::path study = WriteStudy("bad.yaml", text);
  const CommandRun r = Sepsim("optimize " + study.string() + " --out " + (study.parent_path() / "bad_out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("bad.yaml:4:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'bodies.ball.initial.velocity_ned[1]'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'ball.airspeed'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad.yaml:8:"), std::string::npos) << r.output;
}

TEST(OptimizeCommand, InfeasibleStudyExitsWithTheLeastInfeasibleDesign) {
  std::string text = CannonballStudy();
  text.replace(text.find("upper: 1414.2136 ft/s"), 21, "upper: 300 ft/s");  // below every bound pair
  const fs::path study = WriteStudy("infeasible.yaml", text);
  const fs::path out = study.parent_path() / "infeasible_out";
  const CommandRun r = Sepsim("optimize " + study.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("no feasible design"), std::string::npos) << r.output;
  std::ifstream in(out / "result.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_FALSE(j["feasible"].get<bool>());
  // The slowest corner: (500, −500) ft/s.
  EXPECT_NEAR(j["variables"][0]["optimum"].get<double>(), 500 * 0.3048, 1e-3);
  EXPECT_NEAR(j["variables"][1]["optimum"].get<double>(), -500 * 0.3048, 1e-3);
}

}  // namespace
}  // namespace sepsim
