#include "io/montecarlo_study_reader.h"

#include <algorithm>
#include <filesystem>

#include "io/scenario.h"
#include "io/scenario_parameters.h"

namespace sepsim::io {

namespace fs = std::filesystem;

namespace {

// `set`: a list of PATH=VALUE strings.
void ReadSet(ReadContext* context, MapReader* top, std::vector<std::string>* overrides) {
  if (!top->Has("set")) return;
  const YAML::Node set = top->Node("set");
  if (!set.IsSequence()) {
    top->Error("set", "set: expected a list of 'PATH=VALUE' overrides");
    return;
  }
  for (size_t i = 0; i < set.size(); ++i) {
    if (!set[i].IsScalar()) {
      context->Error(set[i].Mark(), "set", "set[" + std::to_string(i) + "]: expected 'PATH=VALUE'");
      continue;
    }
    overrides->push_back(set[i].Scalar());
  }
}

// The `figures` list as written (checked against the run summary by optimize).
std::optional<FigureListSpec> ReadFigureList(MapReader* top) {
  if (!top->Has("figures")) return std::nullopt;
  FigureListSpec figures;
  const YAML::Node list = top->Node("figures");
  figures.at = SourceLocation{top->MarkOf("figures"), "figures"};
  figures.is_list = list.IsSequence();
  if (!figures.is_list) return figures;
  for (size_t i = 0; i < list.size(); ++i) {
    Located<std::optional<std::string>> name;
    name.at = SourceLocation{list[i].Mark(), "figures[" + std::to_string(i) + "]"};
    if (list[i].IsScalar()) name.value = list[i].Scalar();
    figures.names.push_back(std::move(name));
  }
  return figures;
}

// The `probabilities` map as written (the conditions are parsed and checked by optimize).
void ReadProbabilityList(const std::string& file, MapReader* top, MonteCarloStudySpec* spec) {
  // The error of a value that is not a map is kept for the check, which reports it in order.
  ReadContext section_errors(file);
  MapReader probabilities(&section_errors, top->Node("probabilities"), "probabilities");
  if (!section_errors.ok()) {
    spec->probabilities_error = Located<std::string>{
        section_errors.diagnostics().front().message,
        SourceLocation{top->Node("probabilities").Mark(), "probabilities"}};
  }
  for (const MapReader::Entry& entry : probabilities.Entries()) {
    ProbabilitySpec p;
    p.name = entry.key;
    p.key_at = SourceLocation{entry.key_mark, "probabilities." + entry.key};
    if (entry.value.IsScalar()) {
      p.condition = Located<std::string>{entry.value.Scalar(),
                                         SourceLocation{entry.value.Mark(), p.key_at.path}};
    }
    spec->probabilities.push_back(std::move(p));
  }
}

// The study as run: the file's keys with the scenario and covariance files absolute, and
// seed and samples explicit.
std::string AsRunYaml(const YAML::Node& root, const MonteCarloStudySpec& spec,
                      const std::string& base_dir) {
  YAML::Node copy = YAML::Clone(root);
  copy["scenario"] = spec.scenario_file;
  copy["seed"] = spec.seed;
  copy["samples"] = spec.samples;
  if (!spec.overrides.empty()) {
    YAML::Node set(YAML::NodeType::Sequence);
    for (const std::string& o : spec.overrides) set.push_back(o);
    copy["set"] = set;
  }
  if (copy["dispersions"].IsMap()) {
    for (auto it = copy["dispersions"].begin(); it != copy["dispersions"].end(); ++it) {
      YAML::Node value = it->second;
      if (value.IsMap() && value["multivariate_normal"].IsMap() &&
          value["multivariate_normal"]["covariance_file"].IsScalar()) {
        value["multivariate_normal"]["covariance_file"] = ResolveStudyPath(
            base_dir, value["multivariate_normal"]["covariance_file"].Scalar());
      }
    }
  }
  YAML::Emitter emitter;
  emitter << copy;
  return emitter.c_str();
}

// The scenario of the study with its overrides, and the lookup of its parameter paths.
// @throws LoadError with the study's diagnostics so far and the scenario's
PathLookup LoadStudyScenario(const ReadContext& context, MonteCarloStudySpec* spec) {
  // An error about the scenario as a whole (it does not open, its model cannot be built)
  // is located at the study's `scenario:` line.
  const auto at_study = [&](const std::string& message) {
    const YAML::Mark m = spec->scenario_at.mark;
    return Diagnostic{context.file(), m.line + 1, m.column + 1,
                      "scenario '" + spec->scenario_file + "': " + message};
  };
  try {
    spec->problem = LoadScenario(spec->scenario_file, spec->overrides);
  } catch (const LoadError& e) {
    std::vector<Diagnostic> all = context.diagnostics();
    for (const Diagnostic& d : e.diagnostics())
      all.push_back(d.line <= 0 && d.location == spec->scenario_file ? at_study(d.message) : d);
    throw LoadError(all);
  }
  try {
    return ScenarioPathLookup(spec->scenario_file, spec->overrides, spec->problem);
  } catch (const std::exception& e) {
    throw LoadError({at_study(e.what())});
  }
}

}  // namespace

std::string ResolveStudyPath(const std::string& base_dir, const std::string& file) {
  fs::path p(file);
  if (p.is_relative()) p = fs::path(base_dir) / p;
  return fs::absolute(p).lexically_normal().string();
}

MonteCarloStudySpec ReadMonteCarloStudy(ReadContext* context, const std::string& file,
                                        const MonteCarloStudyOptions& options,
                                        const DispersionDrawRules& rules) {
  YAML::Node root = LoadYamlFile(file, "the study file");
  if (!root.IsMap()) {
    throw LoadError({Diagnostic{file, 1, 1,
                                "expected a study (a map with scenario, dispersions, …)"}});
  }
  MapReader top(context, root, "");
  MonteCarloStudySpec spec;
  spec.file = file;
  const std::string parent = fs::path(file).parent_path().string();
  const std::string base_dir = parent.empty() ? "." : parent;
  const std::optional<std::string> scenario = top.RequiredString("scenario");
  spec.scenario_at = SourceLocation{top.MarkOf("scenario"), "scenario"};
  ReadSet(context, &top, &spec.overrides);
  for (const std::string& o : options.extra_overrides) spec.overrides.push_back(o);
  const long seed = top.Integer("seed", 1);
  if (seed < 0) top.Error("seed", "seed: expected a non-negative integer");
  spec.seed = options.seed ? *options.seed : static_cast<uint64_t>(std::max(0L, seed));
  // 1e9 samples: the per-sample table alone would be ~1e11 bytes.
  const long samples = top.Integer("samples", 0, 0, 1000000000);
  spec.samples = options.samples ? *options.samples : static_cast<uint64_t>(std::max(0L, samples));
  if (spec.samples == 0 && context->ok()) {
    top.Error("samples", "the study size is not given: 'samples: N' in the study or --samples N");
  }
  top.Known({"dispersions", "figures", "probabilities", "description"});
  top.CheckUnknownKeys();
  if (!scenario) context->ThrowIfErrors();

  spec.scenario_file = ResolveStudyPath(base_dir, *scenario);
  const PathLookup lookup = LoadStudyScenario(*context, &spec);
  spec.dispersions =
      ReadDispersionSpec(context, root["dispersions"], "dispersions", lookup, base_dir, rules);
  spec.inputs = DispersedPaths(spec.dispersions);
  if (spec.dispersions.dispersions.empty() && context->ok()) {
    top.Error("dispersions",
              "dispersions: the study disperses nothing (see optimize/dispersion.h)");
  }
  spec.figures = ReadFigureList(&top);
  ReadProbabilityList(file, &top, &spec);
  spec.as_run_yaml = AsRunYaml(root, spec, base_dir);
  return spec;
}

}  // namespace sepsim::io
