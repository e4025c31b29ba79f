// Tests of the dispersion reader and of DrawSample.
#include "optimize/dispersion.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "optimize/random.h"
#include "optimize/statistics.h"

namespace sepsim::optimize {
namespace {

constexpr double kLbm = 0.45359237;  // [kg] exact
constexpr double kDeg = M_PI / 180.0;

DispersionSpec Read(const std::string& yaml, const PathLookup& lookup = {},
                    std::string* errors = nullptr) {
  io::ReadContext context("study.yaml");
  const YAML::Node root = YAML::Load(yaml);
  DispersionSpec spec =
      ReadDispersionSpec(&context, root["dispersions"], "dispersions", lookup, "/tmp");
  if (errors) {
    *errors = io::FormatDiagnostics(context.diagnostics());
  } else {
    EXPECT_TRUE(context.ok()) << io::FormatDiagnostics(context.diagnostics());
  }
  return spec;
}

std::string Errors(const std::string& yaml, const PathLookup& lookup = {}) {
  std::string errors;
  Read(yaml, lookup, &errors);
  return errors;
}

// A scenario with a few paths: dimension and nominal value.
std::optional<PathInfo> Scenario(const std::string& path) {
  if (path == "bodies.aux1.mass" || path == "bodies.aux2.mass") {
    return PathInfo{io::dim::kMass, 80000.0};
  }
  if (path == "separation.release_angle") return PathInfo{io::dim::kAngle, 2.0 * kDeg};
  if (path == "bodies.aux1.thrust_scale") return PathInfo{io::dim::kDimensionless, 1.0};
  if (path == "bodies.aux1.cg.x") return PathInfo{io::dim::kLength, 10.0};
  return std::nullopt;
}

TEST(ReadDispersionSpec, AllDistributionsInSiUnits) {
  const DispersionSpec spec = Read(R"(
dispersions:
  bodies.aux1.mass: {normal: {mean: 176370 lbm, sigma: 300 lbm}}
  bodies.aux1.thrust_scale: {uniform: {lower: 0.98, upper: 1.02}}
  separation.release_angle:
    truncated_normal: {mean: 2 deg, sigma: 1 deg, lower: 0 deg, upper: 4 deg, max_redraws: 50}
  wind.speed: {discrete: {values: [0 ft/s, 10 ft/s, 20 ft/s], weights: [2, 1, 1]}}
  aero:
    multivariate_normal:
      paths: [aero.dcn, aero.dcm]
      mean: [0, 0.1]
      covariance: [[4, 1], [1, 9]]
      units: [1, "%"]
  bodies.aux2.mass:
    derived: {terms: [{path: bodies.aux1.mass, coefficient: 1}], offset: 10 lbm}
)");
  ASSERT_EQ(spec.dispersions.size(), 6u);
  const auto& normal = std::get<NormalDistribution>(spec.dispersions[0].distribution);
  EXPECT_DOUBLE_EQ(normal.mean, 176370 * kLbm);
  EXPECT_DOUBLE_EQ(normal.sigma, 300 * kLbm);
  const auto& uniform = std::get<UniformDistribution>(spec.dispersions[1].distribution);
  EXPECT_EQ(uniform.lower, 0.98);
  const auto& t = std::get<TruncatedNormalDistribution>(spec.dispersions[2].distribution);
  EXPECT_DOUBLE_EQ(t.mean, 2 * kDeg);
  EXPECT_DOUBLE_EQ(t.upper, 4 * kDeg);
  EXPECT_EQ(t.max_redraws, 50);
  const auto& d = std::get<DiscreteDistribution>(spec.dispersions[3].distribution);
  EXPECT_DOUBLE_EQ(d.values[2], 20 * 0.3048);
  EXPECT_EQ(d.weights, (std::vector<double>{2, 1, 1}));
  const auto& m = std::get<MultivariateNormalDistribution>(spec.dispersions[4].distribution);
  EXPECT_DOUBLE_EQ(m.covariance(1, 1), 9e-4);  // (%)² → 1e-4
  EXPECT_DOUBLE_EQ(m.covariance(0, 1), 1e-2);
  const auto& q = std::get<DerivedQuantity>(spec.dispersions[5].distribution);
  EXPECT_DOUBLE_EQ(q.offset, 10 * kLbm);
  EXPECT_EQ(DispersedPaths(spec),
            (std::vector<std::string>{"bodies.aux1.mass", "bodies.aux1.thrust_scale",
                                      "separation.release_angle", "wind.speed", "aero.dcn",
                                      "aero.dcm", "bodies.aux2.mass"}));

  const std::map<std::string, double> x = DrawSample(spec, 42, 0);
  EXPECT_EQ(x.size(), 7u);
  EXPECT_DOUBLE_EQ(x.at("bodies.aux2.mass"), x.at("bodies.aux1.mass") + 10 * kLbm);
  EXPECT_GE(x.at("separation.release_angle"), 0.0);
  EXPECT_LE(x.at("separation.release_angle"), 4 * kDeg);
}

TEST(ReadDispersionSpec, LookupGivesDimensionsAndNominals) {
  const DispersionSpec spec = Read(R"(
dispersions:
  bodies.aux1.mass: {normal: {mean_delta: 0, sigma: 300 lbm}}
  separation.release_angle: {uniform: {lower_delta: -0.5, upper_delta: 0.5}}
  bodies.aux1.cg.x:
    derived:
      terms: [{deviation_of: bodies.aux1.mass, coefficient: 0.001 m/kg}]
      offset_delta: 0
)",
                                   Scenario);
  ASSERT_EQ(spec.dispersions.size(), 3u);
  EXPECT_TRUE(spec.dispersions[0].relative_to_nominal);
  // A bare number for an angle path is in degrees (docs/ARCHITECTURE.md).
  const auto& u = std::get<UniformDistribution>(spec.dispersions[1].distribution);
  EXPECT_DOUBLE_EQ(u.upper, 0.5 * kDeg);
  for (uint64_t i = 0; i < 100; ++i) {
    const std::map<std::string, double> x = DrawSample(spec, 7, i);
    EXPECT_NEAR(x.at("separation.release_angle"), 2 * kDeg, 0.5 * kDeg);
    // cg.x = 10 m + 0.001 m/kg · (mass − 80000 kg), to rounding of the sums.
    EXPECT_NEAR(x.at("bodies.aux1.cg.x"), 10.0 + 0.001 * (x.at("bodies.aux1.mass") - 80000.0),
                1e-12);
  }
  // The normal's mean_delta is relative to the nominal 80000 kg: mean of 4000 draws within
  // 3.29 σ/√n (two-sided α = 0.001).
  std::vector<double> mass;
  for (uint64_t i = 0; i < 4000; ++i) mass.push_back(DrawSample(spec, 7, i).at("bodies.aux1.mass"));
  EXPECT_NEAR(Mean(mass), 80000.0, 3.29 * 300 * kLbm / std::sqrt(4000.0));
}

TEST(ReadDispersionSpec, ErrorsAreFileLineColumnMessages) {
  // Line and column are 1-based and point at the offending value.
  const std::string yaml =
      "dispersions:\n"
      "  bodies.aux1.mass: {normal: {mean: 1 kg, sigma: 2 m}}\n"
      "  bodies.aux2.mass: {normel: {mean: 1 kg, sigma: 2 kg}}\n"
      "  a.b: {uniform: {lower: 2, upper: 1}}\n"
      "  c.d: {truncated_normal: {mean: 0, sigma: 1, lower: 6, upper: 7}}\n"
      "  e.f: {normal: {mean: 0, mean_delta: 0, sigma: 1}}\n"
      "  g.h: {normal: {mean: 0, sigma: 1, sgima: 2}}\n"
      "  i.j: {derived: {terms: [{path: k.l}]}}\n"
      "  m.n:\n"
      "    multivariate_normal: {paths: [p, q], mean: [0, 0], covariance: [[1, 2], [2, 1]]}\n";
  const std::string errors = Errors(yaml);
  EXPECT_NE(errors.find("study.yaml:2:50: dispersions.bodies.aux1.mass.normal.sigma: "
                        "'2 m' is length but dispersions.bodies.aux1.mass.normal.mean is mass"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find("study.yaml:3:22: dispersions.bodies.aux2.mass: unknown distribution "
                        "'normel'; did you mean 'normal'?"),
            std::string::npos)
      << errors;
  EXPECT_NE(errors.find("study.yaml:4:"), std::string::npos) << errors;
  EXPECT_NE(errors.find("is below lower"), std::string::npos) << errors;
  EXPECT_NE(errors.find("study.yaml:5:"), std::string::npos) << errors;
  EXPECT_NE(errors.find("the window holds only"), std::string::npos) << errors;
  EXPECT_NE(errors.find("give mean or mean_delta, not both"), std::string::npos) << errors;
  EXPECT_NE(errors.find("study.yaml:7:"), std::string::npos) << errors;
  EXPECT_NE(errors.find("sgima"), std::string::npos) << errors;
  EXPECT_NE(errors.find("study.yaml:8:"), std::string::npos) << errors;
  EXPECT_NE(errors.find("'k.l' is not a dispersed path"), std::string::npos) << errors;
  EXPECT_NE(errors.find("study.yaml:10:"), std::string::npos) << errors;
  EXPECT_NE(errors.find("not positive semi-definite: eigenvalue -1"), std::string::npos)
      << errors;

  // Through a file: LoadError lists every problem.
  const std::string file = testing::TempDir() + "/sepsim_bad_study.yaml";
  std::ofstream(file) << yaml;
  try {
    LoadDispersionSpec(file);
    ADD_FAILURE() << "expected a LoadError";
  } catch (const io::LoadError& e) {
    EXPECT_GE(e.diagnostics().size(), 8u);
    EXPECT_EQ(e.diagnostics()[0].ToString().rfind(file + ":2:", 0), 0u) << e.what();
  }
  std::remove(file.c_str());
}

TEST(ReadDispersionSpec, LookupErrors) {
  const std::string errors = Errors(R"(
dispersions:
  bodies.aux9.mass: {normal: {mean_delta: 0, sigma: 1 kg}}
  separation.release_angle: {normal: {mean_delta: 0, sigma: 1 m}}
  bodies.aux1.mass: {normal: {mean_delta: 0, sigma: 1 kg}}
  bodies.aux2.mass:
    derived: {terms: [{path: bodies.aux1.mass, coefficient: 1 m}]}
)",
                                    Scenario);
  EXPECT_NE(errors.find("'bodies.aux9.mass' is not a scenario path"), std::string::npos)
      << errors;
  EXPECT_NE(errors.find("expected an angle"), std::string::npos) << errors;
  EXPECT_NE(errors.find("coefficient"), std::string::npos) << errors;
}

TEST(ReadDispersionSpec, DerivedOrderAndDuplicates) {
  const std::string errors = Errors(R"(
dispersions:
  a: {derived: {terms: [{path: b}]}}
  b: {derived: {terms: [{path: c}]}}
  c: {normal: {mean: 0, sigma: 1}}
  c2: {derived: {terms: [{path: c}, {path: c, deviation_of: c}]}}
  grp: {multivariate_normal: {paths: [c, d], mean: [0, 0], covariance: [[1, 0], [0, 1]]}}
)");
  EXPECT_NE(errors.find("'b' is derived later in the file"), std::string::npos) << errors;
  EXPECT_EQ(errors.find("'c' is derived later"), std::string::npos) << errors;
  EXPECT_NE(errors.find("give exactly one of 'path' and 'deviation_of'"), std::string::npos)
      << errors;
  EXPECT_NE(errors.find("path 'c' is dispersed twice"), std::string::npos) << errors;
}

TEST(DrawSample, ReproducibleAndIndependentOfOtherEntries) {
  const DispersionSpec small = Read(R"(
dispersions:
  x: {normal: {mean: 1, sigma: 2}}
  y: {truncated_normal: {mean: 0, sigma: 1, lower: -1, upper: 1}}
)");
  const DispersionSpec large = Read(R"(
dispersions:
  z: {uniform: {lower: 0, upper: 1}}
  y: {truncated_normal: {mean: 0, sigma: 1, lower: -1, upper: 1}}
  w: {discrete: {values: [1, 2]}}
  x: {normal: {mean: 1, sigma: 2}}
)");
  for (uint64_t i = 0; i < 50; ++i) {
    const std::map<std::string, double> a = DrawSample(small, 99, i);
    EXPECT_EQ(a, DrawSample(small, 99, i));  // same (seed, index): same bits
    const std::map<std::string, double> b = DrawSample(large, 99, i);
    EXPECT_EQ(a.at("x"), b.at("x"));  // adding/reordering entries changes nothing
    EXPECT_EQ(a.at("y"), b.at("y"));
    EXPECT_NE(a.at("x"), DrawSample(small, 99, i + 1).at("x"));
    EXPECT_NE(a.at("x"), DrawSample(small, 100, i).at("x"));
    // The value is the stream's first normal: replayable from the index alone.
    EXPECT_EQ(a.at("x"), Stream(99, StreamId("x"), i).Normal(1.0, 2.0));
  }
}

TEST(DrawSample, RelativeEntryNeedsNominal) {
  DispersionSpec spec = Read("dispersions:\n  p: {normal: {mean_delta: 0, sigma: 1}}\n");
  EXPECT_THROW(DrawSample(spec, 1, 0), std::invalid_argument);
  // The draw is the nominal plus the stream's first N(0, 1) value, to rounding: two
  // nominals 1000 apart give draws 1000 apart, and the offset is the replayed normal
  // (|N(0, 1)| < 6, so neither check holds if the nominal is dropped or added twice).
  const double z = Stream(1, StreamId("p"), 0).Normal(0.0, 1.0);
  spec.nominal["p"] = 5.0;
  const double at5 = DrawSample(spec, 1, 0).at("p");
  spec.nominal["p"] = 1005.0;
  const double at1005 = DrawSample(spec, 1, 0).at("p");
  EXPECT_NEAR(at5, 5.0 + z, 1e-14);
  EXPECT_NEAR(at1005, 1005.0 + z, 1e-12);
  EXPECT_NEAR(at1005 - at5, 1000.0, 1e-12);
}

TEST(DrawSample, TruncatedRedrawLimitIsASamplingError) {
  // Accepted by the reader only with a large redraw limit ((1 − 0.00132)^20001 = 3e-12);
  // then force the limit down.
  DispersionSpec spec = Read(
      "dispersions:\n  p: {truncated_normal: {mean: 0, sigma: 1, lower: 3, upper: 4,\n"
      "                     max_redraws: 20000}}\n",
      {}, nullptr);
  auto& t = std::get<TruncatedNormalDistribution>(spec.dispersions[0].distribution);
  t.max_redraws = 0;  // P(inside) = 0.00132: the first draws of most samples fail
  int failures = 0;
  for (uint64_t i = 0; i < 20; ++i) {
    try {
      DrawSample(spec, 1, i);
    } catch (const SamplingError& e) {
      ++failures;
      EXPECT_EQ(std::string(e.what()).rfind("p: truncated normal", 0), 0u) << e.what();
    }
  }
  EXPECT_GE(failures, 15);
}

TEST(MultivariateNormal, CorrelationMatchesCovariance) {
  const DispersionSpec spec = Read(R"(
dispersions:
  g:
    multivariate_normal:
      paths: [a, b, c]
      mean: [1 m, 2 kg, 0]
      covariance: [[4, 1.2, 0.25], [1.2, 1, 0.3], [0.25, 0.3, 0.25]]
)");
  const int n = 20000;
  std::vector<double> a, b, c;
  for (uint64_t i = 0; i < n; ++i) {
    const std::map<std::string, double> x = DrawSample(spec, 2024, i);
    a.push_back(x.at("a"));
    b.push_back(x.at("b"));
    c.push_back(x.at("c"));
  }
  // Means: sd σ/√n; correlations: sd of r ≈ (1 − ρ²)/√n. 4 sd bounds each of the 9 checks
  // at two-sided 6e-5, i.e. the family at about 6e-4 (Bonferroni) — under our α = 0.001.
  const double sn = std::sqrt(double(n));
  EXPECT_NEAR(Mean(a), 1.0, 4 * 2.0 / sn);
  EXPECT_NEAR(Mean(b), 2.0, 4 * 1.0 / sn);
  EXPECT_NEAR(Mean(c), 0.0, 4 * 0.5 / sn);
  auto check_r = [&](const std::vector<double>& x, const std::vector<double>& y, double rho) {
    EXPECT_NEAR(PearsonCorrelation(x, y), rho, 4 * (1 - rho * rho) / sn);
  };
  check_r(a, b, 1.2 / (2.0 * 1.0));
  check_r(a, c, 0.25 / (2.0 * 0.5));
  check_r(b, c, 0.3 / (1.0 * 0.5));
  // Standard deviations: sd of s ≈ σ/√(2n).
  EXPECT_NEAR(StandardDeviation(a), 2.0, 4 * 2.0 / std::sqrt(2.0 * n));
  EXPECT_NEAR(StandardDeviation(b), 1.0, 4 * 1.0 / std::sqrt(2.0 * n));
  EXPECT_NEAR(StandardDeviation(c), 0.5, 4 * 0.5 / std::sqrt(2.0 * n));
}

TEST(MultivariateNormal, SingularCovarianceUsesTheEigenFactor) {
  MultivariateNormalDistribution m;
  m.covariance.resize(3, 3);
  // x1 = x2 (fully correlated), x3 independent: rank 2.
  m.covariance << 1, 1, 0, 1, 1, 0, 0, 0, 4;
  ASSERT_EQ(FactorCovariance(&m), "");
  // L L^T reproduces Σ to round-off of the eigendecomposition (~10 ε ‖Σ‖).
  EXPECT_LT((m.factor * m.factor.transpose() - m.covariance).cwiseAbs().maxCoeff(), 1e-14);
  const DispersionSpec spec = Read(R"(
dispersions:
  g: {multivariate_normal: {paths: [a, b], mean: [0, 0], covariance: [[1, 1], [1, 1]]}}
)");
  for (uint64_t i = 0; i < 100; ++i) {
    const std::map<std::string, double> x = DrawSample(spec, 5, i);
    EXPECT_NEAR(x.at("a"), x.at("b"), 1e-14 * (1 + std::fabs(x.at("a"))));
  }
  // Not PSD, and not symmetric: clear errors.
  m.covariance << 1, 2, 0, 2, 1, 0, 0, 0, 1;
  EXPECT_NE(FactorCovariance(&m).find("not positive semi-definite: eigenvalue -1"),
            std::string::npos);
  m.covariance << 1, 0.5, 0, 0.4, 1, 0, 0, 0, 1;
  EXPECT_NE(FactorCovariance(&m).find("not symmetric: entry (1,2)"), std::string::npos);
}

TEST(MultivariateNormal, CovarianceFile) {
  const std::string dir = testing::TempDir();
  {
    std::ofstream f(dir + "/sepsim_cov.csv");
    f << "# covariance of the calibration, SI\n"
         "aero.dcn, aero.dcm\n"
         "1e-4, 2e-5\n"
         "2e-5, 4e-4\n";
  }
  io::ReadContext context("study.yaml");
  const YAML::Node root = YAML::Load(
      "dispersions:\n"
      "  cal: {multivariate_normal: {paths: [aero.dcn, aero.dcm], mean_delta: [0, 0],\n"
      "                              covariance_file: sepsim_cov.csv}}\n");
  const DispersionSpec spec =
      ReadDispersionSpec(&context, root["dispersions"], "dispersions", {}, dir);
  ASSERT_TRUE(context.ok()) << io::FormatDiagnostics(context.diagnostics());
  const auto& m = std::get<MultivariateNormalDistribution>(spec.dispersions[0].distribution);
  EXPECT_EQ(m.covariance(1, 0), 2e-5);
  EXPECT_EQ(m.covariance(1, 1), 4e-4);
  std::remove((dir + "/sepsim_cov.csv").c_str());
}

TEST(DrawSample, UniformThroughTheSpecIsUniform) {
  const DispersionSpec spec = Read("dispersions:\n  u: {uniform: {lower: -3 ft, upper: 5 ft}}\n");
  std::vector<double> x;
  for (uint64_t i = 0; i < 20000; ++i) x.push_back(DrawSample(spec, 3, i).at("u"));
  const double lo = -3 * 0.3048, hi = 5 * 0.3048;
  auto cdf = [&](double v) { return std::clamp((v - lo) / (hi - lo), 0.0, 1.0); };
  // α = 0.001 as in random_test.cc.
  EXPECT_GT(KolmogorovSmirnovPValue(KolmogorovSmirnovStatistic(x, cdf), x.size()), 1e-3);
}

}  // namespace
}  // namespace sepsim::optimize
