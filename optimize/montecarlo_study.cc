#include "optimize/montecarlo_study.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <Eigen/Eigenvalues>

#include "io/montecarlo_study_reader.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "io/text.h"
#include "io/units.h"
#include "io/atomic_write.h"
#include "optimize/gradient.h"
#include "optimize/statistics.h"

namespace sepsim::optimize {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// FNV-1a, 64 bits.
uint64_t Fnv1a64(const std::string& text) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

void Flatten(const nlohmann::json& node, const std::string& prefix,
             std::vector<std::pair<std::string, double>>* out) {
  auto join = [&](const std::string& key) { return prefix.empty() ? key : prefix + "." + key; };
  if (node.is_object()) {
    for (auto it = node.begin(); it != node.end(); ++it) Flatten(it.value(), join(it.key()), out);
  } else if (node.is_array()) {
    std::map<std::string, int> seen;
    for (size_t i = 0; i < node.size(); ++i) {
      const nlohmann::json& element = node[i];
      if (element.is_object() && element.contains("name") && element["name"].is_string()) {
        std::string key = element["name"].get<std::string>();
        const int n = ++seen[key];
        if (n > 1) key += "#" + std::to_string(n);
        Flatten(element, join(key), out);
      } else {
        Flatten(element, prefix + "[" + std::to_string(i) + "]", out);
      }
    }
  } else if (node.is_boolean()) {
    out->emplace_back(prefix, node.get<bool>() ? 1.0 : 0.0);
  } else if (node.is_number()) {
    out->emplace_back(prefix, node.get<double>());
  }
}

// True if the text is a bare number (no unit).
bool IsBareNumber(const std::string& text) {
  const std::string t = io::TrimBlanks(text);
  if (t.empty()) return false;
  char* end = nullptr;
  std::strtod(t.c_str(), &end);
  return end != t.c_str() && *end == '\0';
}

// Canonical text of the dispersion spec (for the fingerprint).
std::string SerializeSpec(const DispersionSpec& spec) {
  std::ostringstream out;
  auto num = [&](double x) { out << FormatExact(x) << ' '; };
  for (const Dispersion& d : spec.dispersions) {
    out << d.name << (d.relative_to_nominal ? " rel " : " abs ") << d.distribution.index() << ": ";
    std::visit(
        [&](const auto& dist) {
          using D = std::decay_t<decltype(dist)>;
          if constexpr (std::is_same_v<D, NormalDistribution>) {
            num(dist.mean), num(dist.sigma);
          } else if constexpr (std::is_same_v<D, UniformDistribution>) {
            num(dist.lower), num(dist.upper);
          } else if constexpr (std::is_same_v<D, TruncatedNormalDistribution>) {
            num(dist.mean), num(dist.sigma), num(dist.lower), num(dist.upper);
            out << dist.max_redraws << ' ';
          } else if constexpr (std::is_same_v<D, DiscreteDistribution>) {
            for (double v : dist.values) num(v);
            out << "| ";
            for (double w : dist.weights) num(w);
          } else if constexpr (std::is_same_v<D, MultivariateNormalDistribution>) {
            for (const std::string& p : dist.paths) out << p << ' ';
            for (Eigen::Index i = 0; i < dist.mean.size(); ++i) num(dist.mean[i]);
            for (Eigen::Index i = 0; i < dist.factor.size(); ++i) num(dist.factor.data()[i]);
          } else {
            for (const LinearTerm& t : dist.terms) {
              out << t.path << (t.deviation ? " dev " : " val ");
              num(t.coefficient);
            }
            num(dist.offset);
          }
        },
        d.distribution);
    out << '\n';
  }
  for (const auto& [path, value] : spec.nominal) {
    out << path << '=';
    num(value);
  }
  return out.str();
}

}  // namespace

// ------------------------------------------------------------------------------- figures

std::vector<std::pair<std::string, double>> SummaryFigures(const nlohmann::json& summary,
                                                           bool include_integrator) {
  std::vector<std::pair<std::string, double>> out;
  if (!summary.is_object()) return out;
  for (auto it = summary.begin(); it != summary.end(); ++it) {
    if (!include_integrator && it.key() == "integrator") continue;
    Flatten(it.value(), it.key(), &out);
  }
  return out;
}

std::optional<std::string> FigureUnit(const std::string& name) {
  const std::string t = io::TrimBlanks(name);
  const auto open = t.rfind(" {");
  if (open != std::string::npos && !t.empty() && t.back() == '}') {
    return t.substr(open + 2, t.size() - open - 3);
  }
  const auto dot = t.rfind('.');
  const std::string last = dot == std::string::npos ? t : t.substr(dot + 1);
  const auto underscore = last.rfind('_');
  if (underscore == std::string::npos || underscore + 1 >= last.size()) return std::nullopt;
  const std::string word = last.substr(underscore + 1);
  std::string error;
  if (io::ParseUnit(word, &error)) return word;
  return std::nullopt;
}

bool Condition::Holds(double v) const {
  if (std::isnan(v)) return false;
  switch (op) {
    case Op::kLess: return v < threshold;
    case Op::kLessEqual: return v <= threshold;
    case Op::kGreater: return v > threshold;
    case Op::kGreaterEqual: return v >= threshold;
    case Op::kEqual: return v == threshold;
    case Op::kNotEqual: return v != threshold;
  }
  return false;
}

std::optional<Condition> ParseCondition(const std::string& name, const std::string& text,
                                        std::string* error) {
  Condition c;
  c.name = name;
  c.text = text;
  static const std::vector<std::pair<std::string, Condition::Op>> kOps = {
      {"<=", Condition::Op::kLessEqual}, {">=", Condition::Op::kGreaterEqual},
      {"==", Condition::Op::kEqual},     {"!=", Condition::Op::kNotEqual},
      {"<", Condition::Op::kLess},       {">", Condition::Op::kGreater}};
  size_t at = std::string::npos, length = 0;
  for (const auto& [symbol, op] : kOps) {
    const size_t p = text.find(symbol);
    if (p != std::string::npos && (p < at || (p == at && symbol.size() > length))) {
      at = p;
      length = symbol.size();
      c.op = op;
    }
  }
  if (at == std::string::npos) {  // a bare figure: true when non-zero
    c.figure = io::TrimBlanks(text);
    c.op = Condition::Op::kNotEqual;
    c.threshold = 0.0;
    if (c.figure.empty()) {
      *error = "empty condition (expected 'FIGURE OP THRESHOLD', e.g. 'final_time_s < 20 s')";
      return std::nullopt;
    }
    return c;
  }
  c.figure = io::TrimBlanks(text.substr(0, at));
  const std::string rhs = io::TrimBlanks(text.substr(at + length));
  if (c.figure.empty() || rhs.empty()) {
    *error = "'" + text + "': expected 'FIGURE OP THRESHOLD', e.g. 'final_time_s < 20 s'";
    return std::nullopt;
  }
  if (rhs.find_first_of("<>=!") != std::string::npos) {
    *error = "'" + text + "': one comparison per condition";
    return std::nullopt;
  }
  if (IsBareNumber(rhs)) {
    c.threshold = std::strtod(rhs.c_str(), nullptr);
    return c;
  }
  std::string parse_error;
  std::optional<io::Quantity> q = io::ParseAnyQuantity(rhs, &parse_error);
  if (!q) {
    *error = "'" + text + "': threshold '" + rhs + "': " + parse_error;
    return std::nullopt;
  }
  const std::optional<std::string> unit = FigureUnit(c.figure);
  if (!unit) {
    *error = "'" + text + "': the unit of figure '" + c.figure +
             "' is not known from its name (no '{unit}' or '_unit' suffix); write the "
             "threshold as a bare number in the figure's unit";
    return std::nullopt;
  }
  std::optional<io::Unit> u = (*unit == "-" || *unit == "1")
                                  ? std::optional<io::Unit>(io::Unit{1.0, io::dim::kDimensionless})
                                  : io::ParseUnit(*unit, &parse_error);
  if (!u) {
    *error = "'" + text + "': unit '" + *unit + "' of figure '" + c.figure + "': " + parse_error;
    return std::nullopt;
  }
  if (u->dimension != q->dimension) {
    *error = "'" + text + "': threshold '" + rhs + "' is " + io::DimensionName(q->dimension) +
             " but figure '" + c.figure + "' is " + io::DimensionName(u->dimension) + " (" +
             *unit + ")";
    return std::nullopt;
  }
  c.threshold = q->value / u->factor;
  return c;
}

// --------------------------------------------------------------------------------- study

std::vector<std::string> Study::Columns() const {
  std::vector<std::string> columns = inputs;
  columns.insert(columns.end(), figures.begin(), figures.end());
  return columns;
}

namespace {

// The figures of the nominal run's summary, and every declared event's time (so that an
// event the nominal run misses still has a column).
std::vector<std::string> AvailableFigures(io::ReadContext* context,
                                          const io::MonteCarloStudySpec& spec,
                                          const Study& study) {
  std::vector<std::string> available;
  nlohmann::json summary;
  try {
    const sim::Model<double> model = sim::BuildModel(study.problem, sim::Parameters<double>());
    const sim::SimulationResult<double> result = sim::Simulate(model);
    summary = io::RunSummary(model, result, "");
  } catch (const std::exception& e) {
    io::ErrorAt(context, spec.scenario_at,
                "scenario: the nominal run failed: " + std::string(e.what()));
  }
  for (const auto& [name, value] : SummaryFigures(summary, false)) available.push_back(name);
  for (const sim::EventProblem& e : study.problem.events) {
    const std::string name = "events." + e.name + ".time_s";
    if (std::find(available.begin(), available.end(), name) == available.end())
      available.push_back(name);
  }
  return available;
}

// The `figures` list (each a figure of the run summary, once), or all available figures.
void CheckFigures(io::ReadContext* context, const std::optional<io::FigureListSpec>& figures,
                  const std::vector<std::string>& available, Study* study) {
  if (!figures) {
    study->figures = available;
    return;
  }
  if (!figures->is_list) {
    io::ErrorAt(context, figures->at, "figures: expected a list of summary figure names");
    return;
  }
  std::vector<std::string> with_integrator = available;
  for (const auto& [name, value] : SummaryFigures(
           nlohmann::json{
               {"integrator",
                {{"steps", 0}, {"rejected_steps", 0}, {"rhs_evaluations", 0}, {"events", 0}}}},
           true))
    with_integrator.push_back(name);
  for (const io::Located<std::optional<std::string>>& item : figures->names) {
    const std::string& where = item.at.path;
    if (!item.value) {
      io::ErrorAt(context, item.at, where + ": expected a figure name");
      continue;
    }
    const std::string& name = *item.value;
    if (std::find(with_integrator.begin(), with_integrator.end(), name) ==
        with_integrator.end()) {
      std::string message = where + ": '" + name + "' is not a figure of the run summary";
      const std::string guess = io::ClosestMatch(name, with_integrator);
      if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
      io::ErrorAt(context, item.at, message);
      continue;
    }
    if (std::find(study->figures.begin(), study->figures.end(), name) != study->figures.end()) {
      io::ErrorAt(context, item.at, where + ": '" + name + "' is listed twice");
      continue;
    }
    study->figures.push_back(name);
  }
}

// The `probabilities`: conditions on the study's figures.
void CheckProbabilities(io::ReadContext* context, const io::MonteCarloStudySpec& spec,
                        Study* study) {
  if (spec.probabilities_error) {
    io::ErrorAt(context, spec.probabilities_error->at, spec.probabilities_error->value);
  }
  for (const io::ProbabilitySpec& p : spec.probabilities) {
    const std::string& where = p.key_at.path;
    if (!p.condition) {
      io::ErrorAt(context, p.key_at,
                  where + ": expected a condition such as \"final_time_s < 20 s\"");
      continue;
    }
    std::string error;
    std::optional<Condition> c = ParseCondition(p.name, p.condition->value, &error);
    if (!c) {
      io::ErrorAt(context, p.condition->at, where + ": " + error);
      continue;
    }
    if (std::find(study->figures.begin(), study->figures.end(), c->figure) ==
        study->figures.end()) {
      std::string message = where + ": figure '" + c->figure + "' is not among the study's figures";
      const std::string guess = io::ClosestMatch(c->figure, study->figures);
      if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
      io::ErrorAt(context, p.condition->at, message);
      continue;
    }
    study->probabilities.push_back(*c);
  }
}

// Throws the study's errors, with the closest scenario path added to each unknown path.
[[noreturn]] void ThrowStudyErrors(const io::ReadContext& context, const sim::Problem& problem) {
  // Unknown paths: add the closest scenario path to the dispersion reader's message.
  std::map<std::string, double> known;
  try {
    known = KnownParameters(problem);
  } catch (const std::exception&) {
  }
  std::vector<io::Diagnostic> diagnostics = context.diagnostics();
  // "… 'PATH' is not a scenario path", found by hand: std::regex matches recursively, a
  // stack frame per character, and a path of 100,000 characters overflowed the stack. A
  // path longer than any scenario path by far gets no suggestion (edit distances to every
  // known path would cost its length times theirs).
  const std::string tail = "' is not a scenario path";
  for (io::Diagnostic& d : diagnostics) {
    const std::string& msg = d.message;
    if (msg.size() <= tail.size() || msg.compare(msg.size() - tail.size(), tail.size(), tail) != 0)
      continue;
    const size_t close = msg.size() - tail.size();
    const size_t open = msg.rfind('\'', close - 1);
    if (open == std::string::npos || open + 1 == close) continue;
    const std::string path = msg.substr(open + 1, close - open - 1);
    const std::string guess = path.size() > 1000 ? std::string() : SuggestParameterPath(known, path);
    d.message +=
        guess.empty() ? " (see sepsim params SCENARIO)" : " (did you mean '" + guess + "'?)";
  }
  throw io::LoadError(diagnostics);
}

// The fingerprint: what a sample's values depend on.
std::string Fingerprint(const Study& study) {
  sim::Problem canonical = study.problem;
  canonical.source_file.clear();
  std::string identity = "sepsim-study-v1\n" + io::ResolvedScenarioJson(canonical) +
                         "\nseed=" + std::to_string(study.seed) + "\n";
  for (const std::string& c : study.Columns()) identity += c + "\n";
  identity += SerializeSpec(study.spec);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(Fnv1a64(identity)));
  return hex;
}

// The study as run, with the fingerprint and the replay command in a comment.
std::string ResolvedYaml(const io::MonteCarloStudySpec& spec, const Study& study) {
  return "# The study as run by sepsim montecarlo (fingerprint " + study.fingerprint + ", from " +
         fs::absolute(spec.file).string() +
         ").\n# Replay sample I: sepsim run THIS_FILE --sample I --out DIR\n" +
         spec.as_run_yaml + "\n";
}

}  // namespace

Study LoadStudy(const std::string& file, const StudyOptions& options) {
  io::ReadContext context(file);
  io::MonteCarloStudySpec spec = io::ReadMonteCarloStudy(&context, file, options, DrawRules());
  Study study;
  study.file = spec.file;
  study.scenario_file = spec.scenario_file;
  study.overrides = spec.overrides;
  study.problem = spec.problem;
  study.seed = spec.seed;
  study.samples = spec.samples;
  study.spec = spec.dispersions;
  study.inputs = spec.inputs;

  const std::vector<std::string> available = AvailableFigures(&context, spec, study);
  CheckFigures(&context, spec.figures, available, &study);
  for (const std::string& f : study.figures) {
    if (f.find_first_of("\n\r") != std::string::npos)
      throw std::runtime_error("figure name with a newline: " + f);
  }

  CheckProbabilities(&context, spec, &study);
  if (!context.ok()) ThrowStudyErrors(context, study.problem);
  study.fingerprint = Fingerprint(study);
  study.resolved_yaml = ResolvedYaml(spec, study);
  return study;
}

sim::Parameters<double> SampleParameters(const Study& study, uint64_t index) {
  return sim::Parameters<double>(DrawSample(study.spec, study.seed, index));
}

void CheckDispersedModel(const sim::Model<double>& model) {
  for (const sim::BodyModel<double>& body : model.bodies) {
    if (!(body.mass > 0.0) || !std::isfinite(body.mass)) {
      throw std::invalid_argument("invalid dispersed body '" + body.name + "': mass " +
                                  FormatExact(body.mass) + " kg is not positive");
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(body.I_B);
    const Eigen::Vector3d m = eig.eigenvalues();  // ascending
    if (!(m[0] > 0.0) || !m.allFinite()) {
      throw std::invalid_argument("invalid dispersed body '" + body.name +
                                  "': inertia tensor is not positive definite (smallest "
                                  "principal moment " + FormatExact(m[0]) + " kg m^2)");
    }
    // I1 + I2 ≥ I3 up to round-off of the eigen-solver (1e-12 relative).
    if (m[0] + m[1] < m[2] * (1.0 - 1e-12)) {
      throw std::invalid_argument("invalid dispersed body '" + body.name +
                                  "': principal moments violate the triangle inequality (" +
                                  FormatExact(m[0]) + " + " + FormatExact(m[1]) + " < " +
                                  FormatExact(m[2]) + " kg m^2)");
    }
  }
}

SampleRecord RecordFromSummary(const Study& study, uint64_t index,
                               const std::map<std::string, double>& inputs,
                               const nlohmann::json& summary) {
  SampleRecord record;
  record.index = index;
  record.values.reserve(study.inputs.size() + study.figures.size());
  for (const std::string& p : study.inputs) {
    const auto it = inputs.find(p);
    record.values.push_back(it == inputs.end() ? kNaN : it->second);
  }
  std::map<std::string, double> figures;
  for (const auto& [name, value] : SummaryFigures(summary, true)) figures.emplace(name, value);
  for (const std::string& f : study.figures) {
    const auto it = figures.find(f);
    record.values.push_back(it == figures.end() ? kNaN : it->second);
  }
  return record;
}

SampleRecord RunSample(const Study& study, uint64_t index, nlohmann::json* summary_out) {
  if (summary_out) *summary_out = nullptr;
  std::map<std::string, double> inputs;
  auto failed = [&](const std::string& reason) {
    SampleRecord r = RecordFromSummary(study, index, inputs, nlohmann::json::object());
    for (size_t k = study.inputs.size(); k < r.values.size(); ++k) r.values[k] = kNaN;
    r.ok = false;
    r.reason = reason;
    return r;
  };
  try {
    inputs = DrawSample(study.spec, study.seed, index);
  } catch (const std::exception& e) {
    return failed(std::string("sampling: ") + e.what());
  }
  sim::Model<double> model;
  try {
    model = sim::BuildModel(study.problem, sim::Parameters<double>(inputs));
    CheckDispersedModel(model);
  } catch (const std::exception& e) {
    return failed(std::string("model: ") + e.what());
  }
  sim::SimulationResult<double> result;
  try {
    result = sim::Simulate(model);
  } catch (const std::exception& e) {
    return failed(std::string("simulation: ") + e.what());
  }
  nlohmann::json summary = io::RunSummary(model, result, "");
  if (!result.ok()) {
    if (summary_out) *summary_out = summary;
    return failed("integration failed: " + result.integration.message);
  }
  SampleRecord record = RecordFromSummary(study, index, inputs, summary);
  if (summary_out) *summary_out = std::move(summary);
  return record;
}

void WriteStudyCopy(const Study& study, const std::string& path) {
  io::WriteFileAtomic(path, study.resolved_yaml);
}

}  // namespace sepsim::optimize
