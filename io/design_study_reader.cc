#include "io/design_study_reader.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "io/dispersion_reader.h"
#include "io/scenario.h"
#include "io/scenario_parameters.h"
#include "io/text.h"
#include "io/units.h"
#include "io/yaml_reader.h"
#include "sim/dynamics/model.h"
#include "sim/dynamics/multibody_system.h"

namespace sepsim::io {

namespace {

struct ChannelInfo {
  Dimension dimension;
  std::string unit;
};

class StudyReader {
 public:
  StudyReader(ReadContext* cx, const std::map<std::string, double>& known,
              const std::vector<sim::Channel>& channels, const DispersionDrawRules& rules)
      : cx_(cx), known_(known), rules_(rules) {
    for (const sim::Channel& c : channels) {
      names_.push_back(c.name);
      ChannelInfo info;
      info.unit = c.si_unit;
      std::string error;
      if (c.si_unit != "-" && !c.si_unit.empty())
        if (std::optional<Unit> u = ParseUnit(c.si_unit, &error)) info.dimension = u->dimension;
      channels_[c.name] = info;
    }
  }

  // A scalar with any unit (bare = SI); *unit gets the unit text written.
  std::optional<Quantity> AnyQuantity(const YAML::Node& node, const std::string& path,
                                          std::string* unit) {
    if (!node.IsScalar()) {
      cx_->Error(node.Mark(), path, path + ": expected a number with a unit, e.g. '20 deg'");
      return std::nullopt;
    }
    std::string error;
    std::optional<Quantity> q = ParseAnyQuantity(node.Scalar(), &error);
    if (!q) {
      cx_->Error(node.Mark(), path, path + ": " + error);
      return std::nullopt;
    }
    if (unit) {
      const std::string text = TrimBlanks(node.Scalar());
      const size_t sp = text.find_first_of(" \t");
      *unit = sp == std::string::npos ? "" : TrimBlanks(text.substr(sp));
    }
    return q;
  }

  // `also: NAME` or `also: [NAME, …]` (strings); empty when absent.
  std::vector<std::string> StringList(MapReader& m, const char* key) {
    std::vector<std::string> out;
    if (!m.Has(key)) return out;
    const YAML::Node n = m.Node(key);
    if (n.IsScalar()) {
      out.push_back(n.Scalar());
    } else if (n.IsSequence()) {
      for (const YAML::Node& e : n) {
        if (e.IsScalar()) out.push_back(e.Scalar());
        else m.Error(key, ChildPathOf(m, key) + ": expected a list of names");
      }
    } else {
      m.Error(key, ChildPathOf(m, key) + ": expected a name or a list of names");
    }
    return out;
  }

  void Variables(MapReader& root, DesignStudySpec* study) {
    if (!root.Has("variables")) {
      root.MissingKey("variables");
      return;
    }
    MapReader vars = root.Map("variables");
    for (const MapReader::Entry& e : vars.Entries()) {
      const std::string path = "variables." + e.key;
      DesignVariable v;
      v.path = e.key;
      v.origin = cx_->file() + ":" + std::to_string(e.key_mark.line + 1);
      if (!known_.count(e.key)) {
        std::string msg = "unknown parameter path '" + e.key + "'";
        const std::string s = SuggestParameterPath(known_, e.key);
        msg += s.empty() ? " (`sepsim params SCENARIO` lists the known paths)" : " (did you mean '" + s + "'?)";
        cx_->Error(e.key_mark, path, msg);
      }
      MapReader m(cx_, e.value, path);
      if (!m.present()) {
        cx_->Error(e.key_mark, path, path + ": expected {lower: …, upper: …[, initial: …]}");
        continue;
      }
      std::optional<Dimension> dim;
      auto read = [&](const char* key, bool required, std::optional<double>* out) {
        if (!m.Has(key)) {
          if (required) m.MissingKey(key);
          return;
        }
        std::string unit;
        std::optional<Quantity> q = AnyQuantity(m.Node(key), path + "." + key, &unit);
        if (!q) return;
        if (dim && *dim != q->dimension) {
          m.Error(key, path + "." + key + ": " + DimensionName(q->dimension) + " does not match the " +
                           DimensionName(*dim) + " of the other bounds");
          return;
        }
        dim = q->dimension;
        if (v.unit.empty()) v.unit = unit;
        *out = q->value;
      };
      std::optional<double> lo, hi, init;
      read("lower", true, &lo);
      read("upper", true, &hi);
      read("initial", false, &init);
      if (m.Has("unit")) v.unit = m.String("unit", v.unit);
      v.also = StringList(m, "also");
      for (const std::string& a : v.also)
        if (!known_.count(a)) {
          std::string msg = path + ".also: unknown parameter path '" + a + "'";
          const std::string s = SuggestParameterPath(known_, a);
          msg += s.empty() ? " (`sepsim params SCENARIO` lists the known paths)" : " (did you mean '" + s + "'?)";
          m.Error("also", msg);
        }
      if (lo) v.lower = *lo;
      if (hi) v.upper = *hi;
      v.initial = init;
      if (lo && hi && !(*lo < *hi)) m.Error("upper", path + ": upper must be above lower");
      if (init && lo && hi && (*init < *lo || *init > *hi))
        m.Error("initial", path + ": initial is outside [lower, upper]");
      if (!init && lo && hi && known_.count(e.key) &&
          (known_.at(e.key) < *lo || known_.at(e.key) > *hi))
        m.Error("lower", path + ": the scenario's value (" + std::to_string(known_.at(e.key)) +
                             " SI) is outside [lower, upper]; give `initial`");
      m.CheckUnknownKeys();
      study->variables.push_back(v);
    }
    if (vars.Entries().empty()) root.Error("variables", "variables: no design variables");
  }

  // The figure keys of a section; `channel` already chosen (empty → read `channel`).
  // *figure_dim gets the dimension of the figure's value (time for time_to).
  FigureSpec Figure(MapReader& m, std::string channel, const std::string& channel_key,
                    Dimension* figure_dim) {
    FigureSpec f;
    if (channel.empty()) {
      std::optional<std::string> c = m.RequiredString("channel");
      if (c) channel = *c;
    }
    f.channel = channel;
    ChannelInfo info;
    channel_known_ = false;
    if (!channel.empty()) {
      const auto it = channels_.find(channel);
      if (it == channels_.end()) {
        std::string msg = m.path() + ": unknown channel '" + channel + "'";
        const std::string g = ClosestMatch(channel, names_);
        msg += g.empty() ? " (the channels are the columns of `sepsim run`'s history.csv)"
                         : " (did you mean '" + g + "'?)";
        m.Error(channel_key, msg);
        channel_known_ = false;
      } else {
        channel_known_ = true;
        info = it->second;
      }
    }
    using M = FigureSpec::Measure;
    f.measure = m.Enum<M>("measure", {{"max", M::kMax}, {"min", M::kMin}, {"final", M::kFinal},
                                      {"value_at", M::kValueAt}, {"time_to", M::kTimeTo}},
                          M::kMax);
    f.also = StringList(m, "also");
    if (!f.also.empty() && f.measure != M::kMax && f.measure != M::kMin)
      m.Error("also", m.path() + ".also: more than one channel only for measure max or min");
    for (const std::string& a : f.also) {
      const auto it = channels_.find(a);
      if (it == channels_.end()) {
        std::string msg = m.path() + ".also: unknown channel '" + a + "'";
        const std::string g = ClosestMatch(a, names_);
        msg += g.empty() ? "" : " (did you mean '" + g + "'?)";
        m.Error("also", msg);
      } else if (channel_known_ && it->second.dimension != info.dimension) {
        m.Error("also", m.path() + ".also: channel '" + a + "' is of dimension " +
                            DimensionName(it->second.dimension) + ", '" + channel + "' of " +
                            DimensionName(info.dimension) + ": one figure needs one dimension");
      }
    }
    if (f.measure == M::kValueAt) {
      if (std::optional<double> t = m.RequiredQuantity("time", dim::kTime)) f.time = *t;
    } else {
      m.Known({"time"});
      if (m.Has("time")) m.Error("time", m.path() + ".time: only for measure value_at");
    }
    if (f.measure == M::kTimeTo) {
      if (!channel_known_) m.Known({"value"});
      else if (std::optional<double> v = m.RequiredQuantity("value", info.dimension)) f.value = *v;
      f.direction = m.Enum<int>("direction", {{"rising", 1}, {"falling", -1}, {"either", 0}}, 0);
    } else {
      m.Known({"value", "direction"});
      if (m.Has("value")) m.Error("value", m.path() + ".value: only for measure time_to");
    }
    if (std::optional<double> t = m.Quantity("from", dim::kTime)) f.from = *t;
    if (std::optional<double> t = m.Quantity("to", dim::kTime)) f.to = *t;
    if (std::optional<std::string> e = m.String("until_event")) f.until_event = *e;
    if (m.Has("rho") && channel_known_) {
      const Dimension inverse = dim::kDimensionless / info.dimension;
      if (std::optional<double> r = m.Quantity("rho", inverse)) f.rho = *r;
      if (f.measure != M::kMax && f.measure != M::kMin)
        m.Error("rho", m.path() + ".rho: only for measure max or min");
    }
    *figure_dim = f.measure == M::kTimeTo ? dim::kTime : info.dimension;
    return f;
  }

  void Objective(MapReader& root, DesignStudySpec* study) {
    MapReader m = root.RequiredMap("objective");
    if (!m.present()) return;
    const bool max = m.Has("maximize"), min = m.Has("minimize");
    if (max == min) {
      m.Error(max ? "minimize" : "maximize",
              "objective: give exactly one of 'maximize: CHANNEL' or 'minimize: CHANNEL'");
      return;
    }
    const std::string key = max ? "maximize" : "minimize";
    ObjectiveSpec& o = study->objective;
    o.maximize = max;
    Dimension d;
    o.figure = Figure(m, m.String(key, ""), key, &d);
    o.statistic = m.Enum<ObjectiveSpec::Statistic>(
        "statistic", {{"mean", ObjectiveSpec::Statistic::kMean}, {"percentile", ObjectiveSpec::Statistic::kPercentile}},
        ObjectiveSpec::Statistic::kMean);
    if (m.Has("percentile")) o.percentile = m.Quantity("percentile", dim::kDimensionless, 50.0);
    if (m.Has("scale") && channel_known_) o.scale = m.Quantity("scale", d);
    m.CheckUnknownKeys();
  }

  void Constraints(MapReader& root, DesignStudySpec* study) {
    YAML::Node list = root.Node("constraints");
    if (!list.IsDefined() || list.IsNull()) return;
    if (!list.IsSequence()) {
      root.Error("constraints", "constraints: expected a list of {channel, measure, upper|lower}");
      return;
    }
    for (size_t i = 0; i < list.size(); ++i) {
      const std::string path = "constraints[" + std::to_string(i) + "]";
      MapReader m(cx_, list[i], path);
      if (!m.present()) {
        cx_->Error(list[i].Mark(), path, path + ": expected a map {channel, measure, upper|lower}");
        continue;
      }
      ConstraintSpec c;
      c.origin = cx_->file() + ":" + std::to_string(m.mark().line + 1);
      c.name = m.String("name", "c" + std::to_string(i + 1));
      Dimension d;
      c.figure = Figure(m, "", "channel", &d);
      const bool up = m.Has("upper"), lo = m.Has("lower");
      if (up == lo) {
        m.Error(up ? "lower" : "upper", path + ": give exactly one of 'upper' (figure ≤ bound) or 'lower' (figure ≥ bound)");
      } else {
        c.upper = up;
        const char* key = up ? "upper" : "lower";
        if (!channel_known_) {
          AnyQuantity(m.Node(key), path + "." + key, nullptr);  // syntax only: no unit to check against
        } else if (std::optional<double> b = m.Quantity(key, d)) {
          c.bound = *b;
        }
      }
      if (m.Has("scale") && channel_known_) c.scale = m.Quantity("scale", d);
      m.CheckUnknownKeys();
      study->constraints.push_back(c);
    }
  }

  void Options(MapReader& root, DesignStudySpec* study) {
    DesignOptions& o = study->options;
    auto algorithm = [&](MapReader& m, const char* key, DesignAlgorithm def) {
      if (!m.Has(key)) return def;
      const std::string name = m.String(key, "");
      DesignAlgorithm a = def;
      if (!ParseAlgorithm(name, &a)) {
        std::string msg = ChildPathOf(m, key) + ": unknown algorithm '" + name + "' (choose ";
        const std::vector<std::string> names = AlgorithmNames();
        for (size_t k = 0; k < names.size(); ++k) msg += (k ? ", " : "") + names[k];
        const std::string g = ClosestMatch(name, names);
        if (!g.empty()) msg += "; did you mean '" + g + "'?";
        m.Error(key, msg + ")");
      }
      return a;
    };
    o.algorithm = algorithm(root, "algorithm", DesignAlgorithm::kSlsqp);
    MapReader m = root.Map("options");
    o.local = algorithm(m, "local", DesignAlgorithm::kSlsqp);
    if (o.local == DesignAlgorithm::kMultistart) m.Error("local", "options.local: multistart of multistart");
    o.starts = static_cast<int>(m.Integer("starts", o.starts, 1, 1000000));
    o.seed = static_cast<uint64_t>(m.Integer("seed", static_cast<long>(o.seed)));
    o.max_evaluations = static_cast<int>(m.Integer("max_evaluations", o.max_evaluations, 1, 1000000000));
    o.xtol_rel = m.Quantity("xtol_rel", dim::kDimensionless, o.xtol_rel);
    o.ftol_rel = m.Quantity("ftol_rel", dim::kDimensionless, o.ftol_rel);
    o.constraint_tolerance = m.Quantity("constraint_tolerance", dim::kDimensionless, o.constraint_tolerance);
    o.active_tolerance = m.Quantity("active_tolerance", dim::kDimensionless, o.active_tolerance);
    o.penalty = m.Quantity("penalty", dim::kDimensionless, o.penalty);
    o.max_time = m.Quantity("max_time", dim::kTime, o.max_time);
    o.phase1 = m.Bool("phase1", o.phase1);
    o.central_differences = m.Enum<bool>("gradient", {{"jet", false}, {"central", true}}, false);
    o.central_step = m.Quantity("central_step", dim::kDimensionless, o.central_step);
    m.CheckUnknownKeys();
  }

  void Robust(MapReader& root, DesignStudySpec* study, const std::string& base_dir) {
    if (!root.Has("robust")) return;
    MapReader m = root.Map("robust");
    RobustSpec r;
    r.samples = static_cast<int>(m.Integer("samples", r.samples, 1, 10000000));
    r.seed = static_cast<uint64_t>(m.Integer("seed", static_cast<long>(r.seed)));
    if (!m.Has("dispersions")) m.MissingKey("dispersions");
    else r.dispersions = ReadDispersionSpec(cx_, m.Node("dispersions"), "robust.dispersions", {}, base_dir, rules_);
    for (const std::string& p : DispersedPaths(r.dispersions))
      if (!known_.count(p)) {
        const std::string s = SuggestParameterPath(known_, p);
        m.Error("dispersions", "robust.dispersions: unknown parameter path '" + p + "'" +
                                   (s.empty() ? std::string() : " (did you mean '" + s + "'?)"));
      }
    m.CheckUnknownKeys();
    study->robust = r;
  }

 private:
  static std::string ChildPathOf(MapReader& m, const char* key) { return ChildPath(m.path(), key); }
  bool channel_known_ = true;  // the last Figure()'s channel exists (else skip unit checks)
  ReadContext* cx_;
  const std::map<std::string, double>& known_;
  const DispersionDrawRules& rules_;
  std::vector<std::string> names_;
  std::map<std::string, ChannelInfo> channels_;
};

}  // namespace

DesignStudySpec ReadDesignStudyFromString(const std::string& text, const std::string& file,
                                          const std::vector<std::string>& scenario_overrides,
                                          const DispersionDrawRules& rules) {
  ReadContext cx(file);
  if (std::optional<Utf8Fault> f = FindInvalidUtf8(text)) {
    throw LoadError({Diagnostic{file, f->line, f->column, f->Message("a study file")}});
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw LoadError({Diagnostic{file, e.mark.line + 1, e.mark.column + 1, e.msg}});
  }
  if (!root.IsMap()) throw LoadError({Diagnostic{file, 1, 1, "a study file is a map (scenario, variables, objective, …)"}});
  MapReader top(&cx, root, "");
  DesignStudySpec study;
  study.where = file;
  const std::filesystem::path base = std::filesystem::path(file).parent_path();
  std::optional<std::string> scenario = top.RequiredString("scenario");
  std::vector<std::string> overrides;
  YAML::Node set = top.Node("set");
  if (set.IsDefined() && !set.IsNull()) {
    if (!set.IsSequence()) {
      top.Error("set", "set: expected a list of \"PATH=VALUE\" strings");
    } else {
      for (size_t i = 0; i < set.size(); ++i) {
        if (set[i].IsScalar())
          overrides.push_back(set[i].Scalar());
        else
          cx.Error(set[i].Mark(), "set", "set[" + std::to_string(i) + "]: expected a \"PATH=VALUE\" string");
      }
    }
  }
  overrides.insert(overrides.end(), scenario_overrides.begin(), scenario_overrides.end());
  study.scenario_overrides = overrides;
  study.name = top.String("name", std::filesystem::path(file).stem().string());
  if (!scenario) cx.ThrowIfErrors();
  std::filesystem::path sp(*scenario);
  if (sp.is_relative()) sp = base / sp;
  try {
    study.problem = LoadScenario(sp.string(), overrides);
  } catch (const LoadError& e) {
    std::vector<Diagnostic> all = cx.diagnostics();
    const YAML::Mark at = top.MarkOf("scenario");
    Diagnostic d{file, at.line + 1, at.column + 1, "the scenario '" + sp.string() + "' has errors:"};
    all.push_back(d);
    for (Diagnostic s : e.diagnostics()) {
      // An error about the scenario file as a whole (it does not open) is the study's.
      if (s.line <= 0 && s.location == sp.string()) {
        s = Diagnostic{file, at.line + 1, at.column + 1, "scenario '" + sp.string() + "': " + s.message};
      }
      all.push_back(s);
    }
    throw LoadError(all);
  }
  std::map<std::string, double> known;
  std::vector<sim::Channel> channels;
  try {
    sim::Parameters<double> params;
    const sim::Model<double> model = sim::BuildModel(study.problem, params);
    known = params.Known();
    channels = sim::ModelChannels(model);
  } catch (const std::exception& e) {
    // Located at the study's `scenario:` key: the model is the scenario with the study's
    // `set:` lines, and a set line can be what fails (a channel an added event names).
    const YAML::Mark at = top.MarkOf("scenario");
    throw LoadError({Diagnostic{file, at.line + 1, at.column + 1,
                                "the scenario '" + sp.string() + "' with the study's set: lines "
                                "cannot be built: " + e.what()}});
  }
  StudyReader reader(&cx, known, channels, rules);
  reader.Variables(top, &study);
  reader.Objective(top, &study);
  reader.Constraints(top, &study);
  reader.Options(top, &study);
  reader.Robust(top, &study, base.empty() ? "." : base.string());
  top.CheckUnknownKeys();
  cx.ThrowIfErrors();
  return study;
}

DesignStudySpec ReadDesignStudy(const std::string& file, const std::vector<std::string>& scenario_overrides,
                                const DispersionDrawRules& rules) {
  std::ifstream in(file);
  if (!in) throw LoadError({Diagnostic{file, 0, 0, "cannot open the study file"}});
  std::stringstream ss;
  ss << in.rdbuf();
  return ReadDesignStudyFromString(ss.str(), file, scenario_overrides, rules);
}

}  // namespace sepsim::io
