// The HL-20 tables the paper cases fly (data/aero/hl20_*.yaml, written by
// scripts/export_hl20_tables.sh with `sepsim aero export` from NASA's DAVE-ML model) against
// the DAVE-ML model itself:
// * at the tables' nodes, for a booster of the three-element case (basic table + wing-flap,
//   body-flap and rudder increments, rates through the table's damping_reference), the loads
//   equal the model's to the 12 printed digits: the export, the sum of increments (the model
//   is a sum over its surfaces) and the damping normalisation are exact;
// * between nodes, the difference is the interpolation error, bounded here as stated in
//   sim/aero/TABLES.md;
// * the abort case (problems/abort_mach1p63.yaml) flown on the tables and on the model
//   (`aero_source=daveml`) gives the same figures to within what that error allows.
// The DAVE-ML model is read from ../shared/data: skipped when it is absent.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/run_output.h"
#include "sim/aero/database_aero.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

constexpr double kDeg = M_PI / 180.0;

#define SEPSIM_REQUIRE_HL20_MODEL()                                                           \
  SEPSIM_REQUIRE_SHARED_DATA();                                                               \
  if (!std::filesystem::exists(testing::ProblemPath("../../shared/data/hl20/HL20_aero.dml")))   \
  GTEST_SKIP() << "HL-20 model absent: ../shared/data/hl20/HL20_aero.dml beside the project "    \
                  "is needed to compare the exported tables with it"

const sim::BodyProblem& Body(const sim::Problem& p, const std::string& name) {
  for (const sim::BodyProblem& b : p.bodies)
    if (b.name == name) return b;
  ADD_FAILURE() << "no body " << name;
  return p.bodies.front();
}

struct Pair {
  sim::DatabaseAeroModel table, daveml;
  sim::AeroReference<double> ref;
};

// The upper booster of the three-element case: every table and every surface the cases use.
Pair ThreeElementBooster() {
  const sim::Problem tables = testing::LoadProblem("shuttle_three_element.yaml");
  const sim::Problem model = testing::LoadProblem("shuttle_three_element.yaml", {"aero_source=daveml"});
  const sim::AeroProblem& at = Body(tables, "upper").aero;
  const sim::AeroProblem& ad = Body(model, "upper").aero;
  EXPECT_EQ(at.model, sim::AeroProblem::Model::kTable);
  EXPECT_EQ(at.increment_files.size(), 3u);
  EXPECT_EQ(ad.model, sim::AeroProblem::Model::kDaveml);
  Pair p{sim::BuildDatabaseAero(at, "upper"), sim::BuildDatabaseAero(ad, "upper"), {}};
  p.ref.area = at.reference_area;
  p.ref.span = at.reference_span;
  p.ref.chord = at.reference_chord;
  return p;
}

sim::AeroCoefficients<double> Evaluate(const sim::DatabaseAeroModel& m, const sim::AeroReference<double>& ref,
                                       const sim::AeroInputs<double>& in) {
  sim::AeroWorkspace<double> ws;
  ws.Init(m);
  sim::AeroCoefficients<double> c;
  const sim::AeroStatus st = sim::EvaluateDatabaseAero(m, ref, in, &ws, &c);
  EXPECT_TRUE(st.ok) << st.message;
  return c;
}

// alpha, beta [deg], Mach, trim, elevator, rudder [deg], p, q, r [rad/s], V [m/s]
sim::AeroInputs<double> Inputs(double alpha, double beta, double mach, double trim, double elevator,
                               double rudder, double p, double q, double r, double v) {
  sim::AeroInputs<double> in;
  in.alpha = alpha * kDeg;
  in.beta = beta * kDeg;
  in.mach = mach;
  in.airspeed = v;
  in.qbar = 1000.0;
  in.v_air_B = {v, 0.0, 0.0};
  in.w_air_B = {p, q, r};
  in.altitude = 30000.0;
  in.delta[0] = trim * kDeg;
  in.delta[1] = elevator * kDeg;
  in.delta[2] = rudder * kDeg;
  return in;
}

struct Errors {
  std::map<std::string, double> max;
  std::map<std::string, std::string> where;  // the inputs of each maximum
  void Add(const sim::AeroCoefficients<double>& a, const sim::AeroCoefficients<double>& b,
           const sim::AeroInputs<double>& in) {
    const std::pair<const char*, double> d[] = {{"CA", a.CA - b.CA}, {"CY", a.CY - b.CY}, {"CN", a.CN - b.CN},
                                                {"Cl", a.Cl - b.Cl}, {"Cm", a.Cm - b.Cm}, {"Cn", a.Cn - b.Cn}};
    for (const auto& [name, e] : d) {
      if (std::abs(e) <= max[name]) continue;
      max[name] = std::abs(e);
      char text[200];
      std::snprintf(text, sizeof text, "alpha %.3f deg, beta %.3f deg, Mach %.4f, trim %.2f, elevator %.2f, rudder %.2f deg",
                    in.alpha / kDeg, in.beta / kDeg, in.mach, in.delta[0] / kDeg, in.delta[1] / kDeg, in.delta[2] / kDeg);
      where[name] = text;
    }
  }
};

TEST(Hl20Tables, EqualTheDavemlModelAtTheirNodes) {
  SEPSIM_REQUIRE_HL20_MODEL();
  const Pair p = ThreeElementBooster();
  // Nodes of every axis (sim/aero/TABLES.md); beta and the rates anywhere (the model is
  // linear in them); the surfaces at their nodes, several at once (their increments add).
  const std::vector<double> alphas = {-5, -2, 0, 3, 7, 12, 15, 16, 20, 26, 30, 45, 100};
  const std::vector<double> machs = {0.3, 0.6, 0.95, 1.009, 1.2, 1.6, 1.8, 2.5, 3.0, 4.0};
  const std::vector<std::array<double, 3>> surfaces = {
      {0, 0, 0}, {-10, 0, 0}, {-30, 45, 0}, {15, -60, 15}, {30, -15, -30}, {0, 60, 30}};
  Errors e;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (double a : alphas)
    for (double m : machs)
      for (const auto& s : surfaces) {
        const double v = 300.0 * m + 50.0;
        const sim::AeroInputs<double> in =
            Inputs(a, 20.0 * u(rng), m, s[0], s[1], s[2], 0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng), v);
        e.Add(Evaluate(p.table, p.ref, in), Evaluate(p.daveml, p.ref, in), in);
      }
  // 12 significant digits in the files (|coefficients| below about 2; a sum of four tables
  // and the rates' terms): 1e-10 absolute.
  for (const auto& [name, err] : e.max) {
    std::printf("at the nodes: max |%s(tables) - %s(DAVE-ML)| = %.3g\n", name.c_str(), name.c_str(), err);
    EXPECT_LT(err, 1e-10) << name;
  }
}

TEST(Hl20Tables, InterpolationErrorIsAsStated) {
  SEPSIM_REQUIRE_HL20_MODEL();
  const Pair p = ThreeElementBooster();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> alpha(-10.0, 40.0), beta(-15.0, 15.0), mach(0.3, 4.0),
      trim(-30.0, 30.0), elevator(-60.0, 60.0), rudder(-30.0, 30.0), rate(-0.3, 0.3);
  // The model's α limit (HL20_aero.dml, ALPHA_MAX_LIM vs Mach), to tell the points near its kink.
  const auto alpha_max = [](double m) {
    if (m <= 1.009) return 26.0;
    if (m <= 1.1) return 26.0 + (15.0 - 26.0) * (m - 1.009) / (1.1 - 1.009);
    if (m <= 1.6) return 15.0;
    if (m <= 3.0) return 15.0 + (30.0 - 15.0) * (m - 1.6) / (3.0 - 1.6);
    return 30.0;
  };
  Errors e, away;
  for (int k = 0; k < 20000; ++k) {
    const double m = mach(rng);
    const sim::AeroInputs<double> in = Inputs(alpha(rng), beta(rng), m, trim(rng), elevator(rng), rudder(rng),
                                              rate(rng), rate(rng), rate(rng), 300.0 * m + 50.0);
    const sim::AeroCoefficients<double> t = Evaluate(p.table, p.ref, in), d = Evaluate(p.daveml, p.ref, in);
    e.Add(t, d, in);
    if (std::abs(in.alpha / kDeg - alpha_max(m)) > 1.5) away.Add(t, d, in);
  }
  // More than 1.5 deg from the kink: the curvature of the model's cubic in α over 1 deg
  // (h²/8 |f''|; measured 3.5e-3 in CN, 1e-3 or less in the others).
  for (const auto& [name, err] : away.max) {
    std::printf("more than 1.5 deg from the alpha limit: max |%s(tables) - %s(DAVE-ML)| = %.3g\n", name.c_str(),
                name.c_str(), err);
    EXPECT_LT(err, 5e-3) << name;
  }
  // Bounds stated in sim/aero/TABLES.md ("The HL-20 tables"): the largest differences over
  // the cases' envelope, rounded up. They sit at the model's Mach-dependent alpha limit,
  // whose kink crosses the 1 deg x 0.1 (0.01) Mach cells diagonally; elsewhere the error is
  // the cubic-in-alpha curvature over 1 deg (h^2/8 |f''|), a quarter of it or less (above).
  const std::map<std::string, double> bound = {{"CA", 1e-2}, {"CN", 2e-2}, {"CY", 2e-3},
                                               {"Cl", 2e-3}, {"Cm", 3e-3}, {"Cn", 1.5e-3}};
  for (const auto& [name, err] : e.max) {
    std::printf("between the nodes (20,000 random points): max |%s(tables) - %s(DAVE-ML)| = %.3g at %s\n",
                name.c_str(), name.c_str(), err, e.where[name].c_str());
    EXPECT_LT(err, bound.at(name)) << name;
  }
}

std::map<std::string, double> Figures(const nlohmann::json& s) {
  std::map<std::string, double> f;
  for (const auto& r : s.at("release_times"))
    f["release " + r.at("joint").get<std::string>()] = r.at("time_s").get<double>();
  for (const auto& [k, v] : s.at("min_clearance").items())
    if (!v.is_null()) f["min_clearance " + k] = v.at("min_m").get<double>();
  for (const auto& [b, v] : s.at("peak_alpha_beta").items())
    f["peak_alpha " + b] = v.at("peak_abs_alpha").at("deg").get<double>();
  for (const auto& [j, v] : s.at("peak_loads").items())
    f["peak_hinge_force " + j] = v.at("peak_hinge_force").at("N").get<double>();
  for (const auto& [station, v] : s.at("peak_pilot_acceleration").items())
    f["peak_pilot_g " + station] = v.at("g").get<double>();
  return f;
}

nlohmann::json RunAbort(const std::vector<std::string>& overrides) {
  const sim::Problem p = testing::LoadProblem("abort_mach1p63.yaml", overrides);
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  EXPECT_TRUE(r.ok());
  return io::RunSummary(m, r, "test");
}

TEST(Hl20Tables, AbortCaseFliesAsOnTheDavemlModel) {
  SEPSIM_REQUIRE_HL20_MODEL();
  const std::map<std::string, double> tables = Figures(RunAbort({}));
  const std::map<std::string, double> model = Figures(RunAbort({"aero_source=daveml"}));
  ASSERT_EQ(tables.size(), model.size());
  // Tolerance 1 %: the loads differ by the interpolation error only (exact at the nodes,
  // above), at most 1.4e-2 in CN against CN ≈ 0.6 … 1.0 of the booster near release, and
  // that only where α crosses the model's α limit (15.3 deg at Mach 1.63, in the last part
  // of the hinged phase); elsewhere 3.5e-3 or less. Measured: every figure within 0.12 %
  // (printed). A wrong term moves them by more: the damping normalised by the body's
  // reference lengths instead of the model's (no damping_reference) moves the peak hinge
  // force and the booster pilot's g by 2 % and the release time by 0.9 %, and fails here.
  for (const auto& [name, value] : model) {
    ASSERT_TRUE(tables.count(name)) << name;
    const double got = tables.at(name);
    std::printf("abort: %-48s DAVE-ML %.6g  tables %.6g  (%+.2e relative)\n", name.c_str(), value, got,
                (got - value) / std::abs(value));
    EXPECT_NEAR(got, value, 0.01 * std::abs(value)) << name;
  }
}

}  // namespace
}  // namespace sepsim
