// Dispersion specification of a Monte Carlo study, by dotted scenario path, and the draw of
// one sample's inputs.
//
// In a study file:
//
//   dispersions:
//     bodies.aux1.mass: {normal: {mean_delta: 0 lbm, sigma: 300 lbm}}
//     bodies.aux1.thrust_scale: {uniform: {lower: 0.98, upper: 1.02}}
//     separation.release_angle: {truncated_normal: {mean: 2 deg, sigma: 1 deg,
//                                                   lower: 0 deg, upper: 4 deg}}
//     wind.profile: {discrete: {values: [0, 1, 2], weights: [0.5, 0.3, 0.2]}}
//     interference:                       # a group name, not a path
//       multivariate_normal:
//         paths: [aero.interference.dcn, aero.interference.dcm]
//         mean_delta: [0, 0]
//         covariance: [[1e-4, 2e-5], [2e-5, 4e-4]]   # or covariance_file: cov.csv
//         units: [1, 1]                  # unit of each path for the covariance (default SI)
//     bodies.aux2.mass:
//       derived:                          # a x + b of other paths
//         terms: [{path: bodies.aux1.mass, coefficient: 1}]
//         offset: 0 kg                    # or offset_delta (relative to the nominal)
//
// Semantics. Every distribution applies to SI values (units are parsed once, by
// io/units.h). Location keys (mean, lower, upper, values, offset) are absolute, or relative
// to the scenario's nominal value of the path with the `_delta` suffix (mean_delta,
// lower_delta, …); one entry uses one convention. The truncated normal redraws
// (never clips) up to `max_redraws` (default 1000) extra times; the reader rejects a window
// so narrow that a sample would exceed the limit with probability above 1e-9. A derived
// quantity is offset + Σ c_k x_k, where a term is `path: P` (x = the drawn value of P) or
// `deviation_of: P` (x = drawn value − nominal), and may use any drawn path and derived
// paths listed before it.
//
// Reproducibility. Each entry draws from its own Stream (optimize/random.h) with stream id
// StreamId(entry name), so sample i's inputs depend only on (master seed, i), and adding,
// removing or reordering other entries leaves an entry's numbers unchanged.
//
// Multivariate normal: x = mean + L z, z standard normal, L the Cholesky factor of Σ
// (L L^T = Σ). A positive semi-definite Σ (singular: e.g. a fully correlated pair) has no
// Cholesky factor; then L = V Λ^½ from the symmetric eigendecomposition Σ = V Λ V^T, after
// eigenvalues ≥ −1e-10 λ_max are set to zero (round-off of a covariance written with 17
// digits is about n ε λ_max ≈ 1e-15 λ_max). A more negative eigenvalue is an error: Σ is not
// a covariance.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "io/units.h"
#include "io/yaml_reader.h"

namespace sepsim::optimize {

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
  Eigen::MatrixXd factor;      ///< L with L L^T = covariance (set by FactorCovariance)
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
  /// the reader from its PathLookup, or by the caller.
  std::map<std::string, double> nominal;
};

/// What the scenario knows about a path: its dimension and nominal SI value.
struct PathInfo {
  /// nullopt when the scenario does not say (e.g. a bare number in the file): the entry's
  /// own values decide, as without a lookup.
  std::optional<io::Dimension> dimension;
  double nominal = 0.0;  ///< [SI]
};
/// Lookup of a path in the scenario: nullopt for a path the scenario does not have.
using PathLookup = std::function<std::optional<PathInfo>(const std::string& path)>;

/// Factors Σ into `mvn->factor` (Cholesky, eigen fallback for a singular PSD Σ).
/// @return "" on success, else why Σ is not a covariance (not square/symmetric, or an
/// eigenvalue below −1e-10 λ_max, named in the message).
std::string FactorCovariance(MultivariateNormalDistribution* mvn);

/// Reads the `dispersions` section.
/// @param context       receives every error as "file:line:column: message"
/// @param section       the map of entries (name → {distribution: parameters})
/// @param section_path  its dotted path, for messages (usually "dispersions")
/// @param lookup        optional: checks each path exists, gives its dimension (so bare
///                      angles are degrees and units are checked) and nominal value.
///                      Without it a bare number is SI of the dimension the entry's other
///                      values carry, and no path is checked.
/// @param base_dir      folder against which covariance_file is resolved
DispersionSpec ReadDispersionSpec(io::ReadContext* context, const YAML::Node& section,
                                  const std::string& section_path,
                                  const PathLookup& lookup = {},
                                  const std::string& base_dir = ".");

/// Loads the `dispersions` section of a study file (other top-level keys are the caller's).
/// @throws io::LoadError listing every problem.
DispersionSpec LoadDispersionSpec(const std::string& file, const PathLookup& lookup = {});

/// The dispersed paths, in the order of the table columns: file order, multivariate
/// groups expanded in their `paths` order.
std::vector<std::string> DispersedPaths(const DispersionSpec& spec);

/// The inputs of sample `index`: path → SI value. Depends only on (spec, master_seed, index).
/// @throws SamplingError (truncated normal over its redraw limit) and std::invalid_argument
/// (a relative entry or deviation term without a nominal value).
std::map<std::string, double> DrawSample(const DispersionSpec& spec, uint64_t master_seed,
                                         uint64_t index);

}  // namespace sepsim::optimize
