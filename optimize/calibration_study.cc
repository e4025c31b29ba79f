#include "optimize/calibration_study.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "io/atomic_write.h"
#include "io/measurement_table.h"
#include "io/scenario.h"
#include "io/text.h"
#include "io/units.h"
#include "optimize/gradient.h"
#include "optimize/interference_traverse.h"
#include "optimize/random.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/simulate.h"

namespace sepsim::optimize {
namespace {

namespace fs = std::filesystem;

// yaml-cpp throws InvalidNode from IsMap() etc. of a missing key: ask IsDefined() first.
bool IsMap(const YAML::Node& n) { return n.IsDefined() && n.IsMap(); }
bool IsSeq(const YAML::Node& n) { return n.IsDefined() && n.IsSequence(); }

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}
  std::string Where(const YAML::Node& n) const {
    std::ostringstream os;
    os << file_;
    if (n.IsDefined() && n.Mark().line >= 0) os << ":" << n.Mark().line + 1 << ":" << n.Mark().column + 1;
    return os.str();
  }
  void Error(const YAML::Node& n, const std::string& msg) { errors_.push_back(Where(n) + ": " + msg); }
  bool ok() const { return errors_.empty(); }
  void ThrowIfErrors() const {
    if (errors_.empty()) return;
    std::string all;
    for (const std::string& e : errors_) all += (all.empty() ? "" : "\n") + e;
    throw StudyError(all);
  }
  // Keys of a map, with unknown ones reported (did-you-mean).
  void Keys(const YAML::Node& map, const std::string& what, const std::vector<std::string>& known) {
    if (!IsMap(map)) return;
    for (const auto& kv : map) {
      const std::string k = kv.first.as<std::string>();
      if (std::find(known.begin(), known.end(), k) != known.end()) continue;
      std::string m = "unknown key '" + k + "' in " + what;
      const std::string g = io::ClosestMatch(k, known);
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
    const std::optional<io::Quantity> q = io::ParseAnyQuantity(*t, &error);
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
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::vector<std::string> errors_;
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
void ReadScenarios(Reader* r, const YAML::Node& root, const std::string& path, StudyFile* s,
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
        s->scenarios[key] = io::LoadScenario(file);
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
                  const std::map<std::string, KnownPaths>& known_in, StudyFile* s) {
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
        const std::string g = io::ClosestMatch(scenario, keys);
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
void ReadDataSets(Reader* r, const YAML::Node& root, const std::string& path, StudyFile* s) {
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
        const std::string g = io::ClosestMatch(ds.scenario, keys);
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
        if (ds.body.empty() || ds.entry.empty()) r->Error(d, "traverse '" + ds.name + "' needs 'body' and 'entry' (its interference entry)");
        else if (s->scenarios.count(ds.scenario)) {
          try {
            MakeInterferenceTraverseModel(s->scenarios[ds.scenario], ds.body, ds.entry);
          } catch (const std::exception& e) {
            r->Error(d["entry"], e.what());
          }
        }
      }
      ReadLoss(r, d["loss"], &ds.loss);
      s->data.push_back(ds);
    }
}

void ReadSolver(Reader* r, const YAML::Node& root, StudyFile* s) {
  const YAML::Node so = root["solver"];
  if (so.IsDefined()) {
    r->Keys(so, "solver", {"strategy", "max_iterations", "function_tolerance", "gradient_tolerance",
                          "parameter_tolerance", "derivatives", "rank_tolerance", "log_progress"});
    const std::string st = r->Text(so["strategy"], "strategy").value_or("levenberg_marquardt");
    if (st == "levenberg_marquardt") s->solver.strategy = SolverSettings::Strategy::kLevenbergMarquardt;
    else if (st == "dogleg") s->solver.strategy = SolverSettings::Strategy::kDogleg;
    else r->Error(so["strategy"], "strategy '" + st + "' is not levenberg_marquardt or dogleg");
    s->solver.max_iterations = static_cast<int>(r->Number(so["max_iterations"], "max_iterations").value_or(s->solver.max_iterations));
    s->solver.function_tolerance = r->Number(so["function_tolerance"], "function_tolerance").value_or(s->solver.function_tolerance);
    s->solver.gradient_tolerance = r->Number(so["gradient_tolerance"], "gradient_tolerance").value_or(s->solver.gradient_tolerance);
    s->solver.parameter_tolerance = r->Number(so["parameter_tolerance"], "parameter_tolerance").value_or(s->solver.parameter_tolerance);
    s->solver.rank_tolerance = r->Number(so["rank_tolerance"], "rank_tolerance").value_or(s->solver.rank_tolerance);
    const std::string dv = r->Text(so["derivatives"], "derivatives").value_or("jet");
    if (dv == "jet") s->solver.derivatives = DerivativeMethod::kJet;
    else if (dv == "central_difference") s->solver.derivatives = DerivativeMethod::kCentralDifference;
    else r->Error(so["derivatives"], "derivatives '" + dv + "' is not jet or central_difference");
    s->solver.log_progress = r->Text(so["log_progress"], "log_progress").value_or("false") == "true";
  }
}

// The synth section: truth values, sample times and traverse grids (their product).
void ReadSynth(Reader* r, const YAML::Node& root, const KnownPaths& known,
               const std::map<std::string, KnownPaths>& known_in, StudyFile* s) {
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

StudyFile ReadStudyFile(const std::string& path) {
  StudyFile s;
  s.file = path;
  Reader r(path);
  YAML::Node root;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw StudyError(path + ": cannot open the study file");
  std::ostringstream text;
  text << in.rdbuf();
  if (std::optional<io::Utf8Fault> f = io::FindInvalidUtf8(text.str())) {
    throw StudyError(path + ":" + std::to_string(f->line) + ":" + std::to_string(f->column) +
                     ": " + f->Message("a study file"));
  }
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::ParserException& e) {
    throw StudyError(path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                     ": YAML syntax error: " + e.msg);
  }
  if (!IsMap(root)) {
    const YAML::Mark m = root.IsDefined() && !root.IsNull() ? root.Mark() : YAML::Mark();
    throw StudyError(path + ":" + std::to_string(std::max(m.line, 0) + 1) + ":" +
                     std::to_string(std::max(m.column, 0) + 1) + ": a study is a YAML map (see optimize/STUDY.md)");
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
    throw StudyError(path + ":" + std::to_string(std::max(e.mark.line, 0) + 1) + ":" +
                     std::to_string(std::max(e.mark.column, 0) + 1) + ": unexpected YAML here: " + e.msg);
  }
  r.ThrowIfErrors();
  return s;
}

namespace {

// The errors about a data set's file that belong to the study lines naming it: the file does
// not open, a channel or placement column is not in its header. Each reads
// "study.yaml:line:column: message".
void CheckDataFile(const DataSetSpec& d) {
  io::MeasurementTable t;
  try {
    t = io::ReadMeasurementTable(d.file);
  } catch (const std::exception& e) {
    throw StudyError(d.file_origin + ": " + e.what());
  }
  std::string errors;
  const auto check = [&](const std::string& name, const std::string& origin,
                         const std::string& what) {
    if (t.Column(name) >= 0) return;
    errors += (errors.empty() ? "" : "\n") + origin + ": " + io::MissingColumnMessage(t, name, what);
  };
  for (size_t k = 0; k < d.placement.size() && k < d.placement_origins.size(); ++k)
    check(d.placement[k], d.placement_origins[k], "a placement coordinate");
  for (size_t k = 0; k < d.channels.size() && k < d.channel_origins.size(); ++k)
    check(d.channels[k].name, d.channel_origins[k],
          d.captive ? "a channel of the data set" : "a measured increment");
  if (!errors.empty()) throw StudyError(errors);
}

}  // namespace

CalibrationStudy LoadStudy(const StudyFile& s) {
  CalibrationStudy study;
  study.name = s.name;
  study.unknowns = s.unknowns;
  study.solver = s.solver;
  for (const DataSetSpec& d : s.data) {
    CheckDataFile(d);
    const sim::Problem& problem = s.scenarios.at(d.scenario);
    if (d.captive) {
      study.captive.push_back(LoadCaptiveTrajectory(d.name, d.file, problem, d.channels, d.loss));
      study.captive.back().scenario = d.scenario;
    } else {
      study.traverse.push_back(LoadTraverse(d.name, d.file, d.placement, d.channels,
                                            MakeInterferenceTraverseModel(problem, d.body, d.entry), d.loss));
      study.traverse.back().scenario = d.scenario;
    }
  }
  return study;
}

namespace {

bool IsAngleName(const std::string& n) { return n == "alpha" || n == "dalpha"; }

}  // namespace

std::vector<std::string> Synthesize(const StudyFile& s, const std::string& out_dir) {
  if (!s.synth.present) throw StudyError(s.file + ": the study has no 'synth' section");
  std::vector<std::string> written;
  for (const DataSetSpec& d : s.data) {
    const bool has = d.captive ? s.synth.captive.count(d.name) > 0 : s.synth.traverse.count(d.name) > 0;
    if (!has) continue;
    const sim::Problem& problem = s.scenarios.at(d.scenario);
    // The truth of this scenario: unqualified paths it reads, and "KEY:path" of its key.
    const std::map<std::string, double> known = KnownParameters(problem);
    sim::Parameters<double> truth;
    std::map<std::string, double> truth_here;
    for (const auto& [p, v] : s.synth.truth) {
      const size_t colon = p.find(':');
      if (colon == std::string::npos) {
        if (known.count(p)) truth_here[p] = v;
      } else if (p.substr(0, colon) == d.scenario) {
        truth_here[p.substr(colon + 1)] = v;
      }
    }
    for (const auto& [p, v] : truth_here) truth.Set(p, v);
    const std::string file = out_dir.empty() ? d.file : (fs::path(out_dir) / fs::path(d.file).filename()).string();
    if (!out_dir.empty()) fs::create_directories(out_dir);
    io::AtomicOutputFile out_file(file);
    std::ostream& out = out_file.stream();
    out << "# SYNTHETIC data set '" << d.name << "' made by `sepsim synth " << fs::path(s.file).filename().string()
        << "` (optimize/study.h Synthesize)\n";
    out << "# scenario '" << d.scenario << "': " << fs::path(s.scenario_files.at(d.scenario)).filename().string() << "\n";
    out << "# truth (SI):";
    if (truth_here.empty()) out << " the scenario's values";
    out << "\n";
    for (const auto& [p, v] : truth_here) out << "#   " << p << " = " << io::Num(v, 10) << "\n";
    out << "# noise: independent N(0, sigma^2) per value, seed " << s.synth.seed
        << ", Philox stream 'synth/" << d.name << "/<channel>', sample = row; sigma (SI):";
    for (const ChannelSigma& c : d.channels) out << " " << c.name << " " << io::Num(c.sigma, 10);
    out << "\n";
    if (d.captive) {
      const SynthCaptive& sc = s.synth.captive.at(d.name);
      sim::Problem p = problem;
      p.output.interval = sc.step;
      const sim::Model<double> model = sim::BuildModel(p, truth);
      if (!truth.Unused().empty()) throw StudyError(s.file + ": truth path '" + truth.Unused()[0] + "' is not read by scenario '" + d.scenario + "'");
      const sim::SimulationResult<double> res = sim::Simulate(model);
      if (!res.ok()) throw StudyError(s.file + ": the truth simulation of '" + d.name + "' failed: " + res.integration.message);
      const auto& ch = res.trajectory.channels;
      std::vector<int> cols;
      out << "time {s}";
      for (const ChannelSigma& c : d.channels) {
        int col = -1;
        for (size_t k = 0; k < ch.size(); ++k)
          if (ch[k].name == c.name) col = static_cast<int>(k);
        if (col < 0) throw StudyError(d.origin + ": data set '" + d.name + "': no channel '" + c.name + "' in scenario '" + d.scenario + "'");
        cols.push_back(col);
        out << "," << c.name << " {" << ch[col].si_unit << "}";
      }
      out << "\n";
      int row = 0;
      const auto& samples = res.trajectory.samples;
      size_t k = 0;
      for (int i = 0;; ++i) {
        const double t = sc.start + i * sc.step;
        if (t > sc.stop + 1e-9 * sc.step) break;
        while (k < samples.size() && samples[k][0] < t - 1e-9) ++k;
        if (k == samples.size() || std::abs(samples[k][0] - t) > 1e-9)
          throw StudyError(s.file + ": synth time " + io::Num(t, 10) + " s of '" + d.name + "' is not a sample time of the run (start " +
                           io::Num(p.start_time, 10) + " s, step " + io::Num(sc.step, 10) + " s, stop " + io::Num(p.stop_time, 10) + " s)");
        out << io::Num(t, 10);
        for (size_t c = 0; c < cols.size(); ++c) {
          Stream rng(s.synth.seed, StreamId("synth/" + d.name + "/" + d.channels[c].name), row);
          const double v = samples[k][cols[c]] + rng.Normal(0.0, d.channels[c].sigma);
          out << "," << io::Num(v * ch[cols[c]].si_scale, 10);
        }
        out << "\n";
        ++row;
      }
    } else {
      const SynthTraverse& st = s.synth.traverse.at(d.name);
      const auto model = MakeInterferenceTraverseModel(problem, d.body, d.entry);
      for (size_t k = 0; k < d.placement.size(); ++k)
        out << (k ? "," : "") << d.placement[k] << " {" << (IsAngleName(d.placement[k]) ? "deg" : "-") << "}";
      for (const ChannelSigma& c : d.channels) out << "," << c.name << " {-}";
      out << "\n";
      for (size_t row = 0; row < st.points.size(); ++row) {
        TraversePoint pt;
        pt.placement = st.points[row];
        pt.line = static_cast<int>(row) + 1;
        for (size_t k = 0; k < d.placement.size(); ++k) {
          const double v = pt.Get(d.placement[k]);
          out << (k ? "," : "") << io::Num(IsAngleName(d.placement[k]) ? v * 180.0 / M_PI : v, 10);
        }
        for (const ChannelSigma& c : d.channels) {
          Stream rng(s.synth.seed, StreamId("synth/" + d.name + "/" + c.name), row);
          out << "," << io::Num(model->Increment(c.name, pt, truth) + rng.Normal(0.0, c.sigma), 10);
        }
        out << "\n";
      }
    }
    out_file.Commit();
    written.push_back(file);
  }
  return written;
}

}  // namespace sepsim::optimize
