#include "optimize/calibration_residuals.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "io/units.h"
#include "optimize/gradient.h"
#include "sim/dynamics/multibody_system.h"

namespace sepsim::optimize::internal {

namespace {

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
      // Allowed: |Δr| ≤ 1e4 rtol · 1e-3 max|y|/σ, i.e. simulated values within 10 rtol of
      // their scale (1e-6 of the residual scale at rtol 1e-10, 1e-5 at 1e-9; never below
      // 1e-6): a rounding difference can flip one accept/reject decision
      // of the step control and shift the solution by a few rtol; a code path chosen
      // differently where only derivatives differ moves it by far more.
      const double rtol = driver_->problem().integrator.rtol;
      const double limit = std::max(1e-6, 1e4 * rtol);
      const double floor = std::max(1e-3 * scale, 1e-3 * ref.cwiseAbs().maxCoeff());
      for (int m = 0; m < ref.size(); ++m) {
        const double d = std::abs(g.values[m] - ref[m]) / std::max(std::abs(ref[m]), floor);
        if (!(d <= limit)) {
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

}  // namespace

std::unique_ptr<ResidualSource> MakeCaptiveSource(const CaptiveTrajectoryData& d,
                                                  const std::vector<std::string>& all_paths,
                                                  const std::vector<int>& columns,
                                                  const SolverSettings& settings) {
  return std::make_unique<CaptiveSource>(d, all_paths, columns, settings);
}

std::unique_ptr<ResidualSource> MakeTraverseSource(const TraverseData& d,
                                                   const std::vector<std::string>& all_paths,
                                                   const std::vector<int>& columns) {
  return std::make_unique<TraverseSource>(d, all_paths, columns);
}

bool CachedSource::Get(const double* x, bool jacobian, const double** r, const double** J) {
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

Eigen::VectorXd CachedSource::Seed(const Eigen::VectorXd& x) {
  values_ = source_->Values(x, &runs_);
  x_values_ = x;
  has_values_ = true;
  has_jacobian_ = false;
  return values_;
}

bool ScalarResidual::Evaluate(double const* const* parameters, double* residuals,
              double** jacobians) const {
  const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;
  const double *r = nullptr, *J = nullptr;
  if (!source_->Get(parameters[0], want_jacobian, &r, &J)) return false;
  residuals[0] = r[m_];
  if (want_jacobian) std::copy(J + static_cast<long>(m_) * P_, J + static_cast<long>(m_ + 1) * P_, jacobians[0]);
  return true;
}

bool PriorResidual::Evaluate(double const* const* parameters, double* residuals,
              double** jacobians) const {
  residuals[0] = (parameters[0][j_] - prior_.value) / prior_.sigma;
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    std::fill(jacobians[0], jacobians[0] + P_, 0.0);
    jacobians[0][j_] = 1.0 / prior_.sigma;
  }
  return true;
}

ceres::LossFunction* MakeLoss(const RobustLoss& loss) {
  switch (loss.kind) {
    case RobustLoss::Kind::kHuber: return new ceres::HuberLoss(loss.scale);
    case RobustLoss::Kind::kCauchy: return new ceres::CauchyLoss(loss.scale);
    case RobustLoss::Kind::kNone: break;
  }
  return nullptr;
}

}  // namespace sepsim::optimize::internal
