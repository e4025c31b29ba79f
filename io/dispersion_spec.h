// The dispersions of a Monte Carlo study: plain data read in io (io/dispersion_reader.h)
// from a study's `dispersions` section, and drawn by optimize (optimize/dispersion.h).
// The file format and the semantics of every distribution are documented in
// optimize/dispersion.h.
#pragma once

#include <map>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

namespace sepsim::io {

/// Normal N(mean, sigma²). [SI unit of the path]
struct NormalDistribution {
  double mean = 0.0;   ///< [SI] (a delta when the entry is relative to the nominal)
  double sigma = 0.0;  ///< [SI] ≥ 0
};

/// Uniform on [lower, upper). [SI]
struct UniformDistribution {
  double lower = 0.0;  ///< [SI]
  double upper = 0.0;  ///< [SI] ≥ lower
};

/// N(mean, sigma²) conditioned on [lower, upper], by redraw.
struct TruncatedNormalDistribution {
  double mean = 0.0;     ///< [SI]
  double sigma = 0.0;    ///< [SI] > 0
  double lower = 0.0;    ///< [SI]
  double upper = 0.0;    ///< [SI] > lower
  int max_redraws = 1000;
};

/// One of `values` with probability weight / Σ weights.
struct DiscreteDistribution {
  std::vector<double> values;   ///< [SI]
  std::vector<double> weights;  ///< ≥ 0, positive sum, same length as values
};

/// Correlated normal of several paths.
struct MultivariateNormalDistribution {
  std::vector<std::string> paths;
  Eigen::VectorXd mean;        ///< [SI of each path]
  Eigen::MatrixXd covariance;  ///< [SI_i · SI_j], symmetric positive semi-definite
  Eigen::MatrixXd factor;      ///< L with L L^T = covariance (set by the reader's factor rule)
};

/// One term of a derived quantity: coefficient · x.
struct LinearTerm {
  std::string path;           ///< a drawn or earlier-derived path
  double coefficient = 1.0;   ///< [SI of target / SI of source]
  bool deviation = false;     ///< x = value − nominal instead of the value
};

/// offset + Σ terms.
struct DerivedQuantity {
  std::vector<LinearTerm> terms;
  double offset = 0.0;  ///< [SI of the target]
};

using Distribution =
    std::variant<NormalDistribution, UniformDistribution, TruncatedNormalDistribution,
                 DiscreteDistribution, MultivariateNormalDistribution, DerivedQuantity>;

/// One entry of the specification.
struct Dispersion {
  /// The dotted path (or, for a multivariate normal, the group name). Also the stream name.
  std::string name;
  Distribution distribution;
  /// Location parameters are deltas from the nominal value of the path (the `_delta` keys).
  bool relative_to_nominal = false;
};

/// The dispersions of a study, in file order.
struct DispersionSpec {
  std::vector<Dispersion> dispersions;
  /// Nominal SI values of paths, for relative entries and `deviation_of` terms. Filled by
  /// the reader from its PathLookup (io/scenario_parameters.h), or by the caller.
  std::map<std::string, double> nominal;
};

/// The dispersed paths, in the order of the table columns: file order, multivariate
/// groups expanded in their `paths` order.
std::vector<std::string> DispersedPaths(const DispersionSpec& spec);

}  // namespace sepsim::io
