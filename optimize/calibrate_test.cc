// Calibration core on traverse data: a model linear in its unknowns gives the closed-form
// weighted least-squares solution and covariance; Jet Jacobians vs central differences;
// rank deficiency named; bad inputs (unknown path, bounds, missing channel, NaN) named by
// file and row.
#include "optimize/calibrate.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <type_traits>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "optimize/calibration_study.h"
#include "optimize/random.h"

namespace sepsim::optimize {
namespace {

namespace fs = std::filesystem;

std::string TempFile(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("sepsim_calibrate_test_" + name);
  std::ofstream(p) << text;
  return p.string();
}

// Basis of the linear model: dCN = θ0 + θ1 dx + θ2 dz + θ3 dx dz; dCm = 0.5 θ0 − θ3 dz.
double Basis(const std::string& ch, int j, double dx, double dz) {
  if (ch == "dCN") {
    const double b[4] = {1.0, dx, dz, dx * dz};
    return b[j];
  }
  const double b[4] = {0.5, 0.0, 0.0, -dz};
  return b[j];
}
const char* kPaths[4] = {"lin.theta0", "lin.theta1", "lin.theta2", "lin.theta3"};

auto LinearModel() {
  return MakeTraverseModel([](const std::string& ch, const TraversePoint& p, const auto& u) {
    using T = std::decay_t<decltype(u.Get("", 0.0))>;
    T y(0.0);
    for (int j = 0; j < 4; ++j) y += u.Get(kPaths[j], 0.0) * Basis(ch, j, p.Get("dx_over_l"), p.Get("dz_over_l"));
    return y;
  });
}

struct LinearCase {
  Eigen::Vector4d truth{0.01, -0.02, 0.03, 0.015};
  double sigma_cn = 0.002, sigma_cm = 0.001;
  std::vector<Eigen::Vector2d> points;
  Eigen::MatrixXd measured;  // points × 2 (dCN, dCm)
  std::string file;
};

LinearCase MakeLinearCase(uint64_t seed) {
  LinearCase c;
  std::ostringstream csv;
  csv << "# test data\ndx_over_l {-},dz_over_l {-},dCN {-},dCm {-}\n";
  for (double dx : {-1.0, -0.5, 0.0, 0.5})
    for (double dz : {0.1, 0.4, 0.8}) c.points.emplace_back(dx, dz);
  c.measured.resize(c.points.size(), 2);
  for (size_t i = 0; i < c.points.size(); ++i) {
    Stream rng(seed, 7, i);
    for (int k = 0; k < 2; ++k) {
      const std::string ch = k ? "dCm" : "dCN";
      double y = 0;
      for (int j = 0; j < 4; ++j) y += c.truth[j] * Basis(ch, j, c.points[i][0], c.points[i][1]);
      c.measured(i, k) = y + rng.Normal(0.0, k ? c.sigma_cm : c.sigma_cn);
    }
    char line[200];
    std::snprintf(line, sizeof line, "%.17g,%.17g,%.17g,%.17g\n", c.points[i][0], c.points[i][1], c.measured(i, 0),
                  c.measured(i, 1));
    csv << line;
  }
  c.file = TempFile("linear_" + std::to_string(seed) + ".csv", csv.str());
  return c;
}

CalibrationStudy LinearStudy(const LinearCase& c) {
  CalibrationStudy s;
  s.name = "linear";
  for (int j = 0; j < 4; ++j) {
    Unknown u;
    u.path = kPaths[j];
    u.initial = 0.0;
    u.origin = "study.yaml:" + std::to_string(3 + j);
    s.unknowns.push_back(u);
  }
  s.unknowns[2].prior = Prior{0.02, 0.01};
  s.traverse.push_back(LoadTraverse("trav", c.file, {"dx_over_l", "dz_over_l"},
                                    {{"dCN", c.sigma_cn}, {"dCm", c.sigma_cm}}, LinearModel()));
  s.solver.function_tolerance = 1e-16;
  s.solver.gradient_tolerance = 1e-20;
  s.solver.parameter_tolerance = 1e-16;
  s.solver.max_iterations = 200;
  return s;
}

TEST(Calibrate, LinearTraverseEqualsClosedFormLeastSquares) {
  const LinearCase c = MakeLinearCase(1);
  const CalibrationStudy s = LinearStudy(c);
  const CalibrationResult r = Calibrate(s);
  // Closed form: whitened rows A θ ≈ b (data / σ, plus the prior row), θ = (AᵀA)⁻¹Aᵀb,
  // C = (AᵀA)⁻¹.
  const int n = static_cast<int>(c.points.size());
  Eigen::MatrixXd A(2 * n + 1, 4);
  Eigen::VectorXd b(2 * n + 1);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 2; ++k) {
      const double sg = k ? c.sigma_cm : c.sigma_cn;
      for (int j = 0; j < 4; ++j) A(2 * i + k, j) = Basis(k ? "dCm" : "dCN", j, c.points[i][0], c.points[i][1]) / sg;
      b[2 * i + k] = c.measured(i, k) / sg;
    }
  A.row(2 * n).setZero();
  A(2 * n, 2) = 1.0 / 0.01;
  b[2 * n] = 0.02 / 0.01;
  const Eigen::MatrixXd N = A.transpose() * A;
  const Eigen::Vector4d theta = N.ldlt().solve(A.transpose() * b);
  const Eigen::Matrix4d C = N.inverse();
  // 1e-9 relative: the problem is exactly linear, so Levenberg–Marquardt ends at the exact
  // minimiser up to its parameter tolerance (1e-16 relative steps) and the rounding of a
  // well-conditioned (cond ≈ 1e2) 4×4 solve, ~1e-13; Ceres' covariance is the SVD inverse
  // of the same whitened Jacobian A (Jets of a linear model are exact).
  ASSERT_TRUE(r.covariance_ok) << r.covariance_message;
  for (int j = 0; j < 4; ++j) {
    EXPECT_NEAR(r.estimate[j], theta[j], 1e-9 * std::max(std::abs(theta[j]), std::sqrt(C(j, j)))) << j;
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(r.covariance(j, k), C(j, k), 1e-9 * std::sqrt(C(j, j) * C(k, k)));
  }
  EXPECT_EQ(r.num_residuals, 2 * n + 1);
  EXPECT_EQ(r.dof, 2 * n + 1 - 4);
  EXPECT_NEAR(r.chi2, (A * theta - b).squaredNorm(), 1e-9 * r.chi2);
  EXPECT_TRUE(r.unidentifiable.empty());
}

TEST(Calibrate, JetJacobianMatchesCentralDifferences) {
  // A nonlinear traverse model: dCN = θ0 exp(θ1 dx) + θ2 dz², dCm = θ0 θ2 sin(dx + θ1).
  const LinearCase c = MakeLinearCase(2);
  CalibrationStudy s;
  for (int j = 0; j < 3; ++j) {
    Unknown u;
    u.path = kPaths[j];
    u.initial = 0.1 * (j + 1);
    s.unknowns.push_back(u);
  }
  s.traverse.push_back(LoadTraverse(
      "trav", c.file, {"dx_over_l", "dz_over_l"}, {{"dCN", 0.002}, {"dCm", 0.001}},
      MakeTraverseModel([](const std::string& ch, const TraversePoint& p, const auto& u) {
        using std::exp;
        using std::sin;
        const auto t0 = u.Get(kPaths[0], 0.0), t1 = u.Get(kPaths[1], 0.0), t2 = u.Get(kPaths[2], 0.0);
        const double dx = p.Get("dx_over_l"), dz = p.Get("dz_over_l");
        return ch == "dCN" ? decltype(t0)(t0 * exp(t1 * dx) + t2 * dz * dz) : decltype(t0)(t0 * t2 * sin(dx + t1));
      })));
  const Eigen::Vector3d x(0.02, -0.3, 0.05);
  Eigen::VectorXd rj, rc;
  Eigen::MatrixXd Jj, Jc;
  EvaluateStudy(s, x, DerivativeMethod::kJet, &rj, &Jj);
  EvaluateStudy(s, x, DerivativeMethod::kCentralDifference, &rc, &Jc);
  EXPECT_LT((rj - rc).cwiseAbs().maxCoeff(), 1e-12 * (1.0 + rc.cwiseAbs().maxCoeff()));  // same values
  // Central differences with h = 1e-6 (|x| + 1) on smooth functions: truncation
  // O(h² f''') ≲ 1e-12·|J| scale plus rounding ε|r|/h ≈ 1e-10·|r|; |r| ≲ 50 here.
  EXPECT_LT((Jj - Jc).cwiseAbs().maxCoeff(), 1e-7 * Jj.cwiseAbs().maxCoeff());
}

TEST(Calibrate, RankDeficientStudyNamesTheUnknowns) {
  const LinearCase c = MakeLinearCase(3);
  CalibrationStudy s;
  for (const char* p : {"a.gain", "a.offset", "b.other"}) {
    Unknown u;
    u.path = p;
    u.initial = 0.01;
    s.unknowns.push_back(u);
  }
  // gain and offset enter only as their sum: a null direction (1, −1, 0).
  s.traverse.push_back(LoadTraverse(
      "trav", c.file, {"dx_over_l", "dz_over_l"}, {{"dCN", 0.002}},
      MakeTraverseModel([](const std::string&, const TraversePoint& p, const auto& u) {
        return (u.Get("a.gain", 0.0) + u.Get("a.offset", 0.0)) * p.Get("dx_over_l") +
               u.Get("b.other", 0.0) * p.Get("dz_over_l");
      })));
  const CalibrationResult r = Calibrate(s);
  EXPECT_FALSE(r.covariance_ok);
  ASSERT_EQ(r.unidentifiable.size(), 1u);
  const std::string& m = r.unidentifiable[0];
  EXPECT_NE(m.find("cannot separate 'a.gain' and 'a.offset'"), std::string::npos) << m;
  EXPECT_EQ(m.find("b.other"), std::string::npos) << m;
  EXPECT_TRUE(std::isnan(r.unknowns[0].sigma));
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Calibrate, BadInputsNameFileAndRow) {
  const LinearCase c = MakeLinearCase(4);
  // Unknown path with a did-you-mean, and bounds that exclude the start.
  CalibrationStudy s = LinearStudy(c);
  s.unknowns[1].path = "lin.theta_1";
  s.unknowns[3].lower = 0.5;
  const std::string e = ErrorOf([&] { Calibrate(s); });
  EXPECT_NE(e.find("study.yaml:4: unknown 'lin.theta_1': no data set's model reads this path (did you mean 'lin.theta1'?)"),
            std::string::npos) << e;
  EXPECT_NE(e.find("study.yaml:6: unknown 'lin.theta3': the initial value 0 is outside its bounds [0.5, +inf]"),
            std::string::npos) << e;
  // Missing channel, with a did-you-mean.
  const std::string m = ErrorOf([&] {
    LoadTraverse("trav", c.file, {"dx_over_l", "dz_over_l"}, {{"dCn", 0.1}}, LinearModel());
  });
  EXPECT_NE(m.find(c.file + ":2:1: no column 'dCn' (a measured increment) in the header (did you mean 'dCN'?)"),
            std::string::npos) << m;
  // NaN in a row: file, line and row.
  const std::string f = TempFile("nan.csv", "# x\ndx_over_l,dz_over_l,dCN\n0,0.1,0.01\n0.5,nan,0.02\n");
  const std::string n = ErrorOf([&] { LoadTraverse("trav", f, {"dx_over_l", "dz_over_l"}, {{"dCN", 0.1}}, LinearModel()); });
  EXPECT_NE(n.find(f + ":4: column 'dz_over_l' is NaN (row 2 of the data)"), std::string::npos) << n;
  // A row with a missing value.
  const std::string g = TempFile("short.csv", "dx_over_l,dz_over_l,dCN\n0,0.1\n");
  const std::string h = ErrorOf([&] { LoadTraverse("trav", g, {"dx_over_l", "dz_over_l"}, {{"dCN", 0.1}}, LinearModel()); });
  EXPECT_NE(h.find(g + ":2: 2 values, the header has 3 columns"), std::string::npos) << h;
}

TEST(Calibrate, CoverageOfTwoSigmaIntervalsOnTheLinearModel) {
  // 200 noise seeds of the linear case. For a linear model with Gaussian noise the ±2σ
  // interval of each unknown contains the truth with probability 0.9545 exactly. One
  // unknown per seed (j = seed mod 4) keeps the trials independent: X ~ Binomial(200,
  // 0.9545) under the hypothesis; we reject when the two-sided exact binomial p < 0.001.
  int inside = 0;
  const int seeds = 200;
  for (int seed = 0; seed < seeds; ++seed) {
    LinearCase c = MakeLinearCase(100 + seed);
    CalibrationStudy s = LinearStudy(c);
    s.unknowns[2].prior.reset();  // the truth is the prior-free estimate's centre
    const CalibrationResult r = Calibrate(s);
    const int j = seed % 4;
    inside += std::abs(r.estimate[j] - c.truth[j]) <= 2.0 * r.unknowns[j].sigma;
  }
  const double p = 0.954499736103642;
  auto pmf = [&](int k) { return std::exp(std::lgamma(seeds + 1.0) - std::lgamma(k + 1.0) - std::lgamma(seeds - k + 1.0) +
                                          k * std::log(p) + (seeds - k) * std::log(1 - p)); };
  double lower = 0, upper = 0;
  for (int k = 0; k <= inside; ++k) lower += pmf(k);
  for (int k = inside; k <= seeds; ++k) upper += pmf(k);
  const double p_two_sided = std::min(1.0, 2.0 * std::min(lower, upper));
  std::printf("coverage: %d of %d inside ±2σ (expected %.1f), two-sided binomial p = %.3g\n", inside, seeds,
              seeds * p, p_two_sided);
  EXPECT_GT(p_two_sided, 1e-3);
}

// Calibration study files: errors about the files a study names (a scenario or data file that
// does not open, a data column that is not there) point at the study line that names them.

fs::path StudyTempDir() {
  const fs::path d = fs::temp_directory_path() / "sepsim_study_test";
  fs::create_directories(d);
  return d;
}

// A one-scenario study with one captive data set; line 3 names the scenario, line 9 the data
// file, line 11 the one channel.
std::string WriteStudy(const std::string& name, const std::string& scenario,
                       const std::string& data_file) {
  const fs::path f = StudyTempDir() / (name + ".yaml");
  std::ofstream(f) << "name: t\n"
                      "scenarios:\n"
                      "  a: " << scenario << "\n"
                      "unknowns:\n"
                      "  - path: bodies.aux1.mass\n"
                      "data:\n"
                      "  - name: d\n"
                      "    type: captive\n"
                      "    file: " << data_file << "\n"
                      "    channels:\n"
                      "      aux1.alpha: 0.1\n";
  return f.string();
}

std::string HingeScenario() {
  return (fs::path(SEPSIM_SOURCE_DIR) / "problems/examples/simple_hinge.yaml").string();
}

TEST(CalibrationStudyFile, ScenarioThatDoesNotOpenIsReportedAtItsLine) {
  const std::string study = WriteStudy("scenario_missing", "no_such_scenario.yaml", "data.csv");
  const std::string e = ErrorOf([&] { ReadStudyFile(study); });
  EXPECT_NE(e.find(study + ":3:6: scenario 'a' ("), std::string::npos) << e;
  EXPECT_NE(e.find("no_such_scenario.yaml"), std::string::npos) << e;
}

TEST(CalibrationStudyFile, DataFileThatDoesNotOpenIsReportedAtItsLine) {
  const std::string study = WriteStudy("data_missing", HingeScenario(), "no_such_data.csv");
  const StudyFile s = ReadStudyFile(study);
  const std::string e = ErrorOf([&] { LoadStudy(s); });
  EXPECT_NE(e.find(study + ":9:11: "), std::string::npos) << e;
  EXPECT_NE(e.find("no_such_data.csv: cannot open"), std::string::npos) << e;
}

TEST(CalibrationStudyFile, MissingDataColumnIsReportedAtTheChannelLine) {
  const fs::path csv = StudyTempDir() / "columns.csv";
  std::ofstream(csv) << "time {s},aux1.alpha_deg {deg}\n0,1\n0.1,2\n";
  const std::string study = WriteStudy("column_missing", HingeScenario(), csv.string());
  const StudyFile s = ReadStudyFile(study);
  const std::string e = ErrorOf([&] { LoadStudy(s); });
  EXPECT_NE(e.find(study + ":11:7: " + csv.string() +
                   ":1:1: no column 'aux1.alpha' (a channel of the data set) in the header"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace sepsim::optimize
