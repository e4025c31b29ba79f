// The statistics of a Monte Carlo study's records (statistics.json).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>

#include "optimize/montecarlo_study.h"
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

}  // namespace

nlohmann::json StudyStatistics(const Study& study, const std::map<uint64_t, SampleRecord>& records) {
  using nlohmann::json;
  json s;
  s["study"] = fs::path(study.file).filename().string();
  s["scenario"] = study.problem.name;
  s["fingerprint"] = study.fingerprint;
  s["seed"] = study.seed;
  s["samples"] = study.samples;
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
