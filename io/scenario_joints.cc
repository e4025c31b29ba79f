// Scenario sections `mechanism:` and `joints:` → sim::MechanismProblem, sim::JointProblem
// (sim/problem/joint_problem.h), with units, validation located at file:line:column, and
// the resolved JSON. Schema and conventions: io/SCENARIO.md, "Joints and mechanisms".
//
// What is checked here (at load, before anything runs) rather than by sim::BuildMechanism
// (which throws without a file location): names, body references, joint types, phase
// sequences (only loosening, a condition on every phase but the last), condition kinds and
// their units, load names, event names, link lengths and the linkage assembly
// (mechanics::CheckLinkageAssembly), which joint places which child, and in what order.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "io/scenario_sections.h"
#include "sim/mechanics/linkage_geometry.h"
#include "sim/mechanics/mechanism.h"

namespace sepsim::io {

namespace {

using sim::JointConditionProblem;
using sim::JointPhaseProblem;
using sim::JointProblem;
using Kind = JointConditionProblem::Kind;

constexpr double kPi = 3.14159265358979323846;

// The mechanism's name table (sim::JointTypeNames), in its order in errors; nullopt: the
// `type` key had an error.
const std::vector<std::pair<std::string, std::optional<sim::JointType>>> kJointTypes = [] {
  std::vector<std::pair<std::string, std::optional<sim::JointType>>> names;
  for (const auto& [name, type] : sim::JointTypeNames()) names.emplace_back(name, type);
  return names;
}();

std::optional<sim::JointType> ReadJointType(MapReader& m) {
  return m.Enum("type", kJointTypes, std::optional<sim::JointType>());
}

const std::vector<std::pair<std::string, std::string>> kLoads = {
    {"force_x", "force_x"},   {"force_y", "force_y"},   {"force_z", "force_z"},
    {"moment_x", "moment_x"}, {"moment_y", "moment_y"}, {"moment_z", "moment_z"},
    {"t1", "t1"},             {"t2", "t2"}};

// Condition keys in the order of JointConditionProblem::Kind's use in the file.
const std::vector<std::pair<std::string, Kind>> kConditionKinds = {
    {"angle", Kind::kAngle},
    {"time", Kind::kTime},
    {"link_length", Kind::kLinkLength},
    {"load", Kind::kLoad},
    {"event", Kind::kEvent},
    {"channel", Kind::kChannel}};

const char* ConditionKey(Kind k) {
  for (const auto& [key, kind] : kConditionKinds)
    if (kind == k) return key.c_str();
  return "?";
}

bool IsIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  for (char c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::string Format(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string Describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a section";
  return "'" + n.Scalar() + "'";
}

YAML::Node Find(const YAML::Node& map, const std::string& key) {
  if (!map.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
  for (YAML::const_iterator it = map.begin(); it != map.end(); ++it)
    if (it->first.IsScalar() && it->first.Scalar() == key) return it->second;
  return YAML::Node(YAML::NodeType::Undefined);
}

std::string Name(sim::JointType type) { return sim::JointTypeName(type); }

/// A list of quantities of any length ≥ 1 (elements at path[k]).
std::optional<std::vector<double>> QuantityList(ReadContext* c, const YAML::Node& v,
                                                const std::string& path, const Dimension& d) {
  if (!v.IsSequence() || v.size() == 0) {
    c->Error(v.Mark(), path,
             path + ": expected a list of " + DimensionName(d) + " values, got " +
                 (v.IsSequence() ? "an empty list" : Describe(v)));
    return std::nullopt;
  }
  std::vector<double> out;
  bool ok = true;
  for (size_t k = 0; k < v.size(); ++k) {
    std::optional<double> q = ReadQuantity(c, v[k], path + "[" + std::to_string(k) + "]", d);
    ok = ok && q.has_value();
    out.push_back(q.value_or(0.0));
  }
  if (!ok) return std::nullopt;
  return out;
}

/// An `event:` condition, checked once every joint is read.
struct PendingEvent {
  YAML::Mark mark;
  std::string path;
  std::string event;
};

/// A `channel:` condition, whose channel's owner (a body, joint, controller, spring) is
/// checked once every joint is read.
struct PendingChannel {
  YAML::Mark mark;
  std::string path;
  std::string channel;
};

struct JointReadState {
  ReadContext* c = nullptr;
  std::vector<std::string> body_names;
  std::vector<std::string> other_prefixes;  ///< controller and spring names
  std::vector<std::string> model_events;
  std::vector<PendingEvent> pending;
  std::vector<PendingChannel> pending_channels;
};

// --------------------------------------------------------------------- conditions

bool ReadCondition(MapReader cm, JointReadState* st, JointConditionProblem* cond) {
  ReadContext* c = st->c;
  const std::string& path = cm.path();
  if (!cm.present()) return false;  // not a section: reported by MapReader or ReadPhase
  std::vector<std::string> given;
  for (const auto& [key, kind] : kConditionKinds)
    if (cm.Has(key)) given.push_back(key);
  const bool has_threshold = cm.Has("threshold");
  const bool has_sign = cm.Has("sign");
  const bool has_direction = cm.Has("direction");
  if (given.empty()) {
    c->Error(cm.mark(), path,
             path + ": a condition needs one of angle, time, link_length, load, event, channel");
    cm.CheckUnknownKeys();
    return false;
  }
  bool ok = true;
  if (given.size() > 1) {
    cm.Error(given[1], path + ": one condition per list element (got '" + given[0] + "' and '" +
                           given[1] + "'); alternatives are separate elements of until");
    ok = false;
  }
  const std::string& key = given[0];
  for (const auto& [k, kind] : kConditionKinds)
    if (k == key) cond->kind = kind;
  if (cond->kind == Kind::kAngle || cond->kind == Kind::kTime ||
      cond->kind == Kind::kLinkLength) {
    const Dimension d = cond->kind == Kind::kAngle  ? dim::kAngle
                        : cond->kind == Kind::kTime ? dim::kTime
                                                    : dim::kLength;
    std::optional<double> v = cm.Quantity(key, d);
    if (has_threshold) {
      // threshold: is the parameter path of the value; --set writes it beside the kind key.
      if (c->OverrideFor(ChildPath(path, "threshold")) != nullptr) {
        std::optional<double> t = cm.Quantity("threshold", d);
        v = t ? t : std::nullopt;
      } else {
        cm.Error("threshold", ChildPath(path, "threshold") + ": the threshold is already given by '" +
                                  key + ":' (threshold is what --set " + path +
                                  ".threshold=... changes)");
        ok = false;
      }
    }
    if (!v) ok = false;
    cond->threshold = v.value_or(0.0);
    if (cond->kind == Kind::kTime && v && *v < 0.0) {
      cm.Error(key, ChildPath(path, key) + ": must not be negative");
      ok = false;
    }
    if (cond->kind == Kind::kLinkLength && v && *v <= 0.0) {
      cm.Error(key, ChildPath(path, key) + ": must be positive");
      ok = false;
    }
  } else if (cond->kind == Kind::kChannel) {
    // {channel: aux.alpha, threshold: 20 deg, direction: rising}: the threshold is the
    // value key (and its parameter path), in the channel's dimension where it is known.
    std::optional<std::string> name = cm.String("channel");
    if (name) {
      cond->channel = *name;
      st->pending_channels.push_back({cm.MarkOf("channel"), ChildPath(path, "channel"), *name});
    } else {
      ok = false;
    }
    if (!has_threshold) {
      cm.MissingKey("threshold");
      ok = false;
    } else if (const std::optional<Dimension> d = name ? ChannelDimension(*name) : std::nullopt) {
      const std::optional<double> v = cm.Quantity("threshold", *d);
      if (!v) ok = false;
      cond->threshold = v.value_or(0.0);
    } else {
      const YAML::Node t = cm.Node("threshold");
      std::string error;
      std::optional<Quantity> q;
      if (t.IsScalar()) q = ParseAnyQuantity(t.Scalar(), &error);
      if (q) {
        cond->threshold = q->value;
      } else {
        c->Error(t.Mark(), ChildPath(path, "threshold"),
                 ChildPath(path, "threshold") + ": " + (t.IsScalar() ? error : "expected a number"));
        ok = false;
      }
    }
    cond->direction = cm.Enum<double>("direction", {{"rising", 1.0}, {"falling", -1.0}}, 1.0);
  } else if (has_threshold) {
    cm.Error("threshold", ChildPath(path, "threshold") +
                              ": only angle, time, link_length and channel conditions have a "
                              "threshold");
    ok = false;
  }
  if (has_direction && cond->kind != Kind::kChannel) {
    cm.Error("direction", ChildPath(path, "direction") + ": only channel conditions have a direction");
    ok = false;
  }
  if (cond->kind == Kind::kLoad) {
    cond->load = cm.Enum("load", kLoads, std::string());
    if (cond->load.empty()) ok = false;
    if (has_sign) {
      const double s = cm.Quantity("sign", dim::kDimensionless, 1.0);
      if (s != 1.0 && s != -1.0) {
        cm.Error("sign", ChildPath(path, "sign") + ": must be +1 or -1 (the sign of the load "
                                                   "while the joint holds), got " + Format(s));
        ok = false;
      }
      cond->sign = s < 0.0 ? -1.0 : 1.0;
    }
  } else if (has_sign) {
    cm.Error("sign", ChildPath(path, "sign") + ": only load conditions have a sign");
    ok = false;
  }
  if (cond->kind == Kind::kEvent) {
    std::optional<std::string> e = cm.String("event");
    if (e) {
      cond->event = *e;
      st->pending.push_back({cm.MarkOf("event"), ChildPath(path, "event"), *e});
    } else {
      ok = false;
    }
  }
  cm.CheckUnknownKeys();
  return ok;
}

// ------------------------------------------------------------------------- phases

bool ReadPhase(MapReader pm, bool last, JointReadState* st, JointPhaseProblem* phase) {
  ReadContext* c = st->c;
  const std::string& path = pm.path();
  if (!pm.present()) return false;  // not a section: reported by MapReader or ReadPhases
  bool ok = true;
  if (!pm.Has("type")) {
    pm.MissingKey("type");
    ok = false;
  } else {
    if (const std::optional<sim::JointType> t = ReadJointType(pm)) phase->type = *t;
    else ok = false;
  }
  YAML::Node until = pm.Node("until");
  const std::string until_path = ChildPath(path, "until");
  bool until_bad = false;
  if (until.IsDefined() && !until.IsNull()) {
    if (!until.IsSequence()) {
      c->Error(until.Mark(), until_path,
               until_path + ": expected a list of conditions ([{angle: 20 deg}, ...]), got " +
                   Describe(until));
      until_bad = true;
    } else {
      for (size_t i = 0; i < until.size(); ++i) {
        const std::string cp = until_path + "[" + std::to_string(i) + "]";
        if (until[i].IsNull()) {
          c->Error(until[i].Mark(), cp, cp + ": empty condition (e.g. {angle: 20 deg})");
          until_bad = true;
          continue;
        }
        JointConditionProblem cond;
        until_bad = !ReadCondition(MapReader(c, until[i], cp), st, &cond) || until_bad;
        phase->until.push_back(cond);
      }
    }
  }
  pm.CheckUnknownKeys();
  if (until_bad) return false;
  if (last && !phase->until.empty()) {
    pm.Error("until", until_path + ": the last phase has conditions but no phase follows it "
                                   "(add a phase, e.g. - {type: free})");
    ok = false;
  }
  if (!last && phase->until.empty()) {
    c->Error(pm.MarkOf("until"), path,
             path + ": only the last phase may have no conditions (until: [...]); the phases "
                    "after it would never start");
    ok = false;
  }
  return ok;
}

// ------------------------------------------------------------------------- joints

void CheckBody(MapReader& m, const std::string& key, const std::string& name,
               const JointReadState& st) {
  if (std::find(st.body_names.begin(), st.body_names.end(), name) != st.body_names.end()) return;
  std::string message = ChildPath(m.path(), key) + ": no body '" + name + "' in bodies";
  const std::string guess = ClosestMatch(name, st.body_names);
  if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
  m.Error(key, message);
}

/// Which of the link keys a joint has: l1, l1_rate, l1dd, l2, la, lc.
struct LinkKeys {
  bool l1 = false, l1_rate = false, l1dd = false, l2 = false, la = false, lc = false;
};

void ReadL1dd(MapReader lm, JointProblem* j) {
  ReadContext* c = lm.context();
  const std::string& path = lm.path();
  YAML::Node times = lm.Node("times"), values = lm.Node("values");
  std::optional<std::vector<double>> t, v;
  if (!times.IsDefined() || times.IsNull()) {
    lm.MissingKey("times");
  } else {
    t = QuantityList(c, times, ChildPath(path, "times"), dim::kTime);
  }
  if (!values.IsDefined() || values.IsNull()) {
    lm.MissingKey("values");
  } else {
    v = QuantityList(c, values, ChildPath(path, "values"), dim::kAcceleration);
  }
  lm.CheckUnknownKeys();
  if (!t || !v) return;
  if (t->size() != v->size()) {
    lm.Error("values", ChildPath(path, "values") + ": " + std::to_string(v->size()) +
                           " values for " + std::to_string(t->size()) + " times");
    return;
  }
  if ((*t)[0] != 0.0) {
    lm.Error("times", ChildPath(path, "times") +
                          ": the first knot must be at 0 s (times count from the start)");
    return;
  }
  for (size_t k = 1; k < t->size(); ++k) {
    if (!((*t)[k] > (*t)[k - 1])) {
      c->Error(times[k].Mark(), ChildPath(path, "times") + "[" + std::to_string(k) + "]",
               ChildPath(path, "times") + ": must increase strictly (" + Format((*t)[k - 1]) +
                   " s then " + Format((*t)[k]) + " s)");
      return;
    }
  }
  j->l1dd_times = *t;
  j->l1dd_values = *v;
}

bool ReadPhases(MapReader& m, JointReadState* st, JointProblem* j) {
  ReadContext* c = st->c;
  const std::string& path = m.path();
  const bool has_phases = m.Has("phases");
  const bool has_type = m.Has("type");
  const bool has_release = m.Has("release_angle");
  if (has_phases && (has_type || has_release)) {
    m.Error(has_type ? "type" : "release_angle",
            path + ": give either phases or type (with an optional release_angle), not both");
    return false;
  }
  if (has_phases) {
    YAML::Node phases = m.Node("phases");
    const std::string pp = ChildPath(path, "phases");
    if (!phases.IsSequence() || phases.size() == 0) {
      c->Error(phases.Mark(), pp,
               pp + ": expected a list of phases ([{type: revolute, until: [...]}, {type: free}]), got " +
                   (phases.IsSequence() ? "an empty list" : Describe(phases)));
      return false;
    }
    bool ok = true;
    for (size_t p = 0; p < phases.size(); ++p) {
      JointPhaseProblem phase;
      if (phases[p].IsNull()) {
        const std::string ph = pp + "[" + std::to_string(p) + "]";
        c->Error(phases[p].Mark(), ph, ph + ": empty phase (e.g. {type: revolute, until: [...]})");
        ok = false;
        continue;
      }
      ok = ReadPhase(MapReader(c, phases[p], pp + "[" + std::to_string(p) + "]"),
                     p + 1 == phases.size(), st, &phase) && ok;
      j->phases.push_back(phase);
    }
    // Phases may only loosen: more rows would need an impulse at the switch.
    for (size_t p = 1; ok && p < j->phases.size(); ++p) {
      if (sim::RowCount(j->phases[p].type) > sim::RowCount(j->phases[p - 1].type)) {
        const std::string tp = pp + "[" + std::to_string(p) + "].type";
        c->Error(Find(phases[p], "type").Mark(), tp,
                 tp + ": a " + Name(j->phases[p].type) + " phase (" +
                     std::to_string(sim::RowCount(j->phases[p].type)) + " constraints) cannot follow a " +
                     Name(j->phases[p - 1].type) + " phase (" +
                     std::to_string(sim::RowCount(j->phases[p - 1].type)) +
                     "): joints may only loosen (tightening would need an impulse)");
        ok = false;
      }
    }
    return ok;
  }
  if (!has_type) {
    c->Error(m.mark(), path,
             "missing required key 'phases' (or 'type' for a one-phase joint) in " + path);
    return false;
  }
  // One phase `type`, or the shorthand type + release_angle → [type until angle, free].
  JointPhaseProblem phase;
  const std::optional<sim::JointType> type = ReadJointType(m);
  if (!type) return false;
  phase.type = *type;
  if (has_release) {
    std::optional<double> a = m.Quantity("release_angle", dim::kAngle);
    if (!a) return false;
    if (phase.type == sim::JointType::kFree) {
      m.Error("release_angle", ChildPath(path, "release_angle") +
                                   ": a free joint holds nothing, so there is nothing to release");
      return false;
    }
    JointConditionProblem cond;
    cond.kind = Kind::kAngle;
    cond.threshold = *a;
    phase.until.push_back(cond);
    j->phases.push_back(phase);
    JointPhaseProblem free;
    free.type = sim::JointType::kFree;
    j->phases.push_back(free);
  } else {
    j->phases.push_back(phase);
  }
  return true;
}

void ReadJoint(MapReader& m, JointReadState* st, const std::vector<sim::BodyProblem>& bodies,
               JointProblem* j) {
  ReadContext* c = st->c;
  const std::string& path = m.path();
  std::optional<std::string> parent = m.RequiredString("parent");
  std::optional<std::string> child = m.RequiredString("child");
  if (parent) {
    j->parent = *parent;
    CheckBody(m, "parent", *parent, *st);
  }
  if (child) {
    j->child = *child;
    CheckBody(m, "child", *child, *st);
    if (parent && *parent == *child)
      m.Error("child", ChildPath(path, "child") + ": a joint connects two different bodies "
                                                  "(parent and child are both '" + *child + "')");
  }
  j->roll = m.Quantity("roll", dim::kAngle, 0.0);
  for (const char* key : {"parent_point", "child_point"}) {
    if (!m.Has(key)) {
      m.MissingKey(key);
      continue;
    }
    std::optional<std::array<double, 3>> v = m.OptionalVector<3>(key, dim::kLength);
    if (v) (std::string(key) == "parent_point" ? j->parent_point : j->child_point) = *v;
  }
  j->assemble = m.Bool("assemble", true);
  const bool has_theta = m.Has("theta"), has_rate = m.Has("theta_rate");
  j->theta = m.Quantity("theta", dim::kAngle, 0.0);
  j->theta_rate = m.Quantity("theta_rate", dim::kAngularRate, 0.0);
  if (!j->assemble && (has_theta || has_rate))
    m.Error(has_theta ? "theta" : "theta_rate",
            ChildPath(path, has_theta ? "theta" : "theta_rate") +
                ": only used to place the child (assemble: true); with assemble: false the "
                "child's own initial state is used");
  LinkKeys has;
  has.l1 = m.Has("l1");
  has.l1_rate = m.Has("l1_rate");
  has.l1dd = m.Has("l1dd");
  has.l2 = m.Has("l2");
  has.la = m.Has("la");
  has.lc = m.Has("lc");
  j->l1 = m.Quantity("l1", dim::kLength, 0.0);
  j->l1_rate = m.Quantity("l1_rate", dim::kVelocity, 0.0);
  if (has.l1dd) ReadL1dd(m.Map("l1dd"), j);
  j->l2 = m.Quantity("l2", dim::kLength, 0.0);
  j->la = m.Quantity("la", dim::kLength, 0.0);
  j->lc = m.Quantity("lc", dim::kLength, 0.0);
  const bool phases_ok = ReadPhases(m, st, j);
  m.Known({"name"});
  m.CheckUnknownKeys();
  if (!phases_ok) {
    j->phases.clear();  // marks the joint as unread (CheckEventConditions)
    return;
  }

  // Conditions that need a link; link keys that need a link phase.
  bool any_link = false, any_linkage = false;
  for (const JointPhaseProblem& ph : j->phases) {
    any_link = any_link || sim::IsLinkType(ph.type);
    any_linkage = any_linkage || ph.type == sim::JointType::kLinkage;
  }
  const YAML::Node phases_node = m.Node("phases");
  for (size_t p = 0; p < j->phases.size(); ++p) {
    for (size_t k = 0; k < j->phases[p].until.size(); ++k) {
      const JointConditionProblem& cond = j->phases[p].until[k];
      YAML::Mark mark = m.mark();
      if (phases_node.IsSequence() && p < phases_node.size()) {
        const YAML::Node u = Find(phases_node[p], "until");
        if (u.IsSequence() && k < u.size()) mark = u[k].Mark();
      }
      const std::string cp = path + ".phases[" + std::to_string(p) + "].until[" + std::to_string(k) + "]";
      const sim::JointType type = j->phases[p].type;
      const bool needs_link = cond.kind == Kind::kLinkLength ||
                              (cond.kind == Kind::kLoad && (cond.load == "t1" || cond.load == "t2"));
      const bool needs_linkage = cond.kind == Kind::kLoad && cond.load == "t2";
      if ((needs_link && !sim::IsLinkType(type)) || (needs_linkage && type != sim::JointType::kLinkage)) {
        c->SubtreeError(mark, cp,
                        cp + ": a " + std::string(cond.kind == Kind::kLoad ? "load " + cond.load
                                                                          : "link_length") +
                            " condition needs a " + (needs_linkage ? "linkage" : "distance or linkage") +
                            " phase (this phase is " + Name(type) + ")");
      }
    }
  }
  auto unused = [&](bool present, const char* key, const char* needs) {
    if (present)
      m.Error(key, ChildPath(path, key) + ": only used by " + needs +
                       " phases, and this joint has none (it would be ignored)");
  };
  if (!any_link) {
    unused(has.l1, "l1", "distance or linkage");
    unused(has.l1_rate, "l1_rate", "distance or linkage");
    unused(has.l1dd, "l1dd", "distance or linkage");
  }
  if (!any_linkage) {
    unused(has.l2, "l2", "linkage");
    unused(has.la, "la", "linkage");
    unused(has.lc, "lc", "linkage");
  }
  if (any_link) {
    if (!has.l1) {
      m.MissingKey("l1");
      return;
    }
    if (j->l1 <= 0.0) {
      m.Error("l1", ChildPath(path, "l1") + ": must be positive, got " + Format(j->l1) + " m");
      return;
    }
  }
  if (!any_linkage) return;
  bool lengths_ok = true;
  for (const auto& [key, present, value] :
       {std::tuple<const char*, bool, double>{"l2", has.l2, j->l2}, {"la", has.la, j->la}}) {
    if (!present) {
      m.MissingKey(key);
      lengths_ok = false;
    } else if (value <= 0.0) {
      m.Error(key, ChildPath(path, key) + ": must be positive, got " + Format(value) + " m");
      lengths_ok = false;
    }
  }
  if (j->lc < 0.0) {
    m.Error("lc", ChildPath(path, "lc") + ": must not be negative (0: one core pivot), got " +
                      Format(j->lc) + " m");
    lengths_ok = false;
  }
  if (!lengths_ok) return;
  // Assembly over the travel: from θ(0) to the release angle of the linkage phase when L1 is
  // fixed (exact: CheckLinkageAssembly checks the interval's ends, see linkage_geometry.h);
  // at θ(0) only when L1 is driven (losing the assembly later stops the run, naming it).
  const sim::BodyProblem* cb = nullptr;
  for (const sim::BodyProblem& b : bodies)
    if (b.name == j->child) cb = &b;
  const std::array<double, 3> cg = cb ? cb->cg_reference : std::array<double, 3>{0, 0, 0};
  const mechanics::LinkageGeometry<double> g{j->l2, j->la, j->lc, -(j->child_point[0] - cg[0]),
                                             -(j->child_point[2] - cg[2])};
  double lo = j->theta, hi = j->theta;
  const bool driven = !j->l1dd_times.empty() || j->l1_rate != 0.0;
  if (!driven) {
    for (const JointPhaseProblem& ph : j->phases) {
      if (ph.type != sim::JointType::kLinkage) continue;
      for (const JointConditionProblem& cond : ph.until)
        if (cond.kind == Kind::kAngle && cond.threshold > hi) hi = cond.threshold;
      break;
    }
    if (lo < 0.0 || hi > kPi) hi = lo;
  }
  const mechanics::LinkageCheck check = mechanics::CheckLinkageAssembly(g, j->l1, lo, hi);
  if (!check.ok()) {
    c->SubtreeError(m.MarkOf("l1"), path, path + ": " + check.message +
                                              (hi > lo ? " (checked for THETA from " +
                                                             Format(lo * 180.0 / kPi) + " to " +
                                                             Format(hi * 180.0 / kPi) + " deg)"
                                                       : std::string()));
  }
}

void CheckEventConditions(JointReadState* st, const std::vector<JointProblem>& joints) {
  std::vector<std::string> names = st->model_events;
  for (const JointProblem& j : joints) {
    bool has_free = false;
    for (size_t p = 1; p < j.phases.size(); ++p) {
      names.push_back(j.name + ".phase" + std::to_string(p));
      has_free = has_free || j.phases[p].type == sim::JointType::kFree;
    }
    if (has_free) names.push_back(j.name + ".released");
  }
  for (const PendingEvent& e : st->pending) {
    if (std::find(names.begin(), names.end(), e.event) != names.end()) continue;
    // A joint whose phases had errors (none were read) is reported already.
    const std::string prefix = e.event.substr(0, e.event.find('.'));
    if (std::any_of(joints.begin(), joints.end(), [&](const JointProblem& j) {
          return j.name == prefix && j.phases.empty();
        }))
      continue;
    std::string message = e.path + ": no event '" + e.event +
                          "' (a name of events, <tank>.depleted, or <joint>.released / "
                          "<joint>.phase<k> of a joint that has that phase)";
    const std::string guess = ClosestMatch(e.event, names);
    if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
    st->c->Error(e.mark, e.path, message);
  }
}

/// The owner of each channel condition's channel: a body (also of the pair channels
/// A.B.dx …), a joint (with that quantity), a controller or a spring; `time` has none.
/// A quantity the owner lacks is refused when the model is built, naming the channel.
void CheckChannelConditions(JointReadState* st, const std::vector<JointProblem>& joints) {
  for (const PendingChannel& pc : st->pending_channels) {
    const size_t dot = pc.channel.find('.');
    if (dot == std::string::npos) {
      if (pc.channel != "time")
        st->c->Error(pc.mark, pc.path, pc.path + ": '" + pc.channel + "' is not a channel (BODY.QUANTITY, JOINT.QUANTITY or time)");
      continue;
    }
    const std::string owner = pc.channel.substr(0, dot);
    const std::string q = pc.channel.substr(dot + 1);
    const auto joint = std::find_if(joints.begin(), joints.end(),
                                    [&](const JointProblem& j) { return j.name == owner; });
    if (joint != joints.end()) {
      const std::vector<std::string>& known = JointChannelQuantities();
      if (std::find(known.begin(), known.end(), q) == known.end()) {
        std::string message = pc.path + ": joint '" + owner + "' has no channel '" + q + "'";
        const std::string guess = ClosestMatch(q, known);
        if (!guess.empty()) message += " (did you mean '" + owner + "." + guess + "'?)";
        st->c->Error(pc.mark, pc.path, message);
      }
      continue;
    }
    std::vector<std::string> names = st->body_names;
    names.insert(names.end(), st->other_prefixes.begin(), st->other_prefixes.end());
    if (std::find(names.begin(), names.end(), owner) != names.end()) continue;
    for (const JointProblem& j : joints) names.push_back(j.name);
    std::string message = pc.path + ": no body, joint, controller or spring '" + owner +
                          "' for channel '" + pc.channel + "'";
    const std::string guess = ClosestMatch(owner, names);
    if (!guess.empty()) message += " (did you mean '" + guess + "'?)";
    st->c->Error(pc.mark, pc.path, message);
  }
}

/// A child placed by two joints, or placed from a parent that a later joint places.
void CheckAssembly(ReadContext* c, const std::vector<JointProblem>& joints,
                   const std::vector<YAML::Node>& nodes, const std::vector<std::string>& paths) {
  std::map<std::string, size_t> placed_by;
  for (size_t i = 0; i < joints.size(); ++i) {
    const JointProblem& j = joints[i];
    if (!j.assemble || j.child.empty()) continue;
    const YAML::Mark mark = Find(nodes[i], "child").Mark();
    if (auto it = placed_by.find(j.child); it != placed_by.end()) {
      c->Error(mark, paths[i] + ".child",
               paths[i] + ".child: body '" + j.child + "' is already placed by joint '" +
                   joints[it->second].name + "'; set assemble: false on one of them");
      continue;
    }
    placed_by[j.child] = i;
  }
  for (size_t i = 0; i < joints.size(); ++i) {
    const JointProblem& j = joints[i];
    if (!j.assemble) continue;
    auto it = placed_by.find(j.parent);
    if (it != placed_by.end() && it->second > i) {
      c->Error(Find(nodes[i], "parent").Mark(), paths[i] + ".parent",
               paths[i] + ".parent: body '" + j.parent + "' is placed by joint '" +
                   joints[it->second].name + "', which comes later; list '" +
                   joints[it->second].name + "' first (children are placed in joint order)");
    }
  }
}

void ReadMechanism(MapReader m, sim::MechanismProblem* mech) {
  using sim::DriftControl;
  mech->drift = m.Enum<DriftControl>("drift",
                                     {{"auto", DriftControl::kAuto},
                                      {"baumgarte", DriftControl::kBaumgarte},
                                      {"projection", DriftControl::kProjection}},
                                     mech->drift);
  const bool has_rate = m.Has("stabilization");
  // A Baumgarte rate asks for Baumgarte (unless projection is named: an error below).
  if (has_rate && mech->drift == DriftControl::kAuto) mech->drift = DriftControl::kBaumgarte;
  mech->stabilization = m.Quantity("stabilization", dim::kInverseTime, mech->stabilization);
  m.CheckUnknownKeys();
  if (mech->stabilization < 0.0)
    m.Error("stabilization", ChildPath(m.path(), "stabilization") +
                                 ": must not be negative (0: no Baumgarte stabilisation)");
  if (has_rate && mech->drift == DriftControl::kProjection)
    m.Error("stabilization", ChildPath(m.path(), "stabilization") +
                                 ": is the Baumgarte rate, not used with drift: projection "
                                 "(remove one of the two)");
}

}  // namespace

// --------------------------------------------------------------------------- public

void ReadJoints(MapReader& top, sim::Problem* problem) {
  ReadContext* c = top.context();
  ReadMechanism(top.Map("mechanism"), &problem->mechanism);
  YAML::Node node = top.Node("joints");
  if (!node.IsDefined() || node.IsNull()) return;
  if (!node.IsSequence()) {
    c->Error(node.Mark(), "joints",
             "joints: expected a list of joints (- name: ..., parent: ..., child: ...), got " +
                 Describe(node));
    return;
  }
  JointReadState st;
  st.c = c;
  for (const sim::BodyProblem& b : problem->bodies) st.body_names.push_back(b.name);
  const YAML::Node events = top.Node("events");
  if (events.IsSequence())
    for (size_t i = 0; i < events.size(); ++i) {
      YAML::Node n = Find(events[i], "name");
      if (n.IsScalar()) st.model_events.push_back(n.Scalar());
    }
  for (const char* section : {"control", "springs"}) {  // owners of channels
    const YAML::Node n = top.Node(section);
    if (n.IsMap())
      for (YAML::const_iterator it = n.begin(); it != n.end(); ++it)
        if (it->first.IsScalar()) st.other_prefixes.push_back(it->first.Scalar());
  }
  for (const sim::BodyProblem& b : problem->bodies)  // <tank>.depleted (propellant tanks)
    for (const sim::TankProblem& t : b.tanks) st.model_events.push_back(t.name + ".depleted");

  std::set<std::string> seen;
  std::vector<YAML::Node> nodes;
  std::vector<std::string> paths;
  for (size_t i = 0; i < node.size(); ++i) {
    const YAML::Node e = node[i];
    const YAML::Node name_node = Find(e, "name");
    const std::string name = name_node.IsScalar() ? name_node.Scalar() : std::string();
    const bool named = IsIdentifier(name) && !seen.count(name);
    const std::string path = named ? "joints." + name : "joints[" + std::to_string(i) + "]";
    MapReader m(c, e, path);
    if (!m.present()) {
      if (!e.IsMap())
        c->Error(e.Mark(), path, path + ": expected a joint (name: ..., parent: ..., child: ...), got " +
                                     Describe(e));
      continue;
    }
    if (!m.Has("name")) {
      m.MissingKey("name");
    } else if (!name_node.IsScalar()) {
      m.Error("name", path + ".name: expected a name, got " + Describe(name_node));
    } else if (!IsIdentifier(name)) {
      m.Error("name", path + ".name: joint name '" + name +
                          "' must be letters, digits and '_' (not first a digit)");
    } else if (seen.count(name)) {
      m.Error("name", path + ".name: duplicate joint name '" + name + "'");
    } else if (std::find(st.body_names.begin(), st.body_names.end(), name) != st.body_names.end()) {
      m.Error("name", path + ".name: '" + name + "' is a body; a joint needs its own name (its "
                                                 "channels are " + name + ".theta, ...)");
    }
    if (named) seen.insert(name);
    JointProblem j;
    j.name = name;
    ReadJoint(m, &st, problem->bodies, &j);
    problem->joints.push_back(std::move(j));
    nodes.push_back(e);
    paths.push_back(path);
  }
  CheckEventConditions(&st, problem->joints);
  CheckChannelConditions(&st, problem->joints);
  CheckAssembly(c, problem->joints, nodes, paths);
}

void PrepareJointOverrides(YAML::Node& root, const std::vector<std::string>& overrides,
                           ReadContext* context) {
  context->lists_by_name.push_back("joints");
  YAML::Node joints = Find(root, "joints");
  if (!joints.IsSequence()) return;
  for (const std::string& assignment : overrides) {
    const std::string path = assignment.substr(0, assignment.find('='));
    const size_t b = path.find_first_not_of(" \t");
    if (b == std::string::npos || path.compare(b, 7, "joints.") != 0) continue;
    const size_t name_begin = b + 7;
    const size_t name_end = path.find_first_of(".[", name_begin);
    if (name_end == std::string::npos || path.compare(name_end, 7, ".phases") != 0) continue;
    const std::string name = path.substr(name_begin, name_end - name_begin);
    for (size_t i = 0; i < joints.size(); ++i) {
      YAML::Node e = joints[i];
      const YAML::Node n = Find(e, "name");
      if (!n.IsScalar() || n.Scalar() != name) continue;
      const YAML::Node type = Find(e, "type"), release = Find(e, "release_angle");
      if (Find(e, "phases").IsDefined() || !type.IsDefined() || !release.IsDefined()) break;
      // The shorthand's own nodes move into the phases, so their marks (file:line) stay.
      YAML::Node condition(YAML::NodeType::Map);
      condition["angle"] = release;
      YAML::Node until(YAML::NodeType::Sequence);
      until.push_back(condition);
      YAML::Node first(YAML::NodeType::Map);
      first["type"] = type;
      first["until"] = until;
      YAML::Node free(YAML::NodeType::Map);
      free["type"] = "free";
      YAML::Node phases(YAML::NodeType::Sequence);
      phases.push_back(first);
      phases.push_back(free);
      e.remove("type");
      e.remove("release_angle");
      e["phases"] = phases;
      break;
    }
  }
}

void WriteJointsJson(const sim::Problem& p, nlohmann::ordered_json* json) {
  using nlohmann::ordered_json;
  const sim::MechanismProblem defaults;
  if (p.joints.empty() && p.mechanism.drift == defaults.drift &&
      p.mechanism.stabilization == defaults.stabilization)
    return;
  auto vec = [](const std::array<double, 3>& v) { return ordered_json::array({v[0], v[1], v[2]}); };
  switch (p.mechanism.drift) {
    case sim::DriftControl::kAuto:
      (*json)["mechanism"] = {{"drift", "auto"}};
      break;
    case sim::DriftControl::kProjection:
      (*json)["mechanism"] = {{"drift", "projection"}};
      break;
    case sim::DriftControl::kBaumgarte:
      (*json)["mechanism"] = {{"drift", "baumgarte"}, {"stabilization", p.mechanism.stabilization}};
      break;
  }
  ordered_json joints = ordered_json::array();
  for (const JointProblem& j : p.joints) {
    ordered_json o;
    o["name"] = j.name;
    o["parent"] = j.parent;
    o["child"] = j.child;
    o["roll"] = j.roll;
    o["parent_point"] = vec(j.parent_point);
    o["child_point"] = vec(j.child_point);
    o["assemble"] = j.assemble;
    if (j.assemble) {
      o["theta"] = j.theta;
      o["theta_rate"] = j.theta_rate;
    }
    bool any_link = false, any_linkage = false;
    for (const JointPhaseProblem& ph : j.phases) {
      any_link = any_link || sim::IsLinkType(ph.type);
      any_linkage = any_linkage || ph.type == sim::JointType::kLinkage;
    }
    if (any_link) {
      o["l1"] = j.l1;
      o["l1_rate"] = j.l1_rate;
      if (!j.l1dd_times.empty()) o["l1dd"] = {{"times", j.l1dd_times}, {"values", j.l1dd_values}};
    }
    if (any_linkage) {
      o["l2"] = j.l2;
      o["la"] = j.la;
      o["lc"] = j.lc;
    }
    ordered_json phases = ordered_json::array();
    for (const JointPhaseProblem& ph : j.phases) {
      ordered_json phase = {{"type", Name(ph.type)}};
      if (!ph.until.empty()) {
        ordered_json until = ordered_json::array();
        for (const JointConditionProblem& cond : ph.until) {
          ordered_json u;
          switch (cond.kind) {
            case Kind::kAngle:
            case Kind::kTime:
            case Kind::kLinkLength: u[ConditionKey(cond.kind)] = cond.threshold; break;
            case Kind::kLoad:
              u["load"] = cond.load;
              u["sign"] = cond.sign;
              break;
            case Kind::kEvent: u["event"] = cond.event; break;
            case Kind::kChannel:
              u["channel"] = cond.channel;
              u["threshold"] = cond.threshold;
              u["direction"] = cond.direction < 0.0 ? "falling" : "rising";
              break;
          }
          until.push_back(u);
        }
        phase["until"] = until;
      }
      phases.push_back(phase);
    }
    o["phases"] = phases;
    joints.push_back(o);
  }
  (*json)["joints"] = joints;
}

const std::vector<std::string>& JointChannelQuantities() {
  static const std::vector<std::string> kNames = [] {
    std::vector<std::string> n = {"phase", "theta", "theta_rate", "l1", "l1_rate", "t1", "t2"};
    for (const char* frame : {"parent", "child", "joint"})
      for (const char* what : {"force", "moment"})
        for (const char* a : {"x", "y", "z"})
          n.push_back(std::string(what) + "_" + frame + "_" + a);
    n.push_back("drift_position");
    n.push_back("drift_angle");
    return n;
  }();
  return kNames;
}

std::optional<Dimension> JointChannelDimension(const std::string& q) {
  static const std::map<std::string, Dimension> kDims = {
      {"phase", dim::kDimensionless},  {"theta", dim::kAngle},
      {"theta_rate", dim::kAngularRate}, {"l1", dim::kLength},
      {"l1_rate", dim::kVelocity},     {"t1", dim::kForce},
      {"t2", dim::kForce},             {"drift_position", dim::kLength},
      {"drift_angle", dim::kAngle},    {"dx", dim::kLength},
      {"dy", dim::kLength},            {"dz", dim::kLength},
      {"dphi", dim::kAngle},           {"dtheta", dim::kAngle},
      {"dpsi", dim::kAngle}};
  if (auto it = kDims.find(q); it != kDims.end()) return it->second;
  if (q.rfind("force_", 0) == 0) return dim::kForce;
  if (q.rfind("moment_", 0) == 0) return dim::kEnergy;  // N*m
  return std::nullopt;
}

}  // namespace sepsim::io
