// Tests of Monte Carlo studies and sweeps (optimize/montecarlo_study.h, optimize/sweep.h): figures read
// from a run summary, conditions with units, the study reader's diagnostics, thread and
// rank invariance of the per-sample table, resume after a kill, failed samples, statistics
// against direct computation, and the sweep grid.
#include "optimize/montecarlo_study.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "io/scenario.h"
#include "io/units.h"
#include "io/yaml_reader.h"
#include "optimize/statistics.h"
#include "optimize/sweep.h"

namespace sepsim::optimize {
namespace {

namespace fs = std::filesystem;

std::string ReadBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path TempRoot() {
  return fs::temp_directory_path() / ("sepsim_study_test_" + std::to_string(::getpid()));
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

std::string Cannonball() {
  return (fs::path(SEPSIM_SOURCE_DIR) / "problems/nesc/atmos_10_northward_cannonball.yaml").string();
}

// A study of NESC case 10 with loose tolerances and a coarse output grid (fast samples).
std::string StudyText(uint64_t samples, const std::string& mass_sigma = "0.02 slug") {
  return "scenario: " + Cannonball() +
         "\n"
         "set: ['stop_time=80 s', 'integrator.rtol=1e-7', 'integrator.atol=1e-7',\n"
         "      'output.interval=5 s']\n"
         "seed: 42\n"
         "samples: " + std::to_string(samples) +
         "\n"
         "dispersions:\n"
         "  bodies.ball.mass: {normal: {mean_delta: 0 slug, sigma: " + mass_sigma +
         "}}\n"
         "  bodies.ball.aero.coefficients.CD: {truncated_normal: {mean: 0.1, sigma: 0.02,\n"
         "                                     lower: 0.05, upper: 0.15}}\n"
         "  bodies.ball.initial.velocity_ned[2]: {uniform: {lower_delta: -20 ft/s, upper_delta: 20 ft/s}}\n"
         "  bodies.ball.inertia.xx: {normal: {mean_delta: 0 slug*ft^2, sigma: 0.1 slug*ft^2}}\n"
         "  bodies.ball.inertia.yy: {derived: {terms: [{path: bodies.ball.inertia.xx}], offset: 0 slug*ft^2}}\n"
         "  bodies.ball.inertia.zz: {derived: {terms: [{path: bodies.ball.inertia.xx}], offset: 0 slug*ft^2}}\n"
         "probabilities:\n"
         "  early: 'events.ground.time_s < 62 s'\n"
         "  high_at_60: 'final_time_s > 1 min'\n";
}

fs::path WriteStudy(const fs::path& dir, const std::string& text) {
  const fs::path file = dir / "study.yaml";
  std::ofstream(file) << text;
  return file;
}

// ---------------------------------------------------------------------------- figures

TEST(SummaryFigures, FlattensObjectsNamedArraysAndBooleans) {
  const nlohmann::json summary = {
      {"status", "reached_end"},
      {"final_time_s", 12.5},
      {"final", {{"ball.altitude {m}", 100.0}, {"ball.q {deg/s}", -2.0}}},
      {"events", {{{"name", "release"}, {"time_s", 1.0}}, {{"name", "release"}, {"time_s", 3.0}},
                  {{"name", "ground"}, {"time_s", 9.0}}}},
      {"recontact", true},
      {"list", {4.0, 5.0}},
      {"integrator", {{"steps", 10}, {"wall_time_s", 0.001}}}};
  const auto f = SummaryFigures(summary);
  std::map<std::string, double> m(f.begin(), f.end());
  EXPECT_EQ(m.size(), 9u);
  EXPECT_EQ(m.at("final_time_s"), 12.5);
  EXPECT_EQ(m.at("final.ball.altitude {m}"), 100.0);
  EXPECT_EQ(m.at("events.release.time_s"), 1.0);
  EXPECT_EQ(m.at("events.release#2.time_s"), 3.0);
  EXPECT_EQ(m.at("events.ground.time_s"), 9.0);
  EXPECT_EQ(m.at("recontact"), 1.0);
  EXPECT_EQ(m.at("list[1]"), 5.0);
  EXPECT_EQ(m.count("integrator.steps"), 0u) << "integrator section skipped by default";
  EXPECT_EQ(m.count("status"), 0u) << "strings are not figures";
  const auto with = SummaryFigures(summary, true);
  EXPECT_EQ(with.size(), 11u);
}

TEST(FigureUnit, FromBracesOrSuffix) {
  EXPECT_EQ(FigureUnit("final.ball.altitude {m}").value(), "m");
  EXPECT_EQ(FigureUnit("final.ball.q {deg/s}").value(), "deg/s");
  EXPECT_EQ(FigureUnit("events.ground.time_s").value(), "s");
  EXPECT_EQ(FigureUnit("core.peak_alpha_deg").value(), "deg");
  EXPECT_FALSE(FigureUnit("recontact").has_value());
  EXPECT_FALSE(FigureUnit("core.peak_alpha").has_value());
}

TEST(Condition, ConvertsTheThresholdToTheFigureUnit) {
  std::string error;
  auto c = ParseCondition("p", "final.ball.altitude {m} < 1 km", &error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->figure, "final.ball.altitude {m}");
  EXPECT_DOUBLE_EQ(c->threshold, 1000.0);
  EXPECT_TRUE(c->Holds(999.0));
  EXPECT_FALSE(c->Holds(1000.0));
  EXPECT_FALSE(c->Holds(std::nan(""))) << "a missing figure satisfies no condition";
  c = ParseCondition("p", "core.peak_alpha_deg >= 1 rad", &error);
  ASSERT_TRUE(c) << error;
  EXPECT_NEAR(c->threshold, 180.0 / M_PI, 1e-12);
  EXPECT_EQ(c->op, Condition::Op::kGreaterEqual);
  c = ParseCondition("p", "recontact", &error);
  ASSERT_TRUE(c) << error;
  EXPECT_TRUE(c->Holds(1.0));
  EXPECT_FALSE(c->Holds(0.0));
  c = ParseCondition("p", "core.peak_alpha > 60", &error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->threshold, 60.0) << "bare threshold: in the figure's unit";

  EXPECT_FALSE(ParseCondition("p", "core.peak_alpha > 60 deg", &error));
  EXPECT_NE(error.find("not known from its name"), std::string::npos) << error;
  EXPECT_FALSE(ParseCondition("p", "final_time_s > 3 m", &error));
  EXPECT_NE(error.find("length"), std::string::npos) << error;
  EXPECT_FALSE(ParseCondition("p", "final_time_s > 3 parsecs", &error));
  EXPECT_FALSE(ParseCondition("p", "< 3", &error));
}

// ------------------------------------------------------------------------------- study

TEST(LoadStudy, ReadsTheStudyAndDefaultsTheFigures) {
  const fs::path dir = TempDir("load");
  const Study s = LoadStudy(WriteStudy(dir, StudyText(10)).string());
  EXPECT_EQ(s.samples, 10u);
  EXPECT_EQ(s.seed, 42u);
  ASSERT_EQ(s.inputs.size(), 6u);
  EXPECT_EQ(s.inputs[0], "bodies.ball.mass");
  // The default figures: the nominal summary's, including the ground event's time.
  EXPECT_NE(std::find(s.figures.begin(), s.figures.end(), "events.ground.time_s"), s.figures.end());
  EXPECT_NE(std::find(s.figures.begin(), s.figures.end(), "final.ball.altitude {m}"), s.figures.end());
  EXPECT_EQ(std::find(s.figures.begin(), s.figures.end(), "integrator.wall_time_s"), s.figures.end());
  ASSERT_EQ(s.probabilities.size(), 2u);
  EXPECT_DOUBLE_EQ(s.probabilities[1].threshold, 60.0);
  EXPECT_EQ(s.spec.nominal.at("bodies.ball.mass"), io::ToSi(1.0, "slug"))
      << "the nominal comes from the scenario (1 slug)";
  // The copy for replay loads to the same study.
  WriteStudyCopy(s, (dir / "copy.yaml").string());
  const Study copy = LoadStudy((dir / "copy.yaml").string());
  EXPECT_EQ(copy.fingerprint, s.fingerprint);
  EXPECT_EQ(copy.Columns(), s.Columns());
  EXPECT_EQ(copy.samples, s.samples);
  // Another seed is another study.
  StudyOptions other;
  other.seed = 43;
  EXPECT_NE(LoadStudy(WriteStudy(dir, StudyText(10)).string(), other).fingerprint, s.fingerprint);
}

TEST(LoadStudy, ReportsEveryErrorWithItsLocation) {
  const fs::path dir = TempDir("errors");
  const std::string text = "scenario: " + Cannonball() +
                           "\n"
                           "samples: 5\n"
                           "dispersions:\n"
                           "  bodies.ball.mas: {normal: {mean: 1 slug, sigma: 0.1 slug}}\n"
                           "  bodies.ball.inertia.xx: {normal: {mean: 3 slug*ft^2, sigma: 1 ft}}\n"
                           "figures: [final_time_s, 'final.ball.altitud {m}']\n"
                           "probabilities:\n"
                           "  p: 'events.ground.time_s < 5 s'\n"
                           "bogus: 1\n";
  const fs::path file = WriteStudy(dir, text);
  try {
    LoadStudy(file.string());
    FAIL() << "expected a LoadError";
  } catch (const io::LoadError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string() + ":4:3: dispersions.bodies.ball.mas: 'bodies.ball.mas' is not a scenario path"),
              std::string::npos) << what;
    EXPECT_NE(what.find("(did you mean 'bodies.ball.mass'?)"), std::string::npos) << what;
    EXPECT_NE(what.find("bodies.ball.inertia.xx"), std::string::npos) << what;
    EXPECT_NE(what.find(":6:"), std::string::npos) << what;
    EXPECT_NE(what.find("did you mean 'final.ball.altitude {m}'"), std::string::npos) << what;
    EXPECT_NE(what.find("figure 'events.ground.time_s' is not among the study's figures"),
              std::string::npos) << what;
    EXPECT_NE(what.find("bogus"), std::string::npos) << what;
  }
}

// A path of 100,000 characters (an explicit YAML key) is an unknown path like any other:
// it used to overflow the stack of the pattern that finds the path in the message.
TEST(MonteCarloStudy, AnUnknownPathOfAHundredThousandCharactersIsAnError) {
  const fs::path dir = TempDir("long_path");
  const std::string path = "bodies.ball." + std::string(100000, 'x');
  const fs::path file = WriteStudy(dir, "scenario: " + Cannonball() +
                                            "\nsamples: 5\ndispersions:\n  ? " + path +
                                            "\n  : {normal: {mean: 1 slug, sigma: 0.1 slug}}\n");
  try {
    LoadStudy(file.string());
    FAIL() << "expected a LoadError";
  } catch (const io::LoadError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(file.string() + ":4:5: dispersions." + path + ": '" + path +
                        "' is not a scenario path (see sepsim params SCENARIO)"),
              std::string::npos)
        << what.substr(0, 300);
  }
}

// ------------------------------------------------------------------------ determinism

MonteCarloResult RunStudy(const Study& s, const fs::path& dir, int threads, bool resume = false,
                     uint64_t limit = 0) {
  MonteCarloOptions o;
  o.out_dir = dir.string();
  o.threads = threads;
  o.resume = resume;
  o.limit = limit;
  o.fsync = FsyncPolicy::kNever;
  return RunMonteCarlo(s, o);
}

TEST(MonteCarlo, TableIsByteIdenticalForOneAndTwoThreadsAndForRanks) {
  const fs::path dir = TempDir("threads");
  const Study s = LoadStudy(WriteStudy(dir, StudyText(60)).string());
  const MonteCarloResult one = RunStudy(s, dir / "one", 1);
  ASSERT_TRUE(one.complete);
  ASSERT_TRUE(one.wrote_outputs);
  EXPECT_EQ(one.batch.ran, 60u);
  const MonteCarloResult two = RunStudy(s, dir / "two", 2);
  ASSERT_TRUE(two.complete);
  const std::string table = ReadBytes(dir / "one/samples.csv");
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 61);
  EXPECT_EQ(table, ReadBytes(dir / "two/samples.csv"));
  EXPECT_EQ(ReadBytes(dir / "one/statistics.json"), ReadBytes(dir / "two/statistics.json"));
  // Two ranks in one process (as mpirun would start them): rank 0 merges.
  MonteCarloOptions r0, r1;
  r0.out_dir = r1.out_dir = (dir / "ranks").string();
  r0.ranks = r1.ranks = 2;
  r1.rank = 1;
  r0.fsync = r1.fsync = FsyncPolicy::kNever;
  MonteCarloResult res1;
  std::thread t1([&] { res1 = RunMonteCarlo(s, r1); });
  const MonteCarloResult res0 = RunMonteCarlo(s, r0);
  t1.join();
  EXPECT_EQ(res0.batch.ran, 30u);
  EXPECT_EQ(res1.batch.ran, 30u);
  EXPECT_TRUE(res0.wrote_outputs);
  EXPECT_FALSE(res1.wrote_outputs);
  EXPECT_TRUE(fs::exists(dir / "ranks/samples.rank0.log"));
  EXPECT_TRUE(fs::exists(dir / "ranks/samples.rank1.log"));
  EXPECT_EQ(table, ReadBytes(dir / "ranks/samples.csv"));
  // The sample is a function of its index only: RunSample agrees with the table.
  const SampleRecord r = RunSample(s, 17);
  EXPECT_EQ(one.records.at(17).values, r.values);
}

TEST(MonteCarlo, StreamingStatisticsAndMergeOnDiskAreTheSameForThreadsRanksAndResume) {
  // The large-study path on a small study: exact statistics only up to 10 samples and the
  // logs merged in runs of 8 records on disk. The table must be the bytes of the in-memory
  // path, and the streaming statistics the same for 1 and 2 threads, 2 ranks and a resume.
  const fs::path dir = TempDir("streaming");
  const Study s = LoadStudy(WriteStudy(dir, StudyText(40)).string());
  RunStudy(s, dir / "memory", 1);
  auto run = [&](const fs::path& out, int threads, int rank, int ranks, bool resume, uint64_t limit) {
    MonteCarloOptions o;
    o.out_dir = out.string();
    o.threads = threads;
    o.rank = rank;
    o.ranks = ranks;
    o.resume = resume;
    o.limit = limit;
    o.fsync = FsyncPolicy::kNever;
    o.exact_statistics_samples = 10;
    o.merge_run_records = 8;
    return RunMonteCarlo(s, o);
  };
  const MonteCarloResult one = run(dir / "one", 1, 0, 1, false, 0);
  EXPECT_TRUE(one.records.empty()) << "a study beyond the exact threshold keeps no records";
  EXPECT_TRUE(one.statistics.contains("estimators"));
  run(dir / "two", 2, 0, 1, false, 0);
  run(dir / "resumed", 2, 0, 1, false, 13);
  run(dir / "resumed", 1, 0, 1, true, 0);
  MonteCarloResult r1;
  std::thread t1([&] { r1 = run(dir / "ranks", 1, 1, 2, false, 0); });
  run(dir / "ranks", 1, 0, 2, false, 0);
  t1.join();
  const std::string table = ReadBytes(dir / "memory/samples.csv");
  const std::string stats = ReadBytes(dir / "one/statistics.json");
  EXPECT_NE(stats, ReadBytes(dir / "memory/statistics.json"));
  for (const char* name : {"one", "two", "resumed", "ranks"}) {
    SCOPED_TRACE(name);
    EXPECT_EQ(ReadBytes(dir / name / "samples.csv"), table);
    EXPECT_EQ(ReadBytes(dir / name / "statistics.json"), stats);
    EXPECT_EQ(ReadBytes(dir / name / "sensitivity.csv"), ReadBytes(dir / "one/sensitivity.csv"));
    for (const auto& e : fs::directory_iterator(dir / name)) EXPECT_NE(e.path().extension(), ".tmp");
  }
}

TEST(MonteCarlo, RefusesToOverwriteAStudyWithoutResume) {
  const fs::path dir = TempDir("refuse");
  const Study s = LoadStudy(WriteStudy(dir, StudyText(4)).string());
  RunStudy(s, dir / "out", 1);
  EXPECT_THROW(RunStudy(s, dir / "out", 1), std::runtime_error);
  const MonteCarloResult again = RunStudy(s, dir / "out", 1, /*resume=*/true);
  EXPECT_EQ(again.batch.ran, 0u) << "a complete study has nothing left to run";
  EXPECT_EQ(again.resumed, 4u);
  // A log of another study (other seed) is refused on resume.
  StudyOptions other;
  other.seed = 7;
  const Study t = LoadStudy((dir / "study.yaml").string(), other);
  EXPECT_THROW(RunStudy(t, dir / "out", 1, true), std::runtime_error);
}

TEST(MonteCarlo, ResumeAfterAStopOrATornLogEqualsTheUninterruptedStudy) {
  const fs::path dir = TempDir("resume");
  const Study s = LoadStudy(WriteStudy(dir, StudyText(50)).string());
  RunStudy(s, dir / "full", 2);
  const std::string table = ReadBytes(dir / "full/samples.csv");

  // Stopped after 18 samples (a limit), then resumed on another thread count.
  const MonteCarloResult part = RunStudy(s, dir / "stopped", 2, false, 18);
  EXPECT_FALSE(part.complete);
  EXPECT_FALSE(fs::exists(dir / "stopped/samples.csv"));
  const MonteCarloResult rest = RunStudy(s, dir / "stopped", 1, true);
  EXPECT_EQ(rest.resumed, 18u);
  EXPECT_EQ(rest.batch.ran, 32u) << "finished samples are not redone";
  EXPECT_EQ(table, ReadBytes(dir / "stopped/samples.csv"));

  // Killed mid-write: the log cut in the middle of a line (no newline at the end).
  fs::create_directories(dir / "torn");
  const std::string log = ReadBytes(dir / "full/samples.log");
  size_t cut = log.size() * 3 / 5;
  while (log[cut - 1] == '\n') ++cut;  // make sure the cut is inside a line
  const size_t complete_lines = std::count(log.begin(), log.begin() + cut, '\n') - 1;  // - header
  std::ofstream(dir / "torn/samples.log", std::ios::binary) << log.substr(0, cut);
  const MonteCarloResult resumed = RunStudy(s, dir / "torn", 2, true);
  EXPECT_EQ(resumed.resumed, complete_lines);
  EXPECT_EQ(resumed.batch.ran, 50u - complete_lines);
  EXPECT_EQ(table, ReadBytes(dir / "torn/samples.csv"));
  // The repaired log holds every sample exactly once.
  const LogContents contents = ReadSampleLog((dir / "torn/samples.log").string(), s.Columns(), s.fingerprint);
  EXPECT_EQ(contents.records.size(), 50u);
  EXPECT_EQ(contents.report.duplicates, 0u);

  // Extending the study: more samples later, the first ones unchanged.
  StudyOptions more;
  more.samples = 60;
  const Study bigger = LoadStudy((dir / "study.yaml").string(), more);
  const MonteCarloResult ext = RunStudy(bigger, dir / "torn", 1, true);
  EXPECT_EQ(ext.batch.ran, 10u);
  const std::string extended = ReadBytes(dir / "torn/samples.csv");
  EXPECT_EQ(extended.substr(0, table.size()), table);
}

TEST(MonteCarlo, AFailingSampleIsRecordedWithItsReasonAndTheRestComplete) {
  const fs::path dir = TempDir("failing");
  // σ = 1 slug around 1 slug: about 16 % of the masses are negative.
  const Study s = LoadStudy(WriteStudy(dir, StudyText(40, "1 slug")).string());
  const MonteCarloResult r = RunStudy(s, dir / "out", 2);
  ASSERT_TRUE(r.complete);
  ASSERT_EQ(r.records.size(), 40u);
  size_t failed = 0, ok = 0;
  for (const auto& [index, rec] : r.records) {
    const double mass = rec.values[0];
    if (mass <= 0.0) {
      ++failed;
      EXPECT_FALSE(rec.ok) << "sample " << index;
      EXPECT_NE(rec.reason.find("mass"), std::string::npos) << rec.reason;
      EXPECT_NE(rec.reason.find("not positive"), std::string::npos) << rec.reason;
      EXPECT_TRUE(std::isnan(rec.values.back())) << "no figures for a failed sample";
    } else {
      ++ok;
      EXPECT_TRUE(rec.ok) << "sample " << index << ": " << rec.reason;
    }
  }
  EXPECT_GT(failed, 0u) << "the seed must give at least one negative mass";
  EXPECT_GT(ok, 0u);
  const std::string table = ReadBytes(dir / "out/samples.csv");
  EXPECT_NE(table.find(",failed,"), std::string::npos);
  const nlohmann::json stats = nlohmann::json::parse(ReadBytes(dir / "out/statistics.json"));
  EXPECT_EQ(stats["failed"].get<size_t>(), failed);
  EXPECT_EQ(stats["failed_samples"]["events"].get<size_t>(), failed);
}

TEST(MonteCarlo, AnIntegrationFailureIsRecordedAsTheSamplesOutcome) {
  const fs::path dir = TempDir("integration_failure");
  StudyOptions o;
  o.extra_overrides = {"integrator.max_steps=5"};  // a 50 s flight needs more steps
  const Study s = LoadStudy(WriteStudy(dir, StudyText(6)).string(), o);
  const MonteCarloResult r = RunStudy(s, dir / "out", 2);
  ASSERT_TRUE(r.complete);
  ASSERT_EQ(r.records.size(), 6u);
  for (const auto& [index, rec] : r.records) {
    EXPECT_FALSE(rec.ok);
    EXPECT_EQ(rec.reason.rfind("integration failed: ", 0), 0u) << rec.reason;
    EXPECT_FALSE(std::isnan(rec.values[0])) << "the inputs are kept";
  }
}

// The table's column `name` (samples.csv as written: index, status, inputs, figures,
// reason; no field of this study holds a comma).
std::vector<double> TableColumn(const fs::path& table, const std::string& name) {
  std::ifstream in(table);
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    return cells;
  };
  const std::vector<std::string> header = split(line);
  const size_t k = std::find(header.begin(), header.end(), name) - header.begin();
  EXPECT_LT(k, header.size()) << name;
  std::vector<double> values;
  while (std::getline(in, line)) values.push_back(std::strtod(split(line).at(k).c_str(), nullptr));
  return values;
}

// The statistics the study writes, against values computed here from samples.csv by other
// methods: two-pass long-double moments (not Welford), order statistics by nth_element,
// the Wilson limits as roots of their quadratic (p̂ − p)² = z² p (1 − p)/n with z from
// tables, Spearman's ρ by 1 − 6Σd²/(n(n² − 1)) (valid without ties, checked). Only the
// order of the sums differs: 1e-12 relative.
TEST(MonteCarlo, StatisticsAgreeWithTheTable) {
  const fs::path dir = TempDir("stats");
  const Study s = LoadStudy(WriteStudy(dir, StudyText(80)).string());
  const MonteCarloResult r = RunStudy(s, dir / "out", 2);
  ASSERT_EQ(r.records.size(), 80u);
  const nlohmann::json stats = nlohmann::json::parse(ReadBytes(dir / "out/statistics.json"));
  const std::vector<double> t = TableColumn(dir / "out/samples.csv", "events.ground.time_s");
  const std::vector<double> cd =
      TableColumn(dir / "out/samples.csv", "bodies.ball.aero.coefficients.CD");
  ASSERT_EQ(t.size(), 80u);
  ASSERT_EQ(cd.size(), 80u);
  const double n = 80.0;

  long double sum = 0.0L;
  for (double v : t) sum += v;
  const double mean = static_cast<double>(sum / 80.0L);
  long double squares = 0.0L;
  for (double v : t) squares += (v - static_cast<long double>(mean)) * (v - static_cast<long double>(mean));
  const double sigma = std::sqrt(static_cast<double>(squares / 79.0L));
  // Type 7 at p = 0.5 and 0.9 with n = 80: h = 39.5 and 71.1 (0-based order statistics).
  auto order = [&](size_t k) {
    std::vector<double> v = t;
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[k];
  };
  const double p50 = 0.5 * (order(39) + order(40));
  const double p90 = order(71) + 0.1 * (order(72) - order(71));

  const nlohmann::json& f = stats["figures"]["events.ground.time_s"];
  EXPECT_EQ(f["count"].get<size_t>(), 80u);
  EXPECT_NEAR(f["mean"].get<double>(), mean, 1e-12 * mean);
  EXPECT_NEAR(f["sigma"].get<double>(), sigma, 1e-12 * sigma);
  EXPECT_GT(sigma, 0.1) << "a dispersed flight time";
  EXPECT_NEAR(f["percentiles"]["p50"].get<double>(), p50, 1e-12 * p50);
  EXPECT_NEAR(f["percentiles"]["p90"].get<double>(), p90, 1e-12 * p90);

  // Probability of an early landing and its 95 % Wilson interval.
  const size_t early = std::count_if(t.begin(), t.end(), [](double v) { return v < 62.0; });
  ASSERT_GT(early, 0u);  // all 80 with this seed: then the roots are n/(n + z²) and 1
  EXPECT_EQ(stats["probabilities"]["early"]["events"].get<size_t>(), early);
  const double z = 1.959963984540054, ph = early / n;
  const double qa = 1.0 + z * z / n, qb = -(2.0 * ph + z * z / n), qc = ph * ph;
  const double root = std::sqrt(qb * qb - 4.0 * qa * qc);
  EXPECT_NEAR(stats["probabilities"]["early"]["wilson_95"][0].get<double>(), (-qb - root) / (2.0 * qa), 1e-12);
  EXPECT_NEAR(stats["probabilities"]["early"]["wilson_95"][1].get<double>(), (-qb + root) / (2.0 * qa), 1e-12);

  // Spearman's ρ of the flight time with CD. Physics: more drag, shorter flight, so it is
  // clearly negative (CD varies ±20 %, the other inputs less than ±2 %).
  auto ranks = [](const std::vector<double>& v) {
    std::vector<size_t> idx(v.size());
    for (size_t i = 0; i < v.size(); ++i) idx[i] = i;
    std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
    std::vector<double> rank(v.size());
    for (size_t k = 0; k < idx.size(); ++k) rank[idx[k]] = static_cast<double>(k + 1);
    for (size_t k = 1; k < idx.size(); ++k) EXPECT_NE(v[idx[k]], v[idx[k - 1]]) << "a tie";
    return rank;
  };
  const std::vector<double> rt = ranks(t), rc = ranks(cd);
  double d2 = 0.0;
  for (size_t i = 0; i < rt.size(); ++i) d2 += (rt[i] - rc[i]) * (rt[i] - rc[i]);
  const double rho_direct = 1.0 - 6.0 * d2 / (n * (n * n - 1.0));
  const double rho = f["spearman"]["bodies.ball.aero.coefficients.CD"].get<double>();
  EXPECT_NEAR(rho, rho_direct, 1e-12);
  EXPECT_LT(rho, -0.5);
  // The running mean ends at the full-sample mean.
  const nlohmann::json& conv = stats["convergence"]["figures"]["events.ground.time_s"];
  EXPECT_EQ(conv["count"].back().get<size_t>(), 80u);
  EXPECT_NEAR(conv["mean"].back().get<double>(), mean, 1e-12 * mean);
  for (const char* name : {"statistics.csv", "probabilities.csv", "sensitivity.csv", "convergence.csv"})
    EXPECT_GT(fs::file_size(dir / "out" / name), 50u) << name;
}

// -------------------------------------------------------------------------------- sweep

TEST(Sweep, ParsesAxesWithUnits) {
  std::string error;
  auto a = ParseSweepAxis("bodies.ball.mass=0.5:1.5:0.5 slug", {}, &error);
  ASSERT_TRUE(a) << error;
  EXPECT_EQ(a->values, (std::vector<double>{0.5, 1.0, 1.5}));
  EXPECT_EQ(a->Column(), "bodies.ball.mass {slug}");
  EXPECT_EQ(a->si_per_unit, io::ToSi(1.0, "slug"));
  a = ParseSweepAxis("x=30 deg:10 deg:-10 deg", {}, &error);
  ASSERT_TRUE(a) << error;
  EXPECT_EQ(a->values, (std::vector<double>{30, 20, 10}));
  a = ParseSweepAxis("x=1 km:3000 m:1 km", {}, &error);
  ASSERT_TRUE(a) << error;
  EXPECT_EQ(a->values, (std::vector<double>{1, 2, 3})) << "STOP converted to the first unit";
  a = ParseSweepAxis("x=0:1:0.25", {}, &error);
  ASSERT_TRUE(a) << error;
  EXPECT_EQ(a->values.size(), 5u) << "STOP included";
  EXPECT_TRUE(a->unit.empty());
  // Linked paths: one axis, every path set to its value; a path listed twice is an error.
  a = ParseSweepAxis("joints.u.release_angle, joints.l.release_angle=10 deg:30 deg:10 deg", {}, &error);
  ASSERT_TRUE(a) << error;
  ASSERT_EQ(a->paths.size(), 2u);
  EXPECT_EQ(a->paths[0], "joints.u.release_angle");
  EXPECT_EQ(a->paths[1], "joints.l.release_angle");
  EXPECT_EQ(a->values.size(), 3u);
  EXPECT_NEAR(a->si_per_unit, M_PI / 180.0, 1e-15);
  EXPECT_FALSE(ParseSweepAxis("x,x=0:1:0.5", {}, &error));
  EXPECT_NE(error.find("listed twice"), std::string::npos) << error;
  EXPECT_FALSE(ParseSweepAxis("x,=0:1:0.5", {}, &error));
  EXPECT_FALSE(ParseSweepAxis("x=0:1:0", {}, &error));
  EXPECT_FALSE(ParseSweepAxis("x=0:1:-1", {}, &error));
  EXPECT_FALSE(ParseSweepAxis("x=0 m:1 s:1", {}, &error));
  EXPECT_FALSE(ParseSweepAxis("x=0:1", {}, &error));
}

TEST(Sweep, RunsTheGridWithOneRowPerRun) {
  const fs::path dir = TempDir("sweep");
  sim::Problem problem = io::LoadScenario(
      Cannonball(), {"stop_time=80 s", "integrator.rtol=1e-7", "integrator.atol=1e-7", "output.interval=5 s"});
  const PathLookup lookup = ScenarioPathLookup(Cannonball(), {}, problem);
  std::string error;
  std::vector<SweepAxis> axes;
  axes.push_back(*ParseSweepAxis("bodies.ball.mass=0.5:1.5:0.5 slug", lookup, &error));
  axes.push_back(*ParseSweepAxis("bodies.ball.aero.coefficients.CD=0.1:0.2:0.1", lookup, &error));
  ASSERT_FALSE(ParseSweepAxis("bodies.ball.mass=1:2:1 ft", lookup, &error)) << "dimension checked";
  ASSERT_FALSE(ParseSweepAxis("bodies.ball.mas=1:2:1", lookup, &error));
  SweepOptions o;
  o.out_dir = (dir / "out").string();
  o.threads = 2;
  const SweepResult r = RunSweep(problem, axes, o);
  EXPECT_EQ(r.runs, 6u);
  EXPECT_EQ(r.failed, 0u);
  std::ifstream in(dir / "out/sweep.csv");
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("run,status,bodies.ball.mass {slug},bodies.ball.aero.coefficients.CD,", 0), 0u)
      << header;
  const std::vector<std::string> expected = {"0,ok,0.5,0.1,", "1,ok,0.5,0.2,", "2,ok,1,0.1,",
                                             "3,ok,1,0.2,",   "4,ok,1.5,0.1,", "5,ok,1.5,0.2,"};
  std::vector<double> flight_time;
  for (const std::string& prefix : expected) {
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(line.rfind(prefix, 0), 0u) << line;
    EXPECT_TRUE(fs::exists(dir / "out" / ("run_" + line.substr(0, 1)) / "summary.json"));
  }
  EXPECT_FALSE(std::getline(in, line)) << "exactly 6 rows";
  // Each run used its values: heavier balls (same drag) fly longer.
  auto time_of = [&](int k) {
    std::ifstream js(dir / "out" / ("run_" + std::to_string(k)) / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(js);
    return j["events"][0]["time_s"].get<double>();
  };
  EXPECT_LT(time_of(0), time_of(2));
  EXPECT_LT(time_of(2), time_of(4));
  EXPECT_GT(time_of(0), time_of(1)) << "more drag, shorter flight";
}

}  // namespace
}  // namespace sepsim::optimize
