// Dispersion specification of a Monte Carlo study, by dotted scenario path, and the draw of
// one sample's inputs. The specification is plain data (io/dispersion_spec.h) read in io
// (io/dispersion_reader.h); this header adds the sampler's rules and the draw.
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
#include <map>
#include <string>

#include <yaml-cpp/yaml.h>

#include "io/dispersion_reader.h"
#include "io/dispersion_spec.h"
#include "io/scenario_parameters.h"
#include "io/yaml_reader.h"

namespace sepsim::optimize {

using io::DerivedQuantity;
using io::DiscreteDistribution;
using io::Dispersion;
using io::DispersionSpec;
using io::DispersedPaths;
using io::Distribution;
using io::LinearTerm;
using io::MultivariateNormalDistribution;
using io::NormalDistribution;
using io::PathInfo;
using io::PathLookup;
using io::TruncatedNormalDistribution;
using io::UniformDistribution;

/// Factors Σ into `mvn->factor` (Cholesky, eigen fallback for a singular PSD Σ).
/// @return "" on success, else why Σ is not a covariance (not square/symmetric, or an
/// eigenvalue below −1e-10 λ_max, named in the message).
std::string FactorCovariance(MultivariateNormalDistribution* mvn);

/// The sampler's rules for the reader (io/dispersion_reader.h): StreamId, NormalCdf
/// (optimize/random.h) and FactorCovariance.
const io::DispersionDrawRules& DrawRules();

/// Reads the `dispersions` section with the sampler's rules (io::ReadDispersionSpec).
/// @param lookup    optional: the scenario's paths (io/scenario_parameters.h)
/// @param base_dir  folder against which covariance_file is resolved
DispersionSpec ReadDispersionSpec(io::ReadContext* context, const YAML::Node& section,
                                  const std::string& section_path,
                                  const PathLookup& lookup = {},
                                  const std::string& base_dir = ".");

/// Loads the `dispersions` section of a study file (other top-level keys are the caller's).
/// @throws io::LoadError listing every problem.
DispersionSpec LoadDispersionSpec(const std::string& file, const PathLookup& lookup = {});

/// The inputs of sample `index`: path → SI value. Depends only on (spec, master_seed, index).
/// @throws SamplingError (truncated normal over its redraw limit) and std::invalid_argument
/// (a relative entry or deviation term without a nominal value).
std::map<std::string, double> DrawSample(const DispersionSpec& spec, uint64_t master_seed,
                                         uint64_t index);

}  // namespace sepsim::optimize
