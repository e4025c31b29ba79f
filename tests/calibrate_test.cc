// Calibration end to end: the study files of data/calibration (YAML reader), synthetic
// data made by Synthesize (what `sepsim synth` runs), recovery of 8 unknowns from captive
// trajectories within 3σ with the residual RMS at the injected noise, the coverage of the
// reported covariance over 100 noise seeds (a check that rejects σ mis-scaled by 20 %), the traverse study
// (70 table values, linear) against its closed form, Jacobians of the captive residuals
// vs central differences, and the command line (`sepsim calibrate`, `--help`). The
// hinge-release study (the first paper's abort and staging scenarios, 9 unknowns, the
// release event inside both fitted windows) the same way, when the HL-20 model is there.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "optimize/calibrate.h"
#include "optimize/calibration_study.h"
#include "optimize/statistics.h"
#include "sim/aero/table.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

namespace fs = std::filesystem;

const std::string kDir = std::string(SEPSIM_SOURCE_DIR) + "/data/calibration/";

fs::path TempDir(const std::string& name) {
  // Per process: another run of the suite on the machine must not write the same files.
  const fs::path d = fs::temp_directory_path() / ("sepsim_calibrate_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// The study with its data made afresh into a temp folder (seed overridable).
optimize::StudyFile Fresh(const std::string& study, const std::string& tag, uint64_t seed = 0) {
  optimize::StudyFile s = optimize::ReadStudyFile(kDir + study);
  if (seed) s.synth.seed = seed;
  const fs::path dir = TempDir(tag);
  optimize::Synthesize(s, dir.string());
  for (optimize::DataSetSpec& d : s.data) d.file = (dir / fs::path(d.file).filename()).string();
  return s;
}

TEST(CalibrateStudy, CaptiveRecoveryOfEightUnknownsWithinThreeSigma) {
  const optimize::StudyFile s = Fresh("captive_study.yaml", "captive");
  ASSERT_EQ(s.unknowns.size(), 8u);
  const optimize::CalibrationStudy study = optimize::LoadStudy(s);
  const optimize::CalibrationResult r = optimize::Calibrate(study);
  std::printf("%s", optimize::FormatReport(r).c_str());
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
  EXPECT_TRUE(r.converged) << r.termination;
  for (const optimize::UnknownEstimate& e : r.unknowns) {
    const double truth = s.synth.truth.at(e.path);
    EXPECT_LE(std::abs(e.estimate - truth), 3.0 * e.sigma) << e.path << " estimate " << e.estimate << " truth " << truth;
    EXPECT_GT(std::abs(e.initial - truth), 3.0 * e.sigma) << e.path << ": the start must be far from the truth";
  }
  // Residual RMS per channel ≈ the injected σ: 41 samples per channel, so RMS/σ has a
  // standard deviation ≈ 1/√82 ≈ 0.11 (less the 8 fitted directions); accept 0.65 … 1.35
  // (3σ). χ²/dof for 246 residuals − 8: sd √(2/238) ≈ 0.09; accept 0.7 … 1.3.
  for (const optimize::ChannelFit& c : r.channels) {
    EXPECT_GT(c.rms / c.sigma, 0.65) << c.channel;
    EXPECT_LT(c.rms / c.sigma, 1.35) << c.channel;
    EXPECT_GT(c.rms_initial, c.rms) << c.channel;
  }
  EXPECT_GT(r.chi2_initial / r.dof, 10.0) << "the start must fit badly";
  EXPECT_GT(r.chi2_per_dof, 0.7);
  EXPECT_LT(r.chi2_per_dof, 1.3);
}

// x with P(χ²_dof > x) = tail, by bisection on the survival function.
double ChiSquareUpperQuantile(double tail, double dof) {
  double lo = 0.0, hi = dof + 100.0 * std::sqrt(2.0 * dof) + 100.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (optimize::ChiSquareSurvival(mid, dof) > tail ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Whether the reported covariance, scaled by `sigma_scale`², is consistent with the errors:
// T = Σ_seeds eᵀ C⁻¹ e / sigma_scale², e = estimate − truth, is χ² with 8 per seed if C is
// right (independent seeds, Gaussian noise, linear near the solution); accept inside the
// two-sided band of false-alarm rate `alpha`.
struct CoverageCheck {
  double statistic, lower, upper;
  bool accepted;
};
CoverageCheck CheckCoverage(const std::vector<double>& mahalanobis, double sigma_scale, double alpha) {
  double t = 0.0;
  for (double d2 : mahalanobis) t += d2;
  t /= sigma_scale * sigma_scale;
  const double dof = 8.0 * static_cast<double>(mahalanobis.size());
  const double lower = ChiSquareUpperQuantile(1.0 - 0.5 * alpha, dof);
  const double upper = ChiSquareUpperQuantile(0.5 * alpha, dof);
  return {t, lower, upper, lower <= t && t <= upper};
}

// Coverage of the linearised covariance over 100 noise seeds of the captive study, with the
// Cmq prior removed (a prior centred off the truth biases the estimate, so its posterior
// intervals would not be frequentist intervals around the fixed truth). The 8-dimensional
// error of each seed, normalised by the reported covariance, is pooled as T ~ χ²_800
// (every interval used, the correlations within a seed accounted for). False-alarm rate
// 1e-3, two-sided: band [674.9, 938.2]. Power: σ all 20 % too large gives T ~ χ²_800/1.44,
// rejected with probability P(χ²_800 < 1.44·674.9) > 0.9999; 20 % too small, P(χ²_800 >
// 0.64·938.2) > 0.9999 (computed and asserted below; 50 seeds would give only 0.96 against
// σ too large). The check is run on the same fits with σ scaled by 1.2 and 0.8 on purpose:
// both must fail. Measured: T = 845.6 (8.46 per seed against 8). Cost: 100 calibrations,
// 4.5 s in the release build (the 50-seed count it replaces took 2 s).
TEST(CalibrateStudy, CaptiveCoverageRejectsSigmaMisScaledByTwentyPercent) {
  const int seeds = 100;
  const double alpha = 1e-3;
  std::vector<double> mahalanobis;
  int pooled = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int seed = 1; seed <= seeds; ++seed) {
    optimize::StudyFile s = Fresh("captive_study.yaml", "coverage", 1000 + seed);
    int priors = 0;
    for (optimize::Unknown& u : s.unknowns) priors += u.prior.has_value(), u.prior.reset();
    ASSERT_EQ(priors, 1) << "the shipped study has one prior (Cmq); the target assumes none";
    const optimize::CalibrationResult r = optimize::Calibrate(optimize::LoadStudy(s));
    ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
    ASSERT_TRUE(r.converged) << "seed " << seed << ": " << r.termination;
    Eigen::VectorXd e(8);
    for (int j = 0; j < 8; ++j) {
      ASSERT_FALSE(r.unknowns[j].at_bound) << "seed " << seed << " " << r.unknowns[j].path;
      e[j] = r.estimate[j] - s.synth.truth.at(r.unknowns[j].path);
      pooled += std::abs(e[j]) <= 2.0 * r.unknowns[j].sigma;
    }
    mahalanobis.push_back(e.dot(r.covariance.ldlt().solve(e)));
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const CoverageCheck right = CheckCoverage(mahalanobis, 1.0, alpha);
  const CoverageCheck too_large = CheckCoverage(mahalanobis, 1.2, alpha);
  const CoverageCheck too_small = CheckCoverage(mahalanobis, 0.8, alpha);
  const double dof = 8.0 * seeds;
  const double power_large = 1.0 - optimize::ChiSquareSurvival(1.44 * right.lower, dof);
  const double power_small = optimize::ChiSquareSurvival(0.64 * right.upper, dof);
  std::printf("captive coverage: T = %.1f for chi2_%d, band [%.1f, %.1f] at false alarm %g; sigma x1.2: T = %.1f, "
              "x0.8: T = %.1f; power at 20 %%: %.6f / %.6f; pooled +-2 sigma: %d of %d (expected %.1f); %.1f s\n",
              right.statistic, 8 * seeds, right.lower, right.upper, alpha, too_large.statistic,
              too_small.statistic, power_large, power_small, pooled, 8 * seeds, 8 * seeds * 0.9545, seconds);
  EXPECT_GT(power_large, 0.9999);
  EXPECT_GT(power_small, 0.9999);
  EXPECT_TRUE(right.accepted) << "the reported covariance does not describe the errors";
  EXPECT_FALSE(too_large.accepted) << "σ 20 % too large passes: the check has no power";
  EXPECT_FALSE(too_small.accepted) << "σ 20 % too small passes: the check has no power";
}

TEST(CalibrateStudy, CaptiveJacobianFromJetsMatchesCentralDifferences) {
  const optimize::StudyFile s = Fresh("captive_study.yaml", "captive_jac");
  optimize::CalibrationStudy study = optimize::LoadStudy(s);
  // Central differences need a step well above the integration noise: h = 1e-4·|x_j| and
  // rtol = atol = 1e-12 make the noise ≈ 1e-12·|y|/(σ h) ≲ 0.02 (|y|/σ ≈ 2e4, h ≥ 1e-6),
  // the truncation (h/x)² ≈ 1e-8 relative; the Jets are exact for the discrete solution.
  study.captive[0].problem.integrator.rtol = 1e-12;
  study.captive[0].problem.integrator.atol = 1e-12;
  study.solver.central_difference_step = 1e-4;
  Eigen::VectorXd x(8);
  for (int j = 0; j < 8; ++j) x[j] = s.unknowns[j].initial;
  Eigen::VectorXd rj, rc;
  Eigen::MatrixXd Jj, Jc;
  optimize::EvaluateStudy(study, x, optimize::DerivativeMethod::kJet, &rj, &Jj);
  optimize::EvaluateStudy(study, x, optimize::DerivativeMethod::kCentralDifference, &rc, &Jc);
  EXPECT_LT((rj - rc).cwiseAbs().maxCoeff(), 1e-6 * rc.cwiseAbs().maxCoeff());
  // Per column, relative to the column's largest entry (noise 0.02 against columns of
  // 0.6 … 3500): 1e-3 fails for a wrong derivative and passes for the expected noise.
  for (int j = 0; j < 8; ++j) {
    const double scale = Jj.col(j).cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0) << j;
    EXPECT_LT((Jj.col(j) - Jc.col(j)).cwiseAbs().maxCoeff(), 1e-3 * scale) << s.unknowns[j].path;
  }
}

TEST(CalibrateStudy, TraverseOfSeventyTableValuesEqualsClosedForm) {
  const optimize::StudyFile s = Fresh("traverse_study.yaml", "traverse");
  ASSERT_EQ(s.unknowns.size(), 70u);
  optimize::CalibrationStudy study = optimize::LoadStudy(s);
  study.solver.function_tolerance = 1e-16;
  study.solver.parameter_tolerance = 1e-16;
  study.solver.gradient_tolerance = 1e-20;
  const optimize::CalibrationResult r = optimize::Calibrate(study);
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message << "\n" << (r.unidentifiable.empty() ? "" : r.unidentifiable[0]);
  // Closed form from the (exact, linear) Jacobian at 0: r(x) = r(0) + J x.
  Eigen::VectorXd r0;
  Eigen::MatrixXd J;
  optimize::EvaluateStudy(study, Eigen::VectorXd::Zero(70), optimize::DerivativeMethod::kJet, &r0, &J);
  const Eigen::MatrixXd N = J.transpose() * J;
  const Eigen::VectorXd x = N.ldlt().solve(-J.transpose() * r0);
  const Eigen::MatrixXd C = N.inverse();
  // As in optimize/calibrate_test.cc: linear problem, LM stops at the minimiser; the 70×70
  // normal matrix is worse conditioned (corner nodes are seen weakly), so 1e-9 of σ.
  for (int j = 0; j < 70; ++j) {
    EXPECT_NEAR(r.estimate[j], x[j], 1e-9 * std::sqrt(C(j, j)) + 1e-12) << s.unknowns[j].path;
    EXPECT_NEAR(r.unknowns[j].sigma, std::sqrt(C(j, j)), 1e-9 * std::sqrt(C(j, j))) << s.unknowns[j].path;
  }
  // And the truth (the table's values) is recovered within 3σ for (nearly) all of them.
  int inside = 0;
  for (int j = 0; j < 70; ++j) {
    const optimize::UnknownEstimate& e = r.unknowns[j];
    inside += std::abs(e.estimate - s.scenarios.at("sep").bodies[1].aero.interference[0].table->outputs[j / 35].table.values()[j % 35]) <= 3 * e.sigma;
  }
  EXPECT_GE(inside, 67);  // P(|z| > 3) = 0.27 %: 70 draws give ≥ 3 outside with p ≈ 1e-3
}

std::string ErrorOf(const std::string& text, const std::string& name) {
  const fs::path f = fs::path(kDir) / name;  // beside the shipped studies (relative paths)
  std::ofstream(f) << text;
  std::string what = "(no error)";
  try {
    const optimize::StudyFile s = optimize::ReadStudyFile(f.string());
    optimize::Calibrate(optimize::LoadStudy(s));
  } catch (const std::exception& e) {
    what = e.what();
  }
  fs::remove(f);
  return what;
}

// The abort and staging scenarios name the HL-20 model as ../../shared/data/hl20/HL20_aero.dml.
#define SEPSIM_REQUIRE_HL20_MODEL()                                                           \
  SEPSIM_REQUIRE_SHARED_DATA();                                                               \
  if (!fs::exists(testing::ProblemPath("../../shared/data/hl20/HL20_aero.dml")))              \
  GTEST_SKIP() << "HL-20 model absent: ../shared/data/hl20/HL20_aero.dml beside the project " \
                  "is needed by problems/abort_mach1p63.yaml and staging_mach4.yaml"

// The release event of a data set's scenario at the given unknowns (SI, study order).
double ReleaseTime(const optimize::StudyFile& s, const optimize::CalibrationStudy& study, size_t set,
                   const Eigen::VectorXd& x) {
  sim::Parameters<double> p;
  for (size_t j = 0; j < s.unknowns.size(); ++j) {
    const optimize::Unknown& u = s.unknowns[j];
    if (u.scenario.empty() || u.scenario == study.captive[set].scenario) p.Set(u.path, x[j]);
  }
  const sim::SimulationResult<double> r = sim::Simulate(sim::BuildModel(study.captive[set].problem, p));
  EXPECT_TRUE(r.ok());
  for (const auto& e : r.integration.events)
    if (e.name.find("aux_hinge") != std::string::npos) return e.time;
  ADD_FAILURE() << "no release event in data set " << study.captive[set].name;
  return std::nan("");
}

TEST(CalibrateStudy, HingeReleaseRecoveryOfFiveUnknownsOnAbortAndStaging) {
  SEPSIM_REQUIRE_HL20_MODEL();
  const optimize::StudyFile s = Fresh("hinge_release_study.yaml", "hinge");
  ASSERT_EQ(s.unknowns.size(), 5u);
  const optimize::CalibrationStudy study = optimize::LoadStudy(s);
  ASSERT_EQ(study.captive.size(), 2u);
  const optimize::CalibrationResult r = optimize::Calibrate(study);
  std::printf("%s", optimize::FormatReport(r).c_str());
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
  EXPECT_TRUE(r.converged) << r.termination;
  // The release lies inside both fitted windows, at the truth and at the estimate, with
  // data on both sides of it (≥ 10 samples after: 0.5 s of free flight).
  Eigen::VectorXd truth(5);
  for (int j = 0; j < 5; ++j) truth[j] = s.synth.truth.at(r.unknowns[j].path);
  for (size_t k = 0; k < 2; ++k) {
    const Eigen::VectorXd& t = study.captive[k].times;
    for (const Eigen::VectorXd* x : std::vector<const Eigen::VectorXd*>{&truth, &r.estimate}) {
      const double te = ReleaseTime(s, study, k, *x);
      std::printf("%s: release at %.4f s, data %.2f … %.2f s\n", study.captive[k].name.c_str(), te, t[0],
                  t[t.size() - 1]);
      EXPECT_GT(te, t[0] + 1.0) << study.captive[k].name;
      EXPECT_LT(te, t[t.size() - 1] - 0.5) << study.captive[k].name;
    }
  }
  for (const optimize::UnknownEstimate& e : r.unknowns) {
    const double tv = s.synth.truth.at(e.path);
    EXPECT_LE(std::abs(e.estimate - tv), 3.0 * e.sigma) << e.path << " estimate " << e.estimate << " truth " << tv;
    EXPECT_GT(std::abs(e.initial - tv), 3.0 * e.sigma) << e.path << ": the start must be far from the truth";
  }
  // Residual RMS per channel ≈ the injected σ: 61 (abort) or 71 (staging) samples per
  // channel, RMS/σ has a standard deviation ≈ 1/√(2·61) ≈ 0.09; accept 0.65 … 1.35 (≈ 4σ).
  // χ²/dof for 366 + 426 residuals − 5: sd √(2/787) ≈ 0.05; accept 0.8 … 1.2 (4σ).
  for (const optimize::ChannelFit& c : r.channels) {
    EXPECT_GT(c.rms / c.sigma, 0.65) << c.data_set << " / " << c.channel;
    EXPECT_LT(c.rms / c.sigma, 1.35) << c.data_set << " / " << c.channel;
  }
  EXPECT_GT(r.chi2_initial / r.dof, 10.0) << "the start must fit badly";
  EXPECT_GT(r.chi2_per_dof, 0.8);
  EXPECT_LT(r.chi2_per_dof, 1.2);
}

TEST(CalibrateStudy, HingeReleaseJacobianFromJetsMatchesCentralDifferences) {
  // Through the release: after the event every sample's Jet time carries d t_release/dp
  // (the samples sit at t_release(p) + const), which the residuals' interpolation at the
  // fixed data times must turn into ∂y/∂p at fixed t = ∂y/∂p|node − ẏ·dt_node/dp. Central
  // differences see that directly. Steps as in CaptiveJacobianFromJetsMatchesCentralDifferences
  // (rtol = atol = 1e-12, h = 1e-4·|x_j|). Tolerance 1e-3 of the column: before the release
  // the two agree to ≤ 3e-5 (CD noise and truncation); after it the Jets' ẏ is the slope
  // of the cubic through 4 samples 0.05 s apart, error O(Δ³ y⁗): measured ≤ 4e-4. Ignoring
  // the node times' derivatives (a mutation tried once) gives errors ≈ 1 (100 %).
  SEPSIM_REQUIRE_HL20_MODEL();
  const optimize::StudyFile s = Fresh("hinge_release_study.yaml", "hinge_jac");
  optimize::CalibrationStudy study = optimize::LoadStudy(s);
  for (auto& d : study.captive) {
    d.problem.integrator.rtol = 1e-12;
    d.problem.integrator.atol = 1e-12;
  }
  study.solver.central_difference_step = 1e-4;
  const int P = static_cast<int>(s.unknowns.size());
  Eigen::VectorXd x(P);
  for (int j = 0; j < P; ++j) x[j] = s.unknowns[j].initial;
  Eigen::VectorXd rj, rc;
  Eigen::MatrixXd Jj, Jc;
  optimize::EvaluateStudy(study, x, optimize::DerivativeMethod::kJet, &rj, &Jj);
  optimize::EvaluateStudy(study, x, optimize::DerivativeMethod::kCentralDifference, &rc, &Jc);
  EXPECT_LT((rj - rc).cwiseAbs().maxCoeff(), 1e-6 * rc.cwiseAbs().maxCoeff());
  // Per data set and column, relative to the block's largest entry; and separately on
  // the rows after the release, where the event-time derivative enters.
  int row = 0;
  for (size_t k = 0; k < study.captive.size(); ++k) {
    const auto& d = study.captive[k];
    const int C = static_cast<int>(d.channels.size()), rows = static_cast<int>(d.times.size());
    const double te = ReleaseTime(s, study, k, x);
    int first_after = 0;
    while (first_after < rows && d.times[first_after] <= te) ++first_after;
    ASSERT_LT(first_after, rows - 5) << d.name;
    for (int j = 0; j < P; ++j) {
      const Eigen::MatrixXd Bj = Jj.block(row, j, rows * C, 1), Bc = Jc.block(row, j, rows * C, 1);
      const double scale = Bj.cwiseAbs().maxCoeff();
      if (!(scale > 0.0)) {  // unknowns of the other scenario: zero in both
        EXPECT_EQ(Bc.cwiseAbs().maxCoeff(), 0.0) << d.name << " " << s.unknowns[j].path;
        continue;
      }
      EXPECT_LT((Bj - Bc).cwiseAbs().maxCoeff(), 1e-3 * scale) << d.name << " " << optimize::UnknownLabel(s.unknowns[j]);
      const int a = first_after * C, n = (rows - first_after) * C;
      const double after = Bj.middleRows(a, n).cwiseAbs().maxCoeff();
      EXPECT_GT(after, 0.1 * scale) << d.name << " " << s.unknowns[j].path << ": the rows after the release must matter";
      const double err = (Bj.middleRows(a, n) - Bc.middleRows(a, n)).cwiseAbs().maxCoeff() / after;
      const double top = Bj.topRows(a).cwiseAbs().maxCoeff();  // ≈ 0 for the release angle
      const double before = top > 1e-6 * scale ? (Bj.topRows(a) - Bc.topRows(a)).cwiseAbs().maxCoeff() / top : 0.0;
      std::printf("%s %-58s max |Jet − CD| / max |J|: before the release %.1e, after %.1e\n", d.name.c_str(),
                  optimize::UnknownLabel(s.unknowns[j]).c_str(), before, err);
      EXPECT_LT(err, 1e-3) << d.name << " " << optimize::UnknownLabel(s.unknowns[j]) << " after the release";
    }
    row += rows * C;
  }
}

TEST(CalibrateStudy, HingeReleaseShippedDataAndScenarioQualifiers) {
  SEPSIM_REQUIRE_HL20_MODEL();
  const optimize::StudyFile s = optimize::ReadStudyFile(kDir + "hinge_release_study.yaml");
  // Qualified unknowns: labels "KEY:path", read only by that scenario's data sets.
  EXPECT_EQ(optimize::UnknownLabel(s.unknowns[2]), "abort:joints.aux_hinge.phases[0].until[0].threshold");
  EXPECT_NEAR(s.unknowns[2].initial, 20.0 * M_PI / 180.0, 1e-12);  // abort's release angle, not staging's 10°
  EXPECT_NEAR(s.unknowns[4].initial, 68.3 * 0.3048, 1e-9);           // staging's CG station
  const fs::path dir = TempDir("again_hinge");
  for (const std::string& f : optimize::Synthesize(s, dir.string())) {
    std::ifstream a(f), b(kDir + fs::path(f).filename().string());
    std::stringstream sa, sb;
    sa << a.rdbuf();
    sb << b.rdbuf();
    EXPECT_EQ(sa.str(), sb.str()) << f;
  }
  // A qualifier that names no scenario, and a path the qualified scenario does not read.
  std::ifstream in(kDir + "hinge_release_study.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string t = ss.str();
  const std::string q = "    scenario: staging\n";
  t.replace(t.find(q), q.size(), "    scenario: stagin\n");
  std::string e = ErrorOf(t, "bad_hinge1.yaml");
  EXPECT_NE(e.find("unknown 'bodies.aux.cg[0]': no scenario 'stagin' in scenarios (did you mean 'staging'?)"),
            std::string::npos) << e;
  t = ss.str();
  const std::string u = "  - path: bodies.aux.aero.reference.area\n";
  t.replace(t.find(u), u.size(),
            u + "  - path: bodies.aux.aero.interference.near_core.scale.dCN\n    scenario: abort\n");
  e = ErrorOf(t, "bad_hinge2.yaml");
  EXPECT_NE(e.find("unknown 'abort:bodies.aux.aero.interference.near_core.scale.dCN': no data set's model "
                   "reads this path in scenario 'abort'"),
            std::string::npos) << e;
  // The same path for every scenario and again for one of them.
  t = ss.str();
  const std::string a = "  - path: bodies.aux.aero.reference.area\n";
  t.replace(t.find(a), a.size(), a + a + "    scenario: abort\n");
  e = ErrorOf(t, "bad_hinge3.yaml");
  EXPECT_NE(e.find("unknown 'abort:bodies.aux.aero.reference.area' is declared twice (once for every scenario, "
                   "once for 'abort')"),
            std::string::npos) << e;
}

TEST(CalibrateStudy, BadStudiesNameFileAndLine) {
  std::ifstream in(kDir + "captive_study.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string base = ss.str();
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = base;
    const size_t k = t.find(from);
    EXPECT_NE(k, std::string::npos) << from;
    return t.replace(k, from.size(), to);
  };
  std::string e = ErrorOf(with("bodies.aux.aero.coefficients.CA", "bodies.aux.aero.coefficients.CX"), "bad1.yaml");
  EXPECT_NE(e.find("bad1.yaml:8:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown 'bodies.aux.aero.coefficients.CX': no data set's model reads this path (did you mean"),
            std::string::npos) << e;
  e = ErrorOf(with("lower: 0 deg/s", "lower: 10 deg/s"), "bad2.yaml");
  EXPECT_NE(e.find("bad2.yaml:16:"), std::string::npos) << e;
  EXPECT_NE(e.find("is outside its bounds"), std::string::npos) << e;
  e = ErrorOf(with("channels: {aux.x", "chanels: {aux.x"), "bad3.yaml");
  EXPECT_NE(e.find("unknown key 'chanels' in a data set (did you mean 'channels'?)"), std::string::npos) << e;
  // Data: a channel not in the file, and a NaN in a row.
  const fs::path dir = TempDir("bad_data");
  const std::string csv = (dir / "c.csv").string();
  std::ofstream(csv) << "# x\ntime {s},aux.x {m},aux.z {m},aux.pitch {deg},core.x {m},core.z {m}\n0,1,2,3,4,5\n0.05,1,nan,3,4,5\n";
  e = ErrorOf(with("file: captive_aux_separation.csv", "file: " + csv), "bad4.yaml");
  EXPECT_NE(e.find(csv + ":2:1: no column 'core.pitch' (a channel of the data set) in the header"), std::string::npos) << e;
  std::ofstream(csv) << "# x\ntime {s},aux.x {m},aux.z {m},aux.pitch {deg},core.x {m},core.z {m},core.pitch {deg}\n0,1,2,3,4,5,6\n0.05,1,nan,3,4,5,6\n";
  e = ErrorOf(with("file: captive_aux_separation.csv", "file: " + csv), "bad5.yaml");
  EXPECT_NE(e.find(csv + ":4: column 'aux.z' is NaN (row 2 of the data)"), std::string::npos) << e;
  // A channel the scenario does not have.
  std::ofstream(csv) << "time {s},aux.xx {m},aux.z {m},aux.pitch {deg},core.x {m},core.z {m},core.pitch {deg}\n0,1,2,3,4,5,6\n";
  std::string t = with("channels: {aux.x: 0.05 m, aux.z", "channels: {aux.xx: 0.05 m, aux.z");
  t.replace(t.find("file: captive_aux_separation.csv"), 32, "file: " + csv);
  e = ErrorOf(t, "bad6.yaml");
  EXPECT_NE(e.find(csv + ": channel 'aux.xx' is not an output of scenario 'aux_separation' (did you mean 'aux.x'?)"),
            std::string::npos) << e;
}

TEST(CalibrateStudy, ShippedDataAreWhatSynthMakes) {
  // data/calibration/*.csv were made by `sepsim synth` with the study's seed: the same
  // numbers come out again (byte for byte: the noise streams are counter-based).
  for (const char* study : {"captive_study.yaml", "traverse_study.yaml"}) {
    const optimize::StudyFile s = optimize::ReadStudyFile(kDir + study);
    const fs::path dir = TempDir(std::string("again_") + study);
    for (const std::string& f : optimize::Synthesize(s, dir.string())) {
      std::ifstream a(f), b(kDir + fs::path(f).filename().string());
      std::stringstream sa, sb;
      sa << a.rdbuf();
      sb << b.rdbuf();
      EXPECT_EQ(sa.str(), sb.str()) << f;
    }
  }
}

TEST(CalibrateCommand, RunsAndWritesItsOutputs) {
  const fs::path out = TempDir("cli");
  const char* bin = std::getenv("SEPSIM_BINARY_DIR");
  if (!bin) GTEST_SKIP() << "SEPSIM_BINARY_DIR is not set (ctest sets it): cannot find the sepsim binary";
  const std::string exe = std::string(bin) + "/cli/sepsim";
  ASSERT_EQ(std::system((exe + " calibrate --help > " + (out / "help.txt").string()).c_str()), 0);
  std::ifstream h(out / "help.txt");
  std::stringstream hs;
  hs << h.rdbuf();
  EXPECT_NE(hs.str().find("study"), std::string::npos);
  const int rc = std::system((exe + " calibrate " + kDir + "traverse_study.yaml --out " + out.string() + " > " +
                              (out / "log.txt").string() + " 2>&1").c_str());
  ASSERT_EQ(rc, 0);
  for (const char* f : {"estimates.csv", "covariance.csv", "fit.json", "overrides.txt", "report.txt",
                        "aux.near_core.calibrated.yaml"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  // A bad study: exit status 2 and the message on stderr.
  std::ofstream(out / "bad.yaml") << "name: x\nscenarios: {}\n";
  EXPECT_EQ(std::system((exe + " calibrate " + (out / "bad.yaml").string() + " --out " + out.string() + " 2> " +
                         (out / "err.txt").string()).c_str()) >> 8, 2);
}

}  // namespace
}  // namespace sepsim
