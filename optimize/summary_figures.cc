#include "optimize/summary_figures.h"

#include <cmath>
#include <stdexcept>

#include "io/run_output.h"
#include "io/units.h"
#include "optimize/design.h"
#include "optimize/montecarlo_study.h"
#include "sim/core/scalar.h"
#include "sim/dynamics/multibody_system.h"

namespace sepsim::optimize {

namespace {

struct FigureRef {
  enum class Kind { kFinalTime, kFinal, kEvent } kind = Kind::kFinalTime;
  std::string name;
  int channel = -1;     ///< kFinal: column of the trajectory
  double scale = 1.0;   ///< kFinal: display = value · scale
  std::string event;    ///< kEvent: the event's name
  int occurrence = 1;   ///< kEvent: 1 for NAME, k for NAME#k
};

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// A figure of the forms of the header, or nullopt-like (kind stays default, channel −1 for
// kFinal) with *why set.
bool Parse(const std::string& name, const std::vector<sim::Channel>& channels, FigureRef* f,
           std::string* why) {
  f->name = name;
  if (name == "final_time_s") {
    f->kind = FigureRef::Kind::kFinalTime;
    return true;
  }
  if (name.rfind("final.", 0) == 0) {
    const size_t brace = name.rfind(" {");
    if (brace == std::string::npos || !EndsWith(name, "}")) {
      *why = "a final value is named 'final.CHANNEL {UNIT}'";
      return false;
    }
    const std::string channel = name.substr(6, brace - 6);
    const std::string unit = name.substr(brace + 2, name.size() - brace - 3);
    for (size_t c = 0; c < channels.size(); ++c) {
      if (channels[c].name != channel) continue;
      if (channels[c].si_unit != unit) {
        *why = "the summary gives channel '" + channel + "' in {" + channels[c].si_unit + "}";
        return false;
      }
      f->kind = FigureRef::Kind::kFinal;
      f->channel = static_cast<int>(c);
      f->scale = channels[c].si_scale;
      return true;
    }
    *why = "no channel '" + channel + "'";
    return false;
  }
  if (name.rfind("events.", 0) == 0 && EndsWith(name, ".time_s")) {
    std::string event = name.substr(7, name.size() - 7 - 7);
    const size_t hash = event.rfind('#');
    if (hash != std::string::npos) {
      try {
        f->occurrence = std::stoi(event.substr(hash + 1));
      } catch (const std::exception&) {
        f->occurrence = 0;
      }
      if (f->occurrence < 2) {
        *why = "a repeated event is named NAME#k with k >= 2";
        return false;
      }
      event = event.substr(0, hash);
    }
    f->kind = FigureRef::Kind::kEvent;
    f->event = event;
    return true;
  }
  *why = "gradients are available for final_time_s, final.CHANNEL {UNIT} and events.NAME.time_s";
  return false;
}

// x with its value part replaced by v (the event's located time, as the summary has it; the
// sample's time can differ from it in the last bits), its derivatives kept.
double WithValue(double, double v) { return v; }
Jet8 WithValue(Jet8 x, double v) {
  x.a = v;
  return x;
}

template <typename T>
T FigureValue(const FigureRef& f, const sim::SimulationResult<T>& r) {
  switch (f.kind) {
    case FigureRef::Kind::kFinalTime:
      // The stop time is fixed unless a stop event ended the run (then it is the event's).
      if (r.integration.status == sim::IntegrationStatus::kStoppedByEvent) return r.integration.t_final;
      return T(ValueOf(r.integration.t_final));
    case FigureRef::Kind::kFinal:
      if (r.trajectory.samples.empty()) throw SimulationError(f.name + ": the run recorded no sample");
      return FinalAtFixedTime(r.trajectory, f.channel) * f.scale;
    case FigureRef::Kind::kEvent: {
      int seen = 0;
      for (const sim::EventRecord& e : r.integration.events) {
        if (e.name != f.event || ++seen < f.occurrence) continue;
        // The trajectory's sample at the event carries the event time with its derivatives.
        int best = -1;
        double best_gap = 0.0;
        for (size_t k = 0; k < r.trajectory.samples.size(); ++k) {
          const double gap = std::abs(ValueOf(r.trajectory.samples[k][0]) - e.time);
          if (best < 0 || gap < best_gap) {
            best = static_cast<int>(k);
            best_gap = gap;
          }
          if (gap == 0.0) break;
        }
        if (best < 0 || best_gap > 1e-9 * std::max(1.0, std::abs(e.time)))
          throw SimulationError(f.name + ": no recorded sample at the event time");
        return WithValue(r.trajectory.samples[best][0], e.time);
      }
      throw SimulationError(f.name + ": the event did not happen in this run");
    }
  }
  throw std::logic_error("unknown figure kind");
}

class FigureFunction final : public SimulationFunction {
 public:
  explicit FigureFunction(std::vector<FigureRef> figures) : figures_(std::move(figures)) {}
  int NumOutputs() const override { return static_cast<int>(figures_.size()); }
  void Evaluate(const sim::SimulationResult<double>& r, double* out) const override {
    for (size_t i = 0; i < figures_.size(); ++i) out[i] = FigureValue(figures_[i], r);
  }
  void Evaluate(const sim::SimulationResult<Jet8>& r, Jet8* out) const override {
    for (size_t i = 0; i < figures_.size(); ++i) out[i] = FigureValue(figures_[i], r);
  }

 private:
  std::vector<FigureRef> figures_;
};

}  // namespace

std::shared_ptr<const SimulationFunction> SummaryFigureFunction(
    const sim::Problem& problem, const std::vector<std::string>& names) {
  const sim::Model<double> model = sim::BuildModel(problem, sim::Parameters<double>());
  const std::vector<sim::Channel> channels = sim::ModelChannels(model);
  std::vector<std::string> nominal;  // the nominal run's figures of the supported forms
  bool ran = false;
  std::string errors;
  std::vector<FigureRef> figures;
  for (const std::string& name : names) {
    FigureRef f;
    std::string why;
    bool ok = Parse(name, channels, &f, &why);
    if (ok && f.kind == FigureRef::Kind::kEvent) {
      if (!ran) {
        const sim::SimulationResult<double> r = sim::Simulate(model);
        for (const auto& [figure, value] : optimize::SummaryFigures(io::RunSummary(model, r, "")))
          if (figure.rfind("events.", 0) == 0) nominal.push_back(figure);
        ran = true;
      }
      ok = false;
      for (const std::string& n : nominal) ok = ok || n == name;
      if (!ok) why = "no such event in the nominal run";
    }
    if (ok) {
      figures.push_back(f);
      continue;
    }
    std::vector<std::string> candidates = {"final_time_s"};
    for (const sim::Channel& c : channels) candidates.push_back("final." + c.name + " {" + c.si_unit + "}");
    candidates.insert(candidates.end(), nominal.begin(), nominal.end());
    const std::string guess = io::ClosestMatch(name, candidates);
    errors += (errors.empty() ? "" : "\n") + std::string("figure '") + name + "': " + why +
              (guess.empty() ? "" : " (did you mean '" + guess + "'?)");
  }
  if (!errors.empty()) throw std::invalid_argument(errors);
  return std::make_shared<FigureFunction>(std::move(figures));
}

}  // namespace sepsim::optimize
