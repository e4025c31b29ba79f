// Design study specs: the plain data of a design study file (`sepsim optimize STUDY.yaml`;
// format: io/design_study_reader.h), read there and run by
// optimize/design.h. Values are SI (radians) unless a field says otherwise.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "io/dispersion_spec.h"
#include "sim/problem/problem.h"

namespace sepsim::io {

/// A design variable: an input by dotted path, between bounds.
struct DesignVariable {
  std::string path;
  double lower = 0.0;             ///< [SI]
  double upper = 0.0;             ///< [SI] > lower
  std::optional<double> initial;  ///< [SI] start; the scenario's value when absent
  std::string unit;               ///< display unit for reports ("deg"; "" → SI)
  std::string origin;             ///< "study.yaml:12" for messages
  /// Further paths set to the same value (one shared variable, e.g. the release angle of two
  /// identical linkages); its derivative is the sum over the paths (chain rule).
  std::vector<std::string> also;
};

/// A scalar figure of one run computed from a channel's samples.
struct FigureSpec {
  enum class Measure { kMax, kMin, kFinal, kValueAt, kTimeTo } measure = Measure::kMax;
  std::string channel;  ///< an output channel name (ModelChannels), e.g. "aux1.alpha"
  /// max/min only: further channels of the same dimension; the figure is the max (min) over
  /// the samples of all of them (one KS aggregate over the union, N = channels × samples).
  std::vector<std::string> also;
  double time = 0.0;    ///< [s] kValueAt
  double value = 0.0;   ///< [SI] kTimeTo: level to reach
  int direction = 0;    ///< kTimeTo: +1 rising, −1 falling, 0 either
  double from = -std::numeric_limits<double>::infinity();  ///< [s] window start
  double to = std::numeric_limits<double>::infinity();     ///< [s] window end
  /// The window also ends at the first occurrence of this event of the run (a scenario
  /// event, `JOINT.released`, …), when it happens before `to`; empty: no event.
  std::string until_event;
  std::optional<double> rho;  ///< [1/SI] KS parameter (kMax, kMin); auto when absent
  /// "max aux1.alpha", "aux1.theta at t = 2 s", … (SI numbers).
  std::string Describe() const;
};

struct ObjectiveSpec {
  FigureSpec figure;
  bool maximize = false;
  enum class Statistic { kMean, kPercentile } statistic = Statistic::kMean;  ///< robust only
  double percentile = 50.0;     ///< [%] kPercentile
  std::optional<double> scale;  ///< [SI] objective scale; |initial value| when absent
};

struct ConstraintSpec {
  std::string name;             ///< for reports; default "c<k>"
  FigureSpec figure;
  bool upper = true;            ///< true: figure ≤ bound; false: figure ≥ bound
  double bound = 0.0;           ///< [SI]
  std::optional<double> scale;  ///< [SI] constraint scale; |bound| (or 1) when absent
  std::string origin;
};

enum class DesignAlgorithm { kSlsqp, kMma, kCobyla, kNelderMead, kDirectL, kIsres, kMultistart };
/// "slsqp", "mma", …; Parse returns false for an unknown name.
std::string AlgorithmName(DesignAlgorithm a);
bool ParseAlgorithm(const std::string& name, DesignAlgorithm* a);
std::vector<std::string> AlgorithmNames();

struct DesignOptions {
  DesignAlgorithm algorithm = DesignAlgorithm::kSlsqp;
  DesignAlgorithm local = DesignAlgorithm::kSlsqp;  ///< multistart's local method
  int starts = 4;                 ///< multistart: number of starts (first = initial design)
  uint64_t seed = 1;              ///< multistart starts, isres
  int max_evaluations = 200;      ///< per optimizer run (objective evaluations)
  double xtol_rel = 1e-6;         ///< [-] on the scaled variables
  double ftol_rel = 1e-10;        ///< [-]
  double constraint_tolerance = 1e-6;  ///< [-] scaled: feasible when every c ≤ this
  /// [-] scaled: a constraint is reported active when |c| ≤ this (1e-3 of its scale).
  double active_tolerance = 1e-3;
  double penalty = 1e3;           ///< μ of the quadratic penalty (nelder_mead, direct_l)
  double max_time = 0.0;          ///< [s] wall time per optimizer run; 0: none
  bool phase1 = true;             ///< infeasible → least-infeasible search
  /// Gradients for slsqp/mma: Jet8 passes (exact for the sampled figures, default) or
  /// central differences with relative step `central_step` (2P double runs; cheaper where
  /// a Jet8 run costs more than 2P/ceil(P/8) double runs, noisier by rtol·|f|/h).
  bool central_differences = false;
  double central_step = 1e-5;     ///< [-] relative step of the central differences
};

/// Robust design: the same S dispersed samples for every design (optimize/design.h).
struct RobustSpec {
  DispersionSpec dispersions;
  uint64_t seed = 1;
  int samples = 10;
};

/// A design study file (format: io/design_study_reader.h), read by ReadDesignStudy
/// (io/design_study_reader.h) and run by optimize::OptimizeDesign.
struct DesignStudySpec {
  std::string name = "design";
  sim::Problem problem;
  std::vector<DesignVariable> variables;
  ObjectiveSpec objective;
  std::vector<ConstraintSpec> constraints;
  DesignOptions options;
  std::optional<RobustSpec> robust;
  std::string where = "the design study";  ///< file name for messages
  std::vector<std::string> scenario_overrides;  ///< --set list the scenario was loaded with
};

}  // namespace sepsim::io
