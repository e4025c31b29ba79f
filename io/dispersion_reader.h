// The reader of a study's `dispersions` section (format: optimize/dispersion.h): it
// produces the plain-data io::DispersionSpec (io/dispersion_spec.h) with every error as
// "file:line:column: message" in an io::ReadContext.
//
// Two kinds of knowledge come from outside the file. What the scenario knows about a path
// (that it exists, its dimension, its nominal value) comes from a PathLookup
// (io/scenario_parameters.h). What depends on how the study draws its samples (the random
// stream of an entry, the redraw limit of a truncated normal, the factor of a covariance)
// comes from DispersionDrawRules, which optimize/dispersion.h supplies; the reader applies
// each rule where it reads the value the rule is about, so that errors come in file order.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include <yaml-cpp/yaml.h>

#include "io/dispersion_spec.h"
#include "io/scenario_parameters.h"
#include "io/yaml_reader.h"

namespace sepsim::io {

/// The rules of the sampler that a dispersion entry must satisfy. A rule left empty is not
/// checked (and a multivariate normal then has no factor).
struct DispersionDrawRules {
  /// The random stream of an entry, by name: two entries on one stream are an error.
  std::function<uint32_t(const std::string& name)> stream_id;
  /// The standard normal CDF: a truncated normal whose window makes a sample exceed its
  /// redraws with probability above 1e-9 is an error.
  std::function<double(double x)> normal_cdf;
  /// Factors the covariance of `mvn` into mvn->factor; returns why it is not a covariance,
  /// or "".
  std::function<std::string(MultivariateNormalDistribution* mvn)> factor_covariance;
};

/// Reads the `dispersions` section.
/// @param context       receives every error as "file:line:column: message"
/// @param section       the map of entries (name → {distribution: parameters})
/// @param section_path  its dotted path, for messages (usually "dispersions")
/// @param lookup        may be empty; else checks each path exists, gives its dimension (so
///                      bare angles are degrees and units are checked) and nominal value.
///                      Without it a bare number is SI of the dimension the entry's other
///                      values carry, and no path is checked.
/// @param base_dir      folder against which covariance_file is resolved
/// @param rules         the sampler's rules (optimize::DrawRules())
DispersionSpec ReadDispersionSpec(ReadContext* context, const YAML::Node& section,
                                  const std::string& section_path, const PathLookup& lookup,
                                  const std::string& base_dir,
                                  const DispersionDrawRules& rules);

/// Loads the `dispersions` section of a study file (other top-level keys are the caller's).
/// @throws LoadError listing every problem.
DispersionSpec LoadDispersionSpec(const std::string& file, const PathLookup& lookup,
                                  const DispersionDrawRules& rules);

}  // namespace sepsim::io
