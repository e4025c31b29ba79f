#include "optimize/calibrate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iomanip>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>

#include <Eigen/SVD>
#include <ceres/ceres.h>
#include <ceres/covariance.h>

#include "io/text.h"
#include "io/units.h"
#include "optimize/elapsed.h"
#include "sim/dynamics/multibody_system.h"

namespace sepsim::optimize {

namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::string Signed(double v) { return (v >= 0 ? "+" : "") + io::Num(v, 3); }

// ---------------------------------------------------------------------------------------
// Captive trajectories: simulated channels at the data times.

// Channel values at the data times (cubic Lagrange in the event segment holding each time),
// written as normalized residuals (measured − simulated)/σ into out[row·C + c].
template <typename T>
void CaptiveResidualValues(const CaptiveTrajectoryData& d, const std::vector<int>& channel,
                           const sim::SimulationResult<T>& result, T* out) {
  const auto& s = result.trajectory.samples;
  const int n = static_cast<int>(s.size());
  if (n == 0) throw SimulationError(d.file + ": the simulation wrote no samples");
  std::vector<double> tv(n);
  for (int k = 0; k < n; ++k) tv[k] = ValueOf(s[k][0]);
  // Segments between events: a repeated time is an event's before/after pair.
  std::vector<int> start{0};
  for (int k = 1; k < n; ++k)
    if (tv[k] <= tv[k - 1]) start.push_back(k);
  const int segments = static_cast<int>(start.size());
  auto segment_end = [&](int g) { return g + 1 < segments ? start[g + 1] - 1 : n - 1; };
  const int rows = static_cast<int>(d.times.size()), C = static_cast<int>(channel.size());
  for (int i = 0; i < rows; ++i) {
    const double td = d.times[i];
    const double eps = 1e-9 * std::max(1.0, std::abs(td));
    int g = -1;
    for (int k = segments - 1; k >= 0; --k)
      if (tv[start[k]] <= td + eps) {
        g = k;
        break;
      }
    // At an event time the data's first row of a repeated pair is "before" the event.
    const bool before = i + 1 < rows && d.times[i + 1] == td && (i == 0 || d.times[i - 1] != td);
    if (g > 0 && before && std::abs(tv[start[g]] - td) <= eps) --g;
    if (g < 0 || td > tv[segment_end(g)] + eps) {
      std::ostringstream msg;
      msg << d.file << ":" << d.lines[i] << ": data time " << td << " s is outside the simulated "
          << "interval [" << tv[0] << ", " << tv[n - 1] << "] s of scenario '" << d.problem.name
          << "'";
      if (!result.integration.events.empty())
        msg << " (stopped by event '" << result.integration.events.back().name << "')";
      throw SimulationError(msg.str());
    }
    const int a = start[g], b = segment_end(g);
    int lo = a, hi = b;
    if (b - a + 1 > 4) {
      // j: last node with tv[j] ≤ td (within [a, b − 1]); window j − 1 … j + 2, clamped.
      const int j = std::clamp(
          static_cast<int>(std::upper_bound(tv.begin() + a, tv.begin() + b + 1, td) - tv.begin()) - 1,
          a, b - 1);
      lo = std::clamp(j - 1, a, b - 3);
      hi = lo + 3;
    }
    const T t(td);
    for (int c = 0; c < C; ++c) out[i * C + c] = T(0.0);
    for (int k = lo; k <= hi; ++k) {
      T w(1.0);
      for (int m = lo; m <= hi; ++m)
        if (m != k) w *= (t - s[m][0]) / (s[k][0] - s[m][0]);
      for (int c = 0; c < C; ++c) out[i * C + c] += w * s[k][channel[c]];
    }
    for (int c = 0; c < C; ++c)
      out[i * C + c] = (d.measured(i, c) - out[i * C + c]) * (1.0 / d.sigma[c]);
  }
}

struct CaptiveResidualFunctor {
  const CaptiveTrajectoryData* data;
  std::vector<int> channel;
  template <typename T>
  void operator()(const sim::SimulationResult<T>& r, T* out) const {
    CaptiveResidualValues(*data, channel, r, out);
  }
};

std::vector<std::string> ChannelNames(const sim::Problem& problem) {
  const sim::Model<double> model = sim::BuildModel(problem, sim::Parameters<double>());
  std::vector<std::string> names;
  for (const sim::Channel& c : sim::ModelChannels(model)) names.push_back(c.name);
  return names;
}

// The run's output interval (see the header: data grid, or a quarter of the spacing).
double ChooseOutputInterval(const CaptiveTrajectoryData& d) {
  if (d.output_interval > 0.0) return d.output_interval;
  const double t0 = d.problem.start_time;
  auto on_grid = [&](double dt) {
    for (int i = 0; i < d.times.size(); ++i) {
      const double q = (d.times[i] - t0) / dt;
      if (std::abs(q - std::round(q)) > 1e-6) return false;
    }
    return true;
  };
  if (d.problem.output.interval > 0.0 && on_grid(d.problem.output.interval))
    return d.problem.output.interval;
  double spacing = std::numeric_limits<double>::infinity();
  for (int i = 1; i < d.times.size(); ++i) {
    const double dt = d.times[i] - d.times[i - 1];
    if (dt > 1e-9) spacing = std::min(spacing, dt);
  }
  if (!std::isfinite(spacing)) return d.problem.output.interval;
  return on_grid(spacing) ? spacing : spacing / 4.0;
}

// ---------------------------------------------------------------------------------------
// Residual sources: a data set as normalized residuals r(x) of all P unknowns, with the
// columns it depends on.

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

class CaptiveSource final : public ResidualSource {
 public:
  CaptiveSource(const CaptiveTrajectoryData& d, const std::vector<std::string>& all_paths,
                const std::vector<int>& columns, const SolverSettings& settings)
      : data_(d), columns_(columns), P_(static_cast<int>(all_paths.size())), settings_(settings) {
    sim::Problem problem = d.problem;
    problem.output.interval = ChooseOutputInterval(d);
    const std::vector<std::string> names = ChannelNames(problem);
    CaptiveResidualFunctor f{&data_, {}};
    for (const std::string& c : d.channels) {
      const auto it = std::find(names.begin(), names.end(), c);
      if (it == names.end()) {
        std::string msg = d.file + ": channel '" + c + "' is not an output of scenario '" +
                          problem.name + "'";
        const std::string s = io::ClosestMatch(c, names);
        if (!s.empty()) msg += " (did you mean '" + s + "'?)";
        throw std::runtime_error(msg);
      }
      f.channel.push_back(static_cast<int>(it - names.begin()));
    }
    std::vector<std::string> paths;
    for (int j : columns) paths.push_back(all_paths[j]);
    const int M = static_cast<int>(d.times.size() * d.channels.size());
    driver_ = std::make_unique<GradientDriver>(std::move(problem), paths,
                                               MakeSimulationFunction(M, f),
                                               "data set '" + d.name + "' (" + d.file + ")");
  }
  int NumResiduals() const override { return driver_->NumOutputs(); }
  std::string Name() const override { return data_.name; }
  Eigen::VectorXd Values(const Eigen::VectorXd& x, long* runs) const override {
    ++*runs;
    return driver_->Values(Local(x));
  }
  void Jacobian(const Eigen::VectorXd& x, const Eigen::VectorXd* reference, Eigen::VectorXd* r,
                RowMajorMatrix* J, long* runs, long* passes) const override {
    GradientOptions o;
    o.method = settings_.derivatives;
    o.relative_step = settings_.central_difference_step;
    o.absolute_step = 1e-6;
    // The value check is done here, not by the driver: the outputs are residuals
    // (y_measured − y_simulated)/σ, which cancel to O(1) near the fit, so the driver's
    // relative test would flag the last-bit differences between Jet and double arithmetic
    // (Ceres' Jet division multiplies by the reciprocal) amplified by |y|/σ ≈ 1e4. Here the
    // floor of the denominator is 1e-3·max|y_measured|/σ: rounding (≈1e-16·|y|/σ) passes,
    // a run that took other steps (≈ rtol·|y|/σ) still fails.
    o.check_values = false;
    const GradientResult g = driver_->Evaluate(Local(x), o, nullptr);
    *runs += g.double_runs;
    *passes += g.jet_passes;
    if (settings_.check_values && settings_.derivatives == DerivativeMethod::kJet) {
      Eigen::VectorXd ref;
      if (reference) {
        ref = *reference;
      } else {
        ref = driver_->Values(Local(x));
        ++*runs;
      }
      double scale = 0.0;
      for (int c = 0; c < data_.measured.cols(); ++c)
        scale = std::max(scale, data_.measured.col(c).cwiseAbs().maxCoeff() / data_.sigma[c]);
      // Allowed: |Δr| ≤ 1e-6 · 1e-3 max|y|/σ, i.e. simulated values within 1e-9 of their
      // scale (≈ 10 rtol): a rounding difference can flip one accept/reject decision of the
      // step control and shift the solution by ≈ rtol; a derivative-dependent branch moves
      // it by far more.
      const double floor = std::max(1e-3 * scale, 1e-3 * ref.cwiseAbs().maxCoeff());
      for (int m = 0; m < ref.size(); ++m) {
        const double d = std::abs(g.values[m] - ref[m]) / std::max(std::abs(ref[m]), floor);
        if (!(d <= 1e-6)) {
          std::ostringstream msg;
          msg.precision(17);
          msg << "data set '" << data_.name << "': residual " << m << " from the Jet run is " << g.values[m]
              << " but the double run gives " << ref[m] << " (difference " << d
              << " of the residual scale): the Jet run did not follow the double run's steps";
          throw std::logic_error(msg.str());
        }
      }
    }
    *r = g.values;
    J->setZero(g.values.size(), P_);
    for (size_t k = 0; k < columns_.size(); ++k) J->col(columns_[k]) = g.jacobian.col(k);
  }

 private:
  Eigen::VectorXd Local(const Eigen::VectorXd& x) const {
    Eigen::VectorXd p(columns_.size());
    for (size_t k = 0; k < columns_.size(); ++k) p[k] = x[columns_[k]];
    return p;
  }
  const CaptiveTrajectoryData& data_;
  std::vector<int> columns_;
  int P_;
  SolverSettings settings_;
  std::unique_ptr<GradientDriver> driver_;
};

class TraverseSource final : public ResidualSource {
 public:
  TraverseSource(const TraverseData& d, const std::vector<std::string>& all_paths,
                 const std::vector<int>& columns)
      : data_(d), paths_(all_paths), columns_(columns) {}
  int NumResiduals() const override {
    return static_cast<int>(data_.points.size() * data_.channels.size());
  }
  std::string Name() const override { return data_.name; }
  Eigen::VectorXd Values(const Eigen::VectorXd& x, long*) const override {
    sim::Parameters<double> u;
    for (int j : columns_) u.Set(paths_[j], x[j]);
    Eigen::VectorXd r(NumResiduals());
    const int C = static_cast<int>(data_.channels.size());
    for (size_t i = 0; i < data_.points.size(); ++i)
      for (int c = 0; c < C; ++c) {
        const double m = data_.model->Increment(data_.channels[c], data_.points[i], u);
        r[i * C + c] = (data_.measured(i, c) - m) / data_.sigma[c];
      }
    return r;
  }
  void Jacobian(const Eigen::VectorXd& x, const Eigen::VectorXd*, Eigen::VectorXd* r,
                RowMajorMatrix* J, long*, long*) const override {
    const int M = NumResiduals(), C = static_cast<int>(data_.channels.size());
    const int n = static_cast<int>(columns_.size());
    r->resize(M);
    J->setZero(M, static_cast<int>(paths_.size()));
    const int passes = std::max(1, (n + kJetSize - 1) / kJetSize);
    for (int k = 0; k < passes; ++k) {
      sim::Parameters<Jet8> u;
      for (int l = 0; l < n; ++l) {
        Jet8 v(x[columns_[l]]);
        const int slot = l - k * kJetSize;
        if (slot >= 0 && slot < kJetSize) v.v[slot] = 1.0;
        u.Set(paths_[columns_[l]], v);
      }
      for (size_t i = 0; i < data_.points.size(); ++i)
        for (int c = 0; c < C; ++c) {
          const Jet8 m = data_.model->Increment(data_.channels[c], data_.points[i], u);
          const int row = static_cast<int>(i) * C + c;
          if (k == 0) (*r)[row] = (data_.measured(i, c) - m.a) / data_.sigma[c];
          for (int slot = 0; slot < kJetSize; ++slot) {
            const int l = k * kJetSize + slot;
            if (l < n) (*J)(row, columns_[l]) = -m.v[slot] / data_.sigma[c];
          }
        }
    }
  }

 private:
  const TraverseData& data_;
  std::vector<std::string> paths_;
  std::vector<int> columns_;
};

// One source's residuals and Jacobian at the last x Ceres asked for. Ceres evaluates every
// residual block at the same x in turn (num_threads = 1), so one simulation serves all of a
// data set's scalar residual blocks; a Jacobian request at an x whose values are cached
// checks the Jet values against them at no extra cost.
class CachedSource {
 public:
  CachedSource(std::unique_ptr<ResidualSource> source, int P) : source_(std::move(source)), P_(P) {}

  const ResidualSource& source() const { return *source_; }

  /// Residuals (and the row-major M × P Jacobian) at x. False when the evaluation failed
  /// (a failed or too-short simulation: Ceres then shrinks its trust region).
  bool Get(const double* x, bool jacobian, const double** r, const double** J) {
    std::lock_guard<std::mutex> lock(mutex_);
    const Eigen::Map<const Eigen::VectorXd> xv(x, P_);
    try {
      const bool values_here = has_values_ && xv == x_values_;
      const bool jacobian_here = has_jacobian_ && xv == x_jacobian_;
      if (jacobian) {
        if (!jacobian_here) {
          source_->Jacobian(xv, values_here ? &values_ : nullptr, &jacobian_values_, &jacobian_, &runs_,
                            &passes_);
          ++jacobians_;
          x_jacobian_ = xv;
          has_jacobian_ = true;
        }
        *J = jacobian_.data();
        *r = jacobian_values_.data();  // the values of the Jacobian's point, not of a later candidate
        return true;
      }
      if (jacobian_here) {
        *r = jacobian_values_.data();
        return true;
      }
      if (!values_here) {
        values_ = source_->Values(xv, &runs_);
        x_values_ = xv;
        has_values_ = true;
      }
      *r = values_.data();
      return true;
    } catch (const SimulationError& e) {
      last_error_ = e.what();
      has_values_ = has_jacobian_ = false;
      return false;
    } catch (const std::exception& e) {  // a bug (value check) or a model error: stop
      fatal_error_ = e.what();
      has_values_ = has_jacobian_ = false;
      return false;
    }
  }

  /// Values at x, seeding the cache; exceptions propagate (used for the start point).
  Eigen::VectorXd Seed(const Eigen::VectorXd& x) {
    values_ = source_->Values(x, &runs_);
    x_values_ = x;
    has_values_ = true;
    has_jacobian_ = false;
    return values_;
  }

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

// Residual m of a cached source: 1 residual, one parameter block of all P unknowns.
class ScalarResidual final : public ceres::CostFunction {
 public:
  ScalarResidual(CachedSource* source, int m, int P) : source_(source), m_(m), P_(P) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(P);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    const double *r = nullptr, *J = nullptr;
    if (!source_->Get(parameters[0], want_jacobian, &r, &J)) return false;
    residuals[0] = r[m_];
    if (want_jacobian) std::copy(J + static_cast<long>(m_) * P_, J + static_cast<long>(m_ + 1) * P_, jacobians[0]);
    return true;
  }

 private:
  CachedSource* source_;
  int m_, P_;
};

// Prior (x_j − μ)/σ.
class PriorResidual final : public ceres::CostFunction {
 public:
  PriorResidual(int j, int P, const Prior& prior) : j_(j), P_(P), prior_(prior) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(P);
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = (parameters[0][j_] - prior_.value) / prior_.sigma;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      std::fill(jacobians[0], jacobians[0] + P_, 0.0);
      jacobians[0][j_] = 1.0 / prior_.sigma;
    }
    return true;
  }

 private:
  int j_, P_;
  Prior prior_;
};

ceres::LossFunction* MakeLoss(const RobustLoss& loss) {
  switch (loss.kind) {
    case RobustLoss::Kind::kHuber: return new ceres::HuberLoss(loss.scale);
    case RobustLoss::Kind::kCauchy: return new ceres::CauchyLoss(loss.scale);
    case RobustLoss::Kind::kNone: break;
  }
  return nullptr;
}

std::string UnknownWhere(const Unknown& u) {
  return (u.origin.empty() ? std::string("unknown") : u.origin + ": unknown") + " '" + UnknownLabel(u) + "'";
}

// Whether unknown u applies to a data set of scenario key `scenario`.
bool AppliesTo(const Unknown& u, const std::string& scenario) {
  return u.scenario.empty() || u.scenario == scenario;
}

// Null directions of the column-scaled Jacobian, as messages naming the unknowns.
std::vector<std::string> Unidentifiable(const Eigen::MatrixXd& J, const std::vector<Unknown>& unknowns,
                                        const Eigen::VectorXd& x, double tolerance) {
  std::vector<std::string> messages;
  const int P = static_cast<int>(J.cols());
  Eigen::VectorXd norm = J.colwise().norm().transpose();
  const double max_norm = norm.size() ? norm.maxCoeff() : 0.0;
  std::vector<int> live;
  for (int j = 0; j < P; ++j) {
    if (!(norm[j] > 1e-300) || norm[j] < 1e-14 * max_norm) {
      messages.push_back("the data cannot determine '" + UnknownLabel(unknowns[j]) +
                         "': no residual depends on it (zero Jacobian column at the estimate)");
    } else {
      live.push_back(j);
    }
  }
  if (live.empty()) return messages;
  Eigen::MatrixXd Js(J.rows(), live.size());
  for (size_t k = 0; k < live.size(); ++k) Js.col(k) = J.col(live[k]) / norm[live[k]];
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Js, Eigen::ComputeFullV);
  const Eigen::VectorXd& s = svd.singularValues();
  const int n = static_cast<int>(live.size());
  for (int k = 0; k < n; ++k) {
    const double sk = k < s.size() ? s[k] : 0.0;
    if (sk >= tolerance * s[0]) continue;
    const Eigen::VectorXd v = svd.matrixV().col(k);
    // Direction in the unknowns' own units: δx_j = v_j / |J_j|.
    Eigen::VectorXd dx(n), rel(n);
    for (int l = 0; l < n; ++l) {
      dx[l] = v[l] / norm[live[l]];
      const double xv = std::abs(x[live[l]]);
      rel[l] = xv > 0 ? dx[l] / xv : 0.0;
    }
    const double vmax = v.cwiseAbs().maxCoeff();
    std::vector<int> involved;
    for (int l = 0; l < n; ++l)
      if (std::abs(v[l]) >= 0.05 * vmax) involved.push_back(l);
    const double dmax = [&] {
      double m = 0;
      for (int l : involved) m = std::max(m, std::abs(dx[l]));
      return m;
    }();
    const double rmax = [&] {
      double m = 0;
      for (int l : involved) m = std::max(m, std::abs(rel[l]));
      return m;
    }();
    std::ostringstream msg;
    msg << "the data cannot separate ";
    for (size_t i = 0; i < involved.size(); ++i)
      msg << (i ? (i + 1 == involved.size() ? " and " : ", ") : "") << "'"
          << UnknownLabel(unknowns[live[involved[i]]]) << "'";
    msg << ": changing them in the ratio ";
    for (size_t i = 0; i < involved.size(); ++i)
      msg << (i ? " : " : "") << Signed(dx[involved[i]] / dmax);
    msg << " (SI units";
    if (rmax > 0) {
      msg << "; relative changes ";
      for (size_t i = 0; i < involved.size(); ++i)
        msg << (i ? " : " : "") << Signed(rel[involved[i]] / rmax);
    }
    msg << ") leaves every residual unchanged (singular value " << io::Num(sk / s[0], 2)
        << " of the largest, column-scaled Jacobian; tolerance " << io::Num(tolerance, 2)
        << "). Fix one of them, give one a prior, or add data that moves them differently.";
    messages.push_back(msg.str());
  }
  return messages;
}

}  // namespace

std::string UnknownLabel(const Unknown& u) { return u.scenario.empty() ? u.path : u.scenario + ":" + u.path; }

// ---------------------------------------------------------------------------------------
// The calibration.

namespace {

// Validated unknowns and the columns (unknowns) each data set depends on.
struct PreparedStudy {
  std::vector<std::string> paths;
  Eigen::VectorXd x0;
  std::vector<std::vector<int>> captive_columns, traverse_columns;
};

PreparedStudy Prepare(const CalibrationStudy& study, const std::string& where) {
  PreparedStudy prep;
  const int P = static_cast<int>(study.unknowns.size());
  if (P == 0) throw std::invalid_argument(where + ": no unknowns");
  if (study.captive.empty() && study.traverse.empty())
    throw std::invalid_argument(where + ": no data sets");
  std::vector<std::string>& paths = prep.paths;
  Eigen::VectorXd& x0 = prep.x0;
  x0.resize(P);
  std::ostringstream errors;
  int n_errors = 0;
  auto error = [&](const std::string& m) { errors << (n_errors++ ? "\n" : "") << m; };
  for (int j = 0; j < P; ++j) {
    const Unknown& u = study.unknowns[j];
    paths.push_back(u.path);
    x0[j] = u.initial;
    for (int k = 0; k < j; ++k) {
      const Unknown& o = study.unknowns[k];
      if (o.path == u.path && (o.scenario.empty() || u.scenario.empty() || o.scenario == u.scenario))
        error(UnknownWhere(u) + " is declared twice" +
              (o.scenario == u.scenario ? "" : " (once for every scenario, once for '" +
                                                   (o.scenario.empty() ? u.scenario : o.scenario) + "')"));
    }
    if (!std::isfinite(u.initial)) error(UnknownWhere(u) + ": the initial value is not finite");
    if (u.lower && u.upper && !(*u.lower < *u.upper))
      error(UnknownWhere(u) + ": lower bound " + io::Num(*u.lower, 12) + " is not below the upper bound " +
            io::Num(*u.upper, 12));
    else if ((u.lower && u.initial < *u.lower) || (u.upper && u.initial > *u.upper))
      error(UnknownWhere(u) + ": the initial value " + io::Num(u.initial, 12) + " is outside its bounds [" +
            (u.lower ? io::Num(*u.lower, 12) : "-inf") + ", " + (u.upper ? io::Num(*u.upper, 12) : "+inf") + "]");
    if (u.prior && !(u.prior->sigma > 0.0 && std::isfinite(u.prior->sigma) && std::isfinite(u.prior->value)))
      error(UnknownWhere(u) + ": the prior needs a finite value and a positive, finite sigma");
  }

  // Which unknowns each data set depends on (the paths its model reads).
  std::map<std::string, double> all_known;
  std::vector<std::vector<int>>& captive_columns = prep.captive_columns;
  std::vector<std::vector<int>>& traverse_columns = prep.traverse_columns;
  captive_columns.resize(study.captive.size());
  traverse_columns.resize(study.traverse.size());
  std::vector<bool> used(P, false);
  for (size_t s = 0; s < study.captive.size(); ++s) {
    const CaptiveTrajectoryData& d = study.captive[s];
    std::map<std::string, double> known;
    try {
      known = KnownParameters(d.problem);
    } catch (const std::exception& e) {
      throw std::invalid_argument("data set '" + d.name + "' (" + d.file + "): scenario '" +
                                  d.problem.name + "' cannot be built: " + e.what());
    }
    all_known.insert(known.begin(), known.end());
    for (int j = 0; j < P; ++j)
      if (known.count(paths[j]) && AppliesTo(study.unknowns[j], d.scenario)) {
        captive_columns[s].push_back(j);
        used[j] = true;
      }
  }
  for (size_t s = 0; s < study.traverse.size(); ++s) {
    const TraverseData& d = study.traverse[s];
    if (!d.model) throw std::invalid_argument("data set '" + d.name + "': no traverse model");
    sim::Parameters<double> u;
    for (int j = 0; j < P; ++j)
      if (AppliesTo(study.unknowns[j], d.scenario)) u.Set(paths[j], x0[j]);
    for (const TraversePoint& p : d.points)
      for (const std::string& c : d.channels) d.model->Increment(c, p, u);
    all_known.insert(u.Known().begin(), u.Known().end());
    const std::vector<std::string> unused = u.Unused();
    for (int j = 0; j < P; ++j)
      if (AppliesTo(study.unknowns[j], d.scenario) &&
          std::find(unused.begin(), unused.end(), paths[j]) == unused.end()) {
        traverse_columns[s].push_back(j);
        used[j] = true;
      }
  }
  for (int j = 0; j < P; ++j) {
    if (used[j]) continue;
    const std::string& key = study.unknowns[j].scenario;
    if (!key.empty()) {
      bool any = false;
      for (const auto& d : study.captive) any |= d.scenario == key;
      for (const auto& d : study.traverse) any |= d.scenario == key;
      if (!any) {
        error(UnknownWhere(study.unknowns[j]) + ": no data set belongs to scenario '" + key + "'");
        continue;
      }
    }
    std::string m = UnknownWhere(study.unknowns[j]) + ": no data set's model reads this path" +
                    (key.empty() ? "" : " in scenario '" + key + "'");
    const std::string s = SuggestParameterPath(all_known, paths[j]);
    m += s.empty() ? " (`sepsim params SCENARIO` lists the known paths)" : " (did you mean '" + s + "'?)";
    error(m);
  }
  if (n_errors) throw std::invalid_argument(errors.str());

  return prep;
}

std::vector<std::unique_ptr<CachedSource>> MakeSources(const CalibrationStudy& study,
                                                       const PreparedStudy& prep,
                                                       std::vector<const RobustLoss*>* losses) {
  const int P = static_cast<int>(prep.paths.size());
  std::vector<std::unique_ptr<CachedSource>> sources;
  for (size_t s = 0; s < study.captive.size(); ++s) {
    sources.push_back(std::make_unique<CachedSource>(
        std::make_unique<CaptiveSource>(study.captive[s], prep.paths, prep.captive_columns[s], study.solver), P));
    if (losses) losses->push_back(&study.captive[s].loss);
  }
  for (size_t s = 0; s < study.traverse.size(); ++s) {
    sources.push_back(std::make_unique<CachedSource>(
        std::make_unique<TraverseSource>(study.traverse[s], prep.paths, prep.traverse_columns[s]), P));
    if (losses) losses->push_back(&study.traverse[s].loss);
  }
  return sources;
}

}  // namespace

void EvaluateStudy(const CalibrationStudy& study, const Eigen::VectorXd& x, DerivativeMethod method,
                   Eigen::VectorXd* r, Eigen::MatrixXd* J) {
  const std::string where = study.name.empty() ? "calibration" : "calibration '" + study.name + "'";
  const PreparedStudy prep = Prepare(study, where);
  const int P = static_cast<int>(prep.paths.size());
  if (x.size() != P) throw std::invalid_argument(where + ": EvaluateStudy needs " + std::to_string(P) + " values");
  SolverSettings settings = study.solver;
  settings.derivatives = method;
  std::vector<Eigen::VectorXd> rs;
  std::vector<RowMajorMatrix> Js;
  int M = 0;
  for (size_t s = 0; s < study.captive.size(); ++s) {
    CaptiveSource src(study.captive[s], prep.paths, prep.captive_columns[s], settings);
    Eigen::VectorXd ri;
    RowMajorMatrix Ji;
    long runs = 0, passes = 0;
    src.Jacobian(x, nullptr, &ri, &Ji, &runs, &passes);
    M += static_cast<int>(ri.size());
    rs.push_back(ri);
    Js.push_back(Ji);
  }
  for (size_t s = 0; s < study.traverse.size(); ++s) {
    TraverseSource src(study.traverse[s], prep.paths, prep.traverse_columns[s]);
    Eigen::VectorXd ri;
    RowMajorMatrix Ji;
    long runs = 0, passes = 0;
    if (method == DerivativeMethod::kJet) {
      src.Jacobian(x, nullptr, &ri, &Ji, &runs, &passes);
    } else {  // central differences of the double model, h = 1e-6 (|x_j| + 1)
      ri = src.Values(x, &runs);
      Ji.resize(ri.size(), P);
      for (int j = 0; j < P; ++j) {
        const double h = 1e-6 * (std::abs(x[j]) + 1.0);
        Eigen::VectorXd xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        Ji.col(j) = (src.Values(xp, &runs) - src.Values(xm, &runs)) / (2.0 * h);
      }
    }
    M += static_cast<int>(ri.size());
    rs.push_back(ri);
    Js.push_back(Ji);
  }
  int priors = 0;
  for (const Unknown& u : study.unknowns) priors += u.prior ? 1 : 0;
  r->resize(M + priors);
  J->setZero(M + priors, P);
  int row = 0;
  for (size_t k = 0; k < rs.size(); ++k) {
    r->segment(row, rs[k].size()) = rs[k];
    J->middleRows(row, rs[k].size()) = Js[k];
    row += static_cast<int>(rs[k].size());
  }
  for (int j = 0; j < P; ++j) {
    const Unknown& u = study.unknowns[j];
    if (!u.prior) continue;
    (*r)[row] = (x[j] - u.prior->value) / u.prior->sigma;
    (*J)(row, j) = 1.0 / u.prior->sigma;
    ++row;
  }
}

namespace {

// The residual blocks (data sets, then priors) and the bounds of the unknowns x (P of them).
// @return the number of residuals
int AddResidualBlocks(const CalibrationStudy& study,
                      const std::vector<std::unique_ptr<CachedSource>>& sources,
                      const std::vector<const RobustLoss*>& losses, double* x,
                      ceres::Problem* problem) {
  const int P = static_cast<int>(study.unknowns.size());
  int num_residuals = 0;
  for (size_t s = 0; s < sources.size(); ++s) {
    const int M = sources[s]->source().NumResiduals();
    ceres::LossFunction* loss = MakeLoss(*losses[s]);  // one per data set; Ceres deletes it once
    for (int m = 0; m < M; ++m)
      problem->AddResidualBlock(new ScalarResidual(sources[s].get(), m, P), loss, x);
    num_residuals += M;
  }
  for (int j = 0; j < P; ++j) {
    const Unknown& u = study.unknowns[j];
    if (u.prior) {
      problem->AddResidualBlock(new PriorResidual(j, P, *u.prior), nullptr, x);
      ++num_residuals;
    }
  }
  for (int j = 0; j < P; ++j) {
    if (study.unknowns[j].lower) problem->SetParameterLowerBound(x, j, *study.unknowns[j].lower);
    if (study.unknowns[j].upper) problem->SetParameterUpperBound(x, j, *study.unknowns[j].upper);
  }
  return num_residuals;
}

ceres::Solver::Options SolverOptions(const SolverSettings& solver) {
  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type =
      solver.strategy == SolverSettings::Strategy::kDogleg ? ceres::DOGLEG : ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = solver.max_iterations;
  options.function_tolerance = solver.function_tolerance;
  options.gradient_tolerance = solver.gradient_tolerance;
  options.parameter_tolerance = solver.parameter_tolerance;
  options.num_threads = 1;  // the caches assume one evaluation at a time
  options.minimizer_progress_to_stdout = solver.log_progress;
  options.logging_type = solver.log_progress ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  return options;
}

// Residuals and Jacobian at the estimate x (cached from Ceres' last Jacobian when it is
// there), data sets then priors; r_final: each data set's residuals.
void EvaluateAtEstimate(const CalibrationStudy& study,
                        const std::vector<std::unique_ptr<CachedSource>>& sources,
                        const std::vector<double>& x, const std::string& where,
                        Eigen::MatrixXd* J, Eigen::VectorXd* r,
                        std::vector<Eigen::VectorXd>* r_final) {
  const int P = static_cast<int>(study.unknowns.size());
  int row = 0;
  for (auto& s : sources) {
    const double *rv = nullptr, *Jv = nullptr;
    if (!s->Get(x.data(), true, &rv, &Jv)) {
      throw std::runtime_error(where + ": data set '" + s->source().Name() +
                               "' cannot be evaluated at the estimate: " +
                               (s->fatal_error().empty() ? s->last_error() : s->fatal_error()));
    }
    const int M = s->source().NumResiduals();
    r->segment(row, M) = Eigen::Map<const Eigen::VectorXd>(rv, M);
    J->middleRows(row, M) = Eigen::Map<const RowMajorMatrix>(Jv, M, P);
    r_final->emplace_back(r->segment(row, M));
    row += M;
  }
  for (int j = 0; j < P; ++j) {
    const Unknown& u = study.unknowns[j];
    if (!u.prior) continue;
    J->row(row).setZero();
    (*J)(row, j) = 1.0 / u.prior->sigma;
    (*r)[row] = (x[j] - u.prior->value) / u.prior->sigma;
    ++row;
  }
}

// Fit statistics per data set and channel; model values before and after.
void AddFits(const CalibrationStudy& study, const std::vector<Eigen::VectorXd>& r_initial,
             const std::vector<Eigen::VectorXd>& r_final, CalibrationResult* result) {
  const size_t sets = study.captive.size() + study.traverse.size();
  for (size_t s = 0; s < sets; ++s) {
    const bool captive = s < study.captive.size();
    const std::string& name = captive ? study.captive[s].name : study.traverse[s - study.captive.size()].name;
    const std::vector<std::string>& channels =
        captive ? study.captive[s].channels : study.traverse[s - study.captive.size()].channels;
    const Eigen::MatrixXd& measured =
        captive ? study.captive[s].measured : study.traverse[s - study.captive.size()].measured;
    const Eigen::VectorXd& sigma =
        captive ? study.captive[s].sigma : study.traverse[s - study.captive.size()].sigma;
    const int rows = static_cast<int>(measured.rows()), C = static_cast<int>(channels.size());
    DataSetFit fit;
    fit.name = name;
    fit.file = captive ? study.captive[s].file : study.traverse[s - study.captive.size()].file;
    fit.captive = captive;
    fit.channels = channels;
    if (captive) fit.times = study.captive[s].times;
    fit.measured = measured;
    fit.initial.resize(rows, C);
    fit.fitted.resize(rows, C);
    for (int c = 0; c < C; ++c) {
      ChannelFit cf;
      cf.data_set = name;
      cf.channel = channels[c];
      cf.count = rows;
      cf.sigma = sigma[c];
      double s0 = 0, s1 = 0;
      for (int i = 0; i < rows; ++i) {
        const double e0 = r_initial[s][i * C + c] * sigma[c], e1 = r_final[s][i * C + c] * sigma[c];
        fit.initial(i, c) = measured(i, c) - e0;
        fit.fitted(i, c) = measured(i, c) - e1;
        s0 += e0 * e0;
        s1 += e1 * e1;
      }
      cf.rms_initial = std::sqrt(s0 / rows);
      cf.rms = std::sqrt(s1 / rows);
      result->channels.push_back(cf);
    }
    result->data_sets.push_back(std::move(fit));
  }
}

// Identifiability, then the covariance and correlation of the estimate x.
void AddCovariance(const CalibrationStudy& study, const Eigen::MatrixXd& J, std::vector<double>* x,
                   ceres::Problem* problem, CalibrationResult* result) {
  const int P = static_cast<int>(study.unknowns.size());
  result->unidentifiable = Unidentifiable(J, study.unknowns, result->estimate, study.solver.rank_tolerance);
  if (!result->unidentifiable.empty()) {
    result->covariance_message =
        "no covariance: the Jacobian at the estimate is rank-deficient, so the data do not "
        "determine every unknown (see the unidentifiable directions)";
  } else {
    ceres::Covariance::Options co;
    // Sparse QR, not DENSE_SVD: rank deficiency is already decided above by our own SVD of
    // the column-scaled Jacobian, so the QR factorisation is only asked for a full-rank
    // (JᵀJ)⁻¹. (DENSE_SVD runs Eigen's BDCSVD, whose template copy in Debian's libceres and
    // ours differ under AddressSanitizer or AVX2 and free each other's aligned blocks.)
    co.algorithm_type = ceres::SPARSE_QR;
    co.min_reciprocal_condition_number = study.solver.min_reciprocal_condition_number;
    co.apply_loss_function = true;
    ceres::Covariance covariance(co);
    std::vector<std::pair<const double*, const double*>> blocks = {{x->data(), x->data()}};
    RowMajorMatrix C(P, P);
    if (covariance.Compute(blocks, problem) && covariance.GetCovarianceBlock(x->data(), x->data(), C.data())) {
      result->covariance = C;
      result->covariance_ok = true;
    } else {
      // Ceres judges the condition of the unscaled Jacobian; unknowns of very different
      // magnitudes (a mass in kg and a coefficient) can trip it although the column-scaled
      // problem is well posed. Invert the scaled normal equations instead.
      const Eigen::VectorXd norm = J.colwise().norm().transpose();
      const Eigen::MatrixXd Js = J * norm.cwiseInverse().asDiagonal();
      const Eigen::MatrixXd Ns = (Js.transpose() * Js).inverse();
      result->covariance = norm.cwiseInverse().asDiagonal() * Ns * norm.cwiseInverse().asDiagonal();
      result->covariance_ok = true;
      result->covariance_message =
          "ceres::Covariance declined (ill-conditioned unscaled Jacobian); covariance from the "
          "column-scaled normal equations (robust losses not applied)";
    }
  }
  if (result->covariance_ok) {
    result->correlation.resize(P, P);
    for (int i = 0; i < P; ++i)
      for (int j = 0; j < P; ++j)
        result->correlation(i, j) =
            result->covariance(i, j) / std::sqrt(result->covariance(i, i) * result->covariance(j, j));
  }
}

// Each unknown's start, estimate, standard deviation and whether it ended at a bound.
void AddUnknownEstimates(const CalibrationStudy& study, const std::vector<double>& x,
                         CalibrationResult* result) {
  for (size_t j = 0; j < study.unknowns.size(); ++j) {
    const Unknown& u = study.unknowns[j];
    UnknownEstimate e;
    e.path = UnknownLabel(u);
    e.initial = u.initial;
    e.estimate = x[j];
    e.sigma = result->covariance_ok ? std::sqrt(result->covariance(j, j))
                                    : std::numeric_limits<double>::quiet_NaN();
    auto near = [&](double b) { return std::abs(x[j] - b) <= 1e-9 * std::max(1.0, std::abs(b)); };
    e.at_bound = (u.lower && near(*u.lower)) || (u.upper && near(*u.upper));
    result->unknowns.push_back(e);
  }
}

}  // namespace

CalibrationResult Calibrate(const CalibrationStudy& study) {
  const auto start = std::chrono::steady_clock::now();
  const int P = static_cast<int>(study.unknowns.size());
  const std::string where = study.name.empty() ? "calibration" : "calibration '" + study.name + "'";
  const PreparedStudy prep = Prepare(study, where);
  const Eigen::VectorXd& x0 = prep.x0;

  // Sources, with their values at the start (errors here are the user's, so they propagate).
  std::vector<const RobustLoss*> losses;
  std::vector<std::unique_ptr<CachedSource>> sources = MakeSources(study, prep, &losses);
  std::vector<Eigen::VectorXd> r_initial;
  for (auto& s : sources) {
    try {
      r_initial.push_back(s->Seed(x0));
    } catch (const SimulationError& e) {
      throw std::runtime_error(std::string(e.what()) + " (at the initial values of the unknowns)");
    }
  }

  std::vector<double> x(x0.data(), x0.data() + P);
  ceres::Problem problem;
  const int num_residuals = AddResidualBlocks(study, sources, losses, x.data(), &problem);
  ceres::Solver::Summary summary;
  ceres::Solve(SolverOptions(study.solver), &problem, &summary);
  for (auto& s : sources)
    if (!s->fatal_error().empty()) throw std::logic_error(where + ": " + s->fatal_error());
  if (study.solver.log_progress) {
    std::printf("Ceres: %d residual evaluations, %d Jacobian evaluations\n", summary.num_residual_evaluations,
                summary.num_jacobian_evaluations);
    for (auto& s : sources)
      std::printf("data set '%s': %ld double runs, %ld Jacobians (%ld Jet passes) so far\n",
                  s->source().Name().c_str(), s->runs(), s->jacobians(), s->passes());
  }

  CalibrationResult result;
  result.estimate = Eigen::Map<const Eigen::VectorXd>(x.data(), P);
  result.iterations = summary.iterations.empty() ? 0 : static_cast<int>(summary.iterations.size()) - 1;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.termination = summary.message;
  result.ceres_report = summary.BriefReport();
  result.solve_time = summary.total_time_in_seconds;
  if (summary.termination_type == ceres::FAILURE) {
    std::string m = where + ": the solver failed: " + summary.message;
    for (auto& s : sources)
      if (!s->last_error().empty()) m += "\nlast evaluation error: " + s->last_error();
    throw std::runtime_error(m);
  }

  Eigen::MatrixXd J(num_residuals, P);
  Eigen::VectorXd r(num_residuals);
  std::vector<Eigen::VectorXd> r_final;
  EvaluateAtEstimate(study, sources, x, where, &J, &r, &r_final);
  result.num_residuals = num_residuals;
  result.dof = num_residuals - P;
  result.chi2 = r.squaredNorm();
  {
    double c0 = 0;
    for (const auto& ri : r_initial) c0 += ri.squaredNorm();
    for (const Unknown& u : study.unknowns)
      if (u.prior) c0 += std::pow((u.initial - u.prior->value) / u.prior->sigma, 2);
    result.chi2_initial = c0;
  }
  result.chi2_per_dof = result.dof > 0 ? result.chi2 / result.dof : std::numeric_limits<double>::quiet_NaN();

  AddFits(study, r_initial, r_final, &result);
  AddCovariance(study, J, &x, &problem, &result);
  AddUnknownEstimates(study, x, &result);
  for (auto& s : sources) {
    result.simulations += s->runs();
    result.jet_passes += s->passes();
  }
  result.total_time = Seconds(start);
  return result;
}

}  // namespace sepsim::optimize
