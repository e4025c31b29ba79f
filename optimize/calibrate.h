// Calibration: find the values of uncertain inputs (by dotted path) that make the simulator
// reproduce measurements, and say how sure we are (docs/ARCHITECTURE.md).
//
// Problem (weighted nonlinear least squares, maximum likelihood under Gaussian noise):
//   minimise ½ Σ_i ρ_i(r_i(x)²) over the unknowns x (bounds l ≤ x ≤ u), with
//   * captive trajectories: r = (y_measured(t_k) − y_simulated(t_k; x)) / σ_channel at every
//     measurement time t_k and channel, through the whole simulation (release events
//     included);
//   * traverse points: r = (ΔC_measured − ΔC_model(placement; x)) / σ_channel;
//   * priors: r = (x_j − μ_j) / σ_j;
//   ρ = identity, or Huber / Cauchy with a scale in σ units (ceres::HuberLoss, CauchyLoss).
// Solved with Ceres' trust-region minimiser (Levenberg–Marquardt or dogleg, dense QR). The
// Jacobian is ours, not Ceres' autodiff: captive residuals come from the gradient driver
// (optimize/gradient.h: the simulator in Jet8, ceil(P/8) passes), traverse residuals from
// the model functor in Jet8 the same way.
//
// Uncertainty: C = (JᵀJ)⁻¹ at the solution (residuals are already divided by σ; robust
// losses enter through Ceres' corrected Jacobian), from ceres::Covariance with DENSE_SVD.
// Before that the Jacobian is checked for rank deficiency: columns are scaled to unit norm
// (so that the units of the unknowns do not matter) and a singular value below
// rank_tolerance·σ_max marks a direction of the unknowns that no residual sees; the result
// then names the unknowns in that direction ("the data cannot separate A and B") and gives
// no covariance — Ceres' pseudo-inverse would be a meaningless number there.
//
// Interpolation of the simulation at measurement times: the simulator samples its channels
// at t0 + k·Δ and at events (before/after pairs). When the data lie on a grid t0 + k·Δ_d the
// run uses Δ = Δ_d and the data times are sample times: no interpolation error beyond the
// integrator's dense output (≈ rtol). Otherwise Δ = (smallest data spacing)/4 and the
// channels are interpolated by the cubic Lagrange polynomial through the 4 nearest samples
// of the same event segment (never across an event), error ≤ (9/16)/4!·Δ⁴·max|y⁽⁴⁾| ≈
// 0.023·Δ⁴·max|y⁽⁴⁾| (1.6e-6 of max|y⁽⁴⁾| for data every 0.1 s). Node times keep their
// derivatives, so a sample grid shifted by an event time is differentiated correctly:
// after a release every sample's Jet time carries dt_event/dp, and the interpolant turns
// that into −ẏ·dt_event/dp with ẏ the cubic's slope (error O(Δ³·y⁽⁴⁾): ≤ 4e-4 of a
// Jacobian column on the abort and staging cases, data every 0.05 s; values are exact).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "io/calibration_study_spec.h"
#include "optimize/gradient.h"
#include "sim/core/scalar.h"
#include "sim/problem/parameters.h"
#include "sim/problem/problem.h"

namespace sepsim::optimize {

using io::Prior;
using io::Unknown;

/// "scenario:path" for a scenario-qualified unknown, else the path (reports, outputs).
std::string UnknownLabel(const Unknown& u);

using io::ChannelSigma;
using io::RobustLoss;

/// Captive-trajectory data: time histories of output channels of one scenario.
struct CaptiveTrajectoryData {
  std::string name;              ///< data set name, used in reports
  std::string file;              ///< source file, used in messages
  std::string scenario;          ///< scenario key (Unknown::scenario), "" when not named
  sim::Problem problem;          ///< the scenario that is simulated
  std::vector<std::string> channels;
  Eigen::VectorXd sigma;         ///< [SI] per channel
  Eigen::VectorXd times;         ///< [s] measurement times (non-decreasing)
  Eigen::MatrixXd measured;      ///< [SI] rows × channels
  std::vector<int> lines;        ///< file line of each row
  RobustLoss loss;
  double output_interval = 0.0;  ///< [s] sampling of the run; 0: chosen as in the header
};

/// Reads captive-trajectory data: column "time" (s) and the named channels, converted to
/// SI by the header units; checks that the scenario has those channels (did-you-mean).
/// @throws std::runtime_error naming the file (and line/column) for a missing column, a
///         NaN or infinite value, a unit that does not fit the channel, decreasing time.
CaptiveTrajectoryData LoadCaptiveTrajectory(const std::string& name, const std::string& file,
                                            const sim::Problem& problem,
                                            const std::vector<ChannelSigma>& channels,
                                            RobustLoss loss = {});

/// One traverse measurement: a placement of the auxiliary relative to the core.
struct TraversePoint {
  /// Placement coordinates in SI (radians): e.g. dx_over_l, dz_over_l, stagger, gap,
  /// alpha, mach — whatever columns the data set declares.
  std::map<std::string, double> placement;
  int line = 0;  ///< file line
  /// The coordinate `name`. @throws std::out_of_range naming the coordinate and the line.
  double Get(const std::string& name) const;
};

/// The modelled coefficient increment at a placement, as a function of the unknowns. The
/// interference model reads the unknowns from `unknowns` by path with Get(path, nominal),
/// exactly like BuildModel reads a Problem.
class TraverseModel {
 public:
  virtual ~TraverseModel() = default;
  virtual double Increment(const std::string& channel, const TraversePoint& point,
                           const sim::Parameters<double>& unknowns) const = 0;
  virtual Jet8 Increment(const std::string& channel, const TraversePoint& point,
                         const sim::Parameters<Jet8>& unknowns) const = 0;
};

/// Adapter from a functor `template <typename T> T operator()(const std::string& channel,
/// const TraversePoint&, const sim::Parameters<T>&) const` (or a generic lambda).
template <typename Functor>
class TraverseFunctor final : public TraverseModel {
 public:
  explicit TraverseFunctor(Functor f) : f_(std::move(f)) {}
  double Increment(const std::string& c, const TraversePoint& p,
                   const sim::Parameters<double>& u) const override { return f_(c, p, u); }
  Jet8 Increment(const std::string& c, const TraversePoint& p,
                 const sim::Parameters<Jet8>& u) const override { return f_(c, p, u); }

 private:
  Functor f_;
};
template <typename Functor>
std::shared_ptr<const TraverseModel> MakeTraverseModel(Functor f) {
  return std::make_shared<TraverseFunctor<Functor>>(std::move(f));
}

/// Traverse data: coefficient increments measured at fixed placements.
struct TraverseData {
  std::string name;
  std::string file;
  std::string scenario;  ///< scenario key (Unknown::scenario), "" when not named
  std::vector<std::string> placement_names;  ///< placement columns
  std::vector<std::string> channels;         ///< increment columns (dCN, dCm, …)
  Eigen::VectorXd sigma;                     ///< [-] per channel
  std::vector<TraversePoint> points;
  Eigen::MatrixXd measured;                  ///< points × channels
  RobustLoss loss;
  std::shared_ptr<const TraverseModel> model;
};

/// Reads traverse data: placement columns (converted to SI by their units) and increment
/// columns. @throws std::runtime_error naming file and line (missing column, NaN, …).
TraverseData LoadTraverse(const std::string& name, const std::string& file,
                          const std::vector<std::string>& placement_names,
                          const std::vector<ChannelSigma>& channels,
                          std::shared_ptr<const TraverseModel> model, RobustLoss loss = {});

struct SolverSettings {
  enum class Strategy { kLevenbergMarquardt, kDogleg } strategy = Strategy::kLevenbergMarquardt;
  int max_iterations = 50;
  double function_tolerance = 1e-10;   ///< [-] Ceres: |Δcost|/cost
  double gradient_tolerance = 1e-12;   ///< [-] Ceres: max-norm of the projected gradient
  double parameter_tolerance = 1e-10;  ///< [-] Ceres: |Δx| / (|x| + tol)
  DerivativeMethod derivatives = DerivativeMethod::kJet;
  /// [-] central differences of captive residuals: h_j = this·|x_j| (1e-6 absolute at 0).
  /// Adaptive steps add noise ≈ rtol·|y|/(σ h) to each column, so checks against Jets
  /// want a larger step (≈1e-4) and a tighter rtol than a fit does.
  double central_difference_step = 1e-6;
  bool check_values = true;  ///< Jet values vs the double run at the same point (no extra runs)
  /// ceres::Covariance DENSE_SVD: fails when σ_min/σ_max of J < sqrt(this).
  double min_reciprocal_condition_number = 1e-14;
  /// Rank test on the column-scaled Jacobian: σ_j/σ_max below this is a null direction.
  /// 1e-7 = sqrt(1e-14), Ceres' own threshold, but scale-free.
  double rank_tolerance = 1e-7;
  bool log_progress = false;  ///< Ceres' per-iteration log on stdout
};

struct CalibrationStudy {
  std::string name;
  std::vector<Unknown> unknowns;
  std::vector<CaptiveTrajectoryData> captive;
  std::vector<TraverseData> traverse;
  SolverSettings solver;
};

struct UnknownEstimate {
  std::string path;       ///< UnknownLabel: "scenario:path" when qualified
  double initial = 0.0;   ///< [SI]
  double estimate = 0.0;  ///< [SI]
  double sigma = 0.0;     ///< [SI] NaN when the covariance is unavailable
  bool at_bound = false;  ///< a bound is active (its σ describes the unconstrained problem)
};

/// Fit of one channel of one data set.
struct ChannelFit {
  std::string data_set, channel;
  int count = 0;
  double sigma = 0.0;        ///< [SI] declared measurement σ
  double rms_initial = 0.0;  ///< [SI] RMS of measured − model at the initial unknowns
  double rms = 0.0;          ///< [SI] RMS of measured − model at the estimate
};

/// Model values at the data points, before and after (for plots: data vs model).
struct DataSetFit {
  std::string name, file;
  bool captive = true;
  std::vector<std::string> channels;
  Eigen::VectorXd times;     ///< [s] captive data only
  Eigen::MatrixXd measured;  ///< [SI]
  Eigen::MatrixXd initial;   ///< [SI] model at the initial unknowns
  Eigen::MatrixXd fitted;    ///< [SI] model at the estimate
};

struct CalibrationResult {
  std::vector<UnknownEstimate> unknowns;
  Eigen::VectorXd estimate;    ///< [SI]
  bool covariance_ok = false;
  Eigen::MatrixXd covariance;  ///< [SI_i·SI_j] (P × P) when covariance_ok
  Eigen::MatrixXd correlation; ///< [-] (P × P) when covariance_ok
  std::string covariance_message;          ///< why there is no covariance
  std::vector<std::string> unidentifiable; ///< one message per null direction
  std::vector<ChannelFit> channels;
  std::vector<DataSetFit> data_sets;
  int num_residuals = 0;       ///< data residuals + priors
  int dof = 0;                 ///< num_residuals − P
  double chi2_initial = 0.0;   ///< Σ r² at the start (no robust loss)
  double chi2 = 0.0;           ///< Σ r² at the estimate
  double chi2_per_dof = 0.0;
  int iterations = 0;
  bool converged = false;
  std::string termination;     ///< Ceres' message
  std::string ceres_report;    ///< Solver::Summary::BriefReport
  double solve_time = 0.0;     ///< [s] Ceres wall time
  double total_time = 0.0;     ///< [s] including set-up and covariance
  long simulations = 0;        ///< double simulations run
  long jet_passes = 0;         ///< Jet8 simulations run
};

/// Validates the study (paths with did-you-mean, bounds against the start, priors, data
/// sets) and runs it. @throws std::invalid_argument / std::runtime_error with every error
/// that names the unknown's origin or the data file and line.
CalibrationResult Calibrate(const CalibrationStudy& study);

/// The normalized residuals r (data sets in study order: captive, then traverse; then the
/// priors) and their Jacobian J (rows × P) at x, as the solver sees them, with the Jacobian
/// from Jets or from central differences (captive: GradientDriver's, h = 1e-6·|x_j|;
/// traverse: h = 1e-6·(|x_j| + 1)). For tests and Jacobian checks.
/// @throws as Calibrate for an invalid study
void EvaluateStudy(const CalibrationStudy& study, const Eigen::VectorXd& x, DerivativeMethod method,
                   Eigen::VectorXd* r, Eigen::MatrixXd* J);

/// Estimates: `path,initial,estimate,sigma,at_bound` (SI), with '#' comment lines first.
void WriteEstimatesCsv(const CalibrationResult& result, std::ostream& out,
                       const std::vector<std::string>& comments = {});

/// Covariance file, readable as a correlated dispersion (optimize/dispersion.h
/// covariance_file): '#' comment lines (what made it; the mean and σ of each path), a
/// header line of the P paths, then P rows of P numbers, C_ij in SI units (rad for angles).
/// @pre result.covariance_ok
void WriteCovarianceCsv(const CalibrationResult& result, std::ostream& out,
                        const std::vector<std::string>& comments = {});

/// The calibrated scenario as overrides "PATH=VALUE" (17 significant digits). `unit_of`
/// gives the unit to write after the SI value (e.g. "rad" for an angle, whose bare numbers
/// a scenario reads as degrees); empty: a bare (SI) number.
std::vector<std::string> CalibratedOverrides(
    const CalibrationResult& result,
    const std::function<std::string(const std::string& path)>& unit_of = nullptr);

/// A human-readable report: estimates ± σ, correlations, identifiability, fit statistics.
std::string FormatReport(const CalibrationResult& result);

}  // namespace sepsim::optimize
