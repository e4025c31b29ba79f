// `sepsim aero check` and `sepsim aero export` through the command-line binary: the HL-20's
// 25 check cases pass, an exported table equals the model at its nodes and carries its
// provenance, and bad arguments are refused with a message.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "io/aero_table_file.h"
#include "io/daveml_reader.h"
#include "sim/aero/daveml_model.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

namespace fs = std::filesystem;

struct Shell {
  int status;
  std::string out, err;
};

Shell Sepsim(const std::string& args) {
  const char* bin = std::getenv("SEPSIM_BINARY_DIR");
  const fs::path dir = fs::temp_directory_path() / ("sepsim_aero_cmd_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string exe = bin ? (fs::path(bin) / "cli" / "sepsim").string() : "sepsim";
  const int raw = std::system((exe + " " + args + " > " + (dir / "out").string() + " 2> " +
                               (dir / "err").string()).c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(dir / "out"), slurp(dir / "err")};
}

std::string Hl20() { return (testing::SharedDataDir() / "hl20" / "HL20_aero.dml").string(); }

TEST(AeroCommand, CheckRunsEveryHl20CaseAndPasses) {
  SEPSIM_REQUIRE_SHARED_DATA();
  if (!std::getenv("SEPSIM_BINARY_DIR")) GTEST_SKIP() << "SEPSIM_BINARY_DIR is not set (ctest sets it)";
  const Shell s = Sepsim("aero check " + Hl20());
  EXPECT_EQ(s.status, 0) << s.out << s.err;
  EXPECT_NE(s.out.find("25 of 25 check cases pass"), std::string::npos) << s.out;
  EXPECT_EQ(s.out.find("FAIL"), std::string::npos) << s.out;
}

TEST(AeroCommand, ExportEqualsTheModelAtTheNodes) {
  SEPSIM_REQUIRE_SHARED_DATA();
  if (!std::getenv("SEPSIM_BINARY_DIR")) GTEST_SKIP() << "SEPSIM_BINARY_DIR is not set (ctest sets it)";
  const fs::path table = fs::temp_directory_path() / ("hl20_export_" + std::to_string(::getpid()) + ".yaml");
  const Shell s = Sepsim("aero export " + Hl20() +
                      " --grid angleOfAttack=-4:12:4 --grid mach=0.4,0.8,1.2"
                      " --fix heightOfCgWrtRwy=50000 --out " + table.string());
  ASSERT_EQ(s.status, 0) << s.out << s.err;
  const sim::TableSet set = io::ReadAeroTableFile(table.string());
  fs::remove(table);
  ASSERT_EQ(set.axes.size(), 2u);
  EXPECT_EQ(set.axes[0].name, "alpha");
  EXPECT_EQ(set.axes[1].name, "mach");
  bool has_method = false;
  for (const auto& [key, text] : set.provenance)
    if (key == "method") has_method = text.find("--grid angleOfAttack=-4:12:4") != std::string::npos;
  EXPECT_TRUE(has_method) << "the provenance must record how the table was made";

  // Independent evaluation of the model at every node (written with 12 significant digits).
  const sim::DavemlModel m = io::ReadDavemlFile(Hl20());
  int compared = 0;
  for (const auto& out : set.outputs) {
    const char* var = out.name == "CL" ? "totalCoefficientOfLift"
                      : out.name == "Cm" ? "aeroBodyMomentCoefficient_Pitch" : nullptr;
    if (!var) continue;
    for (double a : set.axes[0].breakpoints) {
      for (double mach : set.axes[1].breakpoints) {
        sim::DavemlWorkspace<double> ws(m);
        ws.slots[m.FindVariable("angleOfAttack")] = a;
        ws.slots[m.FindVariable("mach")] = mach;
        ws.slots[m.FindVariable("heightOfCgWrtRwy")] = 50000.0;
        ASSERT_TRUE(m.Evaluate(&ws).ok);
        const double expected = ws.slots[m.FindVariable(var)];
        const double x[2] = {a, mach};
        double y = 0.0;
        ASSERT_TRUE(out.table.Evaluate(x, &y).ok);
        EXPECT_NEAR(y, expected, 1e-11 * std::max(1.0, std::abs(expected))) << out.name << " " << a << " " << mach;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 2 * 5 * 3);
}

TEST(AeroCommand, BadArgumentsAreRefusedWithAMessage) {
  SEPSIM_REQUIRE_SHARED_DATA();
  if (!std::getenv("SEPSIM_BINARY_DIR")) GTEST_SKIP() << "SEPSIM_BINARY_DIR is not set (ctest sets it)";
  Shell s = Sepsim("aero export " + Hl20() + " --grid angleOfAtack=0:10:5 --out /tmp/never.yaml");
  EXPECT_EQ(s.status, 2);
  EXPECT_NE(s.err.find("no variable 'angleOfAtack'"), std::string::npos) << s.err;
  s = Sepsim("aero export " + Hl20() + " --grid angleOfAttack=10:0:5 --out /tmp/never.yaml");
  EXPECT_EQ(s.status, 2);
  EXPECT_NE(s.err.find("STOP >= START"), std::string::npos) << s.err;
  s = Sepsim("aero export " + Hl20() + " --grid totalCoefficientOfLift=0:1:1 --out /tmp/never.yaml");
  EXPECT_EQ(s.status, 2);
  EXPECT_NE(s.err.find("not an input"), std::string::npos) << s.err;
}

}  // namespace
}  // namespace sepsim
