// Proximity increments in a two-body free flight (scenario YAML → BuildModel → right-hand
// side): with interference on, the auxiliary's acceleration at t0 differs from the run
// with it off by exactly the hand-computed increment force q̄ S (−ΔCA, ΔCY, −ΔCN) / m (and
// the moment through I⁻¹), with ΔC read from the ILLUSTRATIVE table at the placement; the
// core is unaffected; the weight channel says the database is in use, then fades to 0.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "io/aero_table_file.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "io/scenario_parameters.h"
#include "sim/dynamics/model.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/simulate.h"

namespace sepsim {
namespace {

// dz_m: aux CG below the core CG [m] (negative: above).
std::string Scenario(bool interference, double dz_m) {
  std::string s = R"(
name: interference_pair
earth: {shape: flat}
gravity: {model: constant}
atmosphere: {model: us1976}
stop_time: 3 s
output: {interval: 0.05 s}
bodies:
  core:
    mass: 200000 kg
    inertia: {xx: 1e6 kg*m^2, yy: 1.4e7 kg*m^2, zz: 1.4e7 kg*m^2}
    aero:
      model: constant
      reference: {area: 30 m^2, chord: 40 m}
      coefficients: {CA: 0.3, CN: 0.1}
    initial:
      position: [0 m, 0 m, -15000 m]
      velocity_ned: [472 m/s, 0 m/s, 0 m/s]
      euler: {roll: 0 deg, pitch: 0 deg, yaw: 0 deg}
  aux:
    mass: 40000 kg
    inertia: {xx: 2e5 kg*m^2, yy: 6e6 kg*m^2, zz: 6e6 kg*m^2}
    aero:
      model: constant
      # moment point 1 m ahead of and 0.5 m below the CG (station aft, WL up: −1, −0.5)
      reference: {area: 15 m^2, chord: 30 m, moment_point: [-1 m, 0 m, -0.5 m]}
      coefficients: {CA: 0.25, CN: 0.2, Cm: -0.01}
)";
  if (interference)
    s += R"(      interference:
        near_core:
          relative_to: core
          table: ../data/aero/interference_illustrative.yaml
          reference_length: 40 m
          blend: {inner: 1.9, outer: 2.1}
)";
  s += "    initial:\n      position: [-6 m, 0 m, " + std::to_string(-15000.0 + dz_m) +
       " m]\n      velocity_ned: [472 m/s, 0 m/s, 3 m/s]\n      euler: {roll: 0 deg, pitch: 4 deg, yaw: 0 deg}\n"
       "      rates: {p: 0 deg/s, q: 5 deg/s, r: 0 deg/s}\n";
  return s;
}

const std::string kFile = std::string(SEPSIM_SOURCE_DIR) + "/problems/interference_pair.yaml";

TEST(InterferencePair, OnMinusOffIsTheHandForceAtT0) {
  const sim::Problem on = io::LoadScenarioFromString(Scenario(true, -10.0), kFile);
  const sim::Problem off = io::LoadScenarioFromString(Scenario(false, -10.0), kFile);
  ASSERT_EQ(on.bodies[1].aero.interference.size(), 1u);
  const sim::Model<double> mon = sim::BuildModel(on, sim::Parameters<double>());
  const sim::Model<double> moff = sim::BuildModel(off, sim::Parameters<double>());
  sim::MultibodySystem<double> son(mon), soff(moff);
  VectorX<double> xd_on(mon.StateSize()), xd_off(moff.StateSize());
  ASSERT_TRUE(son.Derivative(0.0, mon.x0, &xd_on).ok);
  ASSERT_TRUE(soff.Derivative(0.0, moff.x0, &xd_off).ok);
  // Hand computation of the increment at t0: placement of aux in core axes (core level,
  // so core axes = W), the table (multilinear) at (dx/L, dz/L, α_aux).
  const VectorX<double>& x = mon.x0;
  const Vector3<double> r = x.segment<3>(13) - x.segment<3>(0);
  const sim::BodyData<double>& bd = son.data().bodies[1];
  const sim::TableSet set = io::ReadAeroTableFile(std::string(SEPSIM_SOURCE_DIR) +
                                                  "/data/aero/interference_illustrative.yaml");
  // The table's axes in the pair's frame: the aux is above the core (r_y = 0), so
  // dz_over_l = r_z/L; stagger = −dx/L (mate.dx_over_l 0).
  std::vector<double> in;
  for (const sim::TableAxis& a : set.axes) {
    if (a.name == "stagger") in.push_back(-r[0] / 40.0);
    else if (a.name == "dz_over_l") in.push_back(r[2] / 40.0);
    else FAIL() << "axis " << a.name;
  }
  ASSERT_LT(std::hypot(r[0], r[2]) / 40.0, 1.9);  // full weight
  double dCA = 0, dCN = 0, dCm = 0;
  ASSERT_LT(set.FindOutput("dCN"), 0);  // the slender-body table has ΔCm only
  ASSERT_TRUE(set.outputs[set.FindOutput("dCm")].table.Evaluate(in.data(), &dCm).ok);
  EXPECT_GT(std::abs(dCm), 1e-4);  // a noticeable increment (the test can fail)
  const double qS = bd.aero_in.qbar * 15.0;
  const Vector3<double> dF_B(-dCA * qS, 0.0, -dCN * qS);
  const Vector3<double> dM_B = Vector3<double>(0.0, dCm * qS * 30.0, 0.0) +
                               Vector3<double>(1.0, 0.0, 0.5).cross(dF_B);
  const Vector3<double> da_W = bd.R_WB * dF_B / 40000.0;
  const Vector3<double> dalpha_B = mon.bodies[1].I_inv_B * dM_B;
  // Same state, same arithmetic except the added increment: agreement to rounding of
  // accelerations of ~10 m/s² (1e-12 relative of the aero force is ~1e-11 m/s²).
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(xd_on[13 + 3 + i] - xd_off[13 + 3 + i], da_W[i], 1e-9) << i;
    EXPECT_NEAR(xd_on[13 + 10 + i] - xd_off[13 + 10 + i], dalpha_B[i], 1e-11) << i;
    EXPECT_EQ(xd_on[3 + i], xd_off[3 + i]);  // the core has no entry
  }
  EXPECT_EQ(bd.interference_weight, 1.0);
  EXPECT_EQ(bd.interference_active, 1);
}

TEST(InterferencePair, DispersedScaleAndBiasChangeTheIncrementAsTheHandValueSays) {
  // The Monte Carlo / calibration paths of one entry's uncertainty: with scale.dCm = 1.37
  // and bias.dCN = 0.0021 set as parameters (what a dispersion sample sets), the on − off
  // acceleration of the auxiliary is the hand increment with ΔCm × 1.37 and ΔCN = 0.0021
  // (a bias on an output the table lacks; full weight here). The paths are listed among
  // the scenario's parameters.
  const sim::Problem on = io::LoadScenarioFromString(Scenario(true, -10.0), kFile);
  const sim::Problem off = io::LoadScenarioFromString(Scenario(false, -10.0), kFile);
  const std::string e = "bodies.aux.aero.interference.near_core.";
  const std::map<std::string, double> known = io::KnownParameters(on);
  for (const char* path : {"scale.dCm", "bias.dCN", "bias.dCY", "bias.dCm", "axis_radius"})
    EXPECT_EQ(known.count(e + path), 1u) << path;
  EXPECT_EQ(known.count(e + "scale.dCN"), 0u);  // not a table output: nothing to scale
  sim::Parameters<double> P;
  P.Set(e + "scale.dCm", 1.37);
  P.Set(e + "bias.dCN", 0.0021);
  const sim::Model<double> mon = sim::BuildModel(on, P);
  const sim::Model<double> m1 = sim::BuildModel(on, sim::Parameters<double>());
  const sim::Model<double> moff = sim::BuildModel(off, sim::Parameters<double>());
  sim::MultibodySystem<double> son(mon), s1(m1), soff(moff);
  VectorX<double> xd_on(mon.StateSize()), xd_1(m1.StateSize()), xd_off(moff.StateSize());
  ASSERT_TRUE(son.Derivative(0.0, mon.x0, &xd_on).ok);
  ASSERT_TRUE(s1.Derivative(0.0, m1.x0, &xd_1).ok);
  ASSERT_TRUE(soff.Derivative(0.0, moff.x0, &xd_off).ok);
  const VectorX<double>& x = mon.x0;
  const Vector3<double> r = x.segment<3>(13) - x.segment<3>(0);
  const sim::BodyData<double>& bd = son.data().bodies[1];
  const sim::TableSet set = io::ReadAeroTableFile(std::string(SEPSIM_SOURCE_DIR) +
                                                  "/data/aero/interference_illustrative.yaml");
  std::vector<double> in;
  for (const sim::TableAxis& a : set.axes) {
    if (a.name == "stagger") in.push_back(-r[0] / 40.0);
    else if (a.name == "dz_over_l") in.push_back(r[2] / 40.0);  // above the core: −ρ/L
    else FAIL() << "axis " << a.name;
  }
  auto table = [&](const char* name) {
    const int k = set.FindOutput(name);
    double v = 0.0;
    if (k >= 0) EXPECT_TRUE(set.outputs[k].table.Evaluate(in.data(), &v).ok);
    return v;
  };
  const double dCA = table("dCA"), dCN = table("dCN") + 0.0021, dCm = 1.37 * table("dCm");
  const double qS = bd.aero_in.qbar * 15.0;
  const Vector3<double> dF_B(-dCA * qS, 0.0, -dCN * qS);
  const Vector3<double> dM_B = Vector3<double>(0.0, dCm * qS * 30.0, 0.0) +
                               Vector3<double>(1.0, 0.0, 0.5).cross(dF_B);
  const Vector3<double> da_W = bd.R_WB * dF_B / 40000.0;
  const Vector3<double> dw_B = mon.bodies[1].I_inv_B * dM_B;
  for (int i = 0; i < 3; ++i) {  // tolerances as in OnMinusOffIsTheHandForceAtT0
    EXPECT_NEAR(xd_on[13 + 3 + i] - xd_off[13 + 3 + i], da_W[i], 1e-9) << i;
    EXPECT_NEAR(xd_on[13 + 10 + i] - xd_off[13 + 10 + i], dw_B[i], 1e-11) << i;
  }
  // And it differs from the nominal entry by a visible amount (the test can fail).
  EXPECT_GT(std::abs(xd_on[13 + 11] - xd_1[13 + 11]), 1e-4);
}

TEST(InterferencePair, WeightChannelFadesAsTheBodiesPart) {
  // Start near the 2.1 L edge, the aux moving away (vertical speed 3 m/s down +
  // gravity): the weight goes from 1 through the band to 0 and stays there.
  const sim::Problem on = io::LoadScenarioFromString(Scenario(true, -75.0), kFile);
  sim::Problem p = on;
  p.bodies[1].initial.velocity_ned = {472.0, 0.0, -12.0};  // climbing away from the core
  p.stop_time = 8.0;
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  const sim::SimulationResult<double> res = sim::Simulate(m);
  ASSERT_TRUE(res.ok()) << res.integration.message;
  int cw = -1, ce = -1;
  for (size_t c = 0; c < res.trajectory.channels.size(); ++c) {
    if (res.trajectory.channels[c].name == "aux.interference_weight") cw = static_cast<int>(c);
    if (res.trajectory.channels[c].name == "aux.interference_entry") ce = static_cast<int>(c);
  }
  ASSERT_GE(cw, 0);
  ASSERT_GE(ce, 0);
  const auto& s = res.trajectory.samples;
  EXPECT_EQ(s.front()[cw], 1.0);
  EXPECT_EQ(s.front()[ce], 1.0);
  EXPECT_EQ(s.back()[cw], 0.0);
  EXPECT_EQ(s.back()[ce], 0.0);
  bool in_band = false;
  for (size_t k = 1; k < s.size(); ++k) {
    EXPECT_LE(s[k][cw], s[k - 1][cw] + 1e-12);  // monotone as the distance grows
    in_band |= s[k][cw] > 0.0 && s[k][cw] < 1.0;
  }
  EXPECT_TRUE(in_band);
  // The summary reports the exit: the first sample with weight 0 after the last with
  // weight > 0, from the only entry. The distance criterion (d = |r_core|/L ≥ outer = 2.1)
  // checked independently from the sampled positions brackets it the same way.
  const nlohmann::json summary = io::SeparationSummary(m, res);
  const nlohmann::json& exits = summary.at("proximity_database_exits");
  ASSERT_EQ(exits.size(), 1u) << summary.dump(2);
  EXPECT_EQ(exits[0].at("body").get<std::string>(), "aux");
  EXPECT_EQ(exits[0].at("entry").get<std::string>(), "near_core");
  EXPECT_FALSE(summary.at("inside_proximity_database_at_end").at("aux").get<bool>());
  const double t_out = exits[0].at("time_s").get<double>();
  const double t_in = exits[0].at("last_inside_s").get<double>();
  auto col = [&](const std::string& n) {
    for (size_t c = 0; c < res.trajectory.channels.size(); ++c)
      if (res.trajectory.channels[c].name == n) return static_cast<int>(c);
    return -1;
  };
  const int cx = col("core.x"), ax = col("aux.x");
  ASSERT_GE(cx, 0);
  ASSERT_GE(ax, 0);
  auto distance_over_l = [&](const std::vector<double>& row) {
    return std::sqrt(std::pow(row[ax] - row[cx], 2) + std::pow(row[ax + 1] - row[cx + 1], 2) +
                     std::pow(row[ax + 2] - row[cx + 2], 2)) / 40.0;
  };
  for (size_t k = 1; k < s.size(); ++k)
    if (s[k][0] == t_out) {
      EXPECT_EQ(s[k - 1][0], t_in);
      EXPECT_GE(distance_over_l(s[k]), 2.1);
      EXPECT_LT(distance_over_l(s[k - 1]), 2.1);
    }
}

TEST(InterferencePair, ResolvedScenarioRoundTrips) {
  const sim::Problem p = io::LoadScenarioFromString(Scenario(true, -10.0), kFile);
  const std::string json = io::ResolvedScenarioJson(p);
  const sim::Problem q = io::LoadScenarioFromString(json, kFile);
  ASSERT_EQ(q.bodies[1].aero.interference.size(), 1u);
  const sim::InterferenceProblem& a = p.bodies[1].aero.interference[0];
  const sim::InterferenceProblem& b = q.bodies[1].aero.interference[0];
  EXPECT_EQ(a.relative_to, b.relative_to);
  EXPECT_EQ(a.table_file, b.table_file);
  EXPECT_EQ(a.reference_length, b.reference_length);
  EXPECT_EQ(a.blend_inner, b.blend_inner);
  EXPECT_EQ(a.blend_outer, b.blend_outer);
  EXPECT_EQ(a.table->outputs.size(), b.table->outputs.size());
}

TEST(InterferencePair, ScenarioErrorsNameTheKey) {
  std::string s = Scenario(true, -10.0);
  s.replace(s.find("relative_to: core"), 17, "relative_to: cor");
  try {
    io::LoadScenarioFromString(s, kFile);
    FAIL() << "expected a LoadError";
  } catch (const io::LoadError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no body 'cor' (did you mean 'core'?)"), std::string::npos) << what;
    EXPECT_NE(what.find("interference_pair.yaml:"), std::string::npos) << what;
  }
  s = Scenario(true, -10.0);
  s.replace(s.find("interference_illustrative"), 25, "no_such_table");
  EXPECT_THROW(io::LoadScenarioFromString(s, kFile), io::LoadError);
  // The pair's-frame keys: each bad value reported at its line, all of them at once.
  s = Scenario(true, -10.0);
  const std::string b = "          blend: {inner: 1.9, outer: 2.1}\n";
  s.replace(s.find(b), b.size(),
            b + "          axis_radius: 0\n          mirror: rol\n          mate: {dz_over_l: 0.1}\n"
                "          scale: {dCY: 2}\n          bias: {dCQ: 1}\n");
  try {
    io::LoadScenarioFromString(s, kFile);
    FAIL() << "expected a LoadError";
  } catch (const io::LoadError& e) {
    const std::string what = e.what();
    for (const char* m : {"axis_radius: must be positive", "mirror", "roll",
                          "mate.dz_over_l: must be <= 0", "has no output dCY to scale", "dCQ"})
      EXPECT_NE(what.find(m), std::string::npos) << m << "\n" << what;
    EXPECT_NE(what.find("interference_pair.yaml:"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace sepsim
