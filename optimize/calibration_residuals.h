// The calibration's residuals for Ceres: each data set as a source of normalized residuals
// r(x) and their Jacobian, a cache that serves all of a source's scalar residual blocks from
// one simulation, the cost functions and the robust losses. Used by optimize/calibrate.cc.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <ceres/ceres.h>

#include "optimize/calibrate.h"

namespace sepsim::optimize::internal {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A data set as normalized residuals r(x) of all P unknowns, with the columns it depends on.
class ResidualSource {
 public:
  virtual ~ResidualSource() = default;
  virtual int NumResiduals() const = 0;
  virtual std::string Name() const = 0;
  /// Residuals at x (all P unknowns). @throws SimulationError.
  virtual Eigen::VectorXd Values(const Eigen::VectorXd& x, long* runs) const = 0;
  /// Residuals and the M × P Jacobian at x; `reference` = Values(x) when known.
  virtual void Jacobian(const Eigen::VectorXd& x, const Eigen::VectorXd* reference,
                        Eigen::VectorXd* r, RowMajorMatrix* J, long* runs, long* passes) const = 0;
};

/// A captive trajectory's residuals: the simulated channels at the data times.
/// @throws std::runtime_error naming a channel the scenario does not output
std::unique_ptr<ResidualSource> MakeCaptiveSource(const CaptiveTrajectoryData& d,
                                                  const std::vector<std::string>& all_paths,
                                                  const std::vector<int>& columns,
                                                  const SolverSettings& settings);

/// A traverse's residuals: the interference model's increments at the placements.
std::unique_ptr<ResidualSource> MakeTraverseSource(const TraverseData& d,
                                                   const std::vector<std::string>& all_paths,
                                                   const std::vector<int>& columns);

/// One source's residuals and Jacobian at the last x Ceres asked for. Ceres evaluates every
/// residual block at the same x in turn (num_threads = 1), so one simulation serves all of a
/// data set's scalar residual blocks; a Jacobian request at an x whose values are cached
/// checks the Jet values against them at no extra cost.
class CachedSource {
 public:
  CachedSource(std::unique_ptr<ResidualSource> source, int P) : source_(std::move(source)), P_(P) {}

  const ResidualSource& source() const { return *source_; }

  /// Residuals (and the row-major M × P Jacobian) at x. False when the evaluation failed
  /// (a failed or too-short simulation: Ceres then shrinks its trust region).
  bool Get(const double* x, bool jacobian, const double** r, const double** J);

  /// Values at x, seeding the cache; exceptions propagate (used for the start point).
  Eigen::VectorXd Seed(const Eigen::VectorXd& x);

  const std::string& fatal_error() const { return fatal_error_; }
  const std::string& last_error() const { return last_error_; }
  long runs() const { return runs_; }
  long passes() const { return passes_; }
  long jacobians() const { return jacobians_; }

 private:
  std::unique_ptr<ResidualSource> source_;
  int P_;
  std::mutex mutex_;
  bool has_values_ = false, has_jacobian_ = false;
  Eigen::VectorXd x_values_, x_jacobian_, values_, jacobian_values_;
  RowMajorMatrix jacobian_;
  long runs_ = 0, passes_ = 0, jacobians_ = 0;
  std::string last_error_, fatal_error_;
};

/// Residual m of a cached source: 1 residual, one parameter block of all P unknowns.
class ScalarResidual final : public ceres::CostFunction {
 public:
  ScalarResidual(CachedSource* source, int m, int P) : source_(source), m_(m), P_(P) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(P);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  CachedSource* source_;
  int m_, P_;
};

/// Prior (x_j − μ)/σ.
class PriorResidual final : public ceres::CostFunction {
 public:
  PriorResidual(int j, int P, const Prior& prior) : j_(j), P_(P), prior_(prior) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(P);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  int j_, P_;
  Prior prior_;
};

/// The Ceres loss of a data set (nullptr: plain least squares); Ceres owns it.
ceres::LossFunction* MakeLoss(const RobustLoss& loss);

}  // namespace sepsim::optimize::internal
