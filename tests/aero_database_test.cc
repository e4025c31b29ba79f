// A body flying on a DAVE-ML aerodynamic model from a scenario file: the loads the
// simulator applies equal NASA's published check-case coefficients of the model
// (stability-axis lift and drag resolved into body axes by hand), the HL-20 trims where its Cm vanishes, and bad
// database entries are reported at the scenario's line.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "io/aero_table_file.h"
#include "io/daveml_reader.h"
#include "io/scenario.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/simulate.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

constexpr double kFt = 0.3048;
constexpr double kDeg = M_PI / 180.0;

std::string Hl20Path() { return (testing::SharedDataDir() / "hl20" / "HL20_aero.dml").string(); }

// An HL-20-sized glider at 20,000 ft, Mach ≈ 0.6, with its CG at the model's moment
// reference (XRP = 0.54 of the 28.24 ft reference length; the scenario's cg and
// moment_point are both there), pitched to α = `alpha_deg`, no rates.
std::string Hl20Scenario(double alpha_deg) {
  return R"(
name: hl20_glide
stop_time: 1 s
earth: {shape: flat}
gravity: {model: constant}
atmosphere: {model: us1976}
bodies:
  hl20:
    mass: 19050 lbm
    inertia: {xx: 9336 slug*ft^2, yy: 35000 slug*ft^2, zz: 39290 slug*ft^2}
    cg: [15.25 ft, 0 ft, 0 ft]
    aero:
      model: daveml
      file: )" + Hl20Path() + R"(
      reference: {area: 286.45 ft^2, span: 13.89 ft, chord: 28.24 ft,
                  moment_point: [15.25 ft, 0 ft, 0 ft]}
    initial:
      altitude: 20000 ft
      velocity_ned: [620 ft/s, 0 ft/s, 0 ft/s]
      euler: {pitch: )" + std::to_string(alpha_deg) + R"( deg}
)";
}

struct Hl20State {
  sim::Model<double> model;
  std::vector<sim::Channel> channels;
  std::vector<double> values;
  Eigen::VectorXd xdot;
  double Get(const std::string& name) const {
    for (size_t c = 0; c < channels.size(); ++c)
      if (channels[c].name == name) return values[c];
    ADD_FAILURE() << "no channel " << name;
    return NAN;
  }
};

// The scenario is read once (parsing the model takes ~0.5 s); each evaluation re-pitches
// the body and rebuilds the model, sharing the loaded DAVE-ML model.
const sim::Problem& Hl20Problem() {
  static const sim::Problem p = io::LoadScenarioFromString(Hl20Scenario(0.0), "hl20.yaml");
  return p;
}

// The right-hand side and every channel of a problem's model at its start.
Hl20State EvaluateProblem(const sim::Problem& p) {
  Hl20State s{sim::BuildModel(p, sim::Parameters<double>()), {}, {}, {}};
  sim::MultibodySystem<double> system(s.model);
  s.xdot.resize(s.model.StateSize());
  const sim::RhsStatus st = system.Derivative(s.model.start_time, s.model.x0, &s.xdot);
  EXPECT_TRUE(st.ok) << st.message;
  s.channels = sim::ModelChannels(s.model);
  s.values.resize(s.channels.size());
  sim::ComputeChannels(s.model, s.model.start_time, s.model.x0, &system.data(), s.values.data());
  return s;
}

Hl20State Evaluate(double alpha_deg) {
  sim::Problem p = Hl20Problem();
  p.bodies[0].initial.euler[1] = alpha_deg * kDeg;
  return EvaluateProblem(p);
}

double Eval(const sim::DavemlModel& m, const Hl20State& s, const std::string& out) {
  sim::DavemlWorkspace<double> ws(m);
  auto set = [&](const char* name, double v) {
    const int k = m.FindVariable(name);
    ASSERT_GE(k, 0) << name;
    ws.slots[k] = v;
  };
  set("angleOfAttack", s.Get("hl20.alpha") / kDeg);
  set("angleOfSideslip", s.Get("hl20.beta") / kDeg);
  set("mach", s.Get("hl20.mach"));
  set("trueAirspeed", s.Get("hl20.airspeed") / kFt);
  set("heightOfCgWrtRwy", s.Get("hl20.altitude") / kFt);
  const sim::DavemlStatus st = m.Evaluate(&ws);
  EXPECT_TRUE(st.ok) << st.message;
  return ws.slots[m.FindVariable(out)];
}

// One row of NASA's HL-20 check data (../shared/data/hl20/HL20_aero_checkcases.csv, the
// model's own staticShots): column name without its unit → value.
std::map<std::string, double> Hl20CheckCase(const std::string& name) {
  std::ifstream in(testing::SharedDataDir() / "hl20" / "HL20_aero_checkcases.csv");
  std::string line;
  std::vector<std::string> header;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    return cells;
  };
  std::map<std::string, double> row;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) {
      header = split(line);
      for (std::string& h : header) h = h.substr(0, h.find('['));
      continue;
    }
    const std::vector<std::string> cells = split(line);
    if (cells.empty() || cells[0] != "\"" + name + "\"") continue;
    for (size_t k = 1; k < cells.size() && k < header.size(); ++k) row[header[k]] = std::stod(cells[k]);
  }
  EXPECT_FALSE(row.empty()) << "no check case " << name;
  return row;
}

// The loads the simulator applies equal NASA's published coefficients of the HL-20 check
// cases "subsonic" (α 10.3°, β 0, Mach 0.8, 20,000 ft, no rates or deflections) and
// "Positive sideslip" (β 3.2°), resolved into body axes by hand — values computed by the
// model's authors, not by our DAVE-ML evaluator. The body flies at those conditions: pitch
// α and yaw −β with the velocity north (3-2-1 angles: α = θ, β = −ψ), the speed 0.8 times
// the speed of sound the simulator reports there, the altitude the check case's height.
TEST(AeroDatabase, DavemlLoadsEqualIndependentEvaluation) {
  SEPSIM_REQUIRE_SHARED_DATA();
  for (const char* name : {"subsonic", "Positive sideslip"}) {
    SCOPED_TRACE(name);
    const std::map<std::string, double> cc = Hl20CheckCase(name);
    ASSERT_FALSE(cc.empty());
    for (const char* zero : {"bodyAngularRate_Roll", "bodyAngularRate_Pitch", "bodyAngularRate_Yaw",
                             "upperLeftBodyFlapDeflection", "lowerRightBodyFlapDeflection",
                             "leftWingFlapDeflection", "rudderDeflection", "landingGearExtension"})
      ASSERT_EQ(cc.at(zero), 0.0) << zero;
    sim::Problem p = Hl20Problem();
    p.bodies[0].initial.altitude = cc.at("heightOfCgWrtRwy") * kFt;
    p.bodies[0].initial.euler = {0.0, cc.at("angleOfAttack") * kDeg, -cc.at("angleOfSideslip") * kDeg};
    const double a = EvaluateProblem(p).Get("hl20.speed_of_sound");
    p.bodies[0].initial.velocity_ned = {cc.at("mach") * a, 0.0, 0.0};
    const Hl20State s = EvaluateProblem(p);
    const double alpha = s.Get("hl20.alpha"), qbar = s.Get("hl20.qbar");
    ASSERT_NEAR(alpha, cc.at("angleOfAttack") * kDeg, 1e-12);
    ASSERT_NEAR(s.Get("hl20.beta"), cc.at("angleOfSideslip") * kDeg, 1e-12);
    ASSERT_NEAR(s.Get("hl20.mach"), cc.at("mach"), 1e-12);
    const double S = 286.45 * kFt * kFt, c = 28.24 * kFt, b = 13.89 * kFt;
    const double CL = cc.at("totalCoefficientOfLift"), CD = cc.at("totalCoefficientOfDrag");
    // TM-107580: lift and drag in stability axes (rotated by α only), side force in body axes.
    const double CA = CD * std::cos(alpha) - CL * std::sin(alpha);
    const double CN = CL * std::cos(alpha) + CD * std::sin(alpha);
    // The check data's own tolerance, 1e-6 of a coefficient (the printed digits are not
    // all significant: our loads meet them to 3e-8 of q̄S); a mis-resolved axis, a missing
    // component or a wrong input unit is 1e-3 … 1e-1.
    const double F = qbar * S, tol = 1e-6 * F;
    EXPECT_NEAR(s.Get("hl20.aero_fx"), -F * CA, tol);
    EXPECT_NEAR(s.Get("hl20.aero_fy"), F * cc.at("aeroBodyForceCoefficient_Y"), tol);
    EXPECT_NEAR(s.Get("hl20.aero_fz"), -F * CN, tol);
    EXPECT_NEAR(s.Get("hl20.aero_l"), F * b * cc.at("aeroBodyMomentCoefficient_Roll"), tol * b);
    EXPECT_NEAR(s.Get("hl20.aero_m"), F * c * cc.at("aeroBodyMomentCoefficient_Pitch"), tol * c);
    EXPECT_NEAR(s.Get("hl20.aero_n"), F * b * cc.at("aeroBodyMomentCoefficient_Yaw"), tol * b);
    EXPECT_GT(CL, 0.2);  // a lifting body at 10°: the loads are not trivially zero
  }
}

// An input bound to a number outside its minValue/maxValue is limited by the model, also
// in the body's specialised copy, where the constant is folded together with its limit:
// the HL-20's trueAirspeed bound to 0.1 f/s (minValue 0.5) with a pitch rate gives the
// damping of V = 0.5 f/s, as the full model evaluated by hand with 0.1 written into it.
// (Every use of VRW in the HL-20 folds; EvaluateDatabaseAero also stops re-writing
// constant inputs into a specialised model, for models where one is read at run time.)
TEST(AeroDatabase, ConstantInputBelowItsMinValueIsLimited) {
  SEPSIM_REQUIRE_SHARED_DATA();
  std::string yaml = Hl20Scenario(6.0);
  const std::string at = "      reference:";
  yaml.replace(yaml.find(at), 0, "      inputs: {VRW: 0.1}\n");
  yaml += "      rates: {q: 5 deg/s}\n";
  const Hl20State st = EvaluateProblem(io::LoadScenarioFromString(yaml, "hl20_vrw.yaml"));
  const auto get = [&](const std::string& name) { return st.Get(name); };
  const sim::DavemlModel m = io::ReadDavemlFile(Hl20Path());
  sim::DavemlWorkspace<double> ws(m);
  ws.slots[m.FindVariable("angleOfAttack")] = get("hl20.alpha") / kDeg;
  ws.slots[m.FindVariable("angleOfSideslip")] = get("hl20.beta") / kDeg;
  ws.slots[m.FindVariable("mach")] = get("hl20.mach");
  ws.slots[m.FindVariable("trueAirspeed")] = 0.1;
  ws.slots[m.FindVariable("heightOfCgWrtRwy")] = get("hl20.altitude") / kFt;
  ws.slots[m.FindVariable("bodyAngularRate_Pitch")] = 5.0 * kDeg;
  ASSERT_TRUE(m.Evaluate(&ws).ok);
  const double Cm = ws.slots[m.FindVariable("aeroBodyMomentCoefficient_Pitch")];
  const double S = 286.45 * kFt * kFt, c = 28.24 * kFt, F = get("hl20.qbar") * S;
  // Same arithmetic to the order of the sums: 1e-10 relative.
  EXPECT_NEAR(get("hl20.aero_m"), F * c * Cm, 1e-10 * std::abs(F * c * Cm));
  // The damping term Cmq·q·c̄/(2V) is a large part of Cm at V = 0.5 f/s (c̄/2V = 28 s); an
  // unlimited VRW of 0.1 would make it five times larger, far outside the tolerance.
  ws.slots[m.FindVariable("bodyAngularRate_Pitch")] = 0.0;
  ASSERT_TRUE(m.Evaluate(&ws).ok);
  const double damping = Cm - ws.slots[m.FindVariable("aeroBodyMomentCoefficient_Pitch")];
  std::printf("Cm %.6f, of which damping %.6f\n", Cm, damping);
  EXPECT_GT(std::abs(damping), 0.1);
}

// Trim: the α where the model's Cm about the CG vanishes (bisection on the model alone)
// is where the simulator's pitch acceleration vanishes, and the HL-20 is statically stable
// there (nose-down above trim).
TEST(AeroDatabase, Hl20TrimsWherePitchingMomentVanishes) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const sim::DavemlModel m = io::ReadDavemlFile(Hl20Path());
  auto cm = [&](double a) { return Eval(m, Evaluate(a), "aeroBodyMomentCoefficient_Pitch"); };
  double lo = 0.0, hi = 20.0;
  ASSERT_GT(cm(lo), 0.0);
  ASSERT_LT(cm(hi), 0.0);
  for (int i = 0; i < 50; ++i) (cm(0.5 * (lo + hi)) > 0.0 ? lo : hi) = 0.5 * (lo + hi);
  const double trim = 0.5 * (lo + hi);
  const int qdot = 11;  // body 0 state: x y z, vx vy vz, qw qx qy qz, p q r
  const Hl20State at = Evaluate(trim);
  const double scale = std::abs(Evaluate(trim + 1.0).xdot[qdot]);  // per degree off trim
  EXPECT_LT(std::abs(at.xdot[qdot]), 1e-9 * scale) << "trim alpha " << trim << " deg";
  EXPECT_LT(Evaluate(trim + 1.0).xdot[qdot], 0.0);
  EXPECT_GT(Evaluate(trim - 1.0).xdot[qdot], 0.0);
}

TEST(AeroDatabase, BadDatabaseEntriesNameTheScenarioLine) {
  SEPSIM_REQUIRE_SHARED_DATA();
  std::string text = Hl20Scenario(5.0);
  const std::string missing = text.substr(0, text.find(Hl20Path())) + "/nonexistent/aero.dml" +
                              text.substr(text.find(Hl20Path()) + Hl20Path().size());
  try {
    io::LoadScenarioFromString(missing, "hl20.yaml");
    FAIL() << "a missing database file must be an error";
  } catch (const io::LoadError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("hl20.yaml:14"), std::string::npos) << what;
    EXPECT_NE(what.find("bodies.hl20.aero.file"), std::string::npos) << what;
    EXPECT_NE(what.find("/nonexistent/aero.dml"), std::string::npos) << what;
  }
  const std::string no_file = text.substr(0, text.find("      file:")) +
                              text.substr(text.find('\n', text.find("      file:")) + 1);
  try {
    io::LoadScenarioFromString(no_file, "hl20.yaml");
    FAIL() << "a database model without a file must be an error";
  } catch (const io::LoadError& e) {
    EXPECT_NE(std::string(e.what()).find("file"), std::string::npos) << e.what();
  }
  std::string bad_input = text;
  bad_input.insert(bad_input.find("      reference:"), "      inputs: {angleOfAttack: alpah}\n");
  EXPECT_THROW(
      sim::BuildModel(io::LoadScenarioFromString(bad_input, "hl20.yaml"), sim::Parameters<double>()),
      std::exception);
}

}  // namespace
}  // namespace sepsim

namespace sepsim {
namespace {

// The same glider on data/aero/hl20_table.yaml (the HL-20 model exported on a 2° × 0.1 Mach
// grid by `sepsim aero export`): the simulator's loads equal the table interpolated
// independently at the simulator's α and Mach (the table-model wiring, 1e-12), and agree
// with the DAVE-ML model to the table's interpolation error (a few percent of CL).
// Bodies naming the same database file share one read of it (the three-element case reads
// the HL-20 once, not three times); a file rewritten in the meantime is read again.
TEST(AeroDatabase, SameFileIsReadOnceAndAgainAfterARewrite) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("sepsim_shared_db_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "table.yaml";
  std::filesystem::copy_file(std::filesystem::path(SEPSIM_SOURCE_DIR) / "data/aero/hl20_table.yaml", file,
                             std::filesystem::copy_options::overwrite_existing);
  const auto load = [&]() {
    sim::AeroProblem a;
    a.model = sim::AeroProblem::Model::kTable;
    a.database_file = "table.yaml";  // relative to the scenario's folder
    io::LoadAeroDatabase(&a, dir.string());
    return a.table;
  };
  const std::shared_ptr<const sim::TableSet> first = load(), second = load();
  ASSERT_TRUE(first);
  EXPECT_EQ(first.get(), second.get()) << "the same unchanged file was read twice";
  const std::string name = first->name;
  {
    std::ofstream out(file, std::ios::app);
    out << "# appended: the file changed\n";
  }
  const std::shared_ptr<const sim::TableSet> third = load();
  EXPECT_NE(third.get(), first.get()) << "a rewritten file must be read again";
  EXPECT_EQ(third->name, name);
  std::filesystem::remove_all(dir);
}

TEST(AeroDatabase, TableModelEqualsItsTableAndApproximatesTheModel) {
  SEPSIM_REQUIRE_SHARED_DATA();
  std::string text = Hl20Scenario(8.0);
  const size_t f = text.find(Hl20Path());
  text.replace(f, Hl20Path().size(),
               (std::filesystem::path(SEPSIM_SOURCE_DIR) / "data/aero/hl20_table.yaml").string());
  text.replace(text.find("model: daveml"), 13, "model: table");
  sim::Problem p = io::LoadScenarioFromString(text, "hl20_table.yaml");
  const sim::Model<double> model = sim::BuildModel(p, sim::Parameters<double>());
  sim::MultibodySystem<double> system(model);
  Eigen::VectorXd xdot(model.StateSize());
  ASSERT_TRUE(system.Derivative(model.start_time, model.x0, &xdot).ok);
  const std::vector<sim::Channel> channels = sim::ModelChannels(model);
  std::vector<double> v(channels.size());
  sim::ComputeChannels(model, model.start_time, model.x0, &system.data(), v.data());
  auto get = [&](const std::string& n) {
    for (size_t c = 0; c < channels.size(); ++c)
      if (channels[c].name == n) return v[c];
    ADD_FAILURE() << n;
    return double(NAN);
  };
  const double alpha = get("hl20.alpha"), mach = get("hl20.mach"), qbar = get("hl20.qbar");
  const sim::TableSet& set = *p.bodies[0].aero.table;
  auto coefficient = [&](const std::string& name) {
    for (const auto& o : set.outputs) {
      if (o.name != name) continue;
      const double x[2] = {alpha / kDeg, mach};
      double y = NAN;
      EXPECT_TRUE(o.table.Evaluate(x, &y).ok);
      return y;
    }
    ADD_FAILURE() << name;
    return double(NAN);
  };
  const double CL = coefficient("CL"), CD = coefficient("CD");
  const double F = qbar * 286.45 * kFt * kFt;
  const double CN = CL * std::cos(alpha) + CD * std::sin(alpha);
  EXPECT_NEAR(get("hl20.aero_fz"), -F * CN, 1e-12 * F);
  // Against the model itself: linear interpolation over 0.1 in Mach and 2° in α.
  const Hl20State s = Evaluate(8.0);
  EXPECT_NEAR(get("hl20.aero_fz"), s.Get("hl20.aero_fz"), 0.03 * std::abs(s.Get("hl20.aero_fz")));
}

}  // namespace
}  // namespace sepsim
