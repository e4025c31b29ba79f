// The statistics of a Monte Carlo study's records (statistics.json).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "optimize/montecarlo_study.h"
#include "optimize/quantile_sketch.h"
#include "optimize/statistics.h"

namespace sepsim::optimize {

namespace fs = std::filesystem;

const std::vector<std::pair<std::string, double>>& StudyPercentiles() {
  static const std::vector<std::pair<std::string, double>> kPercentiles = {
      {"p01", 0.01}, {"p05", 0.05}, {"p10", 0.10}, {"p50", 0.50},
      {"p90", 0.90}, {"p95", 0.95}, {"p99", 0.99}};
  return kPercentiles;
}

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

nlohmann::json Moments(const std::vector<double>& values, size_t missing) {
  nlohmann::json j;
  j["count"] = values.size();
  j["missing"] = missing;
  j["mean"] = Mean(values);
  j["sigma"] = StandardDeviation(values);
  j["min"] = values.empty() ? kNaN : *std::min_element(values.begin(), values.end());
  j["max"] = values.empty() ? kNaN : *std::max_element(values.begin(), values.end());
  std::vector<double> ps;
  for (const auto& [name, p] : StudyPercentiles()) ps.push_back(p);
  const std::vector<double> q = values.empty() ? std::vector<double>(ps.size(), kNaN)
                                               : Percentiles(values, ps);
  nlohmann::json pj;
  for (size_t k = 0; k < ps.size(); ++k) pj[StudyPercentiles()[k].first] = q[k];
  j["percentiles"] = pj;
  return j;
}

nlohmann::json Probability(size_t events, size_t trials) {
  const ProbabilityEstimate w = WilsonInterval(events, trials, 0.95);
  const ProbabilityEstimate cp = ClopperPearsonInterval(events, trials, 0.95);
  return {{"events", events},
          {"trials", trials},
          {"estimate", w.estimate},
          {"wilson_95", {w.lower, w.upper}},
          {"clopper_pearson_95", {cp.lower, cp.upper}}};
}

// The probability of each condition of the study over the ok samples, and its convergence.
void AddProbabilities(const Study& study, const std::vector<const SampleRecord*>& ok,
                      nlohmann::json* s) {
  using nlohmann::json;
  json probabilities = json::object();
  json convergence_probabilities = json::object();
  for (const Condition& c : study.probabilities) {
    const size_t k = study.inputs.size() +
                     (std::find(study.figures.begin(), study.figures.end(), c.figure) -
                      study.figures.begin());
    std::vector<bool> events;
    for (const SampleRecord* r : ok) events.push_back(c.Holds(r->values[k]));
    const size_t n_events = static_cast<size_t>(std::count(events.begin(), events.end(), true));
    json j = Probability(n_events, events.size());
    j["condition"] = c.text;
    probabilities[c.name] = j;
    const std::vector<size_t> checkpoints = ConvergenceCheckpoints(events.size());
    json count = json::array(), est = json::array(), lo = json::array(), hi = json::array();
    for (const RunningPoint& p : RunningProbability(events, checkpoints, 0.95)) {
      count.push_back(p.count);
      est.push_back(p.value);
      lo.push_back(p.lower);
      hi.push_back(p.upper);
    }
    convergence_probabilities[c.name] = {{"count", count}, {"estimate", est},
                                         {"wilson_95_lower", lo}, {"wilson_95_upper", hi}};
  }
  (*s)["probabilities"] = probabilities;
  (*s)["convergence"]["probabilities"] = convergence_probabilities;
}

// One column of a large study: moments, extremes and a quantile sketch of its values.
struct ColumnStream {
  RunningMoments moments;
  size_t missing = 0;
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  QuantileSketch sketch;
  void Add(double x) {
    if (std::isnan(x)) {
      ++missing;
      return;
    }
    moments.Add(x);
    min = std::min(min, x);
    max = std::max(max, x);
    sketch.Add(x);
  }
  // Exact ranks of the percentile estimates, counted in the second pass.
  std::vector<double> estimates;
  std::vector<uint64_t> below, at_most;
  void Estimate(const QuantileSummary& summary) {
    for (const auto& [name, p] : StudyPercentiles()) estimates.push_back(summary.Quantile(p));
    below.assign(estimates.size(), 0);
    at_most.assign(estimates.size(), 0);
  }
  void Rank(double x) {
    if (std::isnan(x)) return;
    for (size_t q = 0; q < estimates.size(); ++q) {
      below[q] += x < estimates[q] ? 1 : 0;
      at_most[q] += x <= estimates[q] ? 1 : 0;
    }
  }
  nlohmann::json Json(const QuantileSummary& summary) const {
    nlohmann::json j;
    const bool empty = moments.count() == 0;
    j["count"] = moments.count();
    j["missing"] = missing;
    j["mean"] = empty ? kNaN : moments.mean();
    j["sigma"] = moments.sigma();
    j["min"] = empty ? kNaN : min;
    j["max"] = empty ? kNaN : max;
    nlohmann::json pj;
    nlohmann::json ranks;
    for (size_t q = 0; q < estimates.size(); ++q) {
      const std::string& name = StudyPercentiles()[q].first;
      pj[name] = estimates[q];
      if (!empty) ranks[name] = {below[q] + 1, at_most[q]};
    }
    j["percentiles"] = pj;
    j["percentile_rank_error"] = summary.rank_error_bound();
    j["percentile_ranks"] = empty ? nlohmann::json::object() : ranks;
    return j;
  }
};

double Value(const SampleRecord& r, size_t k) { return k < r.values.size() ? r.values[k] : kNaN; }

// The keys statistics.json opens with: which study, scenario, inputs and draws it is of.
nlohmann::json StatisticsHeader(const Study& study) {
  nlohmann::json s;
  s["study"] = fs::path(study.file).filename().string();
  s["scenario"] = study.problem.name;
  s["fingerprint"] = study.fingerprint;
  s["seed"] = study.seed;
  s["samples"] = study.samples;
  return s;
}

// The statistics of a study too large to keep its values: two passes over the records in
// index order (the first for moments, sketches and counts; the second for the running
// estimates, whose checkpoints need the counts, and the rank correlations, which need the
// sketches of both columns).
nlohmann::json StreamingStatistics(const Study& study, const RecordSource& source,
                                   uint64_t exact_samples) {
  using nlohmann::json;
  json s = StatisticsHeader(study);
  const size_t num_inputs = study.inputs.size(), num_columns = num_inputs + study.figures.size();
  std::vector<size_t> condition_column;
  for (const Condition& c : study.probabilities) {
    condition_column.push_back(num_inputs + (std::find(study.figures.begin(), study.figures.end(),
                                                       c.figure) - study.figures.begin()));
  }
  std::vector<ColumnStream> columns(num_columns);
  std::vector<size_t> events(study.probabilities.size(), 0);
  size_t ok = 0, failed = 0;
  json first_failures = json::array();
  source([&](const SampleRecord& r) {
    if (r.index >= study.samples) return;
    if (!r.ok) {
      ++failed;
      if (first_failures.size() < 20) first_failures.push_back({{"index", r.index}, {"reason", r.reason}});
      return;
    }
    ++ok;
    for (size_t k = 0; k < num_columns; ++k) columns[k].Add(Value(r, k));
    for (size_t c = 0; c < events.size(); ++c)
      events[c] += study.probabilities[c].Holds(Value(r, condition_column[c])) ? 1 : 0;
  });
  s["recorded"] = ok + failed;
  s["ok"] = ok;
  s["failed"] = failed;
  s["failed_samples"] = Probability(failed, ok + failed);
  s["first_failures"] = first_failures;

  std::vector<QuantileSummary> summaries;
  for (ColumnStream& c : columns) {
    summaries.push_back(c.sketch.Summary());
    c.Estimate(summaries.back());
  }
  // Second pass: running estimates and rank correlations.
  struct Running {
    std::vector<size_t> checkpoints;
    size_t next = 0;
    RunningMoments moments;
    json count = json::array(), mean = json::array(), sigma = json::array();
  };
  std::vector<Running> running(study.figures.size());
  for (size_t f = 0; f < running.size(); ++f)
    running[f].checkpoints = ConvergenceCheckpoints(columns[num_inputs + f].moments.count());
  const std::vector<size_t> ok_checkpoints = ConvergenceCheckpoints(ok);
  struct RunningEvents {
    size_t next = 0, events = 0;
    json count = json::array(), estimate = json::array(), lower = json::array(), upper = json::array();
  };
  std::vector<RunningEvents> running_events(study.probabilities.size());
  std::vector<SketchSpearman> spearman;  // [figure][input]
  for (size_t f = 0; f < study.figures.size(); ++f) {
    for (size_t i = 0; i < num_inputs; ++i) spearman.emplace_back(&summaries[i], &summaries[num_inputs + f]);
  }
  size_t ok_seen = 0;
  std::vector<double> ranks(num_columns);  // of this record's values, from the sketches
  source([&](const SampleRecord& r) {
    if (r.index >= study.samples || !r.ok) return;
    ++ok_seen;
    for (size_t k = 0; k < num_columns; ++k) {
      const double x = Value(r, k);
      columns[k].Rank(x);
      ranks[k] = std::isnan(x) ? kNaN : summaries[k].MidRank(x);
    }
    for (size_t f = 0; f < running.size(); ++f) {
      const double y = Value(r, num_inputs + f);
      if (std::isnan(y)) continue;
      Running& run = running[f];
      run.moments.Add(y);
      if (run.next < run.checkpoints.size() && run.moments.count() == run.checkpoints[run.next]) {
        run.count.push_back(run.moments.count());
        run.mean.push_back(run.moments.mean());
        run.sigma.push_back(run.moments.sigma());
        ++run.next;
      }
      for (size_t i = 0; i < num_inputs; ++i) {
        if (!std::isnan(ranks[i])) spearman[f * num_inputs + i].AddRanks(ranks[i], ranks[num_inputs + f]);
      }
    }
    for (size_t c = 0; c < running_events.size(); ++c) {
      RunningEvents& e = running_events[c];
      e.events += study.probabilities[c].Holds(Value(r, condition_column[c])) ? 1 : 0;
      if (e.next < ok_checkpoints.size() && ok_seen == ok_checkpoints[e.next]) {
        const ProbabilityEstimate w = WilsonInterval(e.events, ok_seen, 0.95);
        e.count.push_back(ok_seen);
        e.estimate.push_back(w.estimate);
        e.lower.push_back(w.lower);
        e.upper.push_back(w.upper);
        ++e.next;
      }
    }
  });

  json inputs = json::object();
  for (size_t k = 0; k < num_inputs; ++k) inputs[study.inputs[k]] = columns[k].Json(summaries[k]);
  s["inputs"] = inputs;
  json figures = json::object(), convergence_figures = json::object();
  for (size_t f = 0; f < study.figures.size(); ++f) {
    json j = columns[num_inputs + f].Json(summaries[num_inputs + f]);
    json rho = json::object(), error = json::object();
    for (size_t i = 0; i < num_inputs; ++i) {
      rho[study.inputs[i]] = spearman[f * num_inputs + i].value();
      error[study.inputs[i]] = spearman[f * num_inputs + i].ErrorBound();
    }
    j["spearman"] = rho;
    j["spearman_error"] = error;
    figures[study.figures[f]] = j;
    convergence_figures[study.figures[f]] = {
        {"count", running[f].count}, {"mean", running[f].mean}, {"sigma", running[f].sigma}};
  }
  s["figures"] = figures;
  json probabilities = json::object(), convergence_probabilities = json::object();
  for (size_t c = 0; c < study.probabilities.size(); ++c) {
    json j = Probability(events[c], ok);
    j["condition"] = study.probabilities[c].text;
    probabilities[study.probabilities[c].name] = j;
    const RunningEvents& e = running_events[c];
    convergence_probabilities[study.probabilities[c].name] = {
        {"count", e.count}, {"estimate", e.estimate}, {"wilson_95_lower", e.lower},
        {"wilson_95_upper", e.upper}};
  }
  s["probabilities"] = probabilities;
  s["convergence"]["probabilities"] = convergence_probabilities;
  s["convergence"]["figures"] = convergence_figures;
  s["estimators"] = {
      {"exact_up_to_samples", exact_samples},
      {"moments", "Welford, one pass in sample-index order; min, max and counts exact"},
      {"percentiles",
       "deterministic KLL quantile sketch, k = " + std::to_string(QuantileSketch::kDefaultCapacity) +
           ": the estimate of p is the exact order statistic of every rank in the column's "
           "percentile_ranks [lo, hi] (1-based, counted in a second pass); Hyndman-Fan type 7 "
           "interpolates between ranks t = floor((n - 1) p) + 1 and t + 1; guaranteed: "
           "|rank - t| <= E, the column's percentile_rank_error"},
      {"probabilities", "exact counts"},
      {"spearman",
       "Pearson correlation of the average ranks the sketches give each pair (second pass); "
       "|estimate - exact| <= the figure's spearman_error of that input"}};
  return s;
}

}  // namespace

nlohmann::json StudyStatistics(const Study& study, const RecordSource& records,
                               uint64_t exact_samples) {
  if (study.samples > exact_samples) return StreamingStatistics(study, records, exact_samples);
  std::map<uint64_t, SampleRecord> kept;
  records([&](const SampleRecord& r) {
    if (r.index < study.samples) kept.emplace(r.index, r);
  });
  return StudyStatistics(study, kept);
}

nlohmann::json StudyStatistics(const Study& study, const std::map<uint64_t, SampleRecord>& records) {
  using nlohmann::json;
  json s = StatisticsHeader(study);
  std::vector<const SampleRecord*> ok;
  size_t failed = 0;
  json first_failures = json::array();
  for (const auto& [index, r] : records) {
    if (index >= study.samples) continue;
    if (r.ok) {
      ok.push_back(&r);
    } else {
      ++failed;
      if (first_failures.size() < 20) first_failures.push_back({{"index", index}, {"reason", r.reason}});
    }
  }
  s["recorded"] = ok.size() + failed;
  s["ok"] = ok.size();
  s["failed"] = failed;
  s["failed_samples"] = Probability(failed, ok.size() + failed);
  s["first_failures"] = first_failures;

  const std::vector<std::string> columns = study.Columns();
  // Column k over the ok samples in index order, NaNs dropped; and paired columns.
  auto column = [&](size_t k, size_t* missing) {
    std::vector<double> v;
    size_t m = 0;
    for (const SampleRecord* r : ok) {
      const double x = k < r->values.size() ? r->values[k] : kNaN;
      if (std::isnan(x)) {
        ++m;
      } else {
        v.push_back(x);
      }
    }
    if (missing) *missing = m;
    return v;
  };
  json inputs = json::object();
  for (size_t k = 0; k < study.inputs.size(); ++k) {
    size_t missing = 0;
    inputs[study.inputs[k]] = Moments(column(k, &missing), missing);
  }
  s["inputs"] = inputs;
  json figures = json::object();
  json convergence_figures = json::object();
  for (size_t f = 0; f < study.figures.size(); ++f) {
    const size_t k = study.inputs.size() + f;
    size_t missing = 0;
    const std::vector<double> v = column(k, &missing);
    json j = Moments(v, missing);
    json sensitivity = json::object();
    for (size_t i = 0; i < study.inputs.size(); ++i) {
      std::vector<double> x, y;
      for (const SampleRecord* r : ok) {
        if (std::isnan(r->values[i]) || std::isnan(r->values[k])) continue;
        x.push_back(r->values[i]);
        y.push_back(r->values[k]);
      }
      sensitivity[study.inputs[i]] = SpearmanCorrelation(x, y);
    }
    j["spearman"] = sensitivity;
    figures[study.figures[f]] = j;
    const std::vector<size_t> checkpoints = ConvergenceCheckpoints(v.size());
    json c;
    json count = json::array(), mean = json::array(), sigma = json::array();
    const std::vector<RunningPoint> m = RunningMean(v, checkpoints);
    const std::vector<RunningPoint> sd = RunningSigma(v, checkpoints);
    for (size_t p = 0; p < m.size(); ++p) {
      count.push_back(m[p].count);
      mean.push_back(m[p].value);
      sigma.push_back(sd[p].value);
    }
    convergence_figures[study.figures[f]] = {{"count", count}, {"mean", mean}, {"sigma", sigma}};
  }
  s["figures"] = figures;
  AddProbabilities(study, ok, &s);
  s["convergence"]["figures"] = convergence_figures;
  (void)columns;
  return s;
}

}  // namespace sepsim::optimize
