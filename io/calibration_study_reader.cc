#include "io/calibration_study_reader.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "io/scenario.h"
#include "io/scenario_parameters.h"
#include "io/text.h"
#include "io/units.h"

namespace sepsim::io {

namespace {

namespace fs = std::filesystem;

// yaml-cpp throws InvalidNode from IsMap() etc. of a missing key: ask IsDefined() first.
bool IsMap(const YAML::Node& n) { return n.IsDefined() && n.IsMap(); }
bool IsSeq(const YAML::Node& n) { return n.IsDefined() && n.IsSequence(); }

// The study's own wording on the shared error list: every error goes to the ReadContext
// (io/yaml_reader.h) at the node's mark, so the messages read "file:line:column: message".
class Reader {
 public:
  explicit Reader(ReadContext* context) : cx_(context) {}
  std::string Where(const YAML::Node& n) const {
    std::ostringstream os;
    os << cx_->file();
    if (n.IsDefined() && n.Mark().line >= 0) os << ":" << n.Mark().line + 1 << ":" << n.Mark().column + 1;
    return os.str();
  }
  static SourceLocation At(const YAML::Node& n) {
    SourceLocation at;
    if (n.IsDefined()) at.mark = n.Mark();
    return at;
  }
  void Error(const YAML::Node& n, const std::string& msg) {
    cx_->Error(n.IsDefined() ? n.Mark() : YAML::Mark::null_mark(), "", msg);
  }
  // Keys of a map, with unknown ones reported (did-you-mean).
  void Keys(const YAML::Node& map, const std::string& what, const std::vector<std::string>& known) {
    if (!IsMap(map)) return;
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (std::find(known.begin(), known.end(), k) != known.end()) continue;
      std::string m = "unknown key '" + k + "' in " + what;
      const std::string g = ClosestMatch(k, known);
      if (!g.empty()) m += " (did you mean '" + g + "'?)";
      Error(kv.first, m);
    }
  }
  std::optional<std::string> Text(const YAML::Node& n, const std::string& what) {
    if (!n.IsDefined() || n.IsNull()) return std::nullopt;
    if (!n.IsScalar()) {
      Error(n, what + ": expected a value");
      return std::nullopt;
    }
    return n.as<std::string>();
  }
  // A number with optional units ("20 deg"), SI; bare numbers are SI.
  std::optional<double> Number(const YAML::Node& n, const std::string& what) {
    const std::optional<std::string> t = Text(n, what);
    if (!t) return std::nullopt;
    std::string error;
    const std::optional<Quantity> q = ParseAnyQuantity(*t, &error);
    if (!q) {
      Error(n, what + ": " + error);
      return std::nullopt;
    }
    if (!std::isfinite(q->value)) {
      Error(n, what + ": not a finite number");
      return std::nullopt;
    }
    return q->value;
  }

 private:
  ReadContext* cx_;
};

std::string Resolve(const std::string& base_file, const std::string& p) {
  fs::path q(p);
  if (q.is_relative()) q = fs::path(base_file).parent_path() / q;
  return q.lexically_normal().string();
}

// Paths of `known` matching a pattern with one "[*]", in index order.
std::vector<std::string> Expand(const std::map<std::string, double>& known, const std::string& pattern) {
  const size_t star = pattern.find("[*]");
  const std::string pre = pattern.substr(0, star), post = pattern.substr(star + 3);
  std::vector<std::pair<long, std::string>> hits;
  for (const auto& [path, v] : known) {
    if (path.size() <= pre.size() + post.size() + 2) continue;
    if (path.compare(0, pre.size(), pre) != 0 || path[pre.size()] != '[') continue;
    const size_t close = path.find(']', pre.size());
    if (close == std::string::npos || path.substr(close + 1) != post) continue;
    const std::string digits = path.substr(pre.size() + 1, close - pre.size() - 1);
    if (digits.empty() || !std::all_of(digits.begin(), digits.end(), ::isdigit)) continue;
    hits.emplace_back(std::stol(digits), path);
  }
  std::sort(hits.begin(), hits.end());
  std::vector<std::string> out;
  for (auto& h : hits) out.push_back(h.second);
  return out;
}

void ReadLoss(Reader* r, const YAML::Node& n, RobustLoss* loss) {
  if (!n.IsDefined() || n.IsNull()) return;
  r->Keys(n, "loss", {"type", "scale"});
  const std::string t = r->Text(n["type"], "loss.type").value_or("none");
  if (t == "none") loss->kind = RobustLoss::Kind::kNone;
  else if (t == "huber") loss->kind = RobustLoss::Kind::kHuber;
  else if (t == "cauchy") loss->kind = RobustLoss::Kind::kCauchy;
  else r->Error(n["type"], "loss.type '" + t + "' is not none, huber or cauchy");
  loss->scale = r->Number(n["scale"], "loss.scale").value_or(1.0);
  if (!(loss->scale > 0.0)) r->Error(n["scale"], "loss.scale must be positive");
}

using KnownPaths = std::map<std::string, double>;

// The scenarios section: each scenario loaded (errors at the line naming it), and the
// parameter paths of all of them (`known`, the first scenario's value) and of each.
void ReadScenarios(Reader* r, const YAML::Node& root, const std::string& path, CalibrationStudySpec* s,
                   KnownPaths* known_all, std::map<std::string, KnownPaths>* known_by_key) {
  KnownPaths& known = *known_all;
  std::map<std::string, KnownPaths>& known_in = *known_by_key;
  const YAML::Node sc = root["scenarios"];
  if (!IsMap(sc) || sc.size() == 0) r->Error(sc.IsDefined() ? sc : root, "'scenarios' must map names to scenario files");
  else
    for (const auto& kv : sc) {
      const std::string key = kv.first.as<std::string>();
      const std::optional<std::string> f = r->Text(kv.second, "scenarios." + key);
      if (!f) continue;
      const std::string file = Resolve(path, *f);
      s->scenario_files[key] = file;
      try {
        s->scenarios[key] = LoadScenario(file);
      } catch (const std::exception& e) {
        r->Error(kv.second, "scenario '" + key + "' (" + file + "): " + e.what());
      }
    }
  for (const auto& [key, p] : s->scenarios) {
    try {
      const auto k = KnownParameters(p);
      known_in[key] = k;
      known.insert(k.begin(), k.end());
    } catch (const std::exception& e) {
      r->Error(sc[key], "scenario '" + key + "' cannot be built: " + e.what());
    }
  }
}

// The unknowns section; `[*]` patterns expand over the paths of their scenario (or all).
void ReadUnknowns(Reader* r, const YAML::Node& root, const KnownPaths& known,
                  const std::map<std::string, KnownPaths>& known_in, CalibrationStudySpec* s) {
  const YAML::Node un = root["unknowns"];
  if (!IsSeq(un) || un.size() == 0) r->Error(un.IsDefined() ? un : root, "'unknowns' must be a non-empty list");
  else
    for (const YAML::Node& u : un) {
      r->Keys(u, "an unknown", {"path", "initial", "lower", "upper", "prior", "scenario"});
      const std::optional<std::string> p = r->Text(u["path"], "unknown path");
      if (!p) {
        r->Error(u, "an unknown needs a 'path'");
        continue;
      }
      // scenario: the unknown belongs to that scenario's data sets only.
      const std::string scenario = r->Text(u["scenario"], "scenario").value_or("");
      if (!scenario.empty() && !s->scenario_files.count(scenario)) {
        std::vector<std::string> keys;
        for (const auto& [k, v] : s->scenario_files) keys.push_back(k);
        std::string m = "unknown '" + *p + "': no scenario '" + scenario + "' in scenarios";
        const std::string g = ClosestMatch(scenario, keys);
        if (!g.empty()) m += " (did you mean '" + g + "'?)";
        r->Error(u["scenario"], m);
        continue;
      }
      const std::map<std::string, double>& known_here =
          scenario.empty() || !known_in.count(scenario) ? known : known_in.at(scenario);
      std::vector<std::string> paths = {*p};
      if (p->find("[*]") != std::string::npos) {
        paths = Expand(known_here, *p);
        if (paths.empty()) {
          r->Error(u["path"], "'" + *p + "' matches no parameter of the scenarios");
          continue;
        }
      }
      Unknown base;
      base.origin = r->Where(u["path"]);
      base.scenario = scenario;
      const std::optional<double> initial = r->Number(u["initial"], "initial");
      base.lower = r->Number(u["lower"], "lower");
      base.upper = r->Number(u["upper"], "upper");
      if (u["prior"].IsDefined()) {
        r->Keys(u["prior"], "prior", {"value", "sigma"});
        Prior pr;
        pr.value = r->Number(u["prior"]["value"], "prior.value").value_or(0.0);
        pr.sigma = r->Number(u["prior"]["sigma"], "prior.sigma").value_or(0.0);
        if (!(pr.sigma > 0.0)) r->Error(u["prior"], "prior.sigma must be positive");
        base.prior = pr;
      }
      for (const std::string& q : paths) {
        Unknown x = base;
        x.path = q;
        const auto it = known_here.find(q);
        // Default start: the scenario's value (unknown paths are reported by Calibrate,
        // with a did-you-mean).
        x.initial = initial ? *initial : it != known_here.end() ? it->second : 0.0;
        s->unknowns.push_back(x);
      }
    }
}

// The data sets section (the data files are read by LoadStudy).
void ReadDataSets(Reader* r, const YAML::Node& root, const std::string& path, CalibrationStudySpec* s) {
  const YAML::Node data = root["data"];
  std::set<std::string> names;
  if (!IsSeq(data) || data.size() == 0) r->Error(data.IsDefined() ? data : root, "'data' must be a non-empty list of data sets");
  else
    for (const YAML::Node& d : data) {
      r->Keys(d, "a data set", {"name", "type", "scenario", "file", "channels", "placement", "body", "entry", "loss"});
      DataSetSpec ds;
      ds.origin = r->Where(d);
      ds.name = r->Text(d["name"], "name").value_or("");
      if (ds.name.empty()) r->Error(d, "a data set needs a 'name'");
      else if (!names.insert(ds.name).second) r->Error(d["name"], "data set '" + ds.name + "' appears twice");
      const std::string type = r->Text(d["type"], "type").value_or("");
      if (type == "captive") ds.captive = true;
      else if (type == "traverse") ds.captive = false;
      else r->Error(d["type"].IsDefined() ? d["type"] : d, "data set '" + ds.name + "': type must be captive or traverse");
      ds.scenario = r->Text(d["scenario"], "scenario").value_or(s->scenarios.size() == 1 ? s->scenarios.begin()->first : "");
      if (!s->scenario_files.count(ds.scenario)) {
        std::vector<std::string> keys;
        for (const auto& [k, v] : s->scenario_files) keys.push_back(k);
        std::string m = "data set '" + ds.name + "': no scenario '" + ds.scenario + "' in scenarios";
        const std::string g = ClosestMatch(ds.scenario, keys);
        if (!g.empty()) m += " (did you mean '" + g + "'?)";
        r->Error(d["scenario"].IsDefined() ? d["scenario"] : d, m);
      }
      const std::optional<std::string> f = r->Text(d["file"], "file");
      if (!f) r->Error(d, "data set '" + ds.name + "' needs a 'file'");
      else ds.file = Resolve(path, *f);
      ds.file_origin = r->Where(d["file"]);
      const YAML::Node ch = d["channels"];
      if (!IsMap(ch) || ch.size() == 0) r->Error(ch.IsDefined() ? ch : d, "data set '" + ds.name + "': 'channels' must map channel names to their sigma");
      else
        for (const auto& kv : ch) {
          ChannelSigma c;
          c.name = kv.first.as<std::string>();
          c.sigma = r->Number(kv.second, "sigma of '" + c.name + "'").value_or(1.0);
          if (!(c.sigma > 0.0)) r->Error(kv.second, "sigma of '" + c.name + "' must be positive");
          ds.channels.push_back(c);
          ds.channel_origins.push_back(r->Where(kv.first));
        }
      if (!ds.captive) {
        const YAML::Node pl = d["placement"];
        if (!IsSeq(pl) || pl.size() == 0) r->Error(pl.IsDefined() ? pl : d, "traverse '" + ds.name + "': 'placement' must list the placement columns");
        else
          for (const YAML::Node& p : pl) {
            ds.placement.push_back(p.as<std::string>());
            ds.placement_origins.push_back(r->Where(p));
          }
        ds.body = r->Text(d["body"], "body").value_or("");
        ds.entry = r->Text(d["entry"], "entry").value_or("");
        ds.entry_at = Reader::At(d["entry"]);
        if (ds.body.empty() || ds.entry.empty()) r->Error(d, "traverse '" + ds.name + "' needs 'body' and 'entry' (its interference entry)");
      }
      ReadLoss(r, d["loss"], &ds.loss);
      s->data.push_back(ds);
    }
}

void ReadSolver(Reader* r, const YAML::Node& root, CalibrationStudySpec* s) {
  const YAML::Node so = root["solver"];
  if (so.IsDefined()) {
    r->Keys(so, "solver", {"strategy", "max_iterations", "function_tolerance", "gradient_tolerance",
                          "parameter_tolerance", "derivatives", "rank_tolerance", "log_progress"});
    CalibrationSolverSpec& v = s->solver;
    using Strategy = CalibrationSolverSpec::Strategy;
    if (const std::optional<std::string> st = r->Text(so["strategy"], "strategy")) {
      if (*st == "levenberg_marquardt") v.strategy = Strategy::kLevenbergMarquardt;
      else if (*st == "dogleg") v.strategy = Strategy::kDogleg;
      else r->Error(so["strategy"], "strategy '" + *st + "' is not levenberg_marquardt or dogleg");
    }
    if (const std::optional<double> n = r->Number(so["max_iterations"], "max_iterations"))
      v.max_iterations = static_cast<int>(*n);
    v.function_tolerance = r->Number(so["function_tolerance"], "function_tolerance");
    v.gradient_tolerance = r->Number(so["gradient_tolerance"], "gradient_tolerance");
    v.parameter_tolerance = r->Number(so["parameter_tolerance"], "parameter_tolerance");
    v.rank_tolerance = r->Number(so["rank_tolerance"], "rank_tolerance");
    if (const std::optional<std::string> dv = r->Text(so["derivatives"], "derivatives")) {
      if (*dv == "jet") v.central_differences = false;
      else if (*dv == "central_difference") v.central_differences = true;
      else r->Error(so["derivatives"], "derivatives '" + *dv + "' is not jet or central_difference");
    }
    if (const std::optional<std::string> lp = r->Text(so["log_progress"], "log_progress"))
      v.log_progress = *lp == "true";
  }
}

// The synth section: truth values, sample times and traverse grids (their product).
void ReadSynth(Reader* r, const YAML::Node& root, const KnownPaths& known,
               const std::map<std::string, KnownPaths>& known_in, CalibrationStudySpec* s) {
  const YAML::Node sy = root["synth"];
  if (sy.IsDefined()) {
    s->synth.present = true;
    r->Keys(sy, "synth", {"seed", "truth", "captive", "traverse"});
    s->synth.seed = static_cast<uint64_t>(r->Number(sy["seed"], "seed").value_or(1.0));
    if (IsMap(sy["truth"]))
      for (const auto& kv : sy["truth"]) {
        const std::string p = kv.first.as<std::string>();
        const std::optional<double> v = r->Number(kv.second, "truth of '" + p + "'");
        // "KEY:path": the truth of a scenario-qualified unknown.
        const size_t colon = p.find(':');
        const std::string key = colon == std::string::npos ? "" : p.substr(0, colon);
        const std::string bare = colon == std::string::npos ? p : p.substr(colon + 1);
        if (!key.empty() && !known_in.count(key)) {
          r->Error(kv.first, "truth '" + p + "': no scenario '" + key + "' in scenarios");
          continue;
        }
        const std::map<std::string, double>& k = key.empty() ? known : known_in.at(key);
        if (!k.count(bare)) {
          std::string m = "truth: unknown parameter path '" + bare + "'" + (key.empty() ? "" : " in scenario '" + key + "'");
          const std::string g = SuggestParameterPath(k, bare);
          if (!g.empty()) m += " (did you mean '" + g + "'?)";
          r->Error(kv.first, m);
        }
        if (v) s->synth.truth[p] = *v;
      }
    const auto find_set = [&](const YAML::Node& key, bool captive) {
      const std::string n = key.as<std::string>();
      for (const DataSetSpec& d : s->data)
        if (d.name == n && d.captive == captive) return true;
      r->Error(key, "synth: no " + std::string(captive ? "captive" : "traverse") + " data set '" + n + "'");
      return false;
    };
    if (IsMap(sy["captive"]))
      for (const auto& kv : sy["captive"]) {
        if (!find_set(kv.first, true)) continue;
        r->Keys(kv.second, "synth.captive", {"start", "stop", "step"});
        SynthCaptive c;
        c.start = r->Number(kv.second["start"], "start").value_or(0.0);
        c.stop = r->Number(kv.second["stop"], "stop").value_or(0.0);
        c.step = r->Number(kv.second["step"], "step").value_or(0.0);
        if (!(c.step > 0.0 && c.stop > c.start)) r->Error(kv.second, "synth.captive needs start < stop and step > 0");
        s->synth.captive[kv.first.as<std::string>()] = c;
      }
    if (IsMap(sy["traverse"]))
      for (const auto& kv : sy["traverse"]) {
        if (!find_set(kv.first, false)) continue;
        r->Keys(kv.second, "synth.traverse", {"grid"});
        const YAML::Node g = kv.second["grid"];
        if (!IsMap(g)) {
          r->Error(kv.second, "synth.traverse needs a 'grid' of placement values");
          continue;
        }
        std::vector<std::pair<std::string, std::vector<double>>> axes;
        for (const auto& a : g) {
          std::vector<double> v;
          if (IsSeq(a.second))
            for (const YAML::Node& x : a.second) v.push_back(r->Number(x, a.first.as<std::string>()).value_or(0.0));
          if (v.empty()) r->Error(a.second, "grid axis '" + a.first.as<std::string>() + "' needs a list of values");
          axes.emplace_back(a.first.as<std::string>(), v);
        }
        SynthTraverse t;
        std::vector<size_t> idx(axes.size(), 0);
        bool done = axes.empty() || std::any_of(axes.begin(), axes.end(), [](auto& a) { return a.second.empty(); });
        while (!done) {
          std::map<std::string, double> pt;
          for (size_t k = 0; k < axes.size(); ++k) pt[axes[k].first] = axes[k].second[idx[k]];
          t.points.push_back(pt);
          int k = static_cast<int>(axes.size()) - 1;
          while (k >= 0 && ++idx[k] == axes[k].second.size()) idx[k--] = 0;
          done = k < 0;
        }
        s->synth.traverse[kv.first.as<std::string>()] = t;
      }
  }
}

}  // namespace

CalibrationStudySpec ReadCalibrationStudy(ReadContext* context, const std::string& path) {
  CalibrationStudySpec s;
  s.file = path;
  Reader r(context);
  YAML::Node root;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LoadError({Diagnostic{path, 0, 0, "cannot open the study file"}});
  std::ostringstream text;
  text << in.rdbuf();
  if (std::optional<Utf8Fault> f = FindInvalidUtf8(text.str())) {
    throw LoadError({Diagnostic{path, f->line, f->column, f->Message("a study file")}});
  }
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::ParserException& e) {
    throw LoadError({Diagnostic{path, e.mark.line + 1, e.mark.column + 1, "YAML syntax error: " + e.msg}});
  }
  if (!IsMap(root)) {
    const YAML::Mark m = root.IsDefined() && !root.IsNull() ? root.Mark() : YAML::Mark();
    throw LoadError({Diagnostic{path, std::max(m.line, 0) + 1, std::max(m.column, 0) + 1,
                                "a study is a YAML map (see optimize/STUDY.md)"}});
  }
  try {
    r.Keys(root, "the study", {"name", "description", "scenarios", "unknowns", "data", "solver", "synth"});
    s.name = r.Text(root["name"], "name").value_or(fs::path(path).stem().string());

    KnownPaths known;
    std::map<std::string, KnownPaths> known_in;
    ReadScenarios(&r, root, path, &s, &known, &known_in);
    ReadUnknowns(&r, root, known, known_in, &s);
    ReadDataSets(&r, root, path, &s);
    ReadSolver(&r, root, &s);
    ReadSynth(&r, root, known, known_in, &s);
  } catch (const YAML::Exception& e) {
    // A node of another shape than the reader checked for (a scalar where a map is wanted).
    throw LoadError({Diagnostic{path, std::max(e.mark.line, 0) + 1, std::max(e.mark.column, 0) + 1,
                                "unexpected YAML here: " + e.msg}});
  }
  return s;
}

}  // namespace sepsim::io
