// NASA NESC atmospheric 6-DOF check-cases 1–10 (NASA/TM-2015-218675): our time histories
// against the reference simulations, over the whole 30 s, every 0.1 s.
//
// Tolerance. The TM gives no pass/fail band; it plots each simulation against the ensemble.
// We score each quantity against the spread of the reference simulations themselves: at
// every sample, our value must lie within the ensemble's [min, max], widened on each side
// by a quarter of the largest spread of that quantity over the run (max over t of max−min
// across sims) plus a floor of 2 units in the references' last printed digits (their
// rounding). So a quantity on which the references agree to 1e-9 must agree with us to
// about that. Measured (2026-12): the worst case is 0.085 of the spread (case 9/10 ECEF X,
// 0.33 ft outside an envelope 3.9 ft wide), so the quarter leaves margin without letting
// a real error through. Known faults of the references (CASES.md) are left out.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "io/run_output.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

struct ColumnMap {
  const char* reference;  // NESC column
  const char* channel;    // our channel suffix (after "<body>.")
  bool angle;             // compare modulo 360 deg
  double floor;           // absolute floor of the tolerance, reference units
};

// Our channels in US units against the NESC columns.
const ColumnMap kColumns[] = {
    {"gePosition_ft_X", "ecef_x", false, 1e-3},
    {"gePosition_ft_Y", "ecef_y", false, 1e-3},
    {"gePosition_ft_Z", "ecef_z", false, 1e-3},
    {"feVelocity_ft_s_X", "v_north", false, 1e-6},
    {"feVelocity_ft_s_Y", "v_east", false, 1e-6},
    {"feVelocity_ft_s_Z", "v_down", false, 1e-6},
    {"altitudeMsl_ft", "altitude", false, 1e-3},
    {"longitude_deg", "longitude", true, 1e-9},
    {"latitude_deg", "latitude", false, 1e-9},
    {"localGravity_ft_s2", "gravity_down", false, 1e-6},
    {"eulerAngle_deg_Yaw", "yaw", true, 1e-6},
    {"eulerAngle_deg_Pitch", "pitch", true, 1e-6},
    {"eulerAngle_deg_Roll", "roll", true, 1e-6},
    {"bodyAngularRateWrtEi_deg_s_Roll", "p", false, 1e-6},
    {"bodyAngularRateWrtEi_deg_s_Pitch", "q", false, 1e-6},
    {"bodyAngularRateWrtEi_deg_s_Yaw", "r", false, 1e-6},
    {"speedOfSound_ft_s", "speed_of_sound", false, 1e-4},
    {"airDensity_slug_ft3", "density", false, 1e-10},
    {"ambientPressure_lbf_ft2", "pressure", false, 1e-4},
    {"ambientTemperature_dgR", "temperature", false, 1e-4},
    {"aero_bodyForce_lbf_X", "aero_fx", false, 1e-6},
    {"aero_bodyForce_lbf_Y", "aero_fy", false, 1e-6},
    {"aero_bodyForce_lbf_Z", "aero_fz", false, 1e-6},
    {"mach", "mach", false, 1e-7},
    {"dynamicPressure_lbf_ft2", "qbar", false, 1e-6},
};

struct Case {
  int number;
  const char* folder;    // under Atmospheric_checkcases/
  const char* scenario;  // under problems/nesc/
  const char* body;
  // reference sims left out per column prefix (CASES.md "known faults")
  std::vector<std::pair<int, std::string>> faulty;
};

double AngleDiff(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d < -180.0) d += 360.0;
  return d;
}

class NescCheckCase : public ::testing::TestWithParam<Case> {};

TEST_P(NescCheckCase, MatchesReferenceEnsemble) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const Case& c = GetParam();
  const auto dir = testing::SharedDataDir() / "nesc-checkcases" / "Atmospheric_checkcases" / c.folder;
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  std::map<int, io::CsvTable> refs;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const auto pos = name.find("_sim_");
    if (pos == std::string::npos) continue;
    refs[std::stoi(name.substr(pos + 5, 2))] = io::ReadCsv(entry.path());
  }
  ASSERT_GE(refs.size(), 2u);

  sim::Problem problem = testing::LoadProblem(std::string("nesc/") + c.scenario);
  const sim::Model<double> model = sim::BuildModel(problem, sim::Parameters<double>());
  const sim::SimulationResult<double> result = sim::Simulate(model);
  ASSERT_TRUE(result.ok()) << result.integration.message;
  const auto& channels = result.trajectory.channels;
  const auto& samples = result.trajectory.samples;

  int compared = 0;
  for (const ColumnMap& col : kColumns) {
    const std::string ch_name = std::string(c.body) + "." + col.channel;
    int ch = -1;
    for (size_t i = 0; i < channels.size(); ++i)
      if (channels[i].name == ch_name) ch = static_cast<int>(i);
    ASSERT_GE(ch, 0) << "no channel " << ch_name;
    // The ensemble for this column.
    std::vector<const io::CsvTable*> ens;
    std::vector<int> ens_col;
    for (const auto& [sim_no, table] : refs) {
      bool faulty = false;
      for (const auto& [bad_sim, prefix] : c.faulty)
        if (bad_sim == sim_no && std::string(col.reference).rfind(prefix, 0) == 0) faulty = true;
      const int k = table.Column(col.reference);
      if (faulty || k < 0) continue;
      ens.push_back(&table);
      ens_col.push_back(k);
    }
    if (ens.size() < 2) continue;  // nothing to score against
    // Largest spread over the run.
    const size_t n = ens[0]->rows.size();
    double spread = 0.0;
    for (size_t r = 0; r < n; ++r) {
      double lo = 1e300, hi = -1e300;
      for (size_t e = 0; e < ens.size(); ++e) {
        if (r >= ens[e]->rows.size()) continue;
        const double v = ens[e]->rows[r][ens_col[e]];
        const double ref0 = ens[0]->rows[r][ens_col[0]];
        const double d = col.angle ? AngleDiff(v, ref0) : v - ref0;
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
      spread = std::max(spread, hi - lo);
    }
    const double tol = 0.25 * spread + 2.0 * col.floor;
    double worst = 0.0, worst_t = 0.0;
    for (size_t r = 0; r < n && r < samples.size(); ++r) {
      const double t_ref = ens[0]->rows[r][0];
      ASSERT_NEAR(samples[r][0], t_ref, 1e-9) << "output times differ";
      const double ours = samples[r][ch] * channels[ch].us_scale;
      double lo = 1e300, hi = -1e300;
      for (size_t e = 0; e < ens.size(); ++e) {
        if (r >= ens[e]->rows.size()) continue;
        const double v = ens[e]->rows[r][ens_col[e]];
        const double d = col.angle ? AngleDiff(v, ours) : v - ours;  // ref − ours
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
      // Distance of ours outside the envelope [ours+lo, ours+hi].
      const double outside = lo > 0 ? lo : (hi < 0 ? -hi : 0.0);
      if (outside > worst) {
        worst = outside;
        worst_t = t_ref;
      }
    }
    std::printf("case %2d %-34s outside envelope %.3g (tolerance %.3g, ensemble spread %.3g)\n",
                c.number, col.reference, worst, tol, spread);
    EXPECT_LE(worst, tol) << "case " << c.number << " " << col.reference << ": outside the reference "
                          << "envelope by " << worst << " at t = " << worst_t << " s (tolerance " << tol
                          << " = ensemble spread " << spread << " + floor)";
    ++compared;
  }
  EXPECT_GT(compared, 10);
  EXPECT_GE(samples.size(), 301u) << "30 s at 0.1 s";
}

const Case kCases[] = {
    {1, "Atmos_01_DroppedSphere", "atmos_01_dropped_sphere.yaml", "ball", {{2, "euler"}}},
    {2, "Atmos_02_TumblingBrickNoDamping", "atmos_02_tumbling_brick_no_damping.yaml", "brick", {{2, "euler"}}},
    {3, "Atmos_03_TumblingBrickDamping", "atmos_03_tumbling_brick_damping.yaml", "brick", {{2, "euler"}}},
    {4, "Atmos_04_DroppedSphereRoundNonRotation", "atmos_04_sphere_round_nonrotating.yaml", "ball",
     {{2, "euler"}, {2, "aero_bodyForce_lbf_X"}, {2, "localGravity"}, {2, "gePosition"}, {2, "feVelocity"}}},
    {5, "Atmos_05_DroppedSphereRoundRotation", "atmos_05_sphere_round_rotating.yaml", "ball",
     {{2, "euler"}, {2, "aero_bodyForce_lbf_X"}, {2, "localGravity"}, {2, "gePosition"}, {2, "feVelocity"}}},
    {6, "Atmos_06_DroppedSphereEllipsoidalNoWind", "atmos_06_sphere_ellipsoidal_no_wind.yaml", "ball",
     {{2, "euler"}, {3, "aero_bodyForce_lbf_Y"}}},
    {7, "Atmos_07_DroppedSphereSteadyWind", "atmos_07_sphere_steady_wind.yaml", "ball",
     {{2, "euler"}, {3, "aero_bodyForce_lbf_Y"}}},
    {8, "Atmos_08_DroppedSphere2DWindShear", "atmos_08_sphere_wind_shear.yaml", "ball",
     {{2, "euler"}, {3, "aero_bodyForce_lbf_Y"}}},
    {9, "Atmos_09_EastwardCannonball", "atmos_09_eastward_cannonball.yaml", "ball", {{2, "euler"}}},
    {10, "Atmos_10_NorthwardCannonball", "atmos_10_northward_cannonball.yaml", "ball", {{2, "euler"}}},
};

INSTANTIATE_TEST_SUITE_P(Nesc, NescCheckCase, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return "Case" + std::to_string(info.param.number);
                         });

}  // namespace
}  // namespace sepsim
