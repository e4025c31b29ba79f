#include "optimize/dispersion.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "optimize/random.h"

namespace sepsim::optimize {

namespace {

std::string Format(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

}  // namespace

// ------------------------------------------------------------------------------ covariance

std::string FactorCovariance(MultivariateNormalDistribution* mvn) {
  const Eigen::MatrixXd& c = mvn->covariance;
  const Eigen::Index n = c.rows();
  if (c.cols() != n || n == 0) return "covariance must be a non-empty square matrix";
  if (!c.allFinite()) return "covariance has non-finite entries";
  const double scale = c.cwiseAbs().maxCoeff();
  // Written with 17 digits, a symmetric matrix stays symmetric to a few ulps; 1e-9 of the
  // largest entry separates round-off from a transposition error.
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      if (std::fabs(c(i, j) - c(j, i)) > 1e-9 * scale) {
        return "covariance is not symmetric: entry (" + std::to_string(i + 1) + "," +
               std::to_string(j + 1) + ") = " + Format(c(i, j)) + " but (" +
               std::to_string(j + 1) + "," + std::to_string(i + 1) + ") = " +
               Format(c(j, i));
      }
    }
  }
  const Eigen::MatrixXd symmetric = 0.5 * (c + c.transpose());
  Eigen::LLT<Eigen::MatrixXd> llt(symmetric);
  if (llt.info() == Eigen::Success) {
    mvn->factor = llt.matrixL();
    return "";
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(symmetric);
  if (eigen.info() != Eigen::Success) return "eigendecomposition of the covariance failed";
  const Eigen::VectorXd& lambda = eigen.eigenvalues();  // ascending
  const double lambda_max = std::max(lambda(n - 1), 0.0);
  if (lambda(0) < -1e-10 * lambda_max || (lambda_max == 0.0 && lambda(0) < 0.0)) {
    return "covariance is not positive semi-definite: eigenvalue " + Format(lambda(0)) +
           " (largest " + Format(lambda_max) + ")";
  }
  const Eigen::VectorXd root = lambda.cwiseMax(0.0).cwiseSqrt();
  mvn->factor = eigen.eigenvectors() * root.asDiagonal();
  return "";
}

// ----------------------------------------------------------------------------------- rules

const io::DispersionDrawRules& DrawRules() {
  static const io::DispersionDrawRules rules{
      [](const std::string& name) { return StreamId(name); },
      [](double x) { return NormalCdf(x); },
      [](MultivariateNormalDistribution* mvn) { return FactorCovariance(mvn); }};
  return rules;
}

DispersionSpec ReadDispersionSpec(io::ReadContext* context, const YAML::Node& section,
                                  const std::string& section_path, const PathLookup& lookup,
                                  const std::string& base_dir) {
  return io::ReadDispersionSpec(context, section, section_path, lookup, base_dir, DrawRules());
}

DispersionSpec LoadDispersionSpec(const std::string& file, const PathLookup& lookup) {
  return io::LoadDispersionSpec(file, lookup, DrawRules());
}

// ------------------------------------------------------------------------------------ draw

namespace {

double NominalOf(const DispersionSpec& spec, const std::string& path) {
  auto it = spec.nominal.find(path);
  if (it == spec.nominal.end()) {
    throw std::invalid_argument("dispersion of '" + path +
                                "' is relative to the nominal, but its nominal value is not "
                                "known (read the study with a PathLookup)");
  }
  return it->second;
}

}  // namespace

std::map<std::string, double> DrawSample(const DispersionSpec& spec, uint64_t master_seed,
                                         uint64_t index) {
  std::map<std::string, double> out;
  // Every entry has its own stream, so the order of evaluation cannot change the numbers;
  // derived quantities go last, in file order, as they need the drawn values.
  for (const Dispersion& d : spec.dispersions) {
    if (std::holds_alternative<DerivedQuantity>(d.distribution)) continue;
    Stream stream(master_seed, StreamId(d.name), index);
    if (const auto* m = std::get_if<MultivariateNormalDistribution>(&d.distribution)) {
      const Eigen::Index n = m->mean.size();
      Eigen::VectorXd z(n);
      for (Eigen::Index i = 0; i < n; ++i) z(i) = stream.Normal();
      const Eigen::VectorXd x = m->mean + m->factor * z;
      for (Eigen::Index i = 0; i < n; ++i) {
        const std::string& path = m->paths[static_cast<size_t>(i)];
        out[path] = x(i) + (d.relative_to_nominal ? NominalOf(spec, path) : 0.0);
      }
      continue;
    }
    double x = 0.0;
    if (const auto* n = std::get_if<NormalDistribution>(&d.distribution)) {
      x = stream.Normal(n->mean, n->sigma);
    } else if (const auto* u = std::get_if<UniformDistribution>(&d.distribution)) {
      x = stream.Uniform(u->lower, u->upper);
    } else if (const auto* t = std::get_if<TruncatedNormalDistribution>(&d.distribution)) {
      try {
        x = stream.TruncatedNormal(t->mean, t->sigma, t->lower, t->upper, t->max_redraws);
      } catch (const SamplingError& e) {
        throw SamplingError(d.name + ": " + e.what());
      }
    } else if (const auto* c = std::get_if<DiscreteDistribution>(&d.distribution)) {
      x = c->values.at(stream.Discrete(c->weights));
    }
    out[d.name] = x + (d.relative_to_nominal ? NominalOf(spec, d.name) : 0.0);
  }
  for (const Dispersion& d : spec.dispersions) {
    const auto* q = std::get_if<DerivedQuantity>(&d.distribution);
    if (!q) continue;
    double x = q->offset + (d.relative_to_nominal ? NominalOf(spec, d.name) : 0.0);
    for (const LinearTerm& t : q->terms) {
      auto it = out.find(t.path);
      if (it == out.end()) {
        throw std::invalid_argument(d.name + ": derived from '" + t.path +
                                    "', which has no value yet");
      }
      x += t.coefficient * (it->second - (t.deviation ? NominalOf(spec, t.path) : 0.0));
    }
    out[d.name] = x;
  }
  return out;
}

}  // namespace sepsim::optimize
