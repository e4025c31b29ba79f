// The separation figures of the run summary (README "What a run reports"),
// computed from the recorded samples (output times plus the event times, where the
// trajectory has a sample before and after each event).
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "io/run_output.h"

namespace sepsim::io {

namespace {

using nlohmann::json;

struct Extremum {
  double value = std::numeric_limits<double>::quiet_NaN();
  double time = std::numeric_limits<double>::quiet_NaN();
  int sample = -1;
};

// Minimum (or maximum of f) over the finite samples from sample `first` on.
template <typename F>
Extremum Extreme(const sim::Trajectory<double>& tr, F f, bool maximum, size_t first = 0) {
  Extremum e;
  for (size_t k = first; k < tr.samples.size(); ++k) {
    const double v = f(tr.samples[k]);
    if (!std::isfinite(v)) continue;
    if (e.sample < 0 || (maximum ? v > e.value : v < e.value)) {
      e.value = v;
      e.time = tr.samples[k][0];
      e.sample = static_cast<int>(k);
    }
  }
  return e;
}

// Refines a sampled interior minimum by the parabola through it and its neighbours (with
// distinct times); kept only if the vertex lies between the neighbours and below the
// sample. For a smooth clearance the error is then O(Δt³) instead of O(Δt²). Neighbours
// before sample `first` are not used.
void RefineMinimum(const sim::Trajectory<double>& tr, int c, Extremum* e, int first = 0) {
  const int k = e->sample;
  if (k <= first || k + 1 >= static_cast<int>(tr.samples.size())) return;
  int a = k - 1, b = k + 1;
  while (a > first && tr.samples[a][0] == tr.samples[k][0]) --a;
  while (b + 1 < static_cast<int>(tr.samples.size()) && tr.samples[b][0] == tr.samples[k][0]) ++b;
  const double t0 = tr.samples[a][0], t1 = tr.samples[k][0], t2 = tr.samples[b][0];
  const double y0 = tr.samples[a][c], y1 = tr.samples[k][c], y2 = tr.samples[b][c];
  if (!(t0 < t1 && t1 < t2) || !std::isfinite(y0) || !std::isfinite(y2)) return;
  const double d01 = (y1 - y0) / (t1 - t0), d12 = (y2 - y1) / (t2 - t1);
  const double curv = (d12 - d01) / (t2 - t0);  // half the second derivative
  if (!(curv > 0.0)) return;
  const double tv = 0.5 * (t0 + t1) - d01 / (2.0 * curv);
  if (!(tv > t0 && tv < t2)) return;
  const double yv = y1 + d01 * (tv - t1) + curv * (tv - t0) * (tv - t1);
  if (yv <= y1) {
    e->value = yv;
    e->time = tv;
  }
}

json Ext(const Extremum& e, const char* value_key) {
  if (e.sample < 0) return nullptr;
  return json{{value_key, e.value}, {"time_s", e.time}};
}

}  // namespace

nlohmann::json SeparationSummary(const sim::Model<double>& model,
                                 const sim::SimulationResult<double>& r) {
  const sim::Trajectory<double>& tr = r.trajectory;
  auto column = [&](const std::string& name) {
    for (size_t c = 0; c < tr.channels.size(); ++c)
      if (tr.channels[c].name == name) return static_cast<int>(c);
    return -1;
  };
  json s;
  // Release times: every joint phase change seen in the samples.
  json releases = json::array();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  // Per joint: the time from which it is free (NaN: never), for the minima after release.
  std::vector<double> free_from(model.mechanism.joints.size(), kNaN);
  for (size_t j = 0; j < model.mechanism.joints.size(); ++j) {
    const auto& jm = model.mechanism.joints[j];
    const int c = column(jm.name + ".phase");
    if (c < 0) continue;
    if (!tr.samples.empty()) {
      const int p0 = static_cast<int>(tr.samples[0][c]);
      if (p0 >= 0 && p0 < static_cast<int>(jm.phases.size()) && jm.phases[p0].type == sim::JointType::kFree)
        free_from[j] = tr.samples[0][0];
    }
    for (size_t k = 1; k < tr.samples.size(); ++k) {
      const int from = static_cast<int>(tr.samples[k - 1][c]), to = static_cast<int>(tr.samples[k][c]);
      if (from == to) continue;
      const sim::JointType type =
          to >= 0 && to < static_cast<int>(jm.phases.size()) ? jm.phases[to].type : sim::JointType::kFree;
      releases.push_back({{"joint", jm.name}, {"time_s", tr.samples[k][0]}, {"from_phase", from},
                          {"to_phase", to}, {"to_type", std::string(sim::JointTypeName(type))},
                          {"released", type == sim::JointType::kFree}});
      free_from[j] = type == sim::JointType::kFree ? tr.samples[k][0] : kNaN;
    }
  }
  s["release_times"] = releases;
  // Minimum clearances.
  json clearances = json::object();
  for (const sim::ClearanceMonitorModel& mon : model.geometry.monitors) {
    const int c = column(mon.channel);
    if (c < 0) continue;
    Extremum e = Extreme(tr, [c](const std::vector<double>& row) { return row[c]; }, false);
    RefineMinimum(tr, c, &e);
    clearances[mon.channel] = Ext(e, "min_m");
  }
  s["min_clearance"] = clearances;
  // Minimum clearances after release: from the time the two bodies are free of each other
  // (every joint between them free; for two bodies not joined to each other, every joint
  // of either body free: both have left the cluster). Bodies without joints are left out
  // (their whole-run minimum is the figure); null if that time never comes.
  json after = json::object();
  for (const sim::ClearanceMonitorModel& mon : model.geometry.monitors) {
    const int c = column(mon.channel);
    if (c < 0 || mon.body < 0 || mon.other < 0) continue;
    std::vector<size_t> between, touching;
    for (size_t j = 0; j < model.mechanism.joints.size(); ++j) {
      const int p = model.mechanism.joints[j].parent, q = model.mechanism.joints[j].child;
      if ((p == mon.body && q == mon.other) || (p == mon.other && q == mon.body)) between.push_back(j);
      if (p == mon.body || q == mon.body || p == mon.other || q == mon.other) touching.push_back(j);
    }
    const std::vector<size_t>& chosen = between.empty() ? touching : between;
    if (chosen.empty()) continue;
    double from = -std::numeric_limits<double>::infinity();
    for (size_t j : chosen) {
      if (std::isnan(free_from[j])) {
        from = kNaN;
        break;
      }
      from = std::max(from, free_from[j]);
    }
    if (std::isnan(from)) {
      after[mon.channel] = nullptr;
      continue;
    }
    size_t first = 0;
    while (first < tr.samples.size() && tr.samples[first][0] < from) ++first;
    Extremum e = Extreme(tr, [c](const std::vector<double>& row) { return row[c]; }, false, first);
    RefineMinimum(tr, c, &e, static_cast<int>(first));
    json v = Ext(e, "min_m");
    if (!v.is_null()) v["from_s"] = from;
    after[mon.channel] = v;
  }
  s["min_clearance_after_release"] = after;
  // Peak link loads and hinge reactions (parent on child at the child pivot).
  json loads = json::object();
  for (const auto& jm : model.mechanism.joints) {
    const int t1 = column(jm.name + ".t1"), t2 = column(jm.name + ".t2");
    const int fx = column(jm.name + ".force_parent_x"), mx = column(jm.name + ".moment_parent_x");
    if (t1 < 0 || fx < 0) continue;
    auto norm3 = [](const std::vector<double>& row, int c0) {
      return std::sqrt(row[c0] * row[c0] + row[c0 + 1] * row[c0 + 1] + row[c0 + 2] * row[c0 + 2]);
    };
    loads[jm.name] = {
        {"peak_abs_t1", Ext(Extreme(tr, [t1](const auto& row) { return std::abs(row[t1]); }, true), "N")},
        {"peak_abs_t2", Ext(Extreme(tr, [t2](const auto& row) { return std::abs(row[t2]); }, true), "N")},
        {"peak_hinge_force", Ext(Extreme(tr, [&](const auto& row) { return norm3(row, fx); }, true), "N")},
        {"peak_hinge_moment", Ext(Extreme(tr, [&](const auto& row) { return norm3(row, mx); }, true), "N_m")}};
  }
  s["peak_loads"] = loads;
  // Peak |α|, |β| per body (channels in rad inside; reported in deg).
  json ab = json::object();
  for (const auto& body : model.bodies) {
    const int a = column(body.name + ".alpha"), b = column(body.name + ".beta");
    if (a < 0 || b < 0) continue;
    const double kDeg = 180.0 / M_PI;
    Extremum ea = Extreme(tr, [a](const auto& row) { return std::abs(row[a]); }, true);
    Extremum eb = Extreme(tr, [b](const auto& row) { return std::abs(row[b]); }, true);
    ea.value *= kDeg;
    eb.value *= kDeg;
    ab[body.name] = {{"peak_abs_alpha", Ext(ea, "deg")}, {"peak_abs_beta", Ext(eb, "deg")}};
  }
  s["peak_alpha_beta"] = ab;
  // Peak pilot specific force |n| per station.
  json pilots = json::object();
  for (size_t b = 0; b < model.geometry.bodies.size(); ++b)
    for (const sim::NamedPointModel& st : model.geometry.bodies[b].stations) {
      const std::string pre = model.bodies[b].name + "." + st.name;
      const int nx = column(pre + ".pilot_nx");
      if (nx < 0) continue;
      const Extremum e = Extreme(tr, [nx](const auto& row) {
        return std::sqrt(row[nx] * row[nx] + row[nx + 1] * row[nx + 1] + row[nx + 2] * row[nx + 2]);
      }, true);
      json p = Ext(e, "g");
      if (e.sample >= 0) {
        const auto& row = tr.samples[e.sample];
        p["n_B_g"] = {row[nx], row[nx + 1], row[nx + 2]};
      }
      pilots[pre] = p;
    }
  s["peak_pilot_acceleration"] = pilots;
  // Recontact events.
  json contacts = json::array();
  for (const auto& ev : r.integration.events)
    if (ev.name.rfind("recontact.", 0) == 0)
      contacts.push_back({{"pair", ev.name.substr(10)}, {"time_s", ev.time}});
  s["recontacts"] = contacts;
  s["recontact"] = contacts.empty() ? json(nullptr) : contacts[0];
  // Proximity database exits: a body's summed interference weight falling from > 0 to 0
  // (its placement beyond every entry's outer blend distance), seen in the samples. The
  // exit lies in (last_inside_s, time_s]; the samples' spacing is the resolution.
  json exits = json::array();
  json inside_at_end = json::object();
  for (const auto& body : model.bodies) {
    if (body.interference.empty()) continue;
    const int w = column(body.name + ".interference_weight");
    const int active = column(body.name + ".interference_entry");
    if (w < 0) continue;
    double last_inside = std::numeric_limits<double>::quiet_NaN();
    int last_entry = 0;
    bool inside = false;
    for (const auto& row : tr.samples) {
      if (!std::isfinite(row[w])) continue;
      if (row[w] > 0.0) {
        inside = true;
        last_inside = row[0];
        if (active >= 0) last_entry = static_cast<int>(row[active]);
      } else if (inside) {
        inside = false;
        json e{{"body", body.name}, {"time_s", row[0]}, {"last_inside_s", last_inside}};
        if (last_entry >= 1 && last_entry <= static_cast<int>(body.interference.size()))
          e["entry"] = body.interference[last_entry - 1].name;
        exits.push_back(e);
      }
    }
    inside_at_end[body.name] = inside;
  }
  s["proximity_database_exits"] = exits;
  s["inside_proximity_database_at_end"] = inside_at_end;
  return s;
}

}  // namespace sepsim::io
