// Design optimization: choose inputs of a scenario (any numeric input, by dotted
// path, within bounds) to minimise or maximise a figure of the run subject to constraints on
// other figures, with NLopt.
//
// Figures of a run (FigureSpec), computed from the output channels sampled over the run
// (the output interval plus the before/after pairs of every event), inside an optional
// window [from, to]:
//   max / min   smooth Kreisselmeier–Steinhauser aggregates over the N samples g_i:
//                 KS_max = m + (1/ρ) ln Σ_i exp(ρ (g_i − m)),  m = max_i g_i (value only;
//                 KS does not depend on m, which only keeps exp from overflowing),
//                 KS_min = −KS_max(−g).
//               Conservatism bound: max_i g_i ≤ KS_max ≤ max_i g_i + ln(N)/ρ (and
//               min_i g_i − ln(N)/ρ ≤ KS_min ≤ min_i g_i): the smooth figure errs on the
//               safe side of a ≤ constraint on a max (≥ on a min). ρ is in 1/(SI unit of
//               the channel); when not given it is fixed once, at the initial design, to
//               ln(N0)/(0.01·s) with s the channel's range over the window there (the
//               bound is then 1 % of that range). KS is smooth in the samples, so its Jet
//               derivative is exact for the sampled figure.
//   final       the last sample in the window.
//   value_at    the channel at time t: cubic Lagrange through the 4 nearest samples of
//               the event-free stretch that contains t (exact at a sample time: put t on
//               the output grid; else error ≤ 0.023·Δ⁴·max|g⁗|).
//   time_to     the first time in the window at which the channel reaches `value`
//               (rising, falling or either), linear interpolation between the two samples
//               around the crossing; not reached → the window end (to, or the run's last
//               time), flagged in the report.
// Samples after an event come from the simulator at times that carry the event time's
// derivatives (t_e + offset); figures use them moved to fixed output times,
// g(t_k) = g_k − ġ_k·(t_k − t_k,value) (only the derivative changes; ġ_k from the cubic
// Lagrange slope of neighbouring samples, O(Δ³)), so the Jet gradient is that of the
// fixed-time figure a finite difference sees. The before/after samples of an event stay at
// the event time. Sampled figures miss what happens between samples: the report re-simulates the optimum
// with a 10× finer output interval and gives the plain (non-smoothed) min/max there.
//
// Optimizer: variables are scaled to u ∈ [0,1]^P (x = lower + u·(upper − lower)); the
// objective is divided by its scale (|value at the initial design| unless given) and each
// constraint c = (figure − bound)/scale ≤ 0 (≥ constraints with the sign turned), scale
// |bound| (or 1 when the bound is 0) unless given. Algorithms (NLopt):
//   slsqp, mma        gradient-based, exact gradients from Jet8 runs (ceil(P/8) passes);
//   cobyla            gradient-free, handles the constraints;
//   nelder_mead       gradient-free, bounds only: constraints enter as the quadratic
//                     penalty μ Σ max(0, c)² (μ = penalty, default 1e3), so its optimum may
//                     violate an active constraint by O(1/μ) in scaled units;
//   direct_l          global (bounds only, penalty as for nelder_mead);
//   isres             global, stochastic (seeded), handles the constraints;
//   multistart        the local method `local` (default slsqp) from the initial design and
//                     starts−1 seeded uniform random points; the best feasible result wins.
// A study that ends infeasible (max violation above the tolerance) runs a phase-1
// minimisation of Σ max(0, c)² and reports the least-infeasible design seen, with the
// violated constraints named.
//
// Robust design: with a dispersion specification (optimize/dispersion.h) and S samples,
// every design is simulated for the same S dispersed inputs (DrawSample(spec, seed, i):
// same random numbers for every design); the objective is a statistic of its figure over
// the samples (mean, or a type-7 percentile, whose gradient is that of the interpolated
// order statistics), and every constraint must hold in every sample (S rows each).
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/design_study_spec.h"
#include "optimize/dispersion.h"
#include "sim/dynamics/simulate.h"
#include "sim/problem/problem.h"

namespace sepsim::optimize {

using io::ConstraintSpec;
using io::DesignAlgorithm;
using io::DesignOptions;
using io::DesignVariable;
using io::FigureSpec;
using io::ObjectiveSpec;
using io::RobustSpec;
using io::AlgorithmName;
using io::AlgorithmNames;
using io::ParseAlgorithm;
using DesignStudy = io::DesignStudySpec;

/// True for the methods that use gradients (slsqp, mma; multistart with such a local method).
bool UsesGradient(DesignAlgorithm a);
/// True for the methods that take constraints only as a penalty (nelder_mead, direct_l).
bool UsesPenalty(DesignAlgorithm a);

/// One evaluation of the objective by an optimizer.
struct HistoryEntry {
  int evaluation = 0;        ///< 1-based, over the whole study
  int run = 0;               ///< optimizer run (multistart start, phase 1 = last)
  std::string phase;         ///< "optimize", "start 2", "phase1"
  double objective = 0.0;    ///< [SI] the (smooth) objective figure or statistic
  double max_violation = 0.0;  ///< [-] max(0, max scaled c)
  bool gradient = false;     ///< gradients were computed at this point
  double best_feasible = std::numeric_limits<double>::quiet_NaN();  ///< [SI] best so far
  Eigen::VectorXd x;         ///< [SI] the design
};

/// Values of every figure at one design (all samples).
struct DesignEvaluation {
  bool ok = true;
  std::string message;  ///< why a simulation failed
  double objective = 0.0;           ///< [SI] (statistic over samples when robust)
  Eigen::VectorXd constraint_figures;  ///< [SI] (C·S): figure of constraint c, sample s at c·S+s
  Eigen::VectorXd scaled_constraints;  ///< [-] (C·S) c ≤ 0 when feasible
  Eigen::VectorXd objective_gradient;  ///< [SI/SI] d objective / d x (when asked)
  Eigen::MatrixXd constraint_jacobian; ///< (C·S × P) d figure / d x (when asked)
  Eigen::MatrixXd scaled_jacobian;     ///< (C·S × P) d scaled c / d x (when asked)
  double max_violation = 0.0;          ///< [-] max(0, max scaled c)
  std::vector<double> sample_objectives;  ///< [SI] objective figure per sample
  int simulations = 0;       ///< double runs
  int jet_passes = 0;        ///< Jet8 runs
};

/// A constraint at the optimum.
struct ConstraintReport {
  std::string name, description, unit;
  bool upper = true;
  double bound = 0.0;        ///< [SI]
  double smooth = 0.0;       ///< [SI] the figure the optimizer saw (worst sample when robust)
  double true_value = 0.0;   ///< [SI] re-simulated, non-smoothed, 10× finer output
  double ks_bound = 0.0;     ///< [SI] ln(N)/ρ (max/min figures), 0 otherwise
  double rho = 0.0;          ///< [1/SI]
  double scaled = 0.0;       ///< [-] scaled c (≤ 0 feasible)
  bool active = false;
  bool satisfied = true;     ///< by the true (re-simulated) value
};

struct DesignResult {
  bool feasible = false;
  bool stopped_by_failure = false;
  std::string message;                 ///< summary, includes the infeasibility explanation
  std::string algorithm;               ///< with the local method / penalty note
  std::string nlopt_status;            ///< NLopt's result code of the last run
  std::vector<std::string> paths;
  std::vector<std::string> units;      ///< display units of the variables
  Eigen::VectorXd x_initial, x_optimum, lower, upper;  ///< [SI]
  std::vector<bool> at_bound;          ///< variable at (within 1e-6 scaled of) a bound
  double objective_initial = 0.0;      ///< [SI] smooth figure at the initial design
  double objective_smooth = 0.0;       ///< [SI] smooth figure at the optimum
  double objective_true = 0.0;         ///< [SI] re-simulated, non-smoothed
  double objective_ks_bound = 0.0;     ///< [SI] ln(N)/ρ of the objective figure
  double objective_rho = 0.0;
  std::string objective_description, objective_unit;
  std::vector<ConstraintReport> constraints;
  std::vector<HistoryEntry> history;
  int evaluations = 0, gradient_evaluations = 0, simulations = 0, jet_passes = 0;
  double wall_time = 0.0;  ///< [s]
  /// The overrides that give the optimum: "PATH=VALUE" in SI (angles in rad written "… rad").
  std::vector<std::string> overrides;
};

/// What the optimizer sees: objective and scaled constraints (c ≤ 0) at x, with gradients.
/// Implemented by DesignEvaluator (the simulator) and by analytic test problems.
class DesignFunction {
 public:
  virtual ~DesignFunction() = default;
  virtual int NumVariables() const = 0;
  virtual int NumConstraintRows() const = 0;
  /// Fills ok/message, objective, scaled_constraints, max_violation and, with gradient,
  /// objective_gradient and scaled_jacobian; the rest is optional.
  virtual DesignEvaluation Evaluate(const Eigen::VectorXd& x, bool gradient) const = 0;
};

/// The search alone (no report): NLopt runs, multistart, penalty and phase 1.
struct SearchResult {
  bool feasible = false;
  Eigen::VectorXd x;            ///< best feasible design, else the least infeasible one
  std::string status;           ///< NLopt status of the last run
  std::string note;             ///< phase-1 remark, "" otherwise
  std::string last_failure;     ///< last simulation failure seen
  std::vector<HistoryEntry> history;
  int evaluations = 0, gradient_evaluations = 0, simulations = 0, jet_passes = 0;
};
/// Minimises (or maximises) the objective of `f` over [lower, upper] from x0, subject to
/// f's scaled constraints ≤ options.constraint_tolerance. objective_scale > 0 divides it.
SearchResult SearchDesign(const DesignFunction& f, const Eigen::VectorXd& x0,
                          const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                          const DesignOptions& options, bool maximize, double objective_scale);

/// The figures of a study evaluated at designs; the part of the optimizer that knows the
/// simulator. Checks paths (did-you-mean) and channel names (did-you-mean) on
/// construction. @throws std::invalid_argument listing every problem.
class DesignEvaluator final : public DesignFunction {
 public:
  explicit DesignEvaluator(const DesignStudy& study);

  int NumVariables() const override { return static_cast<int>(study_.variables.size()); }
  int NumConstraintRows() const override;
  int NumSamples() const;
  const DesignStudy& study() const { return study_; }
  Eigen::VectorXd Initial() const;  ///< [SI]
  /// The KS ρ of figure f (0 = objective, 1 + c = constraint c), fixed at construction.
  double Rho(int figure) const { return rho_[figure]; }
  /// Display unit and scale (display = SI·scale) of a channel's figure.
  std::string ChannelUnit(const std::string& channel) const;
  double ChannelScale(const std::string& channel) const;

  /// Figures at x [SI]; with gradient: Jet8 passes (no double run, except once: the first
  /// Jet evaluation's values are compared with a double run to 1e-9 relative, and a
  /// mismatch — the Jet run took other steps — throws std::logic_error).
  DesignEvaluation Evaluate(const Eigen::VectorXd& x, bool gradient) const override;
  /// The same by central differences (tests): relative step h·|x| (h when x = 0).
  DesignEvaluation EvaluateCentral(const Eigen::VectorXd& x, double h = 1e-6) const;

  /// Re-simulation at x with the output interval divided by `refine`: plain min/max.
  /// Returns the non-smoothed figures: [objective statistic, constraint figure per row].
  Eigen::VectorXd TrueFigures(const Eigen::VectorXd& x, int refine, int* samples_per_run) const;
  /// N of the last double run of the nominal sample (for ln(N)/ρ).
  int SampleCount(const Eigen::VectorXd& x, int figure) const;

  /// The double run of sample s (−1: nominal, no dispersion) at x.
  sim::SimulationResult<double> Run(const Eigen::VectorXd& x, int sample = -1,
                                    int refine = 1) const;

 private:
  template <typename T>
  void Figures(const sim::SimulationResult<T>& result, bool smooth, T* out) const;
  DesignStudy study_;
  std::vector<std::map<std::string, double>> sample_inputs_;  ///< per robust sample
  std::vector<int> figure_channel_;  ///< channel index per figure
  std::vector<std::vector<int>> figure_also_;  ///< indices of the figure's `also` channels
  /// Per figure, the run's event records that end its window (`until_event`): an exact
  /// name, or a prefix ending in '.' ("J.phase0." for J.phase1 or J.released); "" none.
  std::vector<std::string> until_match_;
  std::vector<double> rho_;          ///< per figure
  std::vector<sim::Channel> channels_;
  mutable bool values_checked_ = false;  ///< first Jet evaluation compared with a double run
};

/// The channel `channel` (a trajectory column) at the last sample's output time, held fixed:
/// after an event the simulator's samples are at times that carry the event time's
/// derivatives, so the derivative part is corrected by the channel's slope (cubic Lagrange
/// through the nearest samples of the last event-free stretch; design.cc, FixedTimeSeries).
/// A last sample at an event (a stop event) stays at the event. The value is the sample's.
template <typename T>
T FinalAtFixedTime(const sim::Trajectory<T>& trajectory, int channel);

/// KS aggregate of samples: smooth max (sign +1) or min (sign −1), for double and Jet8.
template <typename T>
T KsAggregate(const std::vector<T>& samples, double rho, int sign);

/// Runs the study. Never throws for a failed design; throws std::invalid_argument for an
/// invalid study (as DesignEvaluator).
DesignResult OptimizeDesign(const DesignStudy& study);

/// Human report (stdout of `sepsim optimize`).
void WriteDesignReport(const DesignResult& result, std::ostream& out);
/// history.csv: evaluation, run, phase, objective, max_violation, gradient, best_feasible,
/// then each variable (display units in the header).
void WriteDesignHistoryCsv(const DesignResult& result, std::ostream& out);
/// result.json.
std::string DesignResultJson(const DesignResult& result);

}  // namespace sepsim::optimize
