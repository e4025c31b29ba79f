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
        {"release aux_hinge phase1", 2.3453986439474384},
        {"min_clearance aux.tail_lower.core.clearance", 0.6891633313028028},
        {"min_clearance core.aux.clearance", 0.3048000000008215},
        {"min_clearance core.main.aux.plume_clearance", 1.6084815782917181},
        {"peak_alpha aux", 15.150777203998143},
        {"peak_alpha core", 10.290167315234383},
        {"peak_hinge_force aux_hinge", 1802058.9999055245},
    }},
    {"staging_mach4", 1, {
        {"release aux_hinge phase1", 1.9476969988565416},
        {"min_clearance aux.tail_lower.core.clearance", 0.9700762656527975},
        {"min_clearance core.aux.clearance", 0.3047999999944764},
        {"min_clearance core.main.aux.plume_clearance", 1.7863208251218066},
        {"peak_alpha aux", 94.22522534725036},
        {"peak_alpha core", 18.6360909425186},
        {"peak_hinge_force aux_hinge", 629480.4516269781},
    }},
    {"five_auxiliary_cluster", 5, {
        {"release aux1_hinge phase1", 2.0541204902480423},
        {"release aux2_hinge phase1", 2.3029302273236847},
        {"release aux3_hinge phase1", 2.6265822291036955},
        {"release aux4_hinge phase1", 2.753097016025419},
        {"release aux5_hinge phase1", 2.6573061528168593},
        {"min_clearance aux1.aux2.clearance", 1.5671312664938684},
        {"min_clearance aux1.aux3.clearance", 4.991651993646608},
        {"min_clearance aux1.aux4.clearance", 4.991651993646571},
        {"min_clearance aux1.aux5.clearance", 1.5671312664938446},
        {"min_clearance aux1.tail_lower.aux2.clearance", 2.911168428202025},
        {"min_clearance aux1.tail_lower.aux3.clearance", 5.077798130364281},
        {"min_clearance aux1.tail_lower.aux4.clearance", 5.077798130364237},
        {"min_clearance aux1.tail_lower.aux5.clearance", 2.911168428201997},
        {"min_clearance aux1.tail_lower.core.clearance", 1.025499149335587},
        {"min_clearance aux2.aux3.clearance", 1.5565587636191907},
        {"min_clearance aux2.aux4.clearance", 4.968220663165686},
        {"min_clearance aux2.aux5.clearance", 4.9540462820084015},
        {"min_clearance aux2.tail_lower.aux1.clearance", 2.7437317920219146},
        {"min_clearance aux2.tail_lower.aux3.clearance", 2.8793287834337606},
        {"min_clearance aux2.tail_lower.aux4.clearance", 4.973993443095051},
        {"min_clearance aux2.tail_lower.aux5.clearance", 4.939699562186036},
        {"min_clearance aux2.tail_lower.core.clearance", 0.9712864619680004},
        {"min_clearance aux3.aux4.clearance", 1.529312088289586},
        {"min_clearance aux3.aux5.clearance", 4.896055515258545},
        {"min_clearance aux3.tail_lower.aux1.clearance", 4.949245466070103},
        {"min_clearance aux3.tail_lower.aux2.clearance", 2.695093928583205},
        {"min_clearance aux3.tail_lower.aux4.clearance", 2.7850758450558573},
        {"min_clearance aux3.tail_lower.aux5.clearance", 4.7849675291890446},
        {"min_clearance aux3.tail_lower.core.clearance", 0.917014441476178},
        {"min_clearance aux4.aux5.clearance", 1.5075010641084197},
        {"min_clearance aux4.tail_lower.aux1.clearance", 4.946722656712514},
        {"min_clearance aux4.tail_lower.aux2.clearance", 4.855581455838024},
        {"min_clearance aux4.tail_lower.aux3.clearance", 2.711610744997621},
        {"min_clearance aux4.tail_lower.aux5.clearance", 2.657034058991948},
        {"min_clearance aux4.tail_lower.core.clearance", 0.8621454193289769},
        {"min_clearance aux5.tail_lower.aux1.clearance", 2.7030936867570894},
        {"min_clearance aux5.tail_lower.aux2.clearance", 4.757818586635692},
        {"min_clearance aux5.tail_lower.aux3.clearance", 4.708799469891781},
        {"min_clearance aux5.tail_lower.aux4.clearance", 2.7422972912307397},
        {"min_clearance aux5.tail_lower.core.clearance", 0.8023448420243723},
        {"min_clearance core.aux1.clearance", 0.3047999999944764},
        {"min_clearance core.aux2.clearance", 0.3048014981624758},
        {"min_clearance core.aux3.clearance", 0.3047935812422746},
        {"min_clearance core.aux4.clearance", 0.3047935812422746},
        {"min_clearance core.aux5.clearance", 0.3048014981624758},
        {"min_clearance core.main.aux1.plume_clearance", 0.7027919004298254},
        {"min_clearance core.main.aux2.plume_clearance", 1.3912298316753067},
        {"min_clearance core.main.aux3.plume_clearance", 1.6309881024035666},
        {"min_clearance core.main.aux4.plume_clearance", 1.6412811296277616},
        {"min_clearance core.main.aux5.plume_clearance", 1.621746572582865},
        {"peak_alpha aux1", 40.95577396554511},
        {"peak_alpha aux2", 41.30460476749677},
        {"peak_alpha aux3", 40.3449479618709},
        {"peak_alpha aux4", 44.24442864547436},
        {"peak_alpha aux5", 50.83794100188698},
        {"peak_alpha core", 3.269180053599848},
        {"peak_hinge_force aux1_hinge", 393503.83283188246},
        {"peak_hinge_force aux2_hinge", 419649.5786601224},
        {"peak_hinge_force aux3_hinge", 464009.8787265078},
        {"peak_hinge_force aux4_hinge", 577889.7676665932},
        {"peak_hinge_force aux5_hinge", 497769.69639348495},
    }},
    {"shuttle_three_element", 2, {
        {"release upper_link phase1", 2.1183665444950455},
        {"release lower_link phase1", 2.2724440213798918},
        {"min_clearance core.lower.clearance", 0.30594217245941446},
        {"min_clearance core.main.lower.plume_clearance", 1.2739019985864117},
        {"min_clearance core.main.upper.plume_clearance", 1.348606257028104},
        {"min_clearance core.upper.clearance", 0.3059421724574818},
        {"min_clearance lower.tail_lower.core.clearance", 1.2327317763802297},
        {"min_clearance lower.tail_lower.upper.clearance", 5.118898691868639},
        {"min_clearance upper.lower.clearance", 5.488684344916898},
        {"min_clearance upper.tail_lower.core.clearance", 1.232731776378785},
        {"min_clearance upper.tail_lower.lower.clearance", 5.126373688468027},
        {"peak_alpha core", 1.9940664419398875},
        {"peak_alpha lower", 94.09429328046933},
        {"peak_alpha upper", 102.79978953652727},
        {"peak_hinge_force lower_link", 549703.1269095272},
        {"peak_hinge_force upper_link", 549691.1876016402},
    }},
    {"lgbb_bimese_mach3", 1, {
        {"release attach phase2", 0.4544300657624331},
        {"min_clearance booster.tail.orbiter.clearance", 1.6886297946702336},
        {"min_clearance orbiter.booster.clearance", 0.3041499389902777},
        {"min_clearance orbiter.main.booster.plume_clearance", -34.71463254960112},
        {"peak_alpha booster", 5.124958896897742},
        {"peak_alpha orbiter", 7.060668651374568},
        {"peak_hinge_force attach", 4890399.725405681},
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
