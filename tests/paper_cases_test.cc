// Regression of the papers' separation cases (problems/*.yaml, problems/CASES.md): each case
// runs to its end and its summary figures — release times, the relative pitch rate θ̇ at each
// release, minimum clearances, peak angle of attack per body, peak hinge force and peak link
// loads T1, T2 per joint, the peak g of every pilot station — match the values recorded here,
// so that an unintended change of physics fails CI (a value recorded from our own run: a
// regression check, not a proof). SEPSIM_PRINT_CASE_FIGURES=1 prints a run's figures in the
// form of the table below. Plus the first paper's "passive scheme" as a
// physics-only expectation: without aerodynamics the auxiliary of the abort case still rotates
// off the hinge, because the core keeps accelerating.
//
// Tolerance: 1e-6 relative (absolute floor 1e-9 in SI). The runs are deterministic (dopri5 at
// the files' rtol = atol = 1e-9, events located to 1e-10 s); 1e-6 leaves room for a different
// compiler or libm (last-digit changes in transcendental functions grow through the
// integration by a few orders, far below 1e-6 over these short runs) while a change of any
// model term (a coefficient, a sign, a lever arm) moves these figures by far more.
// The cases read NASA's HL-20 model from ../shared/data: skipped when it is absent.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "io/run_output.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

struct Expected {
  std::string name;
  double value;  // SI (s, m, N), deg for peak alpha, deg/s for θ̇, g for pilots
};

struct Case {
  std::string file;
  size_t phase_changes;
  std::vector<Expected> figures;
};

// Recorded from `sepsim run problems/<case>.yaml` at commit time (see problems/CASES.md).
const std::vector<Case>& Cases() {
  static const std::vector<Case> cases = {
    {"abort_mach1p63", 1, {
        {"min_clearance aux.tail_lower.core.clearance", 0.52476460989550544},
        {"min_clearance core.aux.clearance", 0.30254909787453127},
        {"min_clearance core.main.aux.plume_clearance", 1.4720331919831855},
        {"peak_alpha aux", 27.604630826743538},
        {"peak_alpha core", 5.329472278243764},
        {"peak_hinge_force aux_hinge", 1882363.9730590545},
        {"peak_pilot_g aux.pilot", 3.0941697403917794},
        {"peak_pilot_g core.pilot", 0.61494435830522309},
        {"release aux_hinge phase1", 2.5267307441670508},
        {"theta_rate_at_release aux_hinge phase1", 49.653989722790413},
    }},
    {"staging_mach4", 1, {
        {"min_clearance aux.tail_lower.core.clearance", 0.97127585618678147},
        {"min_clearance core.aux.clearance", 0.30479999999447638},
        {"min_clearance core.main.aux.plume_clearance", 1.2952276481933289},
        {"peak_alpha aux", 59.438826534159531},
        {"peak_alpha core", 1.5713089063050598},
        {"peak_hinge_force aux_hinge", 652390.01759762282},
        {"peak_pilot_g aux.pilot", 1.9525816449070497},
        {"peak_pilot_g core.pilot", 1.6225270441846644},
        {"release aux_hinge phase1", 1.9058920248188935},
        {"theta_rate_at_release aux_hinge phase1", 15.813674165085702},
    }},
    {"five_auxiliary_cluster", 5, {
        {"min_clearance aux1.aux2.clearance", 1.5675045208569156},
        {"min_clearance aux1.aux3.clearance", 4.9919409696173886},
        {"min_clearance aux1.aux4.clearance", 4.9919409696173886},
        {"min_clearance aux1.aux5.clearance", 1.5675045208569165},
        {"min_clearance aux1.tail_lower.aux2.clearance", 2.9109589154204638},
        {"min_clearance aux1.tail_lower.aux3.clearance", 5.0790633568540677},
        {"min_clearance aux1.tail_lower.aux4.clearance", 5.0790633568540704},
        {"min_clearance aux1.tail_lower.aux5.clearance", 2.9109589154204643},
        {"min_clearance aux1.tail_lower.core.clearance", 1.0256040312853709},
        {"min_clearance aux2.aux3.clearance", 1.5581633095069876},
        {"min_clearance aux2.aux4.clearance", 4.9690384004334716},
        {"min_clearance aux2.aux5.clearance", 4.9541044458757648},
        {"min_clearance aux2.tail_lower.aux1.clearance", 2.7648193032874011},
        {"min_clearance aux2.tail_lower.aux3.clearance", 2.8800989153365499},
        {"min_clearance aux2.tail_lower.aux4.clearance", 4.9770478578767854},
        {"min_clearance aux2.tail_lower.aux5.clearance", 4.9394480805947412},
        {"min_clearance aux2.tail_lower.core.clearance", 0.97135878143741283},
        {"min_clearance aux3.aux4.clearance", 1.5309359037987944},
        {"min_clearance aux3.aux5.clearance", 4.895096616789635},
        {"min_clearance aux3.tail_lower.aux1.clearance", 4.985206679791446},
        {"min_clearance aux3.tail_lower.aux2.clearance", 2.7338820766531726},
        {"min_clearance aux3.tail_lower.aux4.clearance", 2.7888858605790325},
        {"min_clearance aux3.tail_lower.aux5.clearance", 4.7832059865963386},
        {"min_clearance aux3.tail_lower.core.clearance", 0.9165222990377021},
        {"min_clearance aux4.aux5.clearance", 1.5101096953295177},
        {"min_clearance aux4.tail_lower.aux1.clearance", 4.9834325967522375},
        {"min_clearance aux4.tail_lower.aux2.clearance", 4.8872671887960157},
        {"min_clearance aux4.tail_lower.aux3.clearance", 2.6986585272891048},
        {"min_clearance aux4.tail_lower.aux5.clearance", 2.670216043221842},
        {"min_clearance aux4.tail_lower.core.clearance", 0.86078818576121385},
        {"min_clearance aux5.tail_lower.aux1.clearance", 2.7378068308195975},
        {"min_clearance aux5.tail_lower.aux2.clearance", 4.7711326370572698},
        {"min_clearance aux5.tail_lower.aux3.clearance", 4.7035180195639912},
        {"min_clearance aux5.tail_lower.aux4.clearance", 2.7481468130718589},
        {"min_clearance aux5.tail_lower.core.clearance", 0.80238426441604249},
        {"min_clearance core.aux1.clearance", 0.30479999999447638},
        {"min_clearance core.aux2.clearance", 0.30480149816247581},
        {"min_clearance core.aux3.clearance", 0.30479358124227462},
        {"min_clearance core.aux4.clearance", 0.30479358124227462},
        {"min_clearance core.aux5.clearance", 0.30480149816247581},
        {"min_clearance core.main.aux1.plume_clearance", 1.6036666595021662},
        {"min_clearance core.main.aux2.plume_clearance", 1.6462679977425876},
        {"min_clearance core.main.aux3.plume_clearance", 1.2187291009365731},
        {"min_clearance core.main.aux4.plume_clearance", 1.2336502748712961},
        {"min_clearance core.main.aux5.plume_clearance", 1.6286961336982404},
        {"peak_alpha aux1", 42.052671468970985},
        {"peak_alpha aux2", 41.750152216920981},
        {"peak_alpha aux3", 38.404373971117096},
        {"peak_alpha aux4", 41.56000481329766},
        {"peak_alpha aux5", 51.402988807015483},
        {"peak_alpha core", 1.6946283814426966},
        {"peak_hinge_force aux1_hinge", 393503.83283188246},
        {"peak_hinge_force aux2_hinge", 418318.55552514188},
        {"peak_hinge_force aux3_hinge", 468096.82420611987},
        {"peak_hinge_force aux4_hinge", 595201.29550054588},
        {"peak_hinge_force aux5_hinge", 493988.01031456218},
        {"peak_pilot_g aux1.pilot", 1.9181477829574438},
        {"peak_pilot_g aux2.pilot", 1.9326041191305929},
        {"peak_pilot_g aux3.pilot", 1.9524800776909332},
        {"peak_pilot_g aux4.pilot", 1.9636003922347727},
        {"peak_pilot_g aux5.pilot", 1.9625962604550051},
        {"peak_pilot_g core.pilot", 1.6068553437702915},
        {"release aux1_hinge phase1", 2.0567330206495456},
        {"release aux2_hinge phase1", 2.3038114543944084},
        {"release aux3_hinge phase1", 2.6240365768005791},
        {"release aux4_hinge phase1", 2.7496577995569615},
        {"release aux5_hinge phase1", 2.6580015189316972},
        {"theta_rate_at_release aux1_hinge phase1", 11.214607733063376},
        {"theta_rate_at_release aux2_hinge phase1", 13.447865070652366},
        {"theta_rate_at_release aux3_hinge phase1", 15.257879923287744},
        {"theta_rate_at_release aux4_hinge phase1", 17.809048317506768},
        {"theta_rate_at_release aux5_hinge phase1", 21.038986820210436},
    }},
    {"shuttle_three_element", 2, {
        {"min_clearance core.lower.clearance", 0.30594217245941446},
        {"min_clearance core.main.lower.plume_clearance", 1.2585581979423153},
        {"min_clearance core.main.upper.plume_clearance", 1.361596693392312},
        {"min_clearance core.upper.clearance", 0.30594217245748179},
        {"min_clearance lower.tail_lower.core.clearance", 1.2327317763802297},
        {"min_clearance lower.tail_lower.upper.clearance", 5.1282983580776929},
        {"min_clearance upper.lower.clearance", 5.4886843449168978},
        {"min_clearance upper.tail_lower.core.clearance", 1.2327317763787851},
        {"min_clearance upper.tail_lower.lower.clearance", 5.1351581798672621},
        {"peak_alpha core", 2.8379909249317281},
        {"peak_alpha lower", 88.407419868163601},
        {"peak_alpha upper", 99.52987538663055},
        {"peak_hinge_force lower_link", 549703.12690952723},
        {"peak_hinge_force upper_link", 549691.18760164024},
        {"peak_pilot_g core.pilot", 1.1085325211074815},
        {"peak_pilot_g lower.pilot", 2.6265243337785571},
        {"peak_pilot_g upper.pilot", 2.6182772831368197},
        {"peak_t1 lower_link", 209968.61647710094},
        {"peak_t1 upper_link", 237385.10098570213},
        {"peak_t2 lower_link", 535612.30089962168},
        {"peak_t2 upper_link", 535226.22685632482},
        {"release lower_link phase1", 2.267646861828081},
        {"release upper_link phase1", 2.1231668923883942},
        {"theta_rate_at_release lower_link phase1", 26.459311501381855},
        {"theta_rate_at_release upper_link phase1", 27.774694253199989},
    }},
    {"lgbb_bimese_mach3", 1, {
        {"min_clearance booster.tail.orbiter.clearance", 1.6886297946702336},
        {"min_clearance orbiter.booster.clearance", 0.3041499389902777},
        {"min_clearance orbiter.main.booster.plume_clearance", -34.71463254960112},
        {"peak_alpha booster", 5.1249588968977422},
        {"peak_alpha orbiter", 7.0606686513745682},
        {"peak_hinge_force attach", 4890399.7254056809},
        {"release attach phase2", 0.45443006576243311},
        {"theta_rate_at_release attach phase2", 4.7916501089481134},
    }},
  };
  return cases;
}

// The summary's figures under the names used above, and from the run's samples the joint's
// relative pitch rate θ̇ [deg/s] at each phase change (the sample at the event, before it).
std::map<std::string, double> Figures(const nlohmann::json& s,
                                      const sim::SimulationResult<double>& run) {
  std::map<std::string, double> f;
  const auto& ch = run.trajectory.channels;
  auto column = [&](const std::string& name) {
    for (size_t i = 0; i < ch.size(); ++i)
      if (ch[i].name == name) return static_cast<int>(i);
    return -1;
  };
  for (const auto& r : s.at("release_times")) {
    const std::string joint = r.at("joint").get<std::string>();
    const std::string key = joint + " phase" + std::to_string(r.at("to_phase").get<int>());
    const double t = r.at("time_s").get<double>();
    f["release " + key] = t;
    const int c_phase = column(joint + ".phase"), c_rate = column(joint + ".theta_rate");
    for (const auto& row : run.trajectory.samples)
      if (c_rate >= 0 && row[0] == t && row[c_phase] == r.at("from_phase").get<int>()) {
        f["theta_rate_at_release " + key] = row[c_rate] * 180.0 / M_PI;
        break;
      }
  }
  for (const auto& [station, v] : s.at("peak_pilot_acceleration").items())
    f["peak_pilot_g " + station] = v.at("g").get<double>();
  for (const auto& [k, v] : s.at("min_clearance").items())
    if (!v.is_null()) f["min_clearance " + k] = v.at("min_m").get<double>();
  for (const auto& [b, v] : s.at("peak_alpha_beta").items())
    f["peak_alpha " + b] = v.at("peak_abs_alpha").at("deg").get<double>();
  for (const auto& [j, v] : s.at("peak_loads").items()) {
    f["peak_hinge_force " + j] = v.at("peak_hinge_force").at("N").get<double>();
    // Link loads where the joint has links (0 for a hinge: not a figure).
    for (const char* t : {"t1", "t2"}) {
      const double load = v.at(std::string("peak_abs_") + t).at("N").get<double>();
      if (load > 0.0) f[std::string("peak_") + t + " " + j] = load;
    }
  }
  return f;
}

nlohmann::json RunCase(const std::string& file, const std::vector<std::string>& overrides,
                       sim::SimulationResult<double>* result = nullptr) {
  const sim::Problem p = testing::LoadProblem(file, overrides);
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  sim::SimulationResult<double> r = sim::Simulate(m);
  EXPECT_TRUE(r.ok()) << file;
  nlohmann::json s = io::RunSummary(m, r, "test");
  if (result) *result = std::move(r);
  return s;
}

// The scenario files name the model as ../../shared/data/hl20/HL20_aero.dml (relative to
// problems/), i.e. ../shared/data beside the project.
#define SEPSIM_REQUIRE_HL20()                                                               \
  SEPSIM_REQUIRE_SHARED_DATA();                                                             \
  if (!std::filesystem::exists(testing::ProblemPath("../../shared/data/hl20/HL20_aero.dml"))) \
  GTEST_SKIP() << "HL-20 model absent: ../shared/data/hl20/HL20_aero.dml beside the project "  \
                  "is needed by the scenario files"

class PaperCase : public ::testing::TestWithParam<size_t> {};

TEST_P(PaperCase, SummaryMatchesTheRecordedRun) {
  SEPSIM_REQUIRE_HL20();
  const Case& c = Cases()[GetParam()];
  sim::SimulationResult<double> run;
  const nlohmann::json s = RunCase(c.file + ".yaml", {}, &run);
  EXPECT_EQ(s.at("status").get<std::string>(), "reached_end") << c.file;
  EXPECT_EQ(s.at("release_times").size(), c.phase_changes) << c.file;
  const std::map<std::string, double> got = Figures(s, run);
  if (std::getenv("SEPSIM_PRINT_CASE_FIGURES"))  // to record a new run: every figure, full digits
    for (const auto& [name, value] : got) std::printf("        {\"%s\", %.17g},\n", name.c_str(), value);
  EXPECT_EQ(got.size(), c.figures.size()) << c.file << ": the set of summary figures changed";
  for (const Expected& e : c.figures) {
    const auto it = got.find(e.name);
    if (it == got.end()) {
      ADD_FAILURE() << c.file << ": no figure '" << e.name << "'";
      continue;
    }
    const double tol = std::max(1e-6 * std::abs(e.value), 1e-9);
    EXPECT_NEAR(it->second, e.value, tol) << c.file << ": " << e.name;
  }
}

std::string CaseName(const ::testing::TestParamInfo<size_t>& info) {
  return Cases()[info.param].file;
}

INSTANTIATE_TEST_SUITE_P(Problems, PaperCase, ::testing::Range<size_t>(0, 5), CaseName);

// The first paper's passive scheme: abort case in vacuum (atmosphere none), released on the
// hinge angle THETAR = 20 deg (the file releases at the booster's α = 20 deg). The core's
// thrust (2 × 294,301 lbf on 867,397 lb) accelerates the cluster at 0.68 g; the auxiliary's CG
// is 6.2 ft above and 45 ft forward of its pivot, so its inertia turns its nose outboard:
// θ̇ > 0 throughout the hinged phase and θ reaches THETAR = 20 deg (release) within 6 s (4.98 s
// with the core held on its gimbals; 3.6 s when the core is free to pitch with it).
TEST(PaperCases, AbortWithoutAerodynamicsStillRotatesOffTheHinge) {
  SEPSIM_REQUIRE_HL20();
  sim::SimulationResult<double> r;
  const nlohmann::json s = RunCase("abort_mach1p63.yaml",
                                   {"atmosphere.model=none", "stop_time=6 s",
                                    "joints.aux_hinge.phases[0].until[0]={angle: 20 deg}"}, &r);
  ASSERT_EQ(s.at("release_times").size(), 1u);
  EXPECT_TRUE(s.at("release_times")[0].at("released").get<bool>());
  const double t_release = s.at("release_times")[0].at("time_s").get<double>();
  EXPECT_LT(t_release, 6.0);
  const auto& ch = r.trajectory.channels;
  size_t i_time = ch.size(), i_rate = ch.size(), i_theta = ch.size();
  for (size_t i = 0; i < ch.size(); ++i) {
    if (ch[i].name == "time") i_time = i;
    if (ch[i].name == "aux_hinge.theta_rate") i_rate = i;
    if (ch[i].name == "aux_hinge.theta") i_theta = i;
  }
  ASSERT_LT(i_time, ch.size());
  ASSERT_LT(i_rate, ch.size());
  ASSERT_LT(i_theta, ch.size());
  double theta_at_release = 0.0, rate_at_release = 0.0;
  for (const auto& row : r.trajectory.samples) {
    const double t = row[i_time];
    if (t > 0.05 && t <= t_release) {
      EXPECT_GT(row[i_rate], 0.0) << "t = " << t;
    }
    if (t <= t_release) {
      theta_at_release = row[i_theta];
      rate_at_release = row[i_rate];
    }
  }
  EXPECT_NEAR(theta_at_release, 20.0 * M_PI / 180.0, 1e-6);  // released at THETAR (located)
  EXPECT_GT(rate_at_release, 0.0);
  std::printf("vacuum abort: release at %.4f s, theta_dot %.3f deg/s\n", t_release,
              rate_at_release * 180.0 / M_PI);
}

}  // namespace
}  // namespace sepsim
