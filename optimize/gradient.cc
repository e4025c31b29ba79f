#include "optimize/gradient.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "io/units.h"
#include "optimize/elapsed.h"

namespace sepsim::optimize {

namespace {

template <typename T>
sim::SimulationResult<T> RunChecked(const sim::Problem& problem, const sim::Parameters<T>& params) {
  sim::SimulationResult<T> r = sim::Simulate(sim::BuildModel(problem, params));
  if (!r.ok()) {
    throw SimulationError("simulation of '" + problem.name + "' failed: " + r.integration.message);
  }
  return r;
}

}  // namespace

void ValidateParameterPaths(const std::map<std::string, double>& known,
                            const std::vector<std::string>& paths, const std::string& where) {
  std::ostringstream errors;
  int bad = 0;
  for (const std::string& p : paths) {
    if (known.count(p)) continue;
    if (bad++) errors << "\n";
    errors << where << ": unknown parameter path '" << p << "'";
    const std::string s = SuggestParameterPath(known, p);
    if (!s.empty()) errors << " (did you mean '" << s << "'?)";
    else errors << " (`sepsim params SCENARIO` lists the known paths)";
  }
  if (bad) throw std::invalid_argument(errors.str());
}

GradientDriver::GradientDriver(sim::Problem problem, std::vector<std::string> paths,
                               std::shared_ptr<const SimulationFunction> function,
                               const std::string& where)
    : problem_(std::move(problem)), paths_(std::move(paths)), function_(std::move(function)) {
  known_ = KnownParameters(problem_);
  parameter_paths_.clear();
  for (const std::string& path : paths_) parameter_paths_.push_back(ResolveScenarioKey(problem_, known_, path));
  ValidateParameterPaths(known_, parameter_paths_, where);
  for (size_t i = 0; i < paths_.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (parameter_paths_[i] == parameter_paths_[j])
        throw std::invalid_argument(where + ": parameter path '" + paths_[i] + "' given twice" +
                                    (paths_[i] == paths_[j] ? "" : " (as '" + paths_[j] + "')"));
}

std::string ResolveScenarioKey(const sim::Problem& problem, const std::map<std::string, double>& known,
                               const std::string& path) {
  if (known.count(path)) return path;
  // joints.NAME.release_angle: the joint shorthand's key (type + release_angle, as --set
  // takes it), which the reader turns into a first phase ending on that hinge angle.
  const std::string prefix = "joints.", suffix = ".release_angle";
  if (path.size() > prefix.size() + suffix.size() && path.compare(0, prefix.size(), prefix) == 0 &&
      path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0) {
    const std::string name = path.substr(prefix.size(), path.size() - prefix.size() - suffix.size());
    for (const sim::JointProblem& j : problem.joints) {
      if (j.name != name || j.phases.size() < 2 || j.phases[0].until.size() != 1 ||
          j.phases[0].until[0].kind != sim::JointConditionProblem::Kind::kAngle)
        continue;
      const std::string threshold = prefix + name + ".phases[0].until[0].threshold";
      if (known.count(threshold)) return threshold;
    }
  }
  return path;
}

Eigen::VectorXd GradientDriver::Nominal() const {
  Eigen::VectorXd p(paths_.size());
  for (size_t i = 0; i < paths_.size(); ++i) p[i] = known_.at(parameter_paths_[i]);
  return p;
}

sim::SimulationResult<double> GradientDriver::Run(const Eigen::VectorXd& p) const {
  sim::Parameters<double> params;
  for (size_t i = 0; i < paths_.size(); ++i) params.Set(parameter_paths_[i], p[i]);
  return RunChecked(problem_, params);
}

Eigen::VectorXd GradientDriver::Values(const Eigen::VectorXd& p) const {
  Eigen::VectorXd out(NumOutputs());
  function_->Evaluate(Run(p), out.data());
  return out;
}

GradientResult GradientDriver::Evaluate(const Eigen::VectorXd& p, const GradientOptions& options,
                                        const Eigen::VectorXd* reference_values) const {
  const auto start = std::chrono::steady_clock::now();
  const int P = NumParameters(), M = NumOutputs();
  if (p.size() != P) throw std::invalid_argument("GradientDriver: wrong number of parameters");
  GradientResult g;
  g.jacobian.setZero(M, P);

  if (options.method == DerivativeMethod::kCentralDifference) {
    g.values = Values(p);
    g.double_runs = 1;
    for (int j = 0; j < P; ++j) {
      const double h = p[j] != 0.0 ? options.relative_step * std::abs(p[j]) : options.absolute_step;
      Eigen::VectorXd plus = p, minus = p;
      plus[j] += h;
      minus[j] -= h;
      g.jacobian.col(j) = (Values(plus) - Values(minus)) / (2.0 * h);
      g.double_runs += 2;
    }
    g.wall_time = Seconds(start);
    return g;
  }

  Eigen::VectorXd reference;
  if (options.check_values) {
    if (reference_values) {
      reference = *reference_values;
    } else {
      reference = Values(p);
      ++g.double_runs;
    }
  }
  std::vector<Jet8> out(M);
  const int passes = std::max(1, (P + kJetSize - 1) / kJetSize);
  for (int k = 0; k < passes; ++k) {
    sim::Parameters<Jet8> params;
    for (int i = 0; i < P; ++i) {
      Jet8 x(p[i]);
      const int slot = i - k * kJetSize;
      if (slot >= 0 && slot < kJetSize) x.v[slot] = 1.0;
      params.Set(parameter_paths_[i], x);
    }
    const sim::SimulationResult<Jet8> r = RunChecked(problem_, params);
    ++g.jet_passes;
    std::fill(out.begin(), out.end(), Jet8(0.0));
    function_->Evaluate(r, out.data());
    if (k == 0) {
      g.values.resize(M);
      for (int m = 0; m < M; ++m) g.values[m] = out[m].a;
    }
    for (int m = 0; m < M; ++m)
      for (int slot = 0; slot < kJetSize; ++slot) {
        const int i = k * kJetSize + slot;
        if (i < P) g.jacobian(m, i) = out[m].v[slot];
      }
    if (options.check_values) {
      if (reference.size() != M)
        throw std::logic_error("GradientDriver: reference values have the wrong size");
      const double floor = 1e-3 * std::max(reference.cwiseAbs().maxCoeff(), 1e-300);
      const double tolerance = std::max(options.value_tolerance, 1e3 * problem_.integrator.rtol);
      for (int m = 0; m < M; ++m) {
        const double d =
            std::abs(out[m].a - reference[m]) / std::max(std::abs(reference[m]), floor);
        g.max_value_mismatch = std::max(g.max_value_mismatch, d);
        if (!(d <= tolerance)) {
          std::ostringstream msg;
          msg.precision(17);
          msg << "gradient driver: output " << m << " of Jet pass " << k << " has value "
              << out[m].a << " but the double run gives " << reference[m]
              << " (relative difference " << d << "): the Jet run did not follow the double "
              << "run's steps — something in the simulator branches on derivative parts";
          throw std::logic_error(msg.str());
        }
      }
    }
  }
  g.wall_time = Seconds(start);
  return g;
}

}  // namespace sepsim::optimize
