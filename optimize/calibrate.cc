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
#include "optimize/calibration_residuals.h"
#include "optimize/elapsed.h"
#include "sim/dynamics/multibody_system.h"

namespace sepsim::optimize {

namespace {

using internal::CachedSource;
using internal::MakeCaptiveSource;
using internal::MakeLoss;
using internal::MakeTraverseSource;
using internal::PriorResidual;
using internal::RowMajorMatrix;
using internal::ScalarResidual;

std::string Signed(double v) { return (v >= 0 ? "+" : "") + io::Num(v, 3); }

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
        MakeCaptiveSource(study.captive[s], prep.paths, prep.captive_columns[s], study.solver), P));
    if (losses) losses->push_back(&study.captive[s].loss);
  }
  for (size_t s = 0; s < study.traverse.size(); ++s) {
    sources.push_back(std::make_unique<CachedSource>(
        MakeTraverseSource(study.traverse[s], prep.paths, prep.traverse_columns[s]), P));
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
    const std::unique_ptr<internal::ResidualSource> src =
        MakeCaptiveSource(study.captive[s], prep.paths, prep.captive_columns[s], settings);
    Eigen::VectorXd ri;
    RowMajorMatrix Ji;
    long runs = 0, passes = 0;
    src->Jacobian(x, nullptr, &ri, &Ji, &runs, &passes);
    M += static_cast<int>(ri.size());
    rs.push_back(ri);
    Js.push_back(Ji);
  }
  for (size_t s = 0; s < study.traverse.size(); ++s) {
    const std::unique_ptr<internal::ResidualSource> src =
        MakeTraverseSource(study.traverse[s], prep.paths, prep.traverse_columns[s]);
    Eigen::VectorXd ri;
    RowMajorMatrix Ji;
    long runs = 0, passes = 0;
    if (method == DerivativeMethod::kJet) {
      src->Jacobian(x, nullptr, &ri, &Ji, &runs, &passes);
    } else {  // central differences of the double model, h = 1e-6 (|x_j| + 1)
      ri = src->Values(x, &runs);
      Ji.resize(ri.size(), P);
      for (int j = 0; j < P; ++j) {
        const double h = 1e-6 * (std::abs(x[j]) + 1.0);
        Eigen::VectorXd xp = x, xm = x;
        xp[j] += h;
        xm[j] -= h;
        Ji.col(j) = (src->Values(xp, &runs) - src->Values(xm, &runs)) / (2.0 * h);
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
