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
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <Eigen/Eigenvalues>

#include "io/run_output.h"
#include "io/scenario.h"
#include "io/units.h"
#include "optimize/gradient.h"
#include "optimize/statistics.h"

namespace sepsim::optimize {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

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

// Writes `text` to `path` through a temporary file and a rename.
void WriteFileAtomic(const fs::path& path, const std::string& text) {
  const fs::path temporary = path.string() + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(temporary.string() + ": cannot create");
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(temporary.string() + ": write failed");
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) throw std::runtime_error(path.string() + ": cannot rename into place: " + ec.message());
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// The YAML value at a parameter path ("bodies.ball.mass", "wind.steady_ned[1]"), or an
// undefined node.
YAML::Node NodeAtPath(const YAML::Node& root, const std::string& path) {
  YAML::Node node = root;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '.')) {
    std::vector<int> indices;
    std::string key = part;
    const auto bracket = part.find('[');
    if (bracket != std::string::npos) {
      key = part.substr(0, bracket);
      std::string rest = part.substr(bracket);
      while (!rest.empty() && rest[0] == '[') {
        const auto close = rest.find(']');
        if (close == std::string::npos) return YAML::Node(YAML::NodeType::Undefined);
        indices.push_back(std::atoi(rest.substr(1, close - 1).c_str()));
        rest = rest.substr(close + 1);
      }
    }
    if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& current = node;  // const: operator[] must not insert
    YAML::Node next = current[key];
    if (!next.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    node.reset(next);
    for (int k : indices) {
      if (!node.IsSequence() || k < 0 || static_cast<size_t>(k) >= node.size())
        return YAML::Node(YAML::NodeType::Undefined);
      const YAML::Node& current = node;
      YAML::Node element = current[static_cast<size_t>(k)];
      node.reset(element);
    }
  }
  return node;
}

// True if the text is a bare number (no unit).
bool IsBareNumber(const std::string& text) {
  const std::string t = Trim(text);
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

std::string ResolveRelative(const std::string& base_dir, const std::string& file) {
  fs::path p(file);
  if (p.is_relative()) p = fs::path(base_dir) / p;
  return fs::absolute(p).lexically_normal().string();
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
  const std::string t = Trim(name);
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
    c.figure = Trim(text);
    c.op = Condition::Op::kNotEqual;
    c.threshold = 0.0;
    if (c.figure.empty()) {
      *error = "empty condition (expected 'FIGURE OP THRESHOLD', e.g. 'final_time_s < 20 s')";
      return std::nullopt;
    }
    return c;
  }
  c.figure = Trim(text.substr(0, at));
  const std::string rhs = Trim(text.substr(at + length));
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

PathLookup ScenarioPathLookup(const std::string& scenario_file,
                              const std::vector<std::string>& overrides,
                              const sim::Problem& problem) {
  auto known = std::make_shared<const std::map<std::string, double>>(KnownParameters(problem));
  auto root = std::make_shared<YAML::Node>(YAML::LoadFile(scenario_file));
  for (const std::string& text : overrides) {
    std::string error;
    if (std::optional<io::Override> o = io::ParseOverride(text, &error))
      io::ApplyOverride(*root, o->path, o->value);
  }
  return [known, root](const std::string& path) -> std::optional<PathInfo> {
    const auto it = known->find(path);
    if (it == known->end()) return std::nullopt;
    PathInfo info;
    info.nominal = it->second;
    const YAML::Node node = NodeAtPath(*root, path);
    if (node.IsDefined() && node.IsScalar() && !IsBareNumber(node.Scalar())) {
      std::string error;
      if (std::optional<io::Quantity> q = io::ParseAnyQuantity(node.Scalar(), &error))
        info.dimension = q->dimension;
    }
    return info;
  };
}

std::vector<std::string> Study::Columns() const {
  std::vector<std::string> columns = inputs;
  columns.insert(columns.end(), figures.begin(), figures.end());
  return columns;
}

Study LoadStudy(const std::string& file, const StudyOptions& options) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw io::LoadError({io::Diagnostic{file, 0, 0, "cannot open the study file"}});
  } catch (const YAML::ParserException& e) {
    throw io::LoadError({io::Diagnostic{file, e.mark.line + 1, e.mark.column + 1, e.msg}});
  }
  io::ReadContext context(file);
  if (!root.IsMap()) {
    throw io::LoadError({io::Diagnostic{file, 1, 1,
                                        "expected a study (a map with scenario, dispersions, …)"}});
  }
  io::MapReader top(&context, root, "");
  Study study;
  study.file = file;
  const std::string base_dir = fs::path(file).parent_path().string();
  const std::optional<std::string> scenario = top.RequiredString("scenario");
  // `set`: a list of PATH=VALUE strings.
  if (top.Has("set")) {
    const YAML::Node set = top.Node("set");
    if (!set.IsSequence()) {
      top.Error("set", "set: expected a list of 'PATH=VALUE' overrides");
    } else {
      for (size_t i = 0; i < set.size(); ++i) {
        if (!set[i].IsScalar()) {
          context.Error(set[i].Mark(), "set", "set[" + std::to_string(i) + "]: expected 'PATH=VALUE'");
          continue;
        }
        study.overrides.push_back(set[i].Scalar());
      }
    }
  }
  for (const std::string& o : options.extra_overrides) study.overrides.push_back(o);
  const long seed = top.Integer("seed", 1);
  if (seed < 0) top.Error("seed", "seed: expected a non-negative integer");
  study.seed = options.seed ? *options.seed : static_cast<uint64_t>(std::max(0L, seed));
  const long samples = top.Integer("samples", 0);
  if (samples < 0) top.Error("samples", "samples: expected a positive integer");
  study.samples = options.samples ? *options.samples : static_cast<uint64_t>(std::max(0L, samples));
  if (study.samples == 0 && context.ok()) {
    top.Error("samples", "the study size is not given: 'samples: N' in the study or --samples N");
  }
  top.Known({"dispersions", "figures", "probabilities", "description"});
  top.CheckUnknownKeys();
  if (!scenario) context.ThrowIfErrors();

  // The scenario.
  study.scenario_file = ResolveRelative(base_dir.empty() ? "." : base_dir, *scenario);
  try {
    study.problem = io::LoadScenario(study.scenario_file, study.overrides);
  } catch (const io::LoadError& e) {
    std::vector<io::Diagnostic> all = context.diagnostics();
    all.insert(all.end(), e.diagnostics().begin(), e.diagnostics().end());
    throw io::LoadError(all);
  }
  PathLookup lookup;
  try {
    lookup = ScenarioPathLookup(study.scenario_file, study.overrides, study.problem);
  } catch (const std::exception& e) {
    throw io::LoadError({io::Diagnostic{study.scenario_file, 0, 0, e.what()}});
  }
  study.spec = ReadDispersionSpec(&context, root["dispersions"], "dispersions", lookup,
                                  base_dir.empty() ? "." : base_dir);
  study.inputs = DispersedPaths(study.spec);
  if (study.spec.dispersions.empty() && context.ok()) {
    top.Error("dispersions", "dispersions: the study disperses nothing (see optimize/dispersion.h)");
  }

  // Figures: those of the nominal run, and every declared event's time.
  std::vector<std::string> available;
  {
    nlohmann::json summary;
    try {
      const sim::Model<double> model = sim::BuildModel(study.problem, sim::Parameters<double>());
      const sim::SimulationResult<double> result = sim::Simulate(model);
      summary = io::RunSummary(model, result, "");
    } catch (const std::exception& e) {
      context.Error(top.MarkOf("scenario"), "scenario",
                    "scenario: the nominal run failed: " + std::string(e.what()));
    }
    for (const auto& [name, value] : SummaryFigures(summary, false)) available.push_back(name);
    for (const sim::EventProblem& e : study.problem.events) {
      const std::string name = "events." + e.name + ".time_s";
      if (std::find(available.begin(), available.end(), name) == available.end())
        available.push_back(name);
    }
  }
  if (top.Has("figures")) {
    const YAML::Node list = top.Node("figures");
    if (!list.IsSequence()) {
      top.Error("figures", "figures: expected a list of summary figure names");
    } else {
      std::vector<std::string> with_integrator = available;
      for (const auto& [name, value] : SummaryFigures(
               nlohmann::json{{"integrator", {{"steps", 0}, {"rejected_steps", 0},
                                              {"rhs_evaluations", 0}, {"events", 0}}}},
               true))
        with_integrator.push_back(name);
      for (size_t i = 0; i < list.size(); ++i) {
        const std::string where = "figures[" + std::to_string(i) + "]";
        if (!list[i].IsScalar()) {
          context.Error(list[i].Mark(), where, where + ": expected a figure name");
          continue;
        }
        const std::string name = list[i].Scalar();
        if (std::find(with_integrator.begin(), with_integrator.end(), name) ==
            with_integrator.end()) {
          std::string message = where + ": '" + name + "' is not a figure of the run summary";
          const std::string guess = io::ClosestMatch(name, with_integrator);
          if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
          context.Error(list[i].Mark(), where, message);
          continue;
        }
        if (std::find(study.figures.begin(), study.figures.end(), name) != study.figures.end()) {
          context.Error(list[i].Mark(), where, where + ": '" + name + "' is listed twice");
          continue;
        }
        study.figures.push_back(name);
      }
    }
  } else {
    study.figures = available;
  }
  for (const std::string& f : study.figures) {
    if (f.find_first_of("\n\r") != std::string::npos)
      throw std::runtime_error("figure name with a newline: " + f);
  }

  // Probabilities.
  io::MapReader probabilities = top.Map("probabilities");
  for (const io::MapReader::Entry& entry : probabilities.Entries()) {
    const std::string where = "probabilities." + entry.key;
    if (!entry.value.IsScalar()) {
      context.Error(entry.key_mark, where,
                    where + ": expected a condition such as \"final_time_s < 20 s\"");
      continue;
    }
    std::string error;
    std::optional<Condition> c = ParseCondition(entry.key, entry.value.Scalar(), &error);
    if (!c) {
      context.Error(entry.value.Mark(), where, where + ": " + error);
      continue;
    }
    if (std::find(study.figures.begin(), study.figures.end(), c->figure) == study.figures.end()) {
      std::string message = where + ": figure '" + c->figure + "' is not among the study's figures";
      const std::string guess = io::ClosestMatch(c->figure, study.figures);
      if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
      context.Error(entry.value.Mark(), where, message);
      continue;
    }
    study.probabilities.push_back(*c);
  }
  if (!context.ok()) {
    // Unknown paths: add the closest scenario path to the dispersion reader's message.
    std::map<std::string, double> known;
    try {
      known = KnownParameters(study.problem);
    } catch (const std::exception&) {
    }
    std::vector<io::Diagnostic> diagnostics = context.diagnostics();
    static const std::regex kUnknown("'([^']+)' is not a scenario path$");
    for (io::Diagnostic& d : diagnostics) {
      std::smatch m;
      if (!std::regex_search(d.message, m, kUnknown)) continue;
      const std::string guess = SuggestParameterPath(known, m[1].str());
      d.message += guess.empty() ? " (see sepsim params SCENARIO)" : " (did you mean '" + guess + "'?)";
    }
    throw io::LoadError(diagnostics);
  }

  // Fingerprint: what a sample's values depend on.
  sim::Problem canonical = study.problem;
  canonical.source_file.clear();
  std::string identity = "sepsim-study-v1\n" + io::ResolvedScenarioJson(canonical) +
                         "\nseed=" + std::to_string(study.seed) + "\n";
  for (const std::string& c : study.Columns()) identity += c + "\n";
  identity += SerializeSpec(study.spec);
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(Fnv1a64(identity)));
  study.fingerprint = hex;

  // The study as run.
  YAML::Node copy = YAML::Clone(root);
  copy["scenario"] = study.scenario_file;
  copy["seed"] = study.seed;
  copy["samples"] = study.samples;
  if (!study.overrides.empty()) {
    YAML::Node set(YAML::NodeType::Sequence);
    for (const std::string& o : study.overrides) set.push_back(o);
    copy["set"] = set;
  }
  if (copy["dispersions"].IsMap()) {
    for (auto it = copy["dispersions"].begin(); it != copy["dispersions"].end(); ++it) {
      YAML::Node value = it->second;
      if (value.IsMap() && value["multivariate_normal"].IsMap() &&
          value["multivariate_normal"]["covariance_file"].IsScalar()) {
        value["multivariate_normal"]["covariance_file"] = ResolveRelative(
            base_dir.empty() ? "." : base_dir,
            value["multivariate_normal"]["covariance_file"].Scalar());
      }
    }
  }
  YAML::Emitter emitter;
  emitter << copy;
  study.resolved_yaml = "# The study as run by sepsim montecarlo (fingerprint " +
                        study.fingerprint + ", from " + fs::absolute(file).string() +
                        ").\n# Replay sample I: sepsim run THIS_FILE --sample I --out DIR\n" +
                        std::string(emitter.c_str()) + "\n";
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
  WriteFileAtomic(path, study.resolved_yaml);
}

// ------------------------------------------------------------------------------ running

std::pair<int, int> RankFromEnvironment() {
  auto read = [](const char* rank_name, const char* size_name) -> std::optional<std::pair<int, int>> {
    const char* r = std::getenv(rank_name);
    const char* s = std::getenv(size_name);
    if (!r || !s) return std::nullopt;
    const int rank = std::atoi(r), size = std::atoi(s);
    if (size < 1 || rank < 0 || rank >= size) return std::nullopt;
    return std::make_pair(rank, size);
  };
  if (auto p = read("OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE")) return *p;
  if (auto p = read("PMI_RANK", "PMI_SIZE")) return *p;
  return {0, 1};
}

namespace {

std::vector<fs::path> StudyLogs(const std::string& out_dir) {
  static const std::regex kLogName(R"(samples(\.rank[0-9]+)?\.log)");
  std::vector<fs::path> logs;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(out_dir, ec)) {
    if (e.is_regular_file() && std::regex_match(e.path().filename().string(), kLogName))
      logs.push_back(e.path());
  }
  std::sort(logs.begin(), logs.end());
  return logs;
}

}  // namespace

std::map<uint64_t, SampleRecord> ReadStudyRecords(const Study& study, const std::string& out_dir) {
  std::vector<LogContents> logs;
  const std::vector<std::string> columns = study.Columns();
  for (const fs::path& p : StudyLogs(out_dir))
    logs.push_back(ReadSampleLog(p.string(), columns, study.fingerprint));
  std::map<uint64_t, SampleRecord> merged = MergeRecords(logs);
  for (auto it = merged.begin(); it != merged.end();) {
    it = it->first >= study.samples ? merged.erase(it) : std::next(it);
  }
  return merged;
}

MonteCarloResult RunMonteCarlo(const Study& study, const MonteCarloOptions& options) {
  if (options.ranks < 1 || options.rank < 0 || options.rank >= options.ranks)
    throw std::invalid_argument("RunMonteCarlo: need 0 <= rank < ranks");
  const fs::path dir(options.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the output folder: " + ec.message());
  const fs::path own = dir / (options.ranks > 1
                                  ? "samples.rank" + std::to_string(options.rank) + ".log"
                                  : std::string("samples.log"));
  if (!options.resume && (fs::exists(own) || fs::exists(dir / "samples.csv"))) {
    throw std::runtime_error(dir.string() +
                             " already holds a study: pass --resume to continue it, or "
                             "choose another --out");
  }
  const std::vector<std::string> columns = study.Columns();
  // Records of the other logs (other ranks, earlier runs with another rank count).
  std::set<uint64_t> done_elsewhere;
  for (const fs::path& p : StudyLogs(dir.string())) {
    if (p.filename() == own.filename()) continue;
    for (const auto& [index, record] : ReadSampleLog(p.string(), columns, study.fingerprint).records)
      done_elsewhere.insert(index);
  }
  SampleLog::Options log_options;
  log_options.fsync = options.fsync;
  SampleLog log(own.string(), columns, study.fingerprint, log_options);
  if (options.rank == 0) WriteStudyCopy(study, (dir / "study.yaml").string());

  MonteCarloResult result;
  std::vector<uint64_t> pending;
  uint64_t mine_total = 0, mine_done = 0;
  for (uint64_t i = 0; i < study.samples; ++i) {
    const bool done = log.IsDone(i) || done_elsewhere.count(i) > 0;
    if (done) ++result.resumed;
    if (i % static_cast<uint64_t>(options.ranks) != static_cast<uint64_t>(options.rank)) continue;
    ++mine_total;
    if (done) {
      ++mine_done;
    } else {
      pending.push_back(i);
    }
  }
  const bool limited = options.limit > 0 && pending.size() > options.limit;
  if (limited) pending.resize(options.limit);

  BatchOptions batch;
  batch.threads = options.threads;
  batch.on_record = [&log](const SampleRecord& r) { log.Append(r); };
  batch.failure_values = [&study](uint64_t index) {  // a sample that threw: its inputs
    std::map<std::string, double> inputs = DrawSample(study.spec, study.seed, index);
    std::vector<double> values = RecordFromSummary(study, index, inputs, nlohmann::json::object()).values;
    for (size_t k = study.inputs.size(); k < values.size(); ++k) values[k] = kNaN;
    return values;
  };
  batch.progress = options.progress;
  batch.already_done = mine_done;
  batch.total = mine_total;
  const SampleFunction fn = [&study](uint64_t index) { return RunSample(study, index); };
  result.batch = RunBatch(pending, fn, batch);
  log.Sync();
  if (limited || options.rank != 0) {
    result.complete = !limited && options.ranks == 1;
    return result;
  }
  // Rank 0: wait for the other ranks' parts, then merge.
  for (;;) {
    std::map<uint64_t, SampleRecord> records;
    try {
      records = ReadStudyRecords(study, dir.string());
    } catch (const std::exception&) {
      if (options.ranks == 1) throw;
      // Another rank may be writing its header right now: read again.
    }
    if (records.size() == study.samples) {
      result.records = std::move(records);
      result.complete = true;
      break;
    }
    if (options.ranks == 1) {
      throw std::runtime_error("study incomplete after the run: " + std::to_string(records.size()) +
                               " of " + std::to_string(study.samples) + " samples recorded");
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(options.merge_poll_s));
  }
  WriteStudyOutputs(study, result.records, dir.string());
  result.wrote_outputs = true;
  return result;
}

// --------------------------------------------------------------------------- statistics

namespace {

const std::vector<std::pair<std::string, double>> kPercentiles = {
    {"p01", 0.01}, {"p05", 0.05}, {"p10", 0.10}, {"p50", 0.50},
    {"p90", 0.90}, {"p95", 0.95}, {"p99", 0.99}};

nlohmann::json Moments(const std::vector<double>& values, size_t missing) {
  nlohmann::json j;
  j["count"] = values.size();
  j["missing"] = missing;
  j["mean"] = Mean(values);
  j["sigma"] = StandardDeviation(values);
  j["min"] = values.empty() ? kNaN : *std::min_element(values.begin(), values.end());
  j["max"] = values.empty() ? kNaN : *std::max_element(values.begin(), values.end());
  std::vector<double> ps;
  for (const auto& [name, p] : kPercentiles) ps.push_back(p);
  const std::vector<double> q = values.empty() ? std::vector<double>(ps.size(), kNaN)
                                               : Percentiles(values, ps);
  nlohmann::json pj;
  for (size_t k = 0; k < ps.size(); ++k) pj[kPercentiles[k].first] = q[k];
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

std::string Num(const nlohmann::json& j) {
  return j.is_number() ? FormatExact(j.get<double>()) : std::string("nan");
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
  s["probabilities"] = probabilities;
  s["convergence"] = {{"figures", convergence_figures}, {"probabilities", convergence_probabilities}};
  (void)columns;
  return s;
}

void WriteStudyOutputs(const Study& study, const std::map<uint64_t, SampleRecord>& records,
                       const std::string& out_dir) {
  const fs::path dir(out_dir);
  WriteSampleTable((dir / "samples.csv").string(), study.Columns(), records);
  const nlohmann::json s = StudyStatistics(study, records);
  WriteFileAtomic(dir / "statistics.json", s.dump(2) + "\n");

  std::string csv = "kind,name,count,missing,mean,sigma,min";
  for (const auto& [name, p] : kPercentiles) csv += "," + name;
  csv += ",max\n";
  auto row = [&](const std::string& kind, const std::string& name, const nlohmann::json& m) {
    csv += kind + "," + CsvField(name) + "," + std::to_string(m["count"].get<size_t>()) + "," +
           std::to_string(m["missing"].get<size_t>()) + "," + Num(m["mean"]) + "," +
           Num(m["sigma"]) + "," + Num(m["min"]);
    for (const auto& [pname, p] : kPercentiles) csv += "," + Num(m["percentiles"][pname]);
    csv += "," + Num(m["max"]) + "\n";
  };
  for (const std::string& p : study.inputs) row("input", p, s["inputs"][p]);
  for (const std::string& f : study.figures) row("figure", f, s["figures"][f]);
  WriteFileAtomic(dir / "statistics.csv", csv);

  std::string prob =
      "name,condition,events,trials,estimate,wilson_95_lower,wilson_95_upper,"
      "clopper_pearson_95_lower,clopper_pearson_95_upper\n";
  auto prow = [&](const std::string& name, const std::string& condition, const nlohmann::json& p) {
    prob += CsvField(name) + "," + CsvField(condition) + "," +
            std::to_string(p["events"].get<size_t>()) + "," +
            std::to_string(p["trials"].get<size_t>()) + "," + Num(p["estimate"]) + "," +
            Num(p["wilson_95"][0]) + "," + Num(p["wilson_95"][1]) + "," +
            Num(p["clopper_pearson_95"][0]) + "," + Num(p["clopper_pearson_95"][1]) + "\n";
  };
  prow("failed_samples", "sample failed", s["failed_samples"]);
  for (const Condition& c : study.probabilities) prow(c.name, c.text, s["probabilities"][c.name]);
  WriteFileAtomic(dir / "probabilities.csv", prob);

  std::string sens = "figure";
  for (const std::string& p : study.inputs) sens += "," + CsvField(p);
  sens += "\n";
  for (const std::string& f : study.figures) {
    sens += CsvField(f);
    for (const std::string& p : study.inputs) sens += "," + Num(s["figures"][f]["spearman"][p]);
    sens += "\n";
  }
  WriteFileAtomic(dir / "sensitivity.csv", sens);

  std::string conv = "statistic,name,count,value,lower,upper\n";
  for (const std::string& f : study.figures) {
    const nlohmann::json& c = s["convergence"]["figures"][f];
    for (size_t k = 0; k < c["count"].size(); ++k) {
      const std::string n = std::to_string(c["count"][k].get<size_t>());
      conv += "mean," + CsvField(f) + "," + n + "," + Num(c["mean"][k]) + ",,\n";
      conv += "sigma," + CsvField(f) + "," + n + "," + Num(c["sigma"][k]) + ",,\n";
    }
  }
  for (const Condition& c : study.probabilities) {
    const nlohmann::json& p = s["convergence"]["probabilities"][c.name];
    for (size_t k = 0; k < p["count"].size(); ++k) {
      conv += "probability," + CsvField(c.name) + "," + std::to_string(p["count"][k].get<size_t>()) +
              "," + Num(p["estimate"][k]) + "," + Num(p["wilson_95_lower"][k]) + "," +
              Num(p["wilson_95_upper"][k]) + "\n";
    }
  }
  WriteFileAtomic(dir / "convergence.csv", conv);
}

}  // namespace sepsim::optimize
