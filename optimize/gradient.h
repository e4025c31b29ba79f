// The gradient driver: values and the full Jacobian of any function of a simulation with
// respect to any number of parameters given by dotted path.
//
// Method (forward-mode automatic differentiation in strided passes, as Ceres'
// DynamicAutoDiffCostFunction does, ceres/dynamic_autodiff_cost_function.h): with P
// parameters and Jets of N = kJetSize derivative slots, pass k = 0 … ceil(P/N) − 1 runs the
// whole simulation in Jet8 with parameters N·k … N·k + N − 1 seeded (slot i − N·k = 1) and the
// others constant. Pass k gives columns N·k … N·k + N − 1 of the Jacobian; every pass gives
// the same values (step-size control and event location read values only, sim/core/scalar.h),
// which the driver checks against a double run. Cost: ceil(P/8) Jet8 simulations (one Jet8
// simulation costs what the Jet8 arithmetic costs relative to double, measured ≈ 3–4×),
// plus one double run when the value check is asked for and no reference values are given.
//
// Central differences (for tests, or when asked): column j = (f(p + h_j e_j) − f(p − h_j
// e_j)) / (2 h_j), h_j = relative_step·|p_j| (absolute_step when p_j = 0); 2P + 1 double runs.
// Adaptive step control makes perturbed runs take other steps, so these carry integration
// noise ≈ rtol·|f| / h on top of the O(h²) truncation error.
//
// The function of the simulation is a functor templated on the scalar type (Ceres
// curve_fitting.cc style), wrapped by MakeSimulationFunction:
//
//   auto f = MakeSimulationFunction(2, [](const auto& result, auto* out) {
//     out[0] = result.integration.x_final[0];
//     out[1] = result.integration.t_final;
//   });
#pragma once

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "io/scenario_parameters.h"
#include "sim/core/scalar.h"
#include "sim/dynamics/simulate.h"
#include "sim/problem/parameters.h"
#include "sim/problem/problem.h"

namespace sepsim::optimize {

/// A simulation that could not be used (failed integration, or the function of the result
/// found it unusable, e.g. a run that stopped before the last measurement time).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// M outputs of a finished simulation, for double and Jet8 runs.
class SimulationFunction {
 public:
  virtual ~SimulationFunction() = default;
  /// M, the number of outputs (fixed: it must not depend on the parameters).
  virtual int NumOutputs() const = 0;
  /// Fills out[0 … M). @throws SimulationError when the run cannot give the outputs.
  virtual void Evaluate(const sim::SimulationResult<double>& result, double* out) const = 0;
  virtual void Evaluate(const sim::SimulationResult<Jet8>& result, Jet8* out) const = 0;
};

/// Adapter from a functor with `template <typename T> void operator()(const
/// sim::SimulationResult<T>&, T* out) const` (or a generic lambda) to SimulationFunction.
template <typename Functor>
class SimulationFunctor final : public SimulationFunction {
 public:
  SimulationFunctor(int num_outputs, Functor functor)
      : num_outputs_(num_outputs), functor_(std::move(functor)) {}
  int NumOutputs() const override { return num_outputs_; }
  void Evaluate(const sim::SimulationResult<double>& r, double* out) const override {
    functor_(r, out);
  }
  void Evaluate(const sim::SimulationResult<Jet8>& r, Jet8* out) const override {
    functor_(r, out);
  }

 private:
  int num_outputs_;
  Functor functor_;
};

template <typename Functor>
std::shared_ptr<const SimulationFunction> MakeSimulationFunction(int num_outputs, Functor f) {
  return std::make_shared<SimulationFunctor<Functor>>(num_outputs, std::move(f));
}

enum class DerivativeMethod { kJet, kCentralDifference };

struct GradientOptions {
  DerivativeMethod method = DerivativeMethod::kJet;
  /// Jet passes: compare the value parts of every pass with a double run (or with the
  /// reference values given to Evaluate) and throw std::logic_error when they differ.
  bool check_values = true;
  /// [-] allowed |jet value − double value| / max(|double value|, max_m |double value_m|·1e-3),
  /// at least 1e3 times the scenario's rtol. The two runs execute nearly the same double
  /// operations on the values (a Jet quotient is a·(1/b), not a/b), so they differ at
  /// rounding; where the right-hand side has many kinks (piecewise-linear tables) that can
  /// flip accept/reject decisions of the step control and move the solution by its
  /// integration error: the abort case on the exported HL-20 tables moves its final α by
  /// 1.7e-7 relative when a mass changes by 1e-15 (DAVE-ML: 3e-10). A code path chosen
  /// differently where only derivatives differ moves a value by far more.
  double value_tolerance = 1e-9;
  double relative_step = 1e-6;  ///< [-] central differences: h = relative_step·|p|
  double absolute_step = 1e-6;  ///< [unit of p] central differences: h when p = 0
};

struct GradientResult {
  Eigen::VectorXd values;    ///< (M) outputs at p
  Eigen::MatrixXd jacobian;  ///< (M × P) d output / d parameter, SI units
  int jet_passes = 0;        ///< Jet8 simulations run
  int double_runs = 0;       ///< double simulations run
  double max_value_mismatch = 0.0;  ///< [-] largest relative value difference seen (check)
  double wall_time = 0.0;           ///< [s]
};

/// The parameter paths of a problem and a did-you-mean for a path (io/scenario_parameters.h).
using io::KnownParameters;
using io::SuggestParameterPath;

/// Checks that each path is known; otherwise throws std::invalid_argument listing every
/// unknown path with a did-you-mean ("unknown parameter path 'bodies.brick.mas' in <where>
/// (did you mean 'bodies.brick.mass'?)").
void ValidateParameterPaths(const std::map<std::string, double>& known,
                            const std::vector<std::string>& paths, const std::string& where);

/// The parameter path a gradient's `wrt` entry names: itself when it is one, else the
/// parameter behind a scenario key that --set takes but that is not a parameter path —
/// `joints.NAME.release_angle` of a joint written in the shorthand (type + release_angle)
/// is `joints.NAME.phases[0].until[0].threshold`. Unresolved: returned unchanged.
std::string ResolveScenarioKey(const sim::Problem& problem, const std::map<std::string, double>& known,
                               const std::string& path);

/// A problem, P parameter paths and a function of its simulation: values and Jacobian at
/// any parameter vector. Paths are validated once, on construction. Thread-compatible
/// (const methods may run concurrently: each builds its own Model and Data).
class GradientDriver {
 public:
  /// @throws std::invalid_argument for unknown paths (did-you-mean) or a problem that
  ///         cannot be built; `where` names the study or data set in that message.
  /// `paths` may also be scenario keys ResolveScenarioKey resolves; paths() reports them
  /// as given.
  GradientDriver(sim::Problem problem, std::vector<std::string> paths,
                 std::shared_ptr<const SimulationFunction> function,
                 const std::string& where = "the gradient driver");

  int NumParameters() const { return static_cast<int>(paths_.size()); }
  int NumOutputs() const { return function_->NumOutputs(); }
  const std::vector<std::string>& paths() const { return paths_; }
  const sim::Problem& problem() const { return problem_; }
  /// Nominal (Problem) values of the paths, SI.
  Eigen::VectorXd Nominal() const;

  /// Outputs of one double run at p (P values, SI). @throws SimulationError.
  Eigen::VectorXd Values(const Eigen::VectorXd& p) const;

  /// The double run itself (for writing the fitted trajectory).
  sim::SimulationResult<double> Run(const Eigen::VectorXd& p) const;

  /// Values and Jacobian at p. With the Jet method and check_values, `reference_values`
  /// (outputs of a double run at the same p, when the caller has them) replaces the extra
  /// double run. @throws SimulationError, or std::logic_error when the value check fails.
  GradientResult Evaluate(const Eigen::VectorXd& p, const GradientOptions& options = {},
                          const Eigen::VectorXd* reference_values = nullptr) const;

 private:
  sim::Problem problem_;
  std::vector<std::string> paths_;            ///< as given (reported)
  std::vector<std::string> parameter_paths_;  ///< the parameter each names (ResolveScenarioKey)
  std::shared_ptr<const SimulationFunction> function_;
  std::map<std::string, double> known_;
};

}  // namespace sepsim::optimize
