// The simple hinge through the scenario file: problems/examples/simple_hinge.yaml is loaded
// by io::LoadScenario, built by BuildModel and run by sim::Simulate (the `sepsim run` path),
// and θ(t), θ̇(t), the hinge force and the release time are compared with the hand-derived
// minimal-coordinate reference of tests/reference/planar_pinned_pair.h — the comparison
// tests/cluster_mechanics_test.cc makes from C++, here proving the io path (units, points in
// reference coordinates, the release_angle shorthand, --set of THETAR, joint channels).
//
// The reference's inputs are converted by hand below from the numbers written in the file
// (Table 3 of the first paper), not taken from the loaded Problem, so a unit or sign error
// of the loader shows up as a mismatch.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "tests/reference/planar_pinned_pair.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

constexpr double kFt = 0.3048;
constexpr double kLbm = 0.45359237;
constexpr double kLbf = 4.4482216152605;
constexpr double kSlugFt2 = 14.593902937206364 * kFt * kFt;
constexpr double kDeg = M_PI / 180.0;

// The file's numbers, by hand. Pivots: core P1 at station 100 ft, WL +8 ft with the core CG
// at station 53, WL −0.5 → body axes (x = −Δstation, z = −ΔWL) (−47, −8.5) ft; auxiliary Q1
// at station 100, WL −7.6 with its CG at 68.3, −2.6 → (−31.7, +5) ft.
reference::PinnedPairModel FileReference(double thrust, double theta_r) {
  reference::PinnedPairModel m;
  m.core = {485397 * kLbm, 10020000 * kSlugFt2};
  m.aux = {94860 * kLbm, 4920000 * kSlugFt2};
  m.p_CoP_C = {-47.0 * kFt, -8.5 * kFt};
  m.p_AoH_A = {-31.7 * kFt, 5.0 * kFt};
  m.thrust = thrust;
  m.core_attitude = reference::CoreAttitude::kFree;
  m.release_angle = theta_r;
  return m;
}

struct Comparison {
  int compared = 0;
  double theta = 0, rate = 0, force = 0, force_scale = 0, release_ours = NAN, release_ref = NAN;
  double theta_at_release = NAN;
  double drift = 0;  ///< [m] worst aux_hinge.drift_position while attached
};

Comparison Compare(const sim::Problem& problem, const reference::PinnedPairModel& ref_model) {
  const sim::Model<double> model = sim::BuildModel(problem, sim::Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(model);
  EXPECT_TRUE(r.ok()) << r.integration.message;
  std::map<std::string, int> col;
  for (size_t i = 0; i < r.trajectory.channels.size(); ++i) col[r.trajectory.channels[i].name] = static_cast<int>(i);
  for (const char* name : {"aux_hinge.theta", "aux_hinge.theta_rate", "aux_hinge.phase",
                           "aux_hinge.force_parent_x", "aux_hinge.force_parent_z",
                           "aux_hinge.force_parent_y", "aux_hinge.drift_position", "core.aux.dx",
                           "core.aux.dtheta"})
    EXPECT_EQ(col.count(name), 1u) << name;

  reference::PairInitialState x0;
  x0.theta_dot = 20.0 * kDeg;  // the file's theta_rate
  const reference::PairRun rr = reference::SimulatePinnedPair(ref_model, x0, problem.stop_time, 1e-3);

  Comparison c;
  c.release_ref = rr.release_time;
  for (const sim::EventRecord& e : r.integration.events)
    if (e.name == "aux_hinge.phase0.angle") c.release_ours = e.time;
  for (const std::vector<double>& s : r.trajectory.samples) {
    const double t = s[col["time"]];
    if (std::abs(t - c.release_ours) < 1e-12 && s[col["aux_hinge.phase"]] == 0.0)
      c.theta_at_release = s[col["aux_hinge.theta"]];
    if (std::abs(t - rr.release_time) < 1e-6) continue;  // before/after the switch: ambiguous
    const reference::PairSample* q = nullptr;
    for (const reference::PairSample& p : rr.samples)
      if (std::abs(p.t - t) < 1e-9) q = &p;
    if (!q) continue;
    ++c.compared;
    c.theta = std::max(c.theta, std::abs(s[col["aux_hinge.theta"]] - q->theta));
    c.rate = std::max(c.rate, std::abs(s[col["aux_hinge.theta_rate"]] - q->theta_dot));
    EXPECT_EQ(s[col["aux_hinge.phase"]], q->attached ? 0.0 : 1.0) << t;
    const Eigen::Vector2d f(s[col["aux_hinge.force_parent_x"]], s[col["aux_hinge.force_parent_z"]]);
    c.force = std::max(c.force, (f - q->f_joint_C).norm());
    c.force_scale = std::max(c.force_scale, q->f_joint_C.norm());
    c.drift = std::max(c.drift, s[col["aux_hinge.drift_position"]]);
  }
  std::printf("release ours %.12f s, reference %.12f s; %d samples: |dtheta| %.3g rad, "
              "|dtheta_rate| %.3g rad/s, |dF| %.3g N of %.3g N, drift %.3g m\n",
              c.release_ours, c.release_ref, c.compared, c.theta, c.rate, c.force, c.force_scale,
              c.drift);
  return c;
}

// Tolerances. The reference is RK4 at h = 1e-3 s on motion of ω ≲ 1 1/s, global error
// ~(ωh)⁴ ≈ 1e-12 relative; the file runs DOPRI5 at rtol = atol = 1e-10 with the
// attitude quaternions at O(1) and positions at ~5e4 m, so θ (from relative attitude) is
// good to ~1e-9 rad (measured ≤ 1e-10). 1e-8 rad, 1e-8 rad/s and 1e-8 s in release time
// are 10–100× that, while a wrong point, mass or unit moves them by > 1e-3.
// The hinge force of the maximal-coordinate solver also carries the Baumgarte term
// m (β² c + 2β ċ) of the position drift c (β = 10 1/s, m ≤ the auxiliary's 4.3e4 kg):
// with c ~ 1e-10 m that is ~1e-3 N, so the force bound is 1e-8 relative plus
// 10 m_aux β² × (the measured drift), and the drift itself is bounded by 1e-8 m.
constexpr double kThetaTol = 1e-8, kRateTol = 1e-8, kTimeTol = 1e-8, kDriftTol = 1e-8;
double ForceTol(const Comparison& c) {
  return 1e-8 * c.force_scale + 10.0 * 94860 * kLbm * 100.0 * c.drift;
}

TEST(JointsYaml, SimpleHingeFileMatchesTheMinimalCoordinateReference) {
  const sim::Problem p = testing::LoadProblem("examples/simple_hinge.yaml");
  const Comparison c = Compare(p, FileReference(0.0, 20.0 * kDeg));
  ASSERT_TRUE(std::isfinite(c.release_ref));
  EXPECT_NEAR(c.release_ours, c.release_ref, kTimeTol);
  EXPECT_NEAR(c.theta_at_release, 20.0 * kDeg, 1e-9);
  EXPECT_GT(c.compared, 40);
  EXPECT_LT(c.theta, kThetaTol);
  EXPECT_LT(c.rate, kRateTol);
  EXPECT_GT(c.force_scale, 1e3);  // the hinge does carry load (the coupled rotation)
  EXPECT_LT(c.force, ForceTol(c));
  EXPECT_LT(c.drift, kDriftTol);
  // resolved.json of the run is itself the same scenario.
  const std::string json = io::ResolvedScenarioJson(p);
  EXPECT_EQ(io::ResolvedScenarioJson(io::LoadScenarioFromString(json, p.source_file)), json);
}

TEST(JointsYaml, OverrideOfThetaRMovesTheRelease) {
  // THETAR by its parameter path (the shorthand is expanded for it), as `sepsim run --set`.
  const sim::Problem p = testing::LoadProblem(
      "examples/simple_hinge.yaml", {"joints.aux_hinge.phases[0].until[0].threshold=25deg"});
  const Comparison c = Compare(p, FileReference(0.0, 25.0 * kDeg));
  EXPECT_NEAR(c.release_ours, c.release_ref, kTimeTol);
  EXPECT_NEAR(c.theta_at_release, 25.0 * kDeg, 1e-9);
  EXPECT_LT(c.theta, kThetaTol);
  EXPECT_LT(c.rate, kRateTol);
  // The shorthand key gives the same run.
  const sim::Problem q = testing::LoadProblem("examples/simple_hinge.yaml",
                                              {"joints.aux_hinge.release_angle=25 deg"});
  EXPECT_EQ(io::ResolvedScenarioJson(q), io::ResolvedScenarioJson(p));
}

TEST(JointsYaml, SimpleHingeWithCoreThrust) {
  // The file plus the staging core thrust of Table 3 (2 × 400,400 lb through the core CG),
  // added as a propulsion engine in C++ until engines are read from scenario files: the
  // accelerating core makes the aft-hinged auxiliary an inverted pendulum (reference step 8).
  sim::Problem p = testing::LoadProblem("examples/simple_hinge.yaml");
  sim::EngineProblem e;
  e.position_reference = p.bodies[0].cg_reference;
  e.direction_B = {1.0, 0.0, 0.0};
  e.vacuum_thrust = 400400 * kLbf;
  e.count = 2;
  e.throttled = false;
  p.bodies[0].engines.push_back(e);
  const Comparison c = Compare(p, FileReference(2 * 400400 * kLbf, 20.0 * kDeg));
  EXPECT_NEAR(c.release_ours, c.release_ref, kTimeTol);
  EXPECT_LT(c.theta, kThetaTol);
  EXPECT_LT(c.rate, kRateTol);
  EXPECT_LT(c.force, ForceTol(c));
  EXPECT_LT(c.drift, kDriftTol);
  // Thrust pulls the core forward against the aft hinge: the release comes earlier than
  // with the relative rate alone.
  const Comparison free_run = Compare(testing::LoadProblem("examples/simple_hinge.yaml"),
                                      FileReference(0.0, 20.0 * kDeg));
  EXPECT_LT(c.release_ours, free_run.release_ours);
}

TEST(JointsYaml, ReleaseAtTheInstantOfAnotherEventIsRecordedWithIt) {
  // THETAR = 10° is the threshold of the file's `half_way` event (aux_hinge.theta rising
  // through 10°): the release and that event happen at one instant. Both must be in the
  // run's events at that instant, and the release must come at the reference's time.
  const sim::Problem p = testing::LoadProblem("examples/simple_hinge.yaml",
                                              {"joints.aux_hinge.release_angle=10 deg"});
  const sim::Model<double> model = sim::BuildModel(p, sim::Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(model);
  std::map<std::string, double> at;
  for (const auto& e : r.integration.events) at[e.name] = e.time;
  ASSERT_EQ(at.count("half_way"), 1u);
  ASSERT_EQ(at.count("aux_hinge.phase0.angle"), 1u);
  EXPECT_EQ(at["half_way"], at["aux_hinge.phase0.angle"]);
  const Comparison c = Compare(p, FileReference(0.0, 10.0 * kDeg));
  EXPECT_NEAR(at["half_way"], c.release_ref, kTimeTol);
}

}  // namespace
}  // namespace sepsim
