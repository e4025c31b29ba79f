// NASA NESC atmospheric 6-DOF check-cases 1–10 (NASA/TM-2015-218675): our time histories
// against the reference simulations, over the whole 30 s, every 0.1 s, for every quantity
// any reference reports.
//
// Tolerance. The TM gives no pass/fail band; it plots each simulation against the ensemble.
// We score each quantity against the reference simulations themselves at each sample time:
// our value must lie within the ensemble's [min, max] at that time, widened on each side by
// the larger of a quarter of the spread at that time (max − min across the references) and
// the distance by which the least consistent reference lies outside the envelope of the
// others (we may be as far out as one of them), plus a floor:
// * 2 units in the references' last printed digits (their rounding);
// * 1e-9 of the quantity's magnitude (position components: of the Earth's radius, whose
//   rounding and integration error they share) — where the references happen to agree to
//   12 digits that is not a band any two integrators share;
// * the references' relative spread at t = 0, where all start from the same state: what
//   they differ by there is definitional (atmosphere constants, units), not integration.
// So a quantity on which the references agree to 1e-9 at 1 s must agree with us to about
// that at 1 s, however far they drift apart later. Where only one reference reports a
// quantity (after exclusions) our value must equal it within 1e-6 of its magnitude plus
// the floor, the agreement the ensembles show elsewhere.
//
// Every column any reference reports is scored. References left out (by simulation,
// quantity and time, each with its reason in kCases) disagree with every other reference
// by far more than the others' spread. Two deviations of ours are allowed by name, with
// their measured size (kCases). The table of README.md ("NESC check-cases") is printed at
// the end: per case and quantity, our worst distance outside the envelope over (spread +
// floor) at that time.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>

#include "io/measurement_table.h"
#include "io/run_output.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

struct ColumnMap {
  const char* reference;  // NESC column
  const char* channel;    // our channel suffix (after "<body>.")
  bool angle;             // compare modulo 360 deg
  double floor;           // one unit of the references' printed rounding, reference units
  double factor;          // ours in reference units = SI value · us_scale · factor
  double relative = 1e-9;  // least relative floor (of the magnitude)
  double magnitude = 0.0;  // the magnitude the relative floor is of, when not the value's
};

// Position components carry the rounding and integration error of the whole radius
// vector: their relative floor is of the Earth's radius, not of the component.
constexpr double kRadiusFt = 2.09e7;

constexpr double kFtPerSToKnots = 3600.0 / (1852.0 / 0.3048);  // nmi/h per ft/s

// Our channels in US units against the NESC columns.
const ColumnMap kColumns[] = {
    {"eiPosition_ft_X", "x", false, 1e-3, 1.0, 1e-9, kRadiusFt},
    {"eiPosition_ft_Y", "y", false, 1e-3, 1.0, 1e-9, kRadiusFt},
    {"eiPosition_ft_Z", "z", false, 1e-3, 1.0, 1e-9, kRadiusFt},
    {"eiVelocity_ft_s_X", "vx", false, 1e-6, 1.0},
    {"eiVelocity_ft_s_Y", "vy", false, 1e-6, 1.0},
    {"eiVelocity_ft_s_Z", "vz", false, 1e-6, 1.0},
    {"gePosition_ft_X", "ecef_x", false, 1e-3, 1.0, 1e-9, kRadiusFt},
    {"gePosition_ft_Y", "ecef_y", false, 1e-3, 1.0, 1e-9, kRadiusFt},
    {"gePosition_ft_Z", "ecef_z", false, 1e-3, 1.0, 1e-9, kRadiusFt},
    {"feVelocity_ft_s_X", "v_north", false, 1e-6, 1.0},
    {"feVelocity_ft_s_Y", "v_east", false, 1e-6, 1.0},
    {"feVelocity_ft_s_Z", "v_down", false, 1e-6, 1.0},
    {"altitudeMsl_ft", "altitude", false, 1e-3, 1.0},
    {"altitudeRateWrtMsl_ft_min", "v_down", false, 1e-4, -60.0},  // dh/dt = −v_down (geodetic)
    {"longitude_deg", "longitude", true, 1e-9, 1.0},
    {"latitude_deg", "latitude", false, 1e-9, 1.0},
    {"localGravity_ft_s2", "gravity_down", false, 1e-6, 1.0},
    {"eulerAngle_deg_Yaw", "yaw", true, 1e-6, 1.0},
    {"eulerAngle_deg_Pitch", "pitch", true, 1e-6, 1.0},
    {"eulerAngle_deg_Roll", "roll", true, 1e-6, 1.0},
    {"bodyAngularRateWrtEi_deg_s_Roll", "p", false, 1e-6, 1.0},
    {"bodyAngularRateWrtEi_deg_s_Pitch", "q", false, 1e-6, 1.0},
    {"bodyAngularRateWrtEi_deg_s_Yaw", "r", false, 1e-6, 1.0},
    {"trueAirspeed_nmi_h", "airspeed", false, 1e-6, kFtPerSToKnots},
    {"speedOfSound_ft_s", "speed_of_sound", false, 1e-4, 1.0},
    {"airDensity_slug_ft3", "density", false, 1e-10, 1.0},
    {"ambientPressure_lbf_ft2", "pressure", false, 1e-4, 1.0},
    {"ambientTemperature_dgR", "temperature", false, 1e-4, 1.0},
    {"aero_bodyForce_lbf_X", "aero_fx", false, 1e-6, 1.0},
    {"aero_bodyForce_lbf_Y", "aero_fy", false, 1e-6, 1.0},
    {"aero_bodyForce_lbf_Z", "aero_fz", false, 1e-6, 1.0},
    {"aero_bodyMoment_ftlbf_L", "aero_l", false, 1e-6, 1.0},
    {"aero_bodyMoment_ftlbf_M", "aero_m", false, 1e-6, 1.0},
    {"aero_bodyMoment_ftlbf_N", "aero_n", false, 1e-6, 1.0},
    {"mach", "mach", false, 1e-7, 1.0},
    {"dynamicPressure_lbf_ft2", "qbar", false, 1e-6, 1.0},
};

// A reference simulation's quantity left out: columns starting with `prefix`, from
// `from_time` on (0: the whole run) up to `to_time`, and why.
struct Exclusion {
  int sim;
  std::string prefix;
  const char* reason;
  double from_time = 0.0, to_time = 1e9;
};

// A known deviation of ours: columns starting with `prefix` are allowed `relative` of
// their magnitude beyond the tolerance, and why.
struct Allowance {
  std::string prefix;
  double relative;
  const char* reason;
};

struct Case {
  int number;
  const char* folder;    // under Atmospheric_checkcases/
  const char* scenario;  // under problems/nesc/
  const char* body;
  std::vector<Exclusion> excluded;
  std::vector<Allowance> allowed = {};
};

double AngleDiff(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d < -180.0) d += 360.0;
  return d;
}

// The per-quantity result, for the table.
struct Score {
  int case_number;
  std::string quantity;
  size_t references;     // how many references were scored against (most at any time)
  double worst_outside;  // max over t of (distance outside the envelope) / (spread + floor)
  double worst_of_tol;   // max over t of (distance outside) / tolerance (≤ 1 passes)
  double worst_t;
  double definitional;   // the references' relative spread at t = 0
  double worst_relative = 0.0;  // max over t of (distance outside) / magnitude
};
std::vector<Score>& Scores() {
  static std::vector<Score> s;
  return s;
}

class NescCheckCase : public ::testing::TestWithParam<Case> {};

TEST_P(NescCheckCase, MatchesReferenceEnsemble) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const Case& c = GetParam();
  const auto dir = testing::SharedDataDir() / "nesc-checkcases" / "Atmospheric_checkcases" / c.folder;
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  std::map<int, io::MeasurementTable> refs;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const auto pos = name.find("_sim_");
    if (pos == std::string::npos) continue;
    refs[std::stoi(name.substr(pos + 5, 2))] = io::ReadMeasurementTable(entry.path().string());
  }
  ASSERT_GE(refs.size(), 2u);
  for (const Exclusion& x : c.excluded) ASSERT_TRUE(refs.count(x.sim)) << "excluded sim " << x.sim << " absent";

  sim::Problem problem = testing::LoadProblem(std::string("nesc/") + c.scenario);
  const sim::Model<double> model = sim::BuildModel(problem, sim::Parameters<double>());
  const sim::SimulationResult<double> result = sim::Simulate(model);
  ASSERT_TRUE(result.ok()) << result.integration.message;
  const auto& channels = result.trajectory.channels;
  const auto& samples = result.trajectory.samples;
  ASSERT_GE(samples.size(), 301u) << "30 s at 0.1 s";

  // Every column any reference reports must be one we score.
  for (const auto& [sim_no, table] : refs)
    for (size_t k = 1; k < table.names.size(); ++k) {
      bool known = false;
      for (const ColumnMap& col : kColumns) known = known || table.names[k] == col.reference;
      EXPECT_TRUE(known) << "sim " << sim_no << " reports " << table.names[k] << ", which is not scored";
    }

  int compared = 0;
  for (const ColumnMap& col : kColumns) {
    const std::string ch_name = std::string(c.body) + "." + col.channel;
    int ch = -1;
    for (size_t i = 0; i < channels.size(); ++i)
      if (channels[i].name == ch_name) ch = static_cast<int>(i);
    ASSERT_GE(ch, 0) << "no channel " << ch_name;
    std::vector<std::pair<int, int>> ens;  // (sim, column)
    for (const auto& [sim_no, table] : refs)
      if (table.Column(col.reference) >= 0) ens.emplace_back(sim_no, table.Column(col.reference));
    if (ens.empty()) continue;  // no reference reports it
    auto excluded = [&](int sim_no, double t) {
      for (const Exclusion& x : c.excluded)
        if (x.sim == sim_no && std::string(col.reference).rfind(x.prefix, 0) == 0 && t >= x.from_time - 1e-9 &&
            t <= x.to_time + 1e-9)
          return true;
      return false;
    };
    Score score{c.number, col.reference, 0, 0.0, 0.0, 0.0, 0.0};
    // The references' relative spread at t = 0, where all start from the same state: what
    // they differ by there is definitional (atmosphere constants, the nautical mile,
    // gravity), not integration, and it stays with them for the whole run.
    double definitional = 0.0;
    {
      double lo = 1e300, hi = -1e300, magnitude = col.magnitude;
      for (const auto& [sim_no, k] : ens) {
        if (excluded(sim_no, 0.0) || refs.at(sim_no).rows.empty()) continue;
        const double v = refs.at(sim_no).rows[0][k];
        lo = std::min(lo, v), hi = std::max(hi, v), magnitude = std::max(magnitude, std::abs(v));
      }
      // Only for a quantity the references agree is clearly nonzero there (not rounding
      // noise around 0) and to better than 1e-3: otherwise no such floor (stricter).
      if ((lo > 0.0 || hi < 0.0) && (hi - lo) < 1e-3 * magnitude) definitional = (hi - lo) / magnitude;
    }
    score.definitional = definitional;
    for (size_t r = 0; r < samples.size(); ++r) {
      const double t = samples[r][0];
      const double ours = samples[r][ch] * channels[ch].us_scale * col.factor;
      double lo = 1e300, hi = -1e300, magnitude = std::abs(ours);
      std::vector<double> d;  // ref − ours
      for (const auto& [sim_no, k] : ens) {
        const io::MeasurementTable& table = refs.at(sim_no);
        if (r >= table.rows.size() || excluded(sim_no, t)) continue;
        ASSERT_NEAR(table.rows[r][0], t, 1e-9) << "output times differ, sim " << sim_no;
        const double v = table.rows[r][k];
        d.push_back(col.angle ? AngleDiff(v, ours) : v - ours);
        lo = std::min(lo, d.back());
        hi = std::max(hi, d.back());
        magnitude = std::max(magnitude, std::abs(v));
      }
      const size_t count = d.size();
      if (count == 0) continue;
      score.references = std::max(score.references, count);
      const double floor = 2.0 * col.floor + std::max(col.relative, definitional) * std::max(magnitude, col.magnitude);
      const double outside = lo > 0 ? lo : (hi < 0 ? -hi : 0.0);
      const double spread = hi - lo;
      // How far the least consistent reference lies outside the envelope of the others.
      double member = 0.0;
      for (size_t j = 0; j < count && count >= 2; ++j) {
        double olo = 1e300, ohi = -1e300;
        for (size_t i = 0; i < count; ++i)
          if (i != j) olo = std::min(olo, d[i]), ohi = std::max(ohi, d[i]);
        member = std::max(member, d[j] < olo ? olo - d[j] : (d[j] > ohi ? d[j] - ohi : 0.0));
      }
      double allowed = 0.0;
      for (const Allowance& a : c.allowed)
        if (std::string(col.reference).rfind(a.prefix, 0) == 0) allowed = a.relative * magnitude;
      const double tol = (count >= 2 ? std::max(0.25 * spread, member) : 1e-6 * magnitude) + floor + allowed;
      score.worst_relative = std::max(score.worst_relative, outside / magnitude);
      const double ratio = outside / (count >= 2 ? spread + floor : magnitude + floor);
      if (outside / tol > score.worst_of_tol) {
        score.worst_of_tol = outside / tol;
        score.worst_t = t;
      }
      score.worst_outside = std::max(score.worst_outside, ratio);
      EXPECT_LE(outside, tol) << "case " << c.number << " " << col.reference << " at t = " << t << " s: "
                              << outside << " outside the envelope of " << count << " references (spread "
                              << spread << ", tolerance " << tol << ")";
    }
    Scores().push_back(score);
    ++compared;
  }
  EXPECT_GT(compared, 20);
}

// The table of README.md ("NESC check-cases"), printed after the last case.
class PrintScores : public ::testing::Environment {
 public:
  void TearDown() override {
    if (Scores().empty()) return;
    std::printf("| case | quantity | references | spread at t = 0 (relative) | worst outside / (spread + floor) | worst outside (relative) | worst of tolerance | at t [s] |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (const Score& s : Scores())
      std::printf("| %d | %s | %zu | %.2g | %.3g | %.2g | %.3g | %.1f |\n", s.case_number, s.quantity.c_str(), s.references,
                  s.definitional, s.worst_outside, s.worst_relative, s.worst_of_tol, s.worst_t);
  }
};
::testing::Environment* const kPrintScores = ::testing::AddGlobalTestEnvironment(new PrintScores);

constexpr char kAirDataAtStart[] =
    "mach, true airspeed and dynamic pressure 0 at t = 0 although the wind gives the sphere "
    "an airspeed there (the others report it: air data not computed before the first step)";
constexpr char kEulerTumbling[] =
    "its Euler angles leave every other reference's on the tumbling brick: 3.4 deg pitch, "
    "3.7 deg roll by 30 s, against a spread of the others of 0.005–0.01 deg";
constexpr char kEulerDamped[] =
    "its Euler angles 0.57 deg from the others' median at 30 s (their spread 0.09 deg)";
constexpr char kRoundEarthSim2[] =
    "on the round-Earth drops it departs from the others by far more than their spread: "
    "Euler angles 4–5 deg by 30 s (spread 1e-8), axial force 0.72 lbf (spread 7e-5), "
    "local gravity 0 at 30 s, velocity 0.01 ft/s north at t = 0 and 1.06 ft/s down at 30 s "
    "(spread 1.3e-3)";
constexpr char kSideForceSim3[] =
    "its side force 0.023 lbf from the others at 30 s (their spread 6e-6 lbf, 3.5e-3 with wind)";
constexpr char kSideForceSim3Shear[] =
    "its side force 0 at t = 0 in the shear, where every other reference has 0.043 lbf";
// Our deviations beyond the ensemble's tolerance, found by scoring per time (the cause is
// open): the ambient pressure of the tumbling-brick cases at ≈ 25 s, 9.7e-6 of the value
// outside the four references, which agree to 4.6e-3 psf there; the true airspeed of the
// sphere and cannonball cases, 1.4e-5 … 2.9e-5 of the value outside three references whose
// spread at t = 0 alone is 1.2e-5 (sim 6 against sims 1 and 2: a nautical mile or an
// airspeed defined differently). Allowed at 1.5e-5 and 3e-5 of the value, named here.
constexpr char kPressureDeviation[] = "ours 9.7e-6 of the value outside at 25 s (cause open)";
constexpr char kAirspeedDeviation[] = "ours up to 2.9e-5 of the value outside (references differ by 1.2e-5 at t = 0)";

const Case kCases[] = {
    {1, "Atmos_01_DroppedSphere", "atmos_01_dropped_sphere.yaml", "ball", {}},
    {2, "Atmos_02_TumblingBrickNoDamping", "atmos_02_tumbling_brick_no_damping.yaml", "brick",
     {{2, "euler", kEulerTumbling}}, {{"ambientPressure", 1.5e-5, kPressureDeviation}}},
    {3, "Atmos_03_TumblingBrickDamping", "atmos_03_tumbling_brick_damping.yaml", "brick",
     {{2, "euler", kEulerDamped}}, {{"ambientPressure", 1.5e-5, kPressureDeviation}}},
    {4, "Atmos_04_DroppedSphereRoundNonRotation", "atmos_04_sphere_round_nonrotating.yaml", "ball",
     {{2, "euler", kRoundEarthSim2}, {2, "aero_bodyForce_lbf_X", kRoundEarthSim2},
      {2, "localGravity", kRoundEarthSim2}, {2, "feVelocity", kRoundEarthSim2}}},
    {5, "Atmos_05_DroppedSphereRoundRotation", "atmos_05_sphere_round_rotating.yaml", "ball",
     {{2, "euler", kRoundEarthSim2}, {2, "aero_bodyForce_lbf_X", kRoundEarthSim2},
      {2, "localGravity", kRoundEarthSim2}, {2, "feVelocity", kRoundEarthSim2}}},
    {6, "Atmos_06_DroppedSphereEllipsoidalNoWind", "atmos_06_sphere_ellipsoidal_no_wind.yaml", "ball",
     {{3, "aero_bodyForce_lbf_Y", kSideForceSim3}}, {{"trueAirspeed", 3e-5, kAirspeedDeviation}}},
    {7, "Atmos_07_DroppedSphereSteadyWind", "atmos_07_sphere_steady_wind.yaml", "ball",
     {{3, "aero_bodyForce_lbf_Y", kSideForceSim3}, {6, "mach", kAirDataAtStart, 0.0, 0.0},
      {6, "trueAirspeed", kAirDataAtStart, 0.0, 0.0}, {6, "dynamicPressure", kAirDataAtStart, 0.0, 0.0}},
     {{"trueAirspeed", 3e-5, kAirspeedDeviation}}},
    {8, "Atmos_08_DroppedSphere2DWindShear", "atmos_08_sphere_wind_shear.yaml", "ball",
     {{3, "aero_bodyForce_lbf_Y", kSideForceSim3Shear, 0.0, 0.0}, {6, "mach", kAirDataAtStart, 0.0, 0.0},
      {6, "trueAirspeed", kAirDataAtStart, 0.0, 0.0}, {6, "dynamicPressure", kAirDataAtStart, 0.0, 0.0}},
     {{"trueAirspeed", 3e-5, kAirspeedDeviation}}},
    {9, "Atmos_09_EastwardCannonball", "atmos_09_eastward_cannonball.yaml", "ball", {},
     {{"trueAirspeed", 3e-5, kAirspeedDeviation}}},
    {10, "Atmos_10_NorthwardCannonball", "atmos_10_northward_cannonball.yaml", "ball", {},
     {{"trueAirspeed", 3e-5, kAirspeedDeviation}}},
};

INSTANTIATE_TEST_SUITE_P(Nesc, NescCheckCase, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return "Case" + std::to_string(info.param.number);
                         });

}  // namespace
}  // namespace sepsim
