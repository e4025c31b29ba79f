// Regression of the papers' separation cases (problems/*.yaml, problems/CASES.md): each case
// runs to its end and its summary figures — release times, minimum clearances, peak angle of
// attack per body, peak hinge force per joint — match the values recorded here, so that an
// unintended change of physics fails CI. Plus the first paper's "passive scheme" as a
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
  double value;  // SI (s, m, N) or deg for peak alpha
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
        {"release aux_hinge phase1", 2.3421173146700003},
        {"min_clearance aux.tail_lower.core.clearance", 0.68905045928769038},
        {"min_clearance core.aux.clearance", 0.30479999999914997},
        {"min_clearance core.main.aux.plume_clearance", 1.6084421240980182},
        {"peak_alpha aux", 15.274293545948892},
        {"peak_alpha core", 10.210813414345827},
        {"peak_hinge_force aux_hinge", 1796135.0651281239},
    }},
    {"staging_mach4", 1, {
        {"release aux_hinge phase1", 2.3003214308517186},
        {"min_clearance aux.tail_lower.core.clearance", 0.97034185186510824},
        {"min_clearance core.aux.clearance", 0.30479820832627119},
        {"min_clearance core.main.aux.plume_clearance", 1.8017835494869512},
        {"peak_alpha aux", 77.979330748038265},
        {"peak_alpha core", 17.811222026996997},
        {"peak_hinge_force aux_hinge", 636685.49509845721},
    }},
    {"five_auxiliary_cluster", 5, {
        {"release aux1_hinge phase1", 2.0528723674317164},
        {"release aux2_hinge phase1", 2.3012191366628771},
        {"release aux3_hinge phase1", 2.624085138216607},
        {"release aux4_hinge phase1", 2.7503544839921541},
        {"release aux5_hinge phase1", 2.6549913297448007},
        {"min_clearance aux1.aux2.clearance", 1.5670881641621359},
        {"min_clearance aux1.aux3.clearance", 4.9915974617757923},
        {"min_clearance aux1.aux4.clearance", 4.9915974617757932},
        {"min_clearance aux1.aux5.clearance", 1.5670881641621348},
        {"min_clearance aux1.tail_lower.aux2.clearance", 2.9111121319850151},
        {"min_clearance aux1.tail_lower.aux3.clearance", 5.0775203090846555},
        {"min_clearance aux1.tail_lower.aux4.clearance", 5.077520309084667},
        {"min_clearance aux1.tail_lower.aux5.clearance", 2.9111121319850191},
        {"min_clearance aux1.tail_lower.core.clearance", 1.0254774146266676},
        {"min_clearance aux2.aux3.clearance", 1.5564572786197901},
        {"min_clearance aux2.aux4.clearance", 4.9681032330844825},
        {"min_clearance aux2.aux5.clearance", 4.9539150515278285},
        {"min_clearance aux2.tail_lower.aux1.clearance", 2.7423969338626417},
        {"min_clearance aux2.tail_lower.aux3.clearance", 2.8792129245305342},
        {"min_clearance aux2.tail_lower.aux4.clearance", 4.9735367161691704},
        {"min_clearance aux2.tail_lower.aux5.clearance", 4.9392703291316531},
        {"min_clearance aux2.tail_lower.core.clearance", 0.97124542981926043},
        {"min_clearance aux3.aux4.clearance", 1.5291734534434389},
        {"min_clearance aux3.aux5.clearance", 4.8959751802811313},
        {"min_clearance aux3.tail_lower.aux1.clearance", 4.9464785455443447},
        {"min_clearance aux3.tail_lower.aux2.clearance", 2.6933125916557188},
        {"min_clearance aux3.tail_lower.aux4.clearance", 2.7849017792527184},
        {"min_clearance aux3.tail_lower.aux5.clearance", 4.7845419115549266},
        {"min_clearance aux3.tail_lower.core.clearance", 0.91696856856240105},
        {"min_clearance aux4.aux5.clearance", 1.507402759264943},
        {"min_clearance aux4.tail_lower.aux1.clearance", 4.9438604080906119},
        {"min_clearance aux4.tail_lower.aux2.clearance", 4.8528148894184069},
        {"min_clearance aux4.tail_lower.aux3.clearance", 2.7109234376719757},
        {"min_clearance aux4.tail_lower.aux5.clearance", 2.6566616619380121},
        {"min_clearance aux4.tail_lower.core.clearance", 0.86210034625252197},
        {"min_clearance aux5.tail_lower.aux1.clearance", 2.7008606762776139},
        {"min_clearance aux5.tail_lower.aux2.clearance", 4.7554481943027218},
        {"min_clearance aux5.tail_lower.aux3.clearance", 4.7081768147342},
        {"min_clearance aux5.tail_lower.aux4.clearance", 2.7420204399361952},
        {"min_clearance aux5.tail_lower.core.clearance", 0.80227880909921934},
        {"min_clearance core.aux1.clearance", 0.30479999999187402},
        {"min_clearance core.aux2.clearance", 0.30480149816327251},
        {"min_clearance core.aux3.clearance", 0.30479358124429523},
        {"min_clearance core.aux4.clearance", 0.30479358124429523},
        {"min_clearance core.aux5.clearance", 0.30480149816327251},
        {"min_clearance core.main.aux1.plume_clearance", 0.68937913811402518},
        {"min_clearance core.main.aux2.plume_clearance", 1.3790820939837376},
        {"min_clearance core.main.aux3.plume_clearance", 1.6275833014634731},
        {"min_clearance core.main.aux4.plume_clearance", 1.6397903416464696},
        {"min_clearance core.main.aux5.plume_clearance", 1.620625957939285},
        {"peak_alpha aux1", 41.34951891705532},
        {"peak_alpha aux2", 41.633810144356723},
        {"peak_alpha aux3", 40.611681937121382},
        {"peak_alpha aux4", 44.499332862718461},
        {"peak_alpha aux5", 51.105777203342591},
        {"peak_alpha core", 3.2752382834350282},
        {"peak_hinge_force aux1_hinge", 393503.83593469235},
        {"peak_hinge_force aux2_hinge", 419586.07119730057},
        {"peak_hinge_force aux3_hinge", 463911.59233623074},
        {"peak_hinge_force aux4_hinge", 577490.76309054228},
        {"peak_hinge_force aux5_hinge", 497334.49187320785},
    }},
    {"shuttle_three_element", 2, {
        {"release upper_link phase1", 2.1132984090764775},
        {"release lower_link phase1", 2.2655115414885132},
        {"min_clearance core.lower.clearance", 0.30594217245487942},
        {"min_clearance core.main.lower.plume_clearance", 1.2707992600291373},
        {"min_clearance core.main.upper.plume_clearance", 1.3457659097494359},
        {"min_clearance core.upper.clearance", 0.30594217245487942},
        {"min_clearance lower.tail_lower.core.clearance", 1.2327317763802297},
        {"min_clearance lower.tail_lower.upper.clearance", 5.1123880404859152},
        {"min_clearance upper.lower.clearance", 5.4886843449097587},
        {"min_clearance upper.tail_lower.core.clearance", 1.2327317763787851},
        {"min_clearance upper.tail_lower.lower.clearance", 5.1198878865585113},
        {"peak_alpha core", 1.9887349194032855},
        {"peak_alpha lower", 94.840636277299154},
        {"peak_alpha upper", 103.45356917963038},
        {"peak_hinge_force lower_link", 549703.12749919284},
        {"peak_hinge_force upper_link", 549691.18940575444},
    }},
    {"lgbb_bimese_mach3", 2, {
        {"release attach phase1", 0.5},
        {"release attach phase2", 1.7250956200540533},
        {"min_clearance booster.tail.orbiter.clearance", 1.68955069333522},
        {"min_clearance orbiter.booster.clearance", -0.3122284364436781},
        {"min_clearance orbiter.main.booster.plume_clearance", -63.63990997262094},
        {"peak_alpha booster", 7.818726531857117},
        {"peak_alpha orbiter", 16.37287299329241},
        {"peak_hinge_force attach", 5520922.796680287},
    }},
  };
  return cases;
}

// The summary's figures under the names used above.
std::map<std::string, double> Figures(const nlohmann::json& s) {
  std::map<std::string, double> f;
  for (const auto& r : s.at("release_times"))
    f["release " + r.at("joint").get<std::string>() + " phase" +
      std::to_string(r.at("to_phase").get<int>())] = r.at("time_s").get<double>();
  for (const auto& [k, v] : s.at("min_clearance").items())
    if (!v.is_null()) f["min_clearance " + k] = v.at("min_m").get<double>();
  for (const auto& [b, v] : s.at("peak_alpha_beta").items())
    f["peak_alpha " + b] = v.at("peak_abs_alpha").at("deg").get<double>();
  for (const auto& [j, v] : s.at("peak_loads").items())
    f["peak_hinge_force " + j] = v.at("peak_hinge_force").at("N").get<double>();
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
  const nlohmann::json s = RunCase(c.file + ".yaml", {});
  EXPECT_EQ(s.at("status").get<std::string>(), "reached_end") << c.file;
  EXPECT_EQ(s.at("release_times").size(), c.phase_changes) << c.file;
  const std::map<std::string, double> got = Figures(s);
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

// The first paper's passive scheme: abort case in vacuum (atmosphere none). The core's
// thrust (2 × 294,301 lbf on 867,397 lb) accelerates the cluster at 0.68 g; the auxiliary's CG
// is 6.2 ft above and 45 ft forward of its pivot, so its inertia turns its nose outboard:
// θ̇ > 0 throughout the hinged phase and θ reaches THETAR = 20 deg (release) within 5 s.
TEST(PaperCases, AbortWithoutAerodynamicsStillRotatesOffTheHinge) {
  SEPSIM_REQUIRE_HL20();
  sim::SimulationResult<double> r;
  const nlohmann::json s = RunCase("abort_mach1p63.yaml",
                                   {"atmosphere.model=none", "stop_time=5 s"}, &r);
  ASSERT_EQ(s.at("release_times").size(), 1u);
  EXPECT_TRUE(s.at("release_times")[0].at("released").get<bool>());
  const double t_release = s.at("release_times")[0].at("time_s").get<double>();
  EXPECT_LT(t_release, 5.0);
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
