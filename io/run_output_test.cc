// A run killed while it writes its outputs leaves, file by file, the earlier complete file or
// none, and never a summary.json beside the files of another run.
#include "io/run_output.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "io/atomic_write.h"
#include "io/scenario.h"
#include "sim/dynamics/simulate.h"

namespace sepsim::io {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A ball falling in vacuum, sampled densely so that history.csv is large (~0.5 MB): the
// writes then take most of the child's time and a kill at a random moment mostly lands in
// the middle of one.
std::string Scenario(const std::string& name, double stop_s) {
  return "name: " + name + "\n"
         "stop_time: " + std::to_string(stop_s) + " s\n"
         "atmosphere: {model: none}\n"
         "bodies:\n"
         "  ball:\n"
         "    mass: 2 kg\n"
         "    inertia: {xx: 1 kg*m^2, yy: 1 kg*m^2, zz: 1 kg*m^2}\n"
         "    initial:\n"
         "      altitude: 10000 m\n"
         "output:\n"
         "  interval: 0.0005 s\n";
}

// One complete set of the files of a run, as the writers produce them.
struct Version {
  sim::Problem problem;
  sim::Model<double> model;
  sim::SimulationResult<double> result;
  std::string resolved, history, summary;
};

Version MakeVersion(const std::string& name, double stop_s) {
  Version v;
  v.problem = LoadScenarioFromString(Scenario(name, stop_s), name + ".yaml");
  v.model = sim::BuildModel(v.problem, sim::Parameters<double>());
  v.result = sim::Simulate(v.model);
  v.resolved = ResolvedScenarioJson(v.problem) + "\n";
  std::ostringstream csv;
  WriteTimeHistoryCsv(v.result.trajectory, v.model.output_units, csv);
  v.history = csv.str();
  v.summary = RunSummary(v.model, v.result, "test").dump(2) + "\n";
  return v;
}

void WriteRun(const fs::path& dir, const Version& v) {
  BeginRunOutputs(dir, &v.problem);
  FinishRunOutputs(dir, v.model, v.result, "test");
}

TEST(RunOutputs, WrittenFilesEqualTheWriters) {
  const Version a = MakeVersion("a", 1.0);
  const fs::path dir = fs::path(::testing::TempDir()) / "run_output_plain";
  fs::remove_all(dir);
  WriteRun(dir, a);
  EXPECT_EQ(ReadAll(dir / "resolved.json"), a.resolved);
  EXPECT_EQ(ReadAll(dir / "history.csv"), a.history);
  EXPECT_EQ(ReadAll(dir / "summary.json"), a.summary);
  EXPECT_FALSE(fs::exists(dir / "history.csv.tmp"));
  EXPECT_FALSE(fs::exists(dir / "summary.json.tmp"));
}

TEST(RunOutputs, AnUncommittedFileLeavesTheEarlierOne) {
  const fs::path dir = fs::path(::testing::TempDir()) / "run_output_uncommitted";
  fs::remove_all(dir);
  fs::create_directories(dir);
  WriteFileAtomic(dir / "x.txt", "old\n");
  {
    AtomicOutputFile f(dir / "x.txt");
    f.stream() << "new, but never committed";
  }
  EXPECT_EQ(ReadAll(dir / "x.txt"), "old\n");
  EXPECT_FALSE(fs::exists(dir / "x.txt.tmp"));
}

// The child rewrites the outputs of two different runs in turn, for ever; the parent kills
// it with SIGKILL at a pseudo-random moment (a fixed seed: the same delays on every run of
// the test), then looks at the folder. Each file present must be one of the complete
// versions, and a summary.json must belong to the same run as the other files. Whatever
// moment the kill lands on, that holds: the test has no timed assertion. Writing the files
// directly with std::ofstream (no temporary file) fails it within the first few kills.
TEST(RunOutputs, SigkillWhileWritingLeavesCompleteFilesOnly) {
  const Version a = MakeVersion("a", 1.6);
  const Version b = MakeVersion("b", 1.5);
  ASSERT_GT(a.history.size(), 300000u);  // large enough for a write to take milliseconds
  const fs::path dir = fs::path(::testing::TempDir()) / "run_output_killed";
  fs::remove_all(dir);
  WriteRun(dir, a);  // the earlier complete output
  // The time one pair of writes takes on this machine, to spread the kills over it.
  const auto t0 = std::chrono::steady_clock::now();
  WriteRun(dir, b);
  WriteRun(dir, a);
  const double cycle_us =
      std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();

  std::mt19937_64 random(24);
  int with_summary = 0, torn_temporaries = 0;
  constexpr int kKills = 20;
  for (int kill = 0; kill < kKills; ++kill) {
    int ready[2];
    ASSERT_EQ(pipe(ready), 0);
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      close(ready[0]);
      const char byte = 1;
      if (write(ready[1], &byte, 1) != 1) _exit(3);
      for (long i = 0;; ++i) WriteRun(dir, i % 2 ? a : b);
    }
    close(ready[1]);
    char byte = 0;
    ASSERT_EQ(read(ready[0], &byte, 1), 1);
    close(ready[0]);
    const double delay_us = std::uniform_real_distribution<double>(0.0, 2.0 * cycle_us)(random);
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<long>(delay_us)));
    ASSERT_EQ(::kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status));

    const std::string resolved = ReadAll(dir / "resolved.json");
    const std::string history = ReadAll(dir / "history.csv");
    // resolved.json and history.csv were complete before the child started: they are there.
    ASSERT_TRUE(resolved == a.resolved || resolved == b.resolved) << "kill " << kill << ": torn resolved.json";
    ASSERT_TRUE(history == a.history || history == b.history)
        << "kill " << kill << ": torn history.csv (" << history.size() << " bytes)";
    if (fs::exists(dir / "summary.json")) {
      ++with_summary;
      const std::string summary = ReadAll(dir / "summary.json");
      const Version& v = summary == a.summary ? a : b;
      ASSERT_TRUE(summary == a.summary || summary == b.summary) << "kill " << kill << ": torn summary.json";
      EXPECT_EQ(resolved, v.resolved) << "kill " << kill << ": summary.json of another run";
      EXPECT_EQ(history, v.history) << "kill " << kill << ": summary.json of another run";
    }
    torn_temporaries += fs::exists(dir / "history.csv.tmp");
  }
  // How many kills landed where, for the log (summary.json lives only from the end of one
  // run's writes to the start of the next, a small part of the cycle).
  std::cout << "cycle " << cycle_us << " us, history " << a.history.size() << " bytes; " << kKills << " kills: " << with_summary << " with a summary.json, " << torn_temporaries
            << " during the write of history.csv\n";
  // A later complete run replaces a stray temporary file and removes nothing it should keep.
  WriteRun(dir, a);
  EXPECT_EQ(ReadAll(dir / "history.csv"), a.history);
  EXPECT_EQ(ReadAll(dir / "summary.json"), a.summary);
  EXPECT_FALSE(fs::exists(dir / "history.csv.tmp"));
}

}  // namespace
}  // namespace sepsim::io
