#include "optimize/design.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <nlopt.hpp>

#include "io/text.h"
#include "io/units.h"
#include "optimize/elapsed.h"
#include "optimize/gradient.h"
#include "sim/core/scalar.h"

namespace sepsim::optimize {

namespace {

std::string Display(double si, const std::string& unit) {
  if (unit.empty() || unit == "-") return io::Num(si, 8);
  try {
    return io::Num(io::FromSi(si, unit), 8) + " " + unit;
  } catch (const std::exception&) {
    return io::Num(si, 8) + " (SI)";
  }
}

nlopt::algorithm NloptAlgorithm(DesignAlgorithm a) {
  switch (a) {
    case DesignAlgorithm::kSlsqp: return nlopt::LD_SLSQP;
    case DesignAlgorithm::kMma: return nlopt::LD_MMA;
    case DesignAlgorithm::kCobyla: return nlopt::LN_COBYLA;
    case DesignAlgorithm::kNelderMead: return nlopt::LN_NELDERMEAD;
    case DesignAlgorithm::kDirectL: return nlopt::GN_DIRECT_L;
    case DesignAlgorithm::kIsres: return nlopt::GN_ISRES;
    case DesignAlgorithm::kMultistart: break;
  }
  throw std::logic_error("multistart is not an NLopt algorithm");
}

std::string NloptStatus(nlopt::result r) {
  switch (r) {
    case nlopt::SUCCESS: return "success";
    case nlopt::STOPVAL_REACHED: return "stopval reached";
    case nlopt::FTOL_REACHED: return "ftol reached";
    case nlopt::XTOL_REACHED: return "xtol reached";
    case nlopt::MAXEVAL_REACHED: return "max evaluations reached";
    case nlopt::MAXTIME_REACHED: return "max time reached";
    case nlopt::ROUNDOFF_LIMITED: return "roundoff limited";
    case nlopt::FORCED_STOP: return "forced stop";
    case nlopt::INVALID_ARGS: return "invalid arguments";
    case nlopt::OUT_OF_MEMORY: return "out of memory";
    default: return "failure";
  }
}

// Derivative at xs[k] of the Lagrange polynomial through (xs, ys) (values only).
double LagrangeSlopeAtNode(const std::vector<double>& xs, const std::vector<double>& ys, size_t k) {
  const size_t n = xs.size();
  double d = 0.0;
  for (size_t j = 0; j < n; ++j) {
    if (j == k) {
      double s = 0.0;
      for (size_t m = 0; m < n; ++m)
        if (m != k) s += 1.0 / (xs[k] - xs[m]);
      d += ys[k] * s;
    } else {
      double num = 1.0, den = 1.0;
      for (size_t m = 0; m < n; ++m) {
        if (m != j && m != k) num *= xs[k] - xs[m];
        if (m != j) den *= xs[j] - xs[m];
      }
      d += ys[j] * num / den;
    }
  }
  return d;
}

// Up to `count` indices of segment [first, last] nearest to time x, in time order.
std::vector<size_t> NearestNodes(const std::vector<double>& t, size_t first, size_t last, double x, size_t count) {
  std::vector<size_t> idx;
  for (size_t i = first; i <= last; ++i) idx.push_back(i);
  std::stable_sort(idx.begin(), idx.end(),
                   [&](size_t a, size_t b) { return std::abs(t[a] - x) < std::abs(t[b] - x); });
  if (idx.size() > count) idx.resize(count);
  std::sort(idx.begin(), idx.end());
  return idx;
}

// One channel's samples over the run at fixed times. The simulator's samples after an event
// are at times that carry the event time's derivatives (t = t_e + (t_grid − t_e) keeps
// dt_e/dp): the sample is the state at a moving time. A figure over fixed output times
// needs g(t_grid) = g_k − ġ_k·(t_k − t_grid), with t_k − t_grid of value 0: only the
// derivative part changes. ġ_k is the slope of the cubic Lagrange polynomial through the
// 4 nearest samples of the same segment (values only; error O(Δ³)). The before/after
// samples of an event stay at the moving event time (that is where they are, in every run).
template <typename T>
struct Series {
  std::vector<double> t;     // values
  std::vector<T> g;          // fixed-time channel values (event samples: at the event)
  std::vector<int> segment;  // event-free stretch the sample belongs to
};

template <typename T>
Series<T> FixedTimeSeries(const sim::Trajectory<T>& tr, int ci) {
  Series<T> s;
  const size_t n = tr.samples.size();
  std::vector<double> gv(n);
  std::vector<bool> event(n, false);
  int seg = 0;
  for (size_t k = 0; k < n; ++k) {
    const double tv = ValueOf(tr.samples[k][0]);
    if (k > 0 && !(tv > s.t.back())) ++seg;
    s.t.push_back(tv);
    s.segment.push_back(seg);
    gv[k] = ValueOf(tr.samples[k][ci]);
  }
  for (size_t k = 0; k < n; ++k)
    event[k] = (k > 0 && s.t[k] == s.t[k - 1]) || (k + 1 < n && s.t[k] == s.t[k + 1]);
  size_t first = 0;
  for (size_t k = 0; k < n; ++k) {
    if (k > 0 && s.segment[k] != s.segment[k - 1]) first = k;
    const T& gk = tr.samples[k][ci];
    if (event[k] || !IsJet<T>::value) {
      s.g.push_back(gk);
      continue;
    }
    size_t last = k;
    while (last + 1 < n && s.segment[last + 1] == s.segment[k]) ++last;
    const std::vector<size_t> nodes = NearestNodes(s.t, first, last, s.t[k], 4);
    double slope = 0.0;
    if (nodes.size() > 1) {
      std::vector<double> xs, ys;
      size_t at = 0;
      for (size_t i = 0; i < nodes.size(); ++i) {
        if (nodes[i] == k) at = i;
        xs.push_back(s.t[nodes[i]]);
        ys.push_back(gv[nodes[i]]);
      }
      slope = LagrangeSlopeAtNode(xs, ys, at);
    }
    const T shift = tr.samples[k][0] - T(s.t[k]);  // value 0, derivative dt_k/dp
    s.g.push_back(gk - slope * shift);
  }
  return s;
}

// The channel at a fixed time: cubic Lagrange through the 4 nearest samples of the segment
// that contains `time` (exact at a sample; error ≤ 0.023·Δ⁴·max|g⁗| between samples).
template <typename T>
T ValueAtTime(const Series<T>& s, const std::vector<size_t>& window, double time, const std::string& what) {
  if (window.empty() || time < s.t[window.front()] - 1e-12 || time > s.t[window.back()] + 1e-12)
    throw SimulationError(what + ": t = " + io::Num(time) + " s is outside the samples (" +
                          (window.empty() ? std::string("none") : io::Num(s.t[window.front()]) + " … " + io::Num(s.t[window.back()])) +
                          " s; did the run stop early?)");
  // Segment containing time (the earlier one at an event time).
  int seg = s.segment[window.front()];
  for (size_t i : window)
    if (s.t[i] <= time) seg = s.segment[i];
  for (size_t i : window)
    if (s.segment[i] == seg && s.t[i] == time) return s.g[i];
  size_t first = window.back(), last = window.front();
  for (size_t i : window)
    if (s.segment[i] == seg) {
      first = std::min(first, i);
      last = std::max(last, i);
    }
  const std::vector<size_t> nodes = NearestNodes(s.t, first, last, time, 4);
  T out(0.0);
  for (size_t j : nodes) {
    double w = 1.0;
    for (size_t m : nodes)
      if (m != j) w *= (time - s.t[m]) / (s.t[j] - s.t[m]);
    out += w * s.g[j];
  }
  return out;
}

}  // namespace

template <typename T>
T FinalAtFixedTime(const sim::Trajectory<T>& trajectory, int channel) {
  if (trajectory.samples.empty()) throw SimulationError("the run recorded no sample");
  return FixedTimeSeries(trajectory, channel).g.back();
}
template double FinalAtFixedTime(const sim::Trajectory<double>&, int);
template Jet8 FinalAtFixedTime(const sim::Trajectory<Jet8>&, int);

bool UsesGradient(DesignAlgorithm a) {
  return a == DesignAlgorithm::kSlsqp || a == DesignAlgorithm::kMma;
}

bool UsesPenalty(DesignAlgorithm a) {
  return a == DesignAlgorithm::kNelderMead || a == DesignAlgorithm::kDirectL;
}

template <typename T>
T KsAggregate(const std::vector<T>& samples, double rho, int sign) {
  using std::exp;
  using std::log;
  if (samples.empty()) throw std::invalid_argument("KS aggregate of no samples");
  if (!(rho > 0)) throw std::invalid_argument("KS aggregate: rho must be positive");
  double m = -std::numeric_limits<double>::infinity();
  for (const T& g : samples) m = std::max(m, sign * ValueOf(g));
  T sum(0.0);
  for (const T& g : samples) sum += exp(rho * (T(sign) * g - T(m)));
  return T(sign) * (T(m) + log(sum) / rho);
}

template double KsAggregate(const std::vector<double>&, double, int);
template Jet8 KsAggregate(const std::vector<Jet8>&, double, int);

// --------------------------------------------------------------------------------------

namespace {

// The design variables' bounds, starts and paths (each once, `also` paths included).
void CheckVariables(const std::vector<DesignVariable>& variables,
                    const std::map<std::string, double>& known, const std::string& where,
                    std::vector<std::string>* paths, std::vector<std::string>* errors) {
  for (const DesignVariable& v : variables) {
    const std::string at = v.origin.empty() ? where : v.origin;
    paths->push_back(v.path);
    if (!(v.lower < v.upper))
      errors->push_back(at + ": variable '" + v.path + "': lower bound " + io::Num(v.lower) +
                        " is not below the upper bound " + io::Num(v.upper) + " (SI)");
    if (v.initial && (*v.initial < v.lower || *v.initial > v.upper))
      errors->push_back(at + ": variable '" + v.path + "': initial value " + io::Num(*v.initial) +
                        " is outside [" + io::Num(v.lower) + ", " + io::Num(v.upper) + "] (SI)");
    if (!v.initial && known.count(v.path) &&
        (known.at(v.path) < v.lower || known.at(v.path) > v.upper))
      errors->push_back(at + ": variable '" + v.path + "': the scenario's value " +
                        io::Num(known.at(v.path)) + " is outside [" + io::Num(v.lower) + ", " +
                        io::Num(v.upper) + "] (SI); give `initial`");
    if (std::count(paths->begin(), paths->end(), v.path) > 1)
      errors->push_back(at + ": variable '" + v.path + "' given twice");
    for (const std::string& a : v.also) {
      paths->push_back(a);
      if (std::count(paths->begin(), paths->end(), a) > 1)
        errors->push_back(at + ": variable '" + v.path + "': path '" + a +
                          "' of `also` is already a design variable");
    }
  }
}

// A figure's channel (index in `names`, -1 when unknown) and its `also` channels, and the
// checks of its window and KS rho.
int FigureChannels(const FigureSpec& fs, const std::vector<std::string>& names,
                   const std::string& origin, std::vector<int>* also,
                   std::vector<std::string>* errors) {
  int channel = -1;
  const auto it = std::find(names.begin(), names.end(), fs.channel);
  if (it == names.end()) {
    std::string e = origin + ": unknown channel '" + fs.channel + "'";
    const std::string guess = io::ClosestMatch(fs.channel, names);
    if (!guess.empty())
      e += " (did you mean '" + guess + "'?)";
    else
      e += " (the scenario's channels are the columns of `sepsim run`'s history.csv)";
    errors->push_back(e);
  } else {
    channel = static_cast<int>(it - names.begin());
  }
  if (!fs.also.empty() && fs.measure != FigureSpec::Measure::kMax &&
      fs.measure != FigureSpec::Measure::kMin)
    errors->push_back(origin + ": more than one channel (`also`) only for measure max or min");
  for (const std::string& a : fs.also) {
    const auto ia = std::find(names.begin(), names.end(), a);
    if (ia == names.end()) {
      std::string e = origin + ": unknown channel '" + a + "' in `also`";
      const std::string guess = io::ClosestMatch(a, names);
      if (!guess.empty()) e += " (did you mean '" + guess + "'?)";
      errors->push_back(e);
    } else {
      also->push_back(static_cast<int>(ia - names.begin()));
    }
  }
  if (fs.rho && !(*fs.rho > 0)) errors->push_back(origin + ": rho must be positive");
  if (!(fs.from < fs.to)) errors->push_back(origin + ": window 'from' must be before 'to'");
  return channel;
}

}  // namespace

namespace {
// The end of a figure's window in one run: `to`, or the first event record that `match`
// names (DesignEvaluator::until_match_) before it.
double WindowEnd(const FigureSpec& fs, const std::string& match,
                 const std::vector<sim::EventRecord>& events) {
  if (match.empty()) return fs.to;
  const bool prefix = match.back() == '.';
  for (const sim::EventRecord& e : events)
    if (prefix ? e.name.compare(0, match.size(), match) == 0 : e.name == match)
      return std::min(fs.to, e.time);
  return fs.to;
}
}  // namespace

DesignEvaluator::DesignEvaluator(const DesignStudy& study) : study_(study) {
  std::vector<std::string> errors;
  const std::string& where = study_.where;
  if (study_.variables.empty()) errors.push_back(where + ": no design variables");
  std::map<std::string, double> known;
  try {
    known = KnownParameters(study_.problem);
  } catch (const std::exception& e) {
    throw std::invalid_argument(where + ": the scenario cannot be built: " + e.what());
  }
  std::vector<std::string> paths;
  CheckVariables(study_.variables, known, where, &paths, &errors);
  try {
    ValidateParameterPaths(known, paths, where);
  } catch (const std::invalid_argument& e) {
    errors.push_back(e.what());
  }

  // Channels.
  try {
    channels_ = sim::ModelChannels(sim::BuildModel(study_.problem, sim::Parameters<double>()));
  } catch (const std::exception& e) {
    throw std::invalid_argument(where + ": the scenario cannot be built: " + e.what());
  }
  std::vector<std::string> names;
  for (const sim::Channel& c : channels_) names.push_back(c.name);
  std::vector<const FigureSpec*> figures{&study_.objective.figure};
  std::vector<std::string> origins{where + ": objective"};
  for (size_t c = 0; c < study_.constraints.size(); ++c) {
    ConstraintSpec& cs = study_.constraints[c];
    if (cs.name.empty()) cs.name = "c" + std::to_string(c + 1);
    figures.push_back(&cs.figure);
    origins.push_back((cs.origin.empty() ? where : cs.origin) + ": constraint '" + cs.name + "'");
    if (cs.scale && !(*cs.scale > 0)) errors.push_back(origins.back() + ": scale must be positive");
  }
  // Events a window may end at, and the event records that mark them: the scenario's and
  // the tanks' by name; a joint's phase change J.phaseN (J.released: the first free phase)
  // is recorded as the condition that ended phase N − 1 (J.phase<N−1>.angle, …).
  std::vector<std::string> event_names, event_matches;
  for (const sim::EventProblem& e : study_.problem.events) {
    event_names.push_back(e.name);
    event_matches.push_back(e.name);
  }
  for (const sim::JointProblem& j : study_.problem.joints)
    for (size_t k = 1; k < j.phases.size(); ++k) {
      const std::string ended = j.name + ".phase" + std::to_string(k - 1) + ".";
      if (j.phases[k].type == sim::JointType::kFree &&
          std::find(event_names.begin(), event_names.end(), j.name + ".released") == event_names.end()) {
        event_names.push_back(j.name + ".released");
        event_matches.push_back(ended);
      }
      event_names.push_back(j.name + ".phase" + std::to_string(k));
      event_matches.push_back(ended);
    }
  for (const sim::BodyProblem& b : study_.problem.bodies)
    for (const sim::TankProblem& t : b.tanks) {
      event_names.push_back(t.name + ".depleted");
      event_matches.push_back(t.name + ".depleted");
    }
  for (size_t f = 0; f < figures.size(); ++f) {
    figure_also_.emplace_back();
    figure_channel_.push_back(
        FigureChannels(*figures[f], names, origins[f], &figure_also_.back(), &errors));
    const std::string& until = figures[f]->until_event;
    const auto known = std::find(event_names.begin(), event_names.end(), until);
    until_match_.push_back(until.empty() || known == event_names.end()
                               ? std::string()
                               : event_matches[known - event_names.begin()]);
    if (!until.empty() && known == event_names.end()) {
      std::string e = origins[f] + ": until_event '" + until + "' is not an event of the scenario";
      const std::string guess = io::ClosestMatch(until, event_names);
      if (!guess.empty()) e += " (did you mean '" + guess + "'?)";
      errors.push_back(e);
    }
  }
  if (study_.objective.statistic == ObjectiveSpec::Statistic::kPercentile &&
      !(study_.objective.percentile >= 0 && study_.objective.percentile <= 100))
    errors.push_back(where + ": objective percentile must be in [0, 100]");

  // Robust samples.
  if (study_.robust) {
    const RobustSpec& r = *study_.robust;
    if (r.samples < 1) errors.push_back(where + ": robust.samples must be at least 1");
    std::vector<std::string> dispersed = DispersedPaths(r.dispersions);
    try {
      ValidateParameterPaths(known, dispersed, where + " (dispersions)");
    } catch (const std::invalid_argument& e) {
      errors.push_back(e.what());
    }
    for (const std::string& d : dispersed)
      if (std::find(paths.begin(), paths.end(), d) != paths.end())
        errors.push_back(where + ": '" + d + "' is both a design variable and dispersed");
    if (errors.empty()) {
      DispersionSpec spec = r.dispersions;
      for (const auto& [p, v] : known) spec.nominal.emplace(p, v);
      for (int s = 0; s < r.samples; ++s) sample_inputs_.push_back(DrawSample(spec, r.seed, s));
    }
  }
  if (!errors.empty()) {
    std::string all;
    for (const std::string& e : errors) all += (all.empty() ? "" : "\n") + e;
    throw std::invalid_argument(all);
  }

  // KS ρ: given, or fixed from the initial design's nominal run (1 % of the range).
  rho_.assign(figures.size(), 0.0);
  sim::SimulationResult<double> initial;
  bool have_initial = false;
  for (size_t f = 0; f < figures.size(); ++f) {
    const FigureSpec& fs = *figures[f];
    if (fs.measure != FigureSpec::Measure::kMax && fs.measure != FigureSpec::Measure::kMin) continue;
    if (fs.rho) {
      rho_[f] = *fs.rho;
      continue;
    }
    if (!have_initial) {
      initial = Run(Initial(), -1);
      have_initial = true;
    }
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    int n = 0;
    std::vector<int> cols{figure_channel_[f]};
    cols.insert(cols.end(), figure_also_[f].begin(), figure_also_[f].end());
    const double to = WindowEnd(fs, until_match_[f], initial.integration.events);
    for (const std::vector<double>& row : initial.trajectory.samples) {
      if (row[0] < fs.from || row[0] > to) continue;
      for (int col : cols) {
        if (!std::isfinite(row[col])) continue;  // a plume clearance is +inf without thrust
        lo = std::min(lo, row[col]);
        hi = std::max(hi, row[col]);
        ++n;
      }
    }
    if (n == 0)
      throw std::invalid_argument(origins[f] + ": no samples of '" + fs.channel +
                                  "' in its window at the initial design");
    double range = hi - lo;
    if (!(range > 0)) range = std::max(std::abs(hi), 1e-12);
    rho_[f] = std::log(std::max(n, 2)) / (0.01 * range);
  }
}

int DesignEvaluator::NumSamples() const {
  return study_.robust ? static_cast<int>(sample_inputs_.size()) : 1;
}

int DesignEvaluator::NumConstraintRows() const {
  return static_cast<int>(study_.constraints.size()) * NumSamples();
}

Eigen::VectorXd DesignEvaluator::Initial() const {
  const std::map<std::string, double> known = KnownParameters(study_.problem);
  Eigen::VectorXd x(NumVariables());
  for (int i = 0; i < NumVariables(); ++i) {
    const DesignVariable& v = study_.variables[i];
    x[i] = v.initial ? *v.initial : known.at(v.path);
  }
  return x;
}

std::string DesignEvaluator::ChannelUnit(const std::string& channel) const {
  for (const sim::Channel& c : channels_)
    if (c.name == channel) return c.si_unit;
  return "";
}

double DesignEvaluator::ChannelScale(const std::string& channel) const {
  for (const sim::Channel& c : channels_)
    if (c.name == channel) return c.si_scale;
  return 1.0;
}

sim::SimulationResult<double> DesignEvaluator::Run(const Eigen::VectorXd& x, int sample,
                                                   int refine) const {
  sim::Parameters<double> params;
  if (sample >= 0 && sample < static_cast<int>(sample_inputs_.size()))
    for (const auto& [p, v] : sample_inputs_[sample]) params.Set(p, v);
  for (int i = 0; i < NumVariables(); ++i) {
    params.Set(study_.variables[i].path, x[i]);
    for (const std::string& a : study_.variables[i].also) params.Set(a, x[i]);
  }
  sim::Problem problem = study_.problem;
  if (refine > 1) problem.output.interval /= refine;
  sim::SimulationResult<double> r = sim::Simulate(sim::BuildModel(problem, params));
  if (!r.ok()) throw SimulationError("simulation failed: " + r.integration.message);
  return r;
}

template <typename T>
void DesignEvaluator::Figures(const sim::SimulationResult<T>& result, bool smooth, T* out) const {
  const sim::Trajectory<T>& trajectory = result.trajectory;
  const int nf = static_cast<int>(figure_channel_.size());
  for (int f = 0; f < nf; ++f) {
    const FigureSpec& fs = f == 0 ? study_.objective.figure : study_.constraints[f - 1].figure;
    const double to = WindowEnd(fs, until_match_[f], result.integration.events);
    const Series<T> series = FixedTimeSeries(trajectory, figure_channel_[f]);
    std::vector<size_t> window;
    std::vector<double> t;
    std::vector<T> g;
    for (size_t k = 0; k < series.t.size(); ++k) {
      if (series.t[k] < fs.from || series.t[k] > to) continue;
      window.push_back(k);
      t.push_back(series.t[k]);
      g.push_back(series.g[k]);
    }
    for (int col : figure_also_[f]) {
      const Series<T> more = FixedTimeSeries(trajectory, col);
      for (size_t k = 0; k < more.t.size(); ++k)
        if (more.t[k] >= fs.from && more.t[k] <= to) g.push_back(more.g[k]);
    }
    if (g.empty())
      throw SimulationError("no samples of '" + fs.channel + "' in the window of " + fs.Describe());
    switch (fs.measure) {
      case FigureSpec::Measure::kMax:
      case FigureSpec::Measure::kMin: {
        const int sign = fs.measure == FigureSpec::Measure::kMax ? 1 : -1;
        if (smooth) {
          out[f] = KsAggregate(g, rho_[f], sign);
        } else {
          size_t best = 0;
          for (size_t k = 1; k < g.size(); ++k)
            if (sign * ValueOf(g[k]) > sign * ValueOf(g[best])) best = k;
          out[f] = g[best];
        }
        break;
      }
      case FigureSpec::Measure::kFinal: out[f] = g.back(); break;
      case FigureSpec::Measure::kValueAt: out[f] = ValueAtTime(series, window, fs.time, fs.Describe()); break;
      case FigureSpec::Measure::kTimeTo: {
        const double v = fs.value;
        out[f] = T(t.back());  // not reached: the window's end
        const double d0 = ValueOf(g[0]) - v;
        if ((fs.direction > 0 && d0 >= 0) || (fs.direction < 0 && d0 <= 0) ||
            (fs.direction == 0 && d0 == 0)) {
          out[f] = T(t[0]);
          break;
        }
        for (size_t k = 0; k + 1 < g.size(); ++k) {
          const double a = ValueOf(g[k]) - v, b = ValueOf(g[k + 1]) - v;
          const bool rising = a < 0 && b >= 0, falling = a > 0 && b <= 0;
          if ((fs.direction > 0 && rising) || (fs.direction < 0 && falling) ||
              (fs.direction == 0 && (rising || falling))) {
            out[f] = T(t[k]) + (T(v) - g[k]) * (t[k + 1] - t[k]) / (g[k + 1] - g[k]);
            break;
          }
        }
        break;
      }
    }
  }
}

namespace {

// Type-7 percentile of values with its weights on the order statistics.
void PercentileWeights(const std::vector<double>& v, double p, std::vector<double>* w) {
  const size_t n = v.size();
  w->assign(n, 0.0);
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  if (n == 1) {
    (*w)[0] = 1.0;
    return;
  }
  const double h = (n - 1) * p / 100.0;
  const size_t lo = std::min(static_cast<size_t>(std::floor(h)), n - 1);
  const size_t hi = std::min(lo + 1, n - 1);
  const double frac = h - lo;
  (*w)[order[lo]] += 1.0 - frac;
  (*w)[order[hi]] += frac;
}

}  // namespace

DesignEvaluation DesignEvaluator::Evaluate(const Eigen::VectorXd& x, bool gradient) const {
  if (gradient && study_.options.central_differences) return EvaluateCentral(x, study_.options.central_step);
  const int P = NumVariables(), S = NumSamples();
  const int C = static_cast<int>(study_.constraints.size()), M = 1 + C;
  DesignEvaluation ev;
  std::vector<Eigen::VectorXd> F(S, Eigen::VectorXd(M));
  std::vector<Eigen::MatrixXd> J(S, Eigen::MatrixXd::Zero(M, P));
  try {
    for (int s = 0; s < S; ++s) {
      const int sample = study_.robust ? s : -1;
      if (!gradient) {
        const sim::SimulationResult<double> r = Run(x, sample);
        ++ev.simulations;
        Figures(r, true, F[s].data());
        continue;
      }
      const int passes = std::max(1, (P + kJetSize - 1) / kJetSize);
      std::vector<Jet8> out(M);
      for (int k = 0; k < passes; ++k) {
        sim::Parameters<Jet8> params;
        if (sample >= 0)
          for (const auto& [p, v] : sample_inputs_[sample]) params.Set(p, Jet8(v));
        for (int i = 0; i < P; ++i) {
          Jet8 xi(x[i]);
          const int slot = i - k * kJetSize;
          if (slot >= 0 && slot < kJetSize) xi.v[slot] = 1.0;
          params.Set(study_.variables[i].path, xi);
          for (const std::string& a : study_.variables[i].also) params.Set(a, xi);
        }
        const sim::SimulationResult<Jet8> r = sim::Simulate(sim::BuildModel(study_.problem, params));
        ++ev.jet_passes;
        if (!r.ok()) throw SimulationError("simulation failed: " + r.integration.message);
        Figures(r, true, out.data());
        for (int m = 0; m < M; ++m) {
          F[s][m] = out[m].a;
          for (int slot = 0; slot < kJetSize; ++slot) {
            const int i = k * kJetSize + slot;
            if (i < P) J[s](m, i) = out[m].v[slot];
          }
        }
      }
    }
  } catch (const SimulationError& e) {
    ev.ok = false;
    ev.message = e.what();
    return ev;
  }
  if (gradient && !values_checked_) {
    values_checked_ = true;
    const DesignEvaluation plain = Evaluate(x, false);
    if (plain.ok) {
      ev.simulations += plain.simulations;
      // The Jet run uses the same method and tolerances, but it may take a few other steps:
      // its error estimate and event location run in Jet arithmetic (on the three-element
      // shuttle 310 vs 315 steps, the release time 2e-8 s apart, figures 1.3e-7 relative
      // apart). Its figures then differ by the integration error, O(rtol) times the error
      // growth: allowed up to 1000·rtol (at least 1e-9). A Jet run on another branch (a
      // missed event, another phase) moves the figures by far more and is caught.
      const double tol = std::max(1e-9, 1e3 * study_.problem.integrator.rtol);
      for (int s = 0; s < S; ++s)
        for (int m = 0; m < M; ++m) {
          const double ref = m == 0 ? plain.sample_objectives[s] : plain.constraint_figures[(m - 1) * S + s];
          if (!(std::abs(F[s][m] - ref) <= tol * std::abs(ref) + 1e-12))  // SI values: 1e-12 absolute floor
            throw std::logic_error("design evaluator: figure " + std::to_string(m) + " of sample " +
                                   std::to_string(s) + " is " + io::Num(F[s][m], 17) + " in the Jet run but " +
                                   io::Num(ref, 17) + " in the double run: the Jet run did not follow the "
                                   "double run's steps (allowed: " + io::Num(tol) + " relative)");
        }
    }
  }
  // Objective statistic.
  ev.sample_objectives.resize(S);
  for (int s = 0; s < S; ++s) ev.sample_objectives[s] = F[s][0];
  std::vector<double> w(S, 1.0 / S);
  if (study_.robust && study_.objective.statistic == ObjectiveSpec::Statistic::kPercentile)
    PercentileWeights(ev.sample_objectives, study_.objective.percentile, &w);
  if (!study_.robust) w.assign(1, 1.0);
  ev.objective = 0.0;
  ev.objective_gradient = Eigen::VectorXd::Zero(P);
  for (int s = 0; s < S; ++s) {
    ev.objective += w[s] * F[s][0];
    if (gradient) ev.objective_gradient += w[s] * J[s].row(0).transpose();
  }
  ev.constraint_figures.resize(C * S);
  ev.scaled_constraints.resize(C * S);
  if (gradient) {
    ev.constraint_jacobian.setZero(C * S, P);
    ev.scaled_jacobian.setZero(C * S, P);
  }
  ev.max_violation = 0.0;
  for (int c = 0; c < C; ++c) {
    const ConstraintSpec& cs = study_.constraints[c];
    const double scale = cs.scale ? *cs.scale : (cs.bound != 0.0 ? std::abs(cs.bound) : 1.0);
    for (int s = 0; s < S; ++s) {
      const int row = c * S + s;
      ev.constraint_figures[row] = F[s][1 + c];
      ev.scaled_constraints[row] = (cs.upper ? F[s][1 + c] - cs.bound : cs.bound - F[s][1 + c]) / scale;
      if (gradient) {
        ev.constraint_jacobian.row(row) = J[s].row(1 + c);
        ev.scaled_jacobian.row(row) = (cs.upper ? 1.0 : -1.0) / scale * J[s].row(1 + c);
      }
      ev.max_violation = std::max(ev.max_violation, ev.scaled_constraints[row]);
    }
  }
  return ev;
}

DesignEvaluation DesignEvaluator::EvaluateCentral(const Eigen::VectorXd& x, double h) const {
  DesignEvaluation ev = Evaluate(x, false);
  if (!ev.ok) return ev;
  const int P = NumVariables();
  ev.objective_gradient.setZero(P);
  ev.constraint_jacobian.setZero(ev.constraint_figures.size(), P);
  ev.scaled_jacobian.setZero(ev.constraint_figures.size(), P);
  for (int j = 0; j < P; ++j) {
    const double step = x[j] != 0.0 ? h * std::abs(x[j]) : h;
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += step;
    xm[j] -= step;
    const DesignEvaluation a = Evaluate(xp, false), b = Evaluate(xm, false);
    if (!a.ok || !b.ok) {
      ev.ok = false;
      ev.message = a.ok ? b.message : a.message;
      return ev;
    }
    ev.simulations += a.simulations + b.simulations;
    ev.objective_gradient[j] = (a.objective - b.objective) / (2 * step);
    ev.constraint_jacobian.col(j) = (a.constraint_figures - b.constraint_figures) / (2 * step);
    ev.scaled_jacobian.col(j) = (a.scaled_constraints - b.scaled_constraints) / (2 * step);
  }
  return ev;
}

Eigen::VectorXd DesignEvaluator::TrueFigures(const Eigen::VectorXd& x, int refine,
                                             int* samples_per_run) const {
  const int S = NumSamples(), C = static_cast<int>(study_.constraints.size()), M = 1 + C;
  Eigen::VectorXd out(1 + C * S);
  std::vector<double> obj(S);
  for (int s = 0; s < S; ++s) {
    const sim::SimulationResult<double> r = Run(x, study_.robust ? s : -1, refine);
    if (samples_per_run && s == 0) *samples_per_run = static_cast<int>(r.trajectory.samples.size());
    std::vector<double> f(M);
    Figures(r, false, f.data());
    obj[s] = f[0];
    for (int c = 0; c < C; ++c) out[1 + c * S + s] = f[1 + c];
  }
  std::vector<double> w(S, 1.0 / S);
  if (study_.robust && study_.objective.statistic == ObjectiveSpec::Statistic::kPercentile)
    PercentileWeights(obj, study_.objective.percentile, &w);
  out[0] = 0.0;
  for (int s = 0; s < S; ++s) out[0] += w[s] * obj[s];
  return out;
}

int DesignEvaluator::SampleCount(const Eigen::VectorXd& x, int figure) const {
  const FigureSpec& fs = figure == 0 ? study_.objective.figure : study_.constraints[figure - 1].figure;
  const sim::SimulationResult<double> r = Run(x, -1);
  int n = 0;
  const double to = WindowEnd(fs, until_match_[figure], r.integration.events);
  for (const std::vector<double>& row : r.trajectory.samples)
    if (row[0] >= fs.from && row[0] <= to) ++n;
  return n * static_cast<int>(1 + fs.also.size());
}

// --------------------------------------------------------------------------------------
// The optimizer.

namespace {

struct Context {
  const DesignFunction* evaluator = nullptr;
  const DesignOptions* options = nullptr;
  Eigen::VectorXd lower, range;  // x = lower + u ∘ range
  double sign = 1.0;             // minimise sign·objective
  double objective_scale = 1.0;
  int rows = 0;  // constraint rows
  enum class Mode { kPlain, kPenalty, kPhase1 } mode = Mode::kPlain;
  int run = 0;
  std::string phase = "optimize";
  // Cache of the last evaluation.
  std::vector<double> cached_u;
  bool cached_gradient = false;
  DesignEvaluation cached;
  // Bookkeeping.
  std::vector<HistoryEntry> history;
  int evaluations = 0, gradient_evaluations = 0, simulations = 0, jet_passes = 0;
  bool has_feasible = false;
  double best_objective = 0.0;  // sign·objective, smaller is better
  Eigen::VectorXd best_x, least_infeasible_x;
  double least_violation = std::numeric_limits<double>::infinity();
  std::string last_failure;

  Eigen::VectorXd X(const std::vector<double>& u) const {
    Eigen::VectorXd x(u.size());
    for (size_t i = 0; i < u.size(); ++i) x[i] = lower[i] + u[i] * range[i];
    return x;
  }

  const DesignEvaluation& At(const std::vector<double>& u, bool gradient) {
    if (u == cached_u && (cached_gradient || !gradient)) return cached;
    const bool same_point = u == cached_u;
    const Eigen::VectorXd x = X(u);
    cached = evaluator->Evaluate(x, gradient);
    cached_u = u;
    cached_gradient = gradient;
    simulations += cached.simulations;
    jet_passes += cached.jet_passes;
    if (gradient) ++gradient_evaluations;
    if (same_point && !history.empty()) {
      history.back().gradient = true;
      return cached;
    }
    ++evaluations;
    HistoryEntry h;
    h.evaluation = evaluations;
    h.run = run;
    h.phase = phase;
    h.gradient = gradient;
    h.x = x;
    if (cached.ok) {
      h.objective = cached.objective;
      h.max_violation = cached.max_violation;
      if (cached.max_violation <= options->constraint_tolerance &&
          (!has_feasible || sign * cached.objective < best_objective)) {
        has_feasible = true;
        best_objective = sign * cached.objective;
        best_x = x;
      }
      if (cached.max_violation < least_violation) {
        least_violation = cached.max_violation;
        least_infeasible_x = x;
      }
    } else {
      h.objective = std::numeric_limits<double>::quiet_NaN();
      h.max_violation = std::numeric_limits<double>::infinity();
      last_failure = cached.message;
    }
    if (has_feasible) h.best_feasible = sign * best_objective;
    history.push_back(h);
    return cached;
  }
};

double ObjectiveCallback(const std::vector<double>& u, std::vector<double>& grad, void* data) {
  Context& cx = *static_cast<Context*>(data);
  const bool need = !grad.empty();
  const DesignEvaluation& ev = cx.At(u, need);
  const int P = static_cast<int>(u.size());
  if (need) std::fill(grad.begin(), grad.end(), 0.0);
  if (!ev.ok) return 1e30;
  double f = 0.0;
  if (cx.mode != Context::Mode::kPhase1) {
    f = cx.sign * ev.objective / cx.objective_scale;
    if (need)
      for (int j = 0; j < P; ++j)
        grad[j] = cx.sign * ev.objective_gradient[j] * cx.range[j] / cx.objective_scale;
  }
  if (cx.mode != Context::Mode::kPlain) {
    const double mu = cx.mode == Context::Mode::kPenalty ? cx.options->penalty : 1.0;
    for (int r = 0; r < ev.scaled_constraints.size(); ++r) {
      const double c = ev.scaled_constraints[r];
      if (c <= 0) continue;
      f += mu * c * c;
      if (need) {
        for (int j = 0; j < P; ++j) grad[j] += 2 * mu * c * ev.scaled_jacobian(r, j) * cx.range[j];
      }
    }
  }
  return f;
}

void ConstraintCallback(unsigned m, double* result, unsigned n, const double* u, double* grad,
                        void* data) {
  Context& cx = *static_cast<Context*>(data);
  const std::vector<double> uv(u, u + n);
  const DesignEvaluation& ev = cx.At(uv, grad != nullptr);
  if (grad) std::fill(grad, grad + m * n, 0.0);
  for (unsigned r = 0; r < m; ++r) {
    if (!ev.ok) {
      result[r] = 1e10;
      continue;
    }
    result[r] = ev.scaled_constraints[r];
    if (grad) {
      for (unsigned j = 0; j < n; ++j) grad[r * n + j] = ev.scaled_jacobian(r, j) * cx.range[j];
    }
  }
}

// One NLopt run from u0; returns the status text.
std::string RunNlopt(Context* cx, DesignAlgorithm algorithm, std::vector<double> u0) {
  const DesignOptions& o = *cx->options;
  const unsigned P = static_cast<unsigned>(u0.size());
  nlopt::opt opt(NloptAlgorithm(algorithm), P);
  opt.set_lower_bounds(std::vector<double>(P, 0.0));
  opt.set_upper_bounds(std::vector<double>(P, 1.0));
  opt.set_xtol_rel(o.xtol_rel);
  opt.set_ftol_rel(o.ftol_rel);
  opt.set_maxeval(o.max_evaluations);
  if (o.max_time > 0) opt.set_maxtime(o.max_time);
  const unsigned rows = static_cast<unsigned>(cx->rows);
  const bool penalty = UsesPenalty(algorithm) || cx->mode == Context::Mode::kPhase1;
  if (cx->mode != Context::Mode::kPhase1)
    cx->mode = penalty ? Context::Mode::kPenalty : Context::Mode::kPlain;
  opt.set_min_objective(ObjectiveCallback, cx);
  if (rows > 0 && !penalty)
    opt.add_inequality_mconstraint(ConstraintCallback, cx,
                                   std::vector<double>(rows, o.constraint_tolerance * 0.1));
  if (algorithm == DesignAlgorithm::kIsres) nlopt::srand(o.seed);
  if (algorithm == DesignAlgorithm::kNelderMead || algorithm == DesignAlgorithm::kCobyla)
    opt.set_initial_step(std::vector<double>(P, 0.1));
  for (double& u : u0) u = std::min(1.0, std::max(0.0, u));
  double f = 0.0;
  try {
    return NloptStatus(opt.optimize(u0, f));
  } catch (const nlopt::roundoff_limited&) {
    return "roundoff limited";
  } catch (const nlopt::forced_stop&) {
    return "forced stop";
  } catch (const std::exception& e) {
    return std::string("nlopt failure: ") + e.what();
  }
}

std::vector<double> U(const Context& cx, const Eigen::VectorXd& x) {
  std::vector<double> u(x.size());
  for (int i = 0; i < x.size(); ++i) u[i] = (x[i] - cx.lower[i]) / cx.range[i];
  return u;
}

std::string OverrideValue(const DesignVariable& v, double si) {
  std::ostringstream s;
  s << std::setprecision(17);
  if (!v.unit.empty()) {
    try {
      s << io::FromSi(si, v.unit) << " " << v.unit;
      return s.str();
    } catch (const std::exception&) {
    }
  }
  s << si;
  return s.str();
}

}  // namespace

SearchResult SearchDesign(const DesignFunction& f, const Eigen::VectorXd& x0,
                          const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                          const DesignOptions& o, bool maximize, double objective_scale) {
  Context cx;
  cx.evaluator = &f;
  cx.options = &o;
  cx.lower = lower;
  cx.range = upper - lower;
  cx.sign = maximize ? -1.0 : 1.0;
  cx.objective_scale = objective_scale > 0 ? objective_scale : 1.0;
  cx.rows = f.NumConstraintRows();
  const DesignAlgorithm effective =
      o.algorithm == DesignAlgorithm::kMultistart ? o.local : o.algorithm;
  SearchResult sr;
  auto run_main = [&](const std::vector<double>& u0) {
    if (o.algorithm == DesignAlgorithm::kMultistart) {
      uint64_t state = o.seed;
      auto next = [&state] {  // splitmix64: the same sequence on every platform
        uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
      };
      for (int k = 0; k < std::max(1, o.starts); ++k) {
        std::vector<double> u = u0;
        if (k > 0)
          for (double& ui : u) ui = next();
        ++cx.run;
        cx.phase = "start " + std::to_string(k + 1);
        sr.status = RunNlopt(&cx, o.local, u);
      }
    } else {
      ++cx.run;
      cx.phase = "optimize";
      sr.status = RunNlopt(&cx, o.algorithm, u0);
    }
  };
  run_main(U(cx, x0));
  if (!cx.has_feasible && o.phase1 && cx.rows > 0 &&
      cx.least_violation < std::numeric_limits<double>::infinity()) {
    ++cx.run;
    cx.phase = "phase1";
    cx.mode = Context::Mode::kPhase1;
    const DesignAlgorithm p1 = UsesGradient(effective) ? DesignAlgorithm::kSlsqp : DesignAlgorithm::kCobyla;
    RunNlopt(&cx, p1, U(cx, cx.least_infeasible_x));
    cx.mode = Context::Mode::kPlain;
    if (cx.has_feasible) {
      sr.note = "the first search found no feasible design; a phase-1 search (minimise Σ max(0, c)²) "
                "found one and the optimizer was run again from it. ";
      const Eigen::VectorXd from = cx.best_x;
      run_main(U(cx, from));
    }
  }
  sr.feasible = cx.has_feasible;
  sr.x = cx.has_feasible ? cx.best_x
         : (cx.least_violation < std::numeric_limits<double>::infinity() ? cx.least_infeasible_x : x0);
  sr.last_failure = cx.last_failure;
  sr.history = std::move(cx.history);
  sr.evaluations = cx.evaluations;
  sr.gradient_evaluations = cx.gradient_evaluations;
  sr.simulations = cx.simulations;
  sr.jet_passes = cx.jet_passes;
  return sr;
}

namespace {

// The report of each constraint at the optimum: smoothed and true (finer output) values of
// the worst sample, activity and satisfaction. @return the violated ones, described
std::string AddConstraintReports(const DesignEvaluator& evaluator, const DesignEvaluation& evo,
                                 const Eigen::VectorXd& truth,
                                 const std::vector<double>& constraint_scale, DesignResult* res) {
  const DesignStudy& st = evaluator.study();
  const DesignOptions& o = st.options;
  const int S = evaluator.NumSamples();
  const int C = static_cast<int>(st.constraints.size());
  std::ostringstream violated;
  int n_violated = 0;
  for (int c = 0; c < C; ++c) {
    const ConstraintSpec& cs = st.constraints[c];
    ConstraintReport r;
    r.name = cs.name;
    r.description = cs.figure.Describe();
    r.unit = evaluator.ChannelUnit(cs.figure.channel);
    r.upper = cs.upper;
    r.bound = cs.bound;
    r.rho = evaluator.Rho(1 + c);
    int worst = c * S;
    double worst_true = truth[1 + c * S];
    for (int s = 0; s < S; ++s) {
      const int row = c * S + s;
      if (evo.scaled_constraints[row] > evo.scaled_constraints[worst]) worst = row;
      const double tv = truth[1 + row];
      worst_true = cs.upper ? std::max(worst_true, tv) : std::min(worst_true, tv);
    }
    r.smooth = evo.constraint_figures[worst];
    r.scaled = evo.scaled_constraints[worst];
    r.true_value = worst_true;
    r.active = std::abs(r.scaled) <= o.active_tolerance;
    r.satisfied = (cs.upper ? worst_true - cs.bound : cs.bound - worst_true) / constraint_scale[c] <=
                  o.constraint_tolerance;
    if (cs.figure.measure == FigureSpec::Measure::kMax || cs.figure.measure == FigureSpec::Measure::kMin)
      r.ks_bound = std::log(evaluator.SampleCount(res->x_optimum, 1 + c)) / r.rho;
    if (r.scaled > o.constraint_tolerance) {
      violated << (n_violated++ ? "; " : "") << r.name << ": " << r.description << " = "
               << Display(r.smooth, r.unit) << (r.upper ? " > " : " < ") << Display(r.bound, r.unit);
    }
    res->constraints.push_back(r);
  }
  return violated.str();
}

}  // namespace

DesignResult OptimizeDesign(const DesignStudy& study) {
  const auto start = std::chrono::steady_clock::now();
  DesignEvaluator evaluator(study);
  const DesignStudy& st = evaluator.study();
  const DesignOptions& o = st.options;
  const int P = evaluator.NumVariables(), S = evaluator.NumSamples();
  const int C = static_cast<int>(st.constraints.size());
  DesignResult res;
  for (const DesignVariable& v : st.variables) {
    res.paths.push_back(v.path);
    res.units.push_back(v.unit);
  }
  res.x_initial = evaluator.Initial();
  res.lower.resize(P);
  res.upper.resize(P);
  for (int i = 0; i < P; ++i) {
    res.lower[i] = st.variables[i].lower;
    res.upper[i] = st.variables[i].upper;
  }
  res.algorithm = AlgorithmName(o.algorithm);
  if (o.algorithm == DesignAlgorithm::kMultistart)
    res.algorithm += " (" + std::to_string(o.starts) + " starts of " + AlgorithmName(o.local) +
                     ", seed " + std::to_string(o.seed) + ")";
  const DesignAlgorithm effective =
      o.algorithm == DesignAlgorithm::kMultistart ? o.local : o.algorithm;
  if (UsesPenalty(effective) && C > 0)
    res.algorithm += " — constraints as the quadratic penalty μ Σ max(0, c)², μ = " + io::Num(o.penalty) +
                     " (an active constraint may be violated by O(1/μ); the best feasible point seen is reported)";
  res.objective_description = st.objective.figure.Describe();
  res.objective_unit = evaluator.ChannelUnit(st.objective.figure.channel);
  res.objective_rho = evaluator.Rho(0);
  std::vector<double> constraint_scale;
  for (const ConstraintSpec& cs : st.constraints)
    constraint_scale.push_back(cs.scale ? *cs.scale : (cs.bound != 0.0 ? std::abs(cs.bound) : 1.0));

  const DesignEvaluation ev0 = evaluator.Evaluate(res.x_initial, false);
  if (!ev0.ok) {
    res.stopped_by_failure = true;
    res.message = "the initial design cannot be simulated: " + ev0.message;
    res.x_optimum = res.x_initial;
    res.at_bound.assign(P, false);
    res.wall_time = Seconds(start);
    return res;
  }
  res.objective_initial = ev0.objective;
  const double objective_scale =
      st.objective.scale ? *st.objective.scale : (ev0.objective != 0.0 ? std::abs(ev0.objective) : 1.0);
  const SearchResult sr =
      SearchDesign(evaluator, res.x_initial, res.lower, res.upper, o, st.objective.maximize, objective_scale);
  res.feasible = sr.feasible;
  res.x_optimum = sr.x;
  res.nlopt_status = sr.status;
  res.history = sr.history;
  res.evaluations = sr.evaluations;
  res.gradient_evaluations = sr.gradient_evaluations;
  res.simulations = sr.simulations + ev0.simulations;
  res.jet_passes = sr.jet_passes;

  const DesignEvaluation evo = evaluator.Evaluate(res.x_optimum, false);
  res.simulations += evo.simulations;
  res.at_bound.resize(P);
  for (int i = 0; i < P; ++i) {
    const double u = (res.x_optimum[i] - res.lower[i]) / (res.upper[i] - res.lower[i]);
    res.at_bound[i] = u <= 1e-6 || u >= 1 - 1e-6;
  }
  for (int i = 0; i < P; ++i) {
    res.overrides.push_back(st.variables[i].path + "=" + OverrideValue(st.variables[i], res.x_optimum[i]));
    for (const std::string& a : st.variables[i].also)
      res.overrides.push_back(a + "=" + OverrideValue(st.variables[i], res.x_optimum[i]));
  }
  if (!evo.ok) {
    res.stopped_by_failure = true;
    res.message = "the optimum cannot be re-simulated: " + evo.message;
    res.wall_time = Seconds(start);
    return res;
  }
  res.objective_smooth = evo.objective;
  Eigen::VectorXd truth;
  try {
    truth = evaluator.TrueFigures(res.x_optimum, 10, nullptr);
    res.simulations += S;
  } catch (const SimulationError& e) {
    res.stopped_by_failure = true;
    res.message = std::string("the optimum cannot be re-simulated at the finer output: ") + e.what();
    res.wall_time = Seconds(start);
    return res;
  }
  res.objective_true = truth[0];
  const FigureSpec::Measure om = st.objective.figure.measure;
  if (om == FigureSpec::Measure::kMax || om == FigureSpec::Measure::kMin)
    res.objective_ks_bound = std::log(evaluator.SampleCount(res.x_optimum, 0)) / evaluator.Rho(0);

  const std::string violated = AddConstraintReports(evaluator, evo, truth, constraint_scale, &res);
  std::ostringstream msg;
  msg << sr.note;
  if (res.feasible) {
    msg << "optimum found (" << res.evaluations << " evaluations, NLopt: " << res.nlopt_status << ")";
  } else {
    msg << "no feasible design found: no design the search reached within the bounds satisfies every "
           "constraint ("
        << res.evaluations << " evaluations, including a phase-1 search minimising Σ max(0, c)²). "
        << "The least-infeasible design is reported; violated: " << violated;
    if (!sr.last_failure.empty()) msg << ". Last simulation failure: " << sr.last_failure;
  }
  res.message = msg.str();
  res.wall_time = Seconds(start);
  return res;
}

// --------------------------------------------------------------------------------------
// Reports.

namespace {


}  // namespace

void WriteDesignReport(const DesignResult& r, std::ostream& out) {
  out << (r.feasible ? "Design optimum" : "NO FEASIBLE DESIGN") << " — " << r.algorithm << "\n";
  out << r.message << "\n\n";
  out << "Variables (" << (r.feasible ? "optimum" : "least-infeasible design") << "; initial; bounds):\n";
  for (size_t i = 0; i < r.paths.size(); ++i)
    out << "  " << r.paths[i] << " = " << Display(r.x_optimum[i], r.units[i]) << "   (initial "
        << Display(r.x_initial[i], r.units[i]) << "; [" << Display(r.lower[i], r.units[i]) << ", "
        << Display(r.upper[i], r.units[i]) << "]" << (r.at_bound[i] ? "; at a bound" : "") << ")\n";
  out << "\nObjective: " << r.objective_description << "\n"
      << "  initial (smooth) " << Display(r.objective_initial, r.objective_unit) << "\n"
      << "  optimum (smooth, as the optimizer saw it) " << Display(r.objective_smooth, r.objective_unit) << "\n"
      << "  optimum re-simulated (non-smoothed, 10x finer output) "
      << Display(r.objective_true, r.objective_unit) << "\n";
  if (r.objective_ks_bound > 0)
    out << "  KS rho = " << io::Num(r.objective_rho) << " per SI unit; bound |KS - exact| <= ln(N)/rho = "
        << Display(r.objective_ks_bound, r.objective_unit) << "\n";
  if (!r.constraints.empty()) out << "\nConstraints:\n";
  for (const ConstraintReport& c : r.constraints) {
    out << "  " << c.name << ": " << c.description << (c.upper ? " <= " : " >= ")
        << Display(c.bound, c.unit) << "\n      smooth " << Display(c.smooth, c.unit) << ", re-simulated "
        << Display(c.true_value, c.unit) << (c.active ? ", ACTIVE" : ", inactive")
        << (c.satisfied ? ", holds" : ", VIOLATED");
    if (c.ks_bound > 0) out << "; KS bound ln(N)/rho = " << Display(c.ks_bound, c.unit);
    out << "\n";
  }
  out << "\nEvaluations " << r.evaluations << " (" << r.gradient_evaluations << " with gradients), "
      << r.simulations << " double simulations, " << r.jet_passes << " Jet8 simulations, "
      << io::Num(r.wall_time, 4) << " s\n";
}

void WriteDesignHistoryCsv(const DesignResult& r, std::ostream& out) {
  out << "evaluation,run,phase,objective {" << (r.objective_unit.empty() ? "SI" : r.objective_unit)
      << "},max_violation {-},gradient,best_feasible {" << (r.objective_unit.empty() ? "SI" : r.objective_unit)
      << "}";
  for (size_t i = 0; i < r.paths.size(); ++i)
    out << "," << r.paths[i] << " {" << (r.units[i].empty() ? "SI" : r.units[i]) << "}";
  out << "\n" << std::setprecision(12);
  auto disp = [](double si, const std::string& unit) {
    if (unit.empty() || unit == "-" || !std::isfinite(si)) return si;
    try {
      return io::FromSi(si, unit);
    } catch (const std::exception&) {
      return si;
    }
  };
  for (const HistoryEntry& h : r.history) {
    out << h.evaluation << "," << h.run << "," << h.phase << "," << disp(h.objective, r.objective_unit)
        << "," << h.max_violation << "," << (h.gradient ? 1 : 0) << ","
        << disp(h.best_feasible, r.objective_unit);
    for (int i = 0; i < h.x.size(); ++i) out << "," << disp(h.x[i], r.units[i]);
    out << "\n";
  }
}

std::string DesignResultJson(const DesignResult& r) {
  using nlohmann::json;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json j;
  j["feasible"] = r.feasible;
  j["message"] = r.message;
  j["algorithm"] = r.algorithm;
  j["nlopt_status"] = r.nlopt_status;
  j["units"] = "SI (angles in rad)";
  json vars = json::array();
  for (size_t i = 0; i < r.paths.size(); ++i)
    vars.push_back({{"path", r.paths[i]}, {"optimum", num(r.x_optimum[i])}, {"initial", num(r.x_initial[i])},
                    {"lower", r.lower[i]}, {"upper", r.upper[i]}, {"at_bound", bool(r.at_bound[i])},
                    {"display_unit", r.units[i]}});
  j["variables"] = vars;
  j["objective"] = {{"figure", r.objective_description},
                    {"initial_smooth", num(r.objective_initial)},
                    {"optimum_smooth", num(r.objective_smooth)},
                    {"optimum_resimulated", num(r.objective_true)},
                    {"ks_rho", num(r.objective_rho)},
                    {"ks_bound_ln_n_over_rho", num(r.objective_ks_bound)},
                    {"display_unit", r.objective_unit}};
  json cons = json::array();
  for (const ConstraintReport& c : r.constraints)
    cons.push_back({{"name", c.name}, {"figure", c.description}, {"sense", c.upper ? "<=" : ">="},
                    {"bound", c.bound}, {"smooth", num(c.smooth)}, {"resimulated", num(c.true_value)},
                    {"scaled", num(c.scaled)}, {"active", c.active}, {"satisfied", c.satisfied},
                    {"ks_rho", num(c.rho)}, {"ks_bound_ln_n_over_rho", num(c.ks_bound)},
                    {"display_unit", c.unit}});
  j["constraints"] = cons;
  j["overrides"] = r.overrides;
  j["evaluations"] = r.evaluations;
  j["gradient_evaluations"] = r.gradient_evaluations;
  j["simulations"] = r.simulations;
  j["jet_passes"] = r.jet_passes;
  j["wall_time_s"] = r.wall_time;
  return j.dump(2);
}

}  // namespace sepsim::optimize
