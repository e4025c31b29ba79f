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
// The cases fly NASA's HL-20 model as the project's tables (data/aero/): no reference data
// needed.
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
        {"min_clearance aux.tail_lower.core.clearance", 0.52494415960296514},
        {"min_clearance core.aux.clearance", 0.30253741080989838},
        {"min_clearance core.main.aux.plume_clearance", 1.4722034539520348},
        {"peak_alpha aux", 27.606256668099387},
        {"peak_alpha core", 5.3232161719748463},
        {"peak_hinge_force aux_hinge", 1881322.2402045494},
        {"peak_pilot_g aux.pilot", 3.093945549603724},
        {"peak_pilot_g core.pilot", 0.61495766830980181},
        {"release aux_hinge phase1", 2.5251659397433226},
        {"theta_rate_at_release aux_hinge phase1", 49.647455134181833},
    }},
    {"staging_mach4", 1, {
        {"min_clearance aux.tail_lower.core.clearance", 0.97127528365299753},
        {"min_clearance core.aux.clearance", 0.30479999999447638},
        {"min_clearance core.main.aux.plume_clearance", 1.2952599030315557},
        {"peak_alpha aux", 59.451300063759632},
        {"peak_alpha core", 1.5712854680830326},
        {"peak_hinge_force aux_hinge", 652427.69060060929},
        {"peak_pilot_g aux.pilot", 1.9525279004807998},
        {"peak_pilot_g core.pilot", 1.622494166145978},
        {"release aux_hinge phase1", 1.9055832303962918},
        {"theta_rate_at_release aux_hinge phase1", 15.8149285159525},
    }},
    {"five_auxiliary_cluster", 5, {
        {"min_clearance aux1.aux2.clearance", 1.5675027058229316},
        {"min_clearance aux1.aux3.clearance", 4.9919388283097161},
        {"min_clearance aux1.aux4.clearance", 4.9919388283097419},
        {"min_clearance aux1.aux5.clearance", 1.5675027058229314},
        {"min_clearance aux1.tail_lower.aux2.clearance", 2.9109496392443197},
        {"min_clearance aux1.tail_lower.aux3.clearance", 5.0790526931527058},
        {"min_clearance aux1.tail_lower.aux4.clearance", 5.079052693152728},
        {"min_clearance aux1.tail_lower.aux5.clearance", 2.9109496392443188},
        {"min_clearance aux1.tail_lower.core.clearance", 1.0256029889896752},
        {"min_clearance aux2.aux3.clearance", 1.5581615459247589},
        {"min_clearance aux2.aux4.clearance", 4.969036453872576},
        {"min_clearance aux2.aux5.clearance", 4.9541048591775709},
        {"min_clearance aux2.tail_lower.aux1.clearance", 2.7648403617794233},
        {"min_clearance aux2.tail_lower.aux3.clearance", 2.8800914844173104},
        {"min_clearance aux2.tail_lower.aux4.clearance", 4.9770390279774128},
        {"min_clearance aux2.tail_lower.aux5.clearance", 4.9394456577671315},
        {"min_clearance aux2.tail_lower.core.clearance", 0.9713577202435113},
        {"min_clearance aux3.aux4.clearance", 1.5309349273738098},
        {"min_clearance aux3.aux5.clearance", 4.8951125760219467},
        {"min_clearance aux3.tail_lower.aux1.clearance", 4.98517928232312},
        {"min_clearance aux3.tail_lower.aux2.clearance", 2.7338842684019564},
        {"min_clearance aux3.tail_lower.aux4.clearance", 2.7888809392100908},
        {"min_clearance aux3.tail_lower.aux5.clearance", 4.7832078807281739},
        {"min_clearance aux3.tail_lower.core.clearance", 0.91652139841915803},
        {"min_clearance aux4.aux5.clearance", 1.5101040832909691},
        {"min_clearance aux4.tail_lower.aux1.clearance", 4.9834043248410866},
        {"min_clearance aux4.tail_lower.aux2.clearance", 4.8872519355322206},
        {"min_clearance aux4.tail_lower.aux3.clearance", 2.6986757515243709},
        {"min_clearance aux4.tail_lower.aux5.clearance", 2.6702147021431304},
        {"min_clearance aux4.tail_lower.core.clearance", 0.8607873966961036},
        {"min_clearance aux5.tail_lower.aux1.clearance", 2.7378082314820942},
        {"min_clearance aux5.tail_lower.aux2.clearance", 4.771143182910035},
        {"min_clearance aux5.tail_lower.aux3.clearance", 4.7035232895054468},
        {"min_clearance aux5.tail_lower.aux4.clearance", 2.748129663156976},
        {"min_clearance aux5.tail_lower.core.clearance", 0.80238330570807936},
        {"min_clearance core.aux1.clearance", 0.30479999999447638},
        {"min_clearance core.aux2.clearance", 0.30480149816247581},
        {"min_clearance core.aux3.clearance", 0.30479358124227462},
        {"min_clearance core.aux4.clearance", 0.30479358124227462},
        {"min_clearance core.aux5.clearance", 0.30480149816247581},
        {"min_clearance core.main.aux1.plume_clearance", 1.603712537160086},
        {"min_clearance core.main.aux2.plume_clearance", 1.6463037742690954},
        {"min_clearance core.main.aux3.plume_clearance", 1.2189727630211171},
        {"min_clearance core.main.aux4.plume_clearance", 1.2337909618655036},
        {"min_clearance core.main.aux5.plume_clearance", 1.6286809471279247},
        {"peak_alpha aux1", 42.068157474566775},
        {"peak_alpha aux2", 41.767546308386322},
        {"peak_alpha aux3", 38.423307596731895},
        {"peak_alpha aux4", 41.580488002761683},
        {"peak_alpha aux5", 51.424112289706066},
        {"peak_alpha core", 1.694553171496991},
        {"peak_hinge_force aux1_hinge", 393503.83283188241},
        {"peak_hinge_force aux2_hinge", 418357.48713804368},
        {"peak_hinge_force aux3_hinge", 468129.30809628812},
        {"peak_hinge_force aux4_hinge", 595213.42025609303},
        {"peak_hinge_force aux5_hinge", 494053.49707920785},
        {"peak_pilot_g aux1.pilot", 1.9180768311056224},
        {"peak_pilot_g aux2.pilot", 1.9325293472692657},
        {"peak_pilot_g aux3.pilot", 1.9523883909349813},
        {"peak_pilot_g aux4.pilot", 1.9635027510966931},
        {"peak_pilot_g aux5.pilot", 1.962502178116754},
        {"peak_pilot_g core.pilot", 1.6068244822991078},
        {"release aux1_hinge phase1", 2.0562455388134295},
        {"release aux2_hinge phase1", 2.3032539874324574},
        {"release aux3_hinge phase1", 2.6234084453422044},
        {"release aux4_hinge phase1", 2.7490148501815077},
        {"release aux5_hinge phase1", 2.6574111365418855},
        {"theta_rate_at_release aux1_hinge phase1", 11.215929885023543},
        {"theta_rate_at_release aux2_hinge phase1", 13.449349500281579},
        {"theta_rate_at_release aux3_hinge phase1", 15.259690072034532},
        {"theta_rate_at_release aux4_hinge phase1", 17.810791234209187},
        {"theta_rate_at_release aux5_hinge phase1", 21.040575952305804},
    }},
    {"shuttle_three_element", 2, {
        {"min_clearance core.lower.clearance", 0.30594217245941446},
        {"min_clearance core.main.lower.plume_clearance", 1.258498942993002},
        {"min_clearance core.main.upper.plume_clearance", 1.361548848442812},
        {"min_clearance core.upper.clearance", 0.30594217245748179},
        {"min_clearance lower.tail_lower.core.clearance", 1.2327317763802297},
        {"min_clearance lower.tail_lower.upper.clearance", 5.1281811501173244},
        {"min_clearance upper.lower.clearance", 5.4886843449168978},
        {"min_clearance upper.tail_lower.core.clearance", 1.2327317763787851},
        {"min_clearance upper.tail_lower.lower.clearance", 5.1350591702430348},
        {"peak_alpha core", 2.8379637933949033},
        {"peak_alpha lower", 88.427124754734578},
        {"peak_alpha upper", 99.546604988064871},
        {"peak_hinge_force lower_link", 549703.12690952723},
        {"peak_hinge_force upper_link", 549691.18760164024},
        {"peak_pilot_g core.pilot", 1.1085325211074815},
        {"peak_pilot_g lower.pilot", 2.6265227192674074},
        {"peak_pilot_g upper.pilot", 2.6182731910529333},
        {"peak_t1 lower_link", 210038.61973072108},
        {"peak_t1 upper_link", 237481.08330672668},
        {"peak_t2 lower_link", 535612.30089962168},
        {"peak_t2 upper_link", 535226.22685632482},
        {"release lower_link phase1", 2.2673362493721378},
        {"release upper_link phase1", 2.1229129070739714},
        {"theta_rate_at_release lower_link phase1", 26.462823151575599},
        {"theta_rate_at_release upper_link phase1", 27.777589413315361},
    }},
    {"lgbb_bimese_mach3", 1, {
        {"min_clearance booster.tail.orbiter.clearance", 1.6886287948126106},
        {"min_clearance orbiter.booster.clearance", 0.30414581461308177},
        {"min_clearance orbiter.main.booster.plume_clearance", -34.646770079551338},
        {"peak_alpha booster", 5.128679626670281},
        {"peak_alpha orbiter", 7.0668910459275649},
        {"peak_hinge_force attach", 4890404.1235413272},
        {"release attach phase2", 0.45423047910698994},
        {"theta_rate_at_release attach phase2", 4.7945149215578642},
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

class PaperCase : public ::testing::TestWithParam<size_t> {};

TEST_P(PaperCase, SummaryMatchesTheRecordedRun) {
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
