// Aerodynamic uncertainty as inputs: a scale and a bias on every coefficient of a body's
// isolated aerodynamics (bodies.B.aero.scale.C, bodies.B.aero.bias.C) and a table model's
// values by path (bodies.B.aero.OUTPUT.values[k]). The loads follow the hand formula
// C ← s·C + b; the derivatives of a flight w.r.t. them are those of central differences;
// a calibration recovers a bias from synthetic data; the Monte Carlo example disperses them.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/scenario.h"
#include "optimize/calibrate.h"
#include "optimize/calibration_study.h"
#include "optimize/gradient.h"
#include "optimize/summary_figures.h"
#include "sim/aero/table.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/simulate.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

namespace fs = std::filesystem;
constexpr double kFt = 0.3048;
constexpr double kDeg = M_PI / 180.0;

std::string TablePath() { return (fs::path(SEPSIM_SOURCE_DIR) / "data/aero/hl20_table.yaml").string(); }

// An HL-20-sized glider on our gridded HL-20 table (data/aero/hl20_table.yaml, in the
// project: no reference data needed), CG at the moment reference point, pitched to 8°.
// `extra` is added under aero (scale/bias sections).
std::string GliderScenario(const std::string& model, const std::string& file, const std::string& extra,
                           const std::string& stop = "1 s") {
  return R"(
name: glider
stop_time: )" + stop + R"(
earth: {shape: flat}
gravity: {model: constant}
atmosphere: {model: us1976}
integrator: {rtol: 1e-10, atol: 1e-10}
output: {interval: 0.05 s}
bodies:
  hl20:
    mass: 19050 lbm
    inertia: {xx: 9336 slug*ft^2, yy: 35000 slug*ft^2, zz: 39290 slug*ft^2}
    cg: [15.25 ft, 0 ft, 0 ft]
    aero:
      model: )" + model + R"(
      file: )" + file + R"(
      reference: {area: 286.45 ft^2, span: 13.89 ft, chord: 28.24 ft,
                  moment_point: [15.25 ft, 0 ft, 0 ft]}
)" + extra + R"(
    initial:
      altitude: 20000 ft
      velocity_ned: [620 ft/s, 0 ft/s, 0 ft/s]
      euler: {pitch: 8 deg}
      rates: {q: 2 deg/s}
)";
}

struct Loads {
  double fx = 0, fz = 0, m = 0, alpha = 0, mach = 0, qbar = 0;
};

Loads LoadsAtStart(const sim::Problem& p, const sim::Parameters<double>& P = {}) {
  const sim::Model<double> model = sim::BuildModel(p, P);
  sim::MultibodySystem<double> system(model);
  Eigen::VectorXd xdot(model.StateSize());
  const sim::RhsStatus st = system.Derivative(model.start_time, model.x0, &xdot);
  EXPECT_TRUE(st.ok) << st.message;
  const std::vector<sim::Channel> channels = sim::ModelChannels(model);
  std::vector<double> v(channels.size());
  sim::ComputeChannels(model, model.start_time, model.x0, &system.data(), v.data());
  auto get = [&](const std::string& n) {
    for (size_t c = 0; c < channels.size(); ++c)
      if (channels[c].name == n) return v[c];
    ADD_FAILURE() << n;
    return double(NAN);
  };
  return {get("hl20.aero_fx"), get("hl20.aero_fz"), get("hl20.aero_m"), get("hl20.alpha"),
          get("hl20.mach"), get("hl20.qbar")};
}

double TableOutput(const sim::TableSet& set, const std::string& name, double alpha, double mach,
                   const std::vector<double>* values = nullptr) {
  for (const auto& o : set.outputs) {
    if (o.name != name) continue;
    const double x[2] = {alpha / kDeg, mach};
    double y = NAN;
    EXPECT_TRUE((values ? o.table.EvaluateValues(x, values->data(), &y) : o.table.Evaluate(x, &y)).ok);
    return y;
  }
  ADD_FAILURE() << name;
  return NAN;
}

// The loads with scale.CL = 1.2, bias.CD = 0.01, bias.Cm = 0.003 (in the file) equal the
// hand formula on the table's own CL, CD, Cm: stability axes, CN = CL' cos α + CD' sin α,
// CA = CD' cos α − CL' sin α, M = q̄ S c̄ (Cm' + Cmq q c̄/2V), with CL' = 1.2 CL, CD' = CD + 0.01,
// Cm' = Cm + 0.003. The table has no Cmq (the damping is in the model's Cm), so the moment is
// q̄ S c̄ Cm'. Tolerance 1e-12 of q̄S: the same double operations in another order; a scale
// applied after the axis rotation, to the wrong coefficient or not at all is ≥ 1e-3.
TEST(AeroUncertainty, ScaleAndBiasChangeTheLoadsAsTheHandFormulaSays) {
  const std::string extra = "      scale: {CL: 1.2}\n      bias: {CD: 0.01, Cm: 0.003}\n";
  const sim::Problem nominal = io::LoadScenarioFromString(GliderScenario("table", TablePath(), ""), "g.yaml");
  const sim::Problem p = io::LoadScenarioFromString(GliderScenario("table", TablePath(), extra), "g.yaml");
  const Loads l = LoadsAtStart(p), l0 = LoadsAtStart(nominal);
  const sim::TableSet& set = *p.bodies[0].aero.table;
  const double CL = 1.2 * TableOutput(set, "CL", l.alpha, l.mach);
  const double CD = TableOutput(set, "CD", l.alpha, l.mach) + 0.01;
  const double Cm = TableOutput(set, "Cm", l.alpha, l.mach) + 0.003;
  const double F = l.qbar * 286.45 * kFt * kFt, c = 28.24 * kFt;
  const double ca = std::cos(l.alpha), sa = std::sin(l.alpha);
  EXPECT_NEAR(l.fz, -F * (CL * ca + CD * sa), 1e-12 * F);
  EXPECT_NEAR(l.fx, -F * (CD * ca - CL * sa), 1e-12 * F);
  EXPECT_NEAR(l.m, F * c * Cm, 1e-12 * F * c);
  // The change is large compared to the tolerance: the test sees the adjustment.
  EXPECT_GT(std::abs(l.fz - l0.fz), 0.02 * F);
  EXPECT_GT(std::abs(l.m - l0.m), 0.002 * F * c);
  // The same through Parameters<double> (a Monte Carlo sample or a design variable), and
  // the resolved scenario keeps them.
  sim::Parameters<double> P;
  P.Set("bodies.hl20.aero.scale.CL", 1.2);
  P.Set("bodies.hl20.aero.bias.CD", 0.01);
  P.Set("bodies.hl20.aero.bias.Cm", 0.003);
  const Loads lp = LoadsAtStart(nominal, P);
  EXPECT_EQ(lp.fz, l.fz);
  EXPECT_EQ(lp.m, l.m);
  EXPECT_TRUE(P.Unused().empty());
  const std::string resolved = io::ResolvedScenarioJson(p);
  EXPECT_NE(resolved.find("\"scale\""), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("\"Cm\": 0.003"), std::string::npos) << resolved;
}

// The constant-coefficient model takes them too: CN' = 0.9·0.3 + 0.02 by hand.
TEST(AeroUncertainty, ConstantModelCoefficientsAreScaledAndBiased) {
  std::string text = GliderScenario("constant", "x", "      coefficients: {CN: 0.3, CA: 0.05}\n"
                                                    "      scale: {CN: 0.9}\n      bias: {CN: 0.02}\n");
  text.erase(text.find("      file: x\n"), 14);
  const sim::Problem p = io::LoadScenarioFromString(text, "c.yaml");
  const Loads l = LoadsAtStart(p);
  const double F = l.qbar * 286.45 * kFt * kFt;
  EXPECT_NEAR(l.fz, -F * (0.9 * 0.3 + 0.02), 1e-13 * F);
  EXPECT_NEAR(l.fx, -F * 0.05, 1e-13 * F);
}

// A table value set by path moves the coefficient as the table evaluated with that value
// (the interpolation itself is tested in sim/aero/table_test.cc): node k of CL's cell.
TEST(AeroUncertainty, TableValueSetByPathReplacesTheFilesValue) {
  const sim::Problem p = io::LoadScenarioFromString(GliderScenario("table", TablePath(), ""), "g.yaml");
  const Loads l0 = LoadsAtStart(p);
  const sim::TableSet& set = *p.bodies[0].aero.table;
  // The node at or below (α, Mach): α = 8° lies at index 9 of −10:2:40, Mach ≈ 0.6 near 3.
  const int ia = 9;
  int im = 0;
  const std::vector<double>& mach = set.axes[1].breakpoints;
  while (im + 1 < static_cast<int>(mach.size()) && mach[im + 1] <= l0.mach) ++im;
  const int k = ia * static_cast<int>(mach.size()) + im;
  std::vector<double> values;
  for (const auto& o : set.outputs)
    if (o.name == "CL") values = o.table.values();
  ASSERT_FALSE(values.empty());
  values[k] += 0.1;
  sim::Parameters<double> P;
  P.Set("bodies.hl20.aero.CL.values[" + std::to_string(k) + "]", values[k]);
  const Loads l = LoadsAtStart(p, P);
  EXPECT_TRUE(P.Unused().empty());
  const double CL = TableOutput(set, "CL", l.alpha, l.mach, &values);
  const double CD = TableOutput(set, "CD", l.alpha, l.mach);
  const double F = l.qbar * 286.45 * kFt * kFt;
  EXPECT_NEAR(l.fz, -F * (CL * std::cos(l.alpha) + CD * std::sin(l.alpha)), 1e-12 * F);
  EXPECT_GT(std::abs(l.fz - l0.fz), 1e-3 * F);  // the node carries weight here
  // The known paths list them (sepsim params); an index past the table is unknown.
  const std::map<std::string, double> known = io::KnownParameters(p);
  EXPECT_EQ(known.count("bodies.hl20.aero.CL.values[" + std::to_string(k) + "]"), 1u);
  EXPECT_EQ(known.count("bodies.hl20.aero.CL.values[" + std::to_string(values.size()) + "]"), 0u);
  EXPECT_EQ(known.at("bodies.hl20.aero.scale.Cm"), 1.0);
  EXPECT_EQ(known.at("bodies.hl20.aero.bias.CD"), 0.0);
}

// A coefficient the model does not give is refused at its line, naming those it has.
TEST(AeroUncertainty, UnknownCoefficientIsReportedAtItsLine) {
  const std::string text = GliderScenario("table", TablePath(), "      scale: {CX: 1.1}\n");
  try {
    io::LoadScenarioFromString(text, "bad.yaml");
    FAIL() << "accepted";
  } catch (const std::exception& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.yaml:19:"), std::string::npos) << m;
    EXPECT_NE(m.find("bodies.hl20.aero.scale.CX"), std::string::npos) << m;
    EXPECT_NE(m.find("CL, CD"), std::string::npos) << m;
  }
}

// Jet derivatives of a 1 s flight's final altitude and pitch w.r.t. scale.CL, bias.CD,
// bias.Cm, scale.Cm and the table value at α = 8°, Mach 0.6 (index 9·38 + 3, a node of the
// cells the flight is in), against central differences (relative step 1e-5,
// 1e-5 absolute at 0). At rtol 1e-10 the differences carry integration noise ≈ 1e-10·|f|/h
// ≈ 1e-5 relative; the tolerance, 1e-4 of each row's largest entry, is ten times that. A
// missing factor (scale not applied to a Jet, the bias dropped) is an O(1) error.
TEST(AeroUncertainty, JetDerivativesMatchCentralDifferences) {
  const sim::Problem p = io::LoadScenarioFromString(GliderScenario("table", TablePath(), ""), "g.yaml");
  const std::vector<std::string> paths = {"bodies.hl20.aero.scale.CL", "bodies.hl20.aero.bias.CD",
                                          "bodies.hl20.aero.bias.Cm", "bodies.hl20.aero.scale.Cm",
                                          "bodies.hl20.aero.CL.values[345]"};
  const auto f = optimize::SummaryFigureFunction(p, {"final.hl20.altitude {m}", "final.hl20.pitch {deg}"});
  const optimize::GradientDriver driver(p, paths, f, "aero uncertainty");
  const Eigen::VectorXd x = driver.Nominal();
  const optimize::GradientResult jet = driver.Evaluate(x);
  optimize::GradientOptions cd;
  cd.method = optimize::DerivativeMethod::kCentralDifference;
  cd.relative_step = 1e-5;
  cd.absolute_step = 1e-5;
  const optimize::GradientResult num = driver.Evaluate(x, cd);
  for (int i = 0; i < jet.jacobian.rows(); ++i) {
    const double scale = num.jacobian.row(i).cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0);
    for (int j = 0; j < jet.jacobian.cols(); ++j) {
      EXPECT_NEAR(jet.jacobian(i, j), num.jacobian(i, j), 1e-4 * scale) << i << " " << paths[j];
      EXPECT_NE(jet.jacobian(i, j), 0.0) << i << " " << paths[j];
    }
  }
}

// Calibration recovers a known bias: synthetic captive data of the glider with
// bias.Cm = 0.004 and scale.CL = 1.1 (seeded noise: 0.01° on pitch, 0.05 m on altitude),
// fitted from 0 and 1. The estimates lie within 3 σ of the truth, and σ is small compared
// with the bias (the data resolve it).
TEST(AeroUncertainty, CalibrationRecoversAKnownBias) {
  const fs::path dir = fs::temp_directory_path() / ("sepsim_aero_cal_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    std::ofstream(dir / "glider.yaml") << GliderScenario("table", TablePath(), "", "2 s");
    std::ofstream(dir / "study.yaml") << R"(
name: aero_bias
scenarios: {g: glider.yaml}
unknowns:
  - {path: bodies.hl20.aero.bias.Cm, initial: 0}
  - {path: bodies.hl20.aero.scale.CL, initial: 1}
data:
  - name: captive
    type: captive
    scenario: g
    file: captive.csv
    channels: {hl20.pitch: 0.01 deg, hl20.altitude: 0.05 m}
synth:
  seed: 7
  truth: {bodies.hl20.aero.bias.Cm: 0.004, bodies.hl20.aero.scale.CL: 1.1}
  captive: {captive: {start: 0 s, stop: 2 s, step: 0.05 s}}
)";
  }
  const optimize::StudyFile study = optimize::ReadStudyFile((dir / "study.yaml").string());
  optimize::Synthesize(study);
  const optimize::CalibrationResult r = optimize::Calibrate(optimize::LoadStudy(study));
  ASSERT_EQ(r.unknowns.size(), 2u);
  const double truth[2] = {0.004, 1.1};
  for (int i = 0; i < 2; ++i) {
    SCOPED_TRACE(r.unknowns[i].path);
    ASSERT_GT(r.unknowns[i].sigma, 0.0);
    EXPECT_NEAR(r.unknowns[i].estimate, truth[i], 3.0 * r.unknowns[i].sigma);
  }
  EXPECT_LT(r.unknowns[0].sigma, 0.05 * 0.004);
  fs::remove_all(dir);
}

// The Monte Carlo example (problems/examples/montecarlo_aero_uncertainty.yaml) runs: 6 of its
// samples, every one ok, each with its own release time (the dispersed aerodynamics move
// it), the dispersed scale and bias columns in samples.csv. ≈ 2 s (the HL-20's parsing).
TEST(AeroUncertainty, MonteCarloExampleDispersesThem) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const fs::path dir = fs::temp_directory_path() / ("sepsim_aero_mc_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string cmd = testing::SepsimBinary().string() + " montecarlo " +
                          (fs::path(SEPSIM_SOURCE_DIR) / "problems/examples/montecarlo_aero_uncertainty.yaml").string() +
                          " --samples 6 --threads 1 --out " + dir.string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::ifstream in(dir / "samples.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_NE(header.find("bodies.aux.aero.scale.CL"), std::string::npos) << header;
  EXPECT_NE(header.find("bodies.core.aero.bias.Cm"), std::string::npos) << header;
  std::vector<std::string> cells;
  {
    std::stringstream ss(header);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
  }
  const size_t k = std::find(cells.begin(), cells.end(), "release_times[0].time_s") - cells.begin();
  ASSERT_LT(k, cells.size()) << header;
  std::set<std::string> times;
  int rows = 0;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> row;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) row.push_back(c);
    ASSERT_GT(row.size(), k) << line;
    EXPECT_EQ(row[1], "ok") << line;
    times.insert(row[k]);
    ++rows;
  }
  EXPECT_EQ(rows, 6);
  EXPECT_EQ(times.size(), 6u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sepsim
