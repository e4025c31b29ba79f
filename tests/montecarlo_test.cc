// End-to-end tests of `sepsim montecarlo`, `sepsim run --sample` and `sepsim sweep` through
// the command-line binary: the per-sample table of `mpirun -np 2` is byte-identical to one
// thread; so are those of the three-element study on one and two threads, two ranks and
// after a resume; replaying sample i reproduces its table row exactly; a 3 × 2 sweep gives 6 rows.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "optimize/sample_store.h"
#include "optimize/montecarlo_study.h"

#include "testing/scenario_support.h"

namespace sepsim {
namespace {

namespace fs = std::filesystem;

using testing::ReadBytes;
fs::path Binary() { return testing::SepsimBinary(); }

fs::path TempRoot() {
  return fs::temp_directory_path() / ("sepsim_montecarlo_test_" + std::to_string(::getpid()));
}

// Removes this process's temporary folders after the last test.
class RemoveTempRoot : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(TempRoot()); }
};
::testing::Environment* const kRemoveTempRoot =
    ::testing::AddGlobalTestEnvironment(new RemoveTempRoot);

// A fresh folder under the test temporary directory.
fs::path TempDir(const std::string& name) {
  const fs::path dir = TempRoot() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int Shell(const std::string& command) {
  const fs::path err = TempRoot() / "stderr.txt";
  const int status = std::system((command + " > /dev/null 2> " + err.string()).c_str());
  if (status != 0) std::cerr << command << "\n" << ReadBytes(err);
  return status;
}

fs::path Example() {
  return fs::path(SEPSIM_SOURCE_DIR) / "problems/examples/montecarlo_nesc.yaml";
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.push_back("");  // an empty last field
  return cells;
}

TEST(MonteCarloCli, MpirunTwoRanksGivesTheTableOfOneThread) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "mpirun is absent (scripts/setup.sh installs openmpi-bin)";
  const fs::path dir = TempDir("mpi");
  const std::string base = Binary().string() + " montecarlo " + Example().string() + " --samples 60";
  ASSERT_EQ(Shell(base + " --threads 1 --out " + (dir / "one").string()), 0);
  ASSERT_EQ(Shell("mpirun --allow-run-as-root --oversubscribe -np 2 " + base + " --out " +
                (dir / "mpi").string()),
            0);
  EXPECT_TRUE(fs::exists(dir / "mpi/samples.rank0.log"));
  EXPECT_TRUE(fs::exists(dir / "mpi/samples.rank1.log"));
  const std::string one = ReadBytes(dir / "one/samples.csv");
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(one, ReadBytes(dir / "mpi/samples.csv"));
  EXPECT_EQ(ReadBytes(dir / "one/statistics.json"), ReadBytes(dir / "mpi/statistics.json"));
}

// The three-element study (problems/examples/montecarlo_shuttle.yaml: three bodies, two
// linkages with release events and projection, the HL-20 DAVE-ML model shared by every
// thread), 40 samples: one thread, two threads, two MPI ranks (when mpirun is there) and a
// study killed after 25 samples with its last log record torn, then resumed to 40, all
// write the same samples.csv and statistics.json bytes. Cost: five runs of 40 samples
// (≈ 0.1 s of simulation each, the model's parsing ≈ 0.5 s per process), ≈ 4 s.
TEST(MonteCarloCli, ShuttleStudyIsByteIdenticalForThreadsRanksAndResume) {
  SEPSIM_REQUIRE_SHARED_DATA();
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  const fs::path dir = TempDir("shuttle");
  const fs::path study = fs::path(SEPSIM_SOURCE_DIR) / "problems/examples/montecarlo_shuttle.yaml";
  const std::string base = Binary().string() + " montecarlo " + study.string();
  ASSERT_EQ(Shell(base + " --samples 40 --threads 1 --out " + (dir / "one").string()), 0);
  const std::string table = ReadBytes(dir / "one/samples.csv");
  const std::string stats = ReadBytes(dir / "one/statistics.json");
  // 40 rows, every sample ok, the figures dispersed (not one value repeated).
  std::istringstream rows(table);
  std::string line;
  std::getline(rows, line);
  std::set<std::string> release_times;
  int n = 0;
  const std::vector<std::string> header = Split(line);
  const size_t k = std::find(header.begin(), header.end(), "release_times[0].time_s") - header.begin();
  ASSERT_LT(k, header.size()) << line;
  while (std::getline(rows, line)) {
    const std::vector<std::string> cells = Split(line);
    ASSERT_EQ(cells.size(), header.size()) << line;
    EXPECT_EQ(cells[1], "ok") << line;
    release_times.insert(cells[k]);
    ++n;
  }
  EXPECT_EQ(n, 40);
  EXPECT_GT(release_times.size(), 30u);

  ASSERT_EQ(Shell(base + " --samples 40 --threads 2 --out " + (dir / "two").string()), 0);
  EXPECT_EQ(ReadBytes(dir / "two/samples.csv"), table) << "two threads";
  EXPECT_EQ(ReadBytes(dir / "two/statistics.json"), stats) << "two threads";

  ASSERT_EQ(Shell(base + " --samples 25 --threads 2 --out " + (dir / "resumed").string()), 0);
  const fs::path log = dir / "resumed/samples.log";
  const uintmax_t size = fs::file_size(log);
  ASSERT_GT(size, 40u);
  fs::resize_file(log, size - 20);  // the last record torn, as a kill mid-write leaves it
  ASSERT_EQ(Shell(base + " --resume --samples 40 --threads 2 --out " + (dir / "resumed").string()), 0);
  EXPECT_EQ(ReadBytes(dir / "resumed/samples.csv"), table) << "resumed";
  EXPECT_EQ(ReadBytes(dir / "resumed/statistics.json"), stats) << "resumed";

  if (std::system("command -v mpirun > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "mpirun is absent (scripts/setup.sh installs openmpi-bin): ranks not compared";
  ASSERT_EQ(Shell("mpirun --allow-run-as-root --oversubscribe -np 2 " + base + " --samples 40 --out " +
                  (dir / "mpi").string()),
            0);
  EXPECT_TRUE(fs::exists(dir / "mpi/samples.rank1.log"));
  EXPECT_EQ(ReadBytes(dir / "mpi/samples.csv"), table) << "two ranks";
  EXPECT_EQ(ReadBytes(dir / "mpi/statistics.json"), stats) << "two ranks";
}

TEST(MonteCarloCli, RunSampleReplaysTheTableRowExactly) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  const fs::path dir = TempDir("replay");
  ASSERT_EQ(Shell(Binary().string() + " montecarlo " + Example().string() +
                " --samples 20 --threads 2 --out " + (dir / "mc").string()),
            0);
  const int index = 13;
  ASSERT_EQ(Shell(Binary().string() + " run " + (dir / "mc/study.yaml").string() + " --sample " +
                std::to_string(index) + " --out " + (dir / "replay").string()),
            0);
  // The table row of sample 13.
  std::ifstream table(dir / "mc/samples.csv");
  std::string header, line, row;
  std::getline(table, header);
  while (std::getline(table, line))
    if (line.rfind(std::to_string(index) + ",", 0) == 0) row = line;
  ASSERT_FALSE(row.empty());
  const std::vector<std::string> names = Split(header), cells = Split(row);
  ASSERT_EQ(names.size(), cells.size());
  // The replay's inputs and figures, formatted as the table formats them.
  const nlohmann::json sample = nlohmann::json::parse(ReadBytes(dir / "replay/sample.json"));
  const nlohmann::json summary = nlohmann::json::parse(ReadBytes(dir / "replay/summary.json"));
  std::map<std::string, double> figures;
  for (const auto& [name, value] : optimize::SummaryFigures(summary, true)) figures[name] = value;
  size_t compared = 0;
  for (size_t c = 2; c + 1 < names.size(); ++c) {
    double value;
    if (sample["inputs_si"].contains(names[c])) {
      value = sample["inputs_si"][names[c]].get<double>();
    } else {
      ASSERT_TRUE(figures.count(names[c])) << names[c];
      value = figures[names[c]];
    }
    EXPECT_EQ(optimize::FormatExact(value), cells[c]) << names[c];
    ++compared;
  }
  EXPECT_GT(compared, 5u);
}

TEST(SweepCli, ThreeByTwoGridGivesSixRows) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  const fs::path dir = TempDir("sweep");
  const fs::path scenario =
      fs::path(SEPSIM_SOURCE_DIR) / "problems/nesc/atmos_10_northward_cannonball.yaml";
  ASSERT_EQ(Shell(Binary().string() + " sweep " + scenario.string() +
                " --vary 'bodies.ball.initial.velocity_ned[0]=800 ft/s:1200 ft/s:200 ft/s'"
                " --vary 'bodies.ball.aero.coefficients.CD=0.1:0.2:0.1' --set 'output.interval=1 s'"
                " --threads 2 --out " + (dir / "out").string()),
            0);
  std::ifstream in(dir / "out/sweep.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("run,status,bodies.ball.initial.velocity_ned[0] {ft/s},"
                       "bodies.ball.aero.coefficients.CD,", 0), 0u) << line;
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 6u);
  const char* expected[] = {"0,ok,800,0.1,", "1,ok,800,0.2,", "2,ok,1000,0.1,",
                            "3,ok,1000,0.2,", "4,ok,1200,0.1,", "5,ok,1200,0.2,"};
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_EQ(rows[k].rfind(expected[k], 0), 0u) << rows[k];
    EXPECT_TRUE(fs::exists(dir / "out" / ("run_" + std::to_string(k)) / "history.csv"));
  }
}

}  // namespace
}  // namespace sepsim
