// Tests of a study's statistics read from a record source: byte-identical to the exact
// statistics while the study is small, and, beyond the exact threshold, the streaming
// estimators against the exact values of the same seeded records within their stated
// bounds (those bounds are proven worst cases, counted as the estimators run: no slack).
#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "optimize/montecarlo_study.h"
#include "optimize/random.h"
#include "optimize/statistics.h"

namespace sepsim::optimize {
namespace {

// A study without a scenario: two inputs, a figure in seconds, one with 5 % missing values,
// a boolean (heavy ties), and 2 % failed samples.
Study SyntheticStudy(uint64_t samples) {
  Study s;
  s.file = "synthetic.yaml";
  s.problem.name = "synthetic";
  s.fingerprint = "synthetic";
  s.seed = 3;
  s.samples = samples;
  s.inputs = {"a", "b"};
  s.figures = {"y_s", "z_m", "flag"};
  std::string error;
  s.probabilities.push_back(*ParseCondition("late", "y_s > 1 s", &error));
  s.probabilities.push_back(*ParseCondition("flagged", "flag", &error));
  return s;
}

std::map<uint64_t, SampleRecord> SyntheticRecords(uint64_t samples) {
  std::map<uint64_t, SampleRecord> out;
  for (uint64_t i = 0; i < samples; ++i) {
    Stream s(11, StreamId("records"), i);
    SampleRecord r;
    r.index = i;
    const double a = s.Normal(), b = s.Uniform();
    const double y = a + 0.3 * b + 0.2 * s.Normal();
    const double z = s.Uniform() < 0.05 ? std::nan("") : b * b - 0.1 * a;
    r.values = {a, b, y, z, a > 0.2 ? 1.0 : 0.0};
    if (s.Uniform() < 0.02) {
      r.ok = false;
      r.reason = "synthetic failure";
      for (size_t k = 2; k < r.values.size(); ++k) r.values[k] = std::nan("");
    }
    out.emplace(i, r);
  }
  return out;
}

RecordSource SourceOf(const std::map<uint64_t, SampleRecord>& records) {
  return [&records](const RecordVisitor& visit) {
    for (const auto& [index, r] : records) visit(r);
  };
}

TEST(StudyStatisticsFromASource, SmallStudyIsTheExactStatisticsByteForByte) {
  const Study s = SyntheticStudy(2000);
  const std::map<uint64_t, SampleRecord> records = SyntheticRecords(2000);
  const nlohmann::json exact = StudyStatistics(s, records);
  const nlohmann::json streamed = StudyStatistics(s, SourceOf(records));
  EXPECT_EQ(streamed.dump(2), exact.dump(2));
  EXPECT_FALSE(streamed.contains("estimators"));
  // At the threshold itself the statistics are still exact.
  EXPECT_EQ(StudyStatistics(s, SourceOf(records), 2000).dump(2), exact.dump(2));
}

TEST(StudyStatisticsFromASource, LargeStudyStreamsWithinTheStatedBounds) {
  // 30,000 records with the exact threshold at 1,000: the sketches compact (E > 0), and
  // the exact statistics of the same records are the reference.
  const uint64_t n = 30000;
  const Study s = SyntheticStudy(n);
  const std::map<uint64_t, SampleRecord> records = SyntheticRecords(n);
  const nlohmann::json exact = StudyStatistics(s, records);
  const nlohmann::json est = StudyStatistics(s, SourceOf(records), 1000);
  ASSERT_TRUE(est.contains("estimators"));
  EXPECT_EQ(est["estimators"]["exact_up_to_samples"].get<uint64_t>(), 1000u);
  // Counts, failures and probabilities are exact in both.
  for (const char* key : {"recorded", "ok", "failed", "failed_samples", "first_failures", "probabilities"})
    EXPECT_EQ(est[key], exact[key]) << key;
  // The running estimates are the same Welford sums in the same order: identical.
  EXPECT_EQ(est["convergence"].dump(), exact["convergence"].dump());

  const std::vector<std::string> columns = {"a", "b", "y_s", "z_m", "flag"};
  uint64_t actual_error = 0, largest_bound = 0;
  for (size_t k = 0; k < columns.size(); ++k) {
    SCOPED_TRACE(columns[k]);
    const char* group = k < 2 ? "inputs" : "figures";
    const nlohmann::json& e = est[group][columns[k]];
    const nlohmann::json& x = exact[group][columns[k]];
    for (const char* key : {"count", "missing", "min", "max"}) EXPECT_EQ(e[key], x[key]) << key;
    // Welford against the exact two-pass sums: rounding only (n ε ≈ 7e-12 relative).
    EXPECT_NEAR(e["mean"].get<double>(), x["mean"].get<double>(), 1e-11 * std::fabs(x["sigma"].get<double>()));
    EXPECT_NEAR(e["sigma"].get<double>(), x["sigma"].get<double>(), 1e-11 * x["sigma"].get<double>());
    // Percentiles: between the exact order statistics of ranks t − E and t + E.
    std::vector<double> sorted;
    for (const auto& [index, r] : records)
      if (r.ok && !std::isnan(r.values[k])) sorted.push_back(r.values[k]);
    std::sort(sorted.begin(), sorted.end());
    const uint64_t m = sorted.size(), rank_error = e["percentile_rank_error"].get<uint64_t>();
    if (k == 0) {
      EXPECT_GT(rank_error, 0u) << "the sketch must have compacted";
    }
    // The guaranteed bound at ≈ 3·10⁴ values: 3 compacting levels, E ≈ 3 n/(2k) ≈ 3.7e-4 n.
    EXPECT_LT(static_cast<double>(rank_error), 5e-4 * static_cast<double>(m));
    largest_bound = std::max(largest_bound, rank_error);
    for (const auto& [name, p] : StudyPercentiles()) {
      const uint64_t t = static_cast<uint64_t>(std::floor(static_cast<double>(m - 1) * p)) + 1;
      const uint64_t lo = t > rank_error ? t - rank_error : 1, hi = std::min(m, t + rank_error);
      const double q = e["percentiles"][name].get<double>();
      EXPECT_GE(q, sorted[lo - 1]) << name;
      EXPECT_LE(q, sorted[hi - 1]) << name;
      // The ranks stated for the estimate are its exact ranks among the values.
      const uint64_t first = std::lower_bound(sorted.begin(), sorted.end(), q) - sorted.begin() + 1;
      const uint64_t last = std::upper_bound(sorted.begin(), sorted.end(), q) - sorted.begin();
      EXPECT_EQ(e["percentile_ranks"][name][0].get<uint64_t>(), first) << name;
      EXPECT_EQ(e["percentile_ranks"][name][1].get<uint64_t>(), last) << name;
      actual_error = std::max(actual_error, t < first ? first - t : t > last ? t - last : 0);
    }
  }
  EXPECT_LE(actual_error, largest_bound);
  // Spearman's ρ of each figure with each input within its stated error, and that error
  // useful (the missing z_m values widen its bound by m/2n ≈ 2.5 % in rank).
  for (const char* f : {"y_s", "z_m", "flag"}) {
    for (const char* i : {"a", "b"}) {
      SCOPED_TRACE(std::string(f) + " vs " + i);
      const double rho = est["figures"][f]["spearman"][i].get<double>();
      const double bound = est["figures"][f]["spearman_error"][i].get<double>();
      EXPECT_LE(std::fabs(rho - exact["figures"][f]["spearman"][i].get<double>()), bound);
      EXPECT_LT(bound, std::string(f) == "z_m" ? 0.5 : 0.05);
    }
  }
  EXPECT_LT(est["figures"]["y_s"]["spearman"]["a"].get<double>(), 1.0);
  EXPECT_GT(est["figures"]["y_s"]["spearman"]["a"].get<double>(), 0.9);
}

}  // namespace
}  // namespace sepsim::optimize
