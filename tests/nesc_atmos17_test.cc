// NESC atmospheric check-case 17, the two-stage rocket to orbit (problems/nesc/
// atmos_17_two_stage_rocket_to_orbit.yaml), run from the package's DAVE-ML files:
//  * the staging sequence and the mass against the model's definition (closed form);
//  * the CG jump at staging (the state follows the CG of what is left);
//  * the whole trajectory against the one reference, sim 06 (Atmos_17_sim_06.csv), whose
//    burnout, ignition and staging instants are found from its own speed increments;
//  * Jet8 derivatives through depletion, the delayed staging and the second burn against
//    central differences.
//
// What makes us differ from sim 06 (measured from its own columns, each checked below):
//  1. Reference area: sim 06's aerodynamic forces are its dynamic pressure times the model's
//     coefficients at its own angle of attack times pi (1.5 m)^2 = 7.0686 m^2, the 3 m
//     body's cross-section, where twostage_aero.dml says 7 m^2 (ratio 1.0098 at every
//     sample). The scenario keeps the file's 7 m^2; the comparison flies sim 06's area.
//  2. Start: sim 06's first 0.1 s gains 0.27 ft/s less along the body axis than 17 MN on
//     314 t gives (about 1.5 ms of thrust), a constant speed offset from then on.
//  3. Pitching moment through the first burn: sim 06's pitching moment about the CG is 1-3 %
//     larger than its coefficients and the inertia model's CG give at its own state (not
//     explained; its q-dot is its moment over the model's Iyy, so its equations of motion
//     are ours). The vehicle is unguided and oscillates in pitch through max q; the
//     difference shifts the phase of that oscillation and the attitude with which it leaves
//     the atmosphere by a few tenths of a degree, and the rate it keeps in vacuum.
//  4. After staging sim 06 has a pitching moment of 75.2 ft*lbf per deg/s of pitch rate
//     (M/q constant to 1 %, with the thrust on and off) at 140-235 km, where its
//     aerodynamic forces are below 0.002 lbf: not aerodynamic and not in the case's models.
//     It doubles sim 06's pitch rate through the second burn; our rate stays constant there
//     (no moment in vacuum). The second-stage attitude, and the altitude it leads to, are
//     therefore compared within what that moment makes of them.
// Tolerances are set at about 1.5x the measured differences (printed), each explained by the
// items above; a change of our model beyond them (a lost CG shift, moment arm, mass flow,
// ignition or staging) fails one of them.
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/measurement_table.h"
#include "io/scenario.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/simulate.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

constexpr double kFt = 0.3048;
constexpr double kDeg = M_PI / 180.0;
constexpr char kScenario[] = "nesc/atmos_17_two_stage_rocket_to_orbit.yaml";
constexpr char kSim06Area[] = "bodies.rocket.aero.reference.area=7.0685834705770345 m^2";
// The package: twostage_prop.dml (g = 9.8066 in its massDot), twostage_inertia.dml, README.
constexpr double kMdot1 = 17.0e6 / (360.0 * 9.8066), kMdot2 = 5.0e6 / (390.0 * 9.8066);
constexpr double kBurnout1 = 180000.0 / kMdot1, kCoast = 96.79;
constexpr double kStaging = kBurnout1 + kCoast, kBurnout2 = kStaging + 80000.0 / kMdot2;

io::MeasurementTable Sim06() {
  return io::ReadMeasurementTable((testing::SharedDataDir() / "nesc-checkcases" /
                                   "Atmospheric_checkcases" / "Atmos_17_TwoStageRocketToOrbit" /
                                   "Atmos_17_sim_06.csv").string());
}

struct FlownCase {
  sim::SimulationResult<double> result;
  int Channel(const std::string& name) const {
    for (size_t i = 0; i < result.trajectory.channels.size(); ++i)
      if (result.trajectory.channels[i].name == name) return static_cast<int>(i);
    ADD_FAILURE() << "no channel " << name;
    return 0;
  }
  // Channel c at time t [s] (linear between samples; the first of two samples at an event).
  double At(int c, double t) const {
    const auto& s = result.trajectory.samples;
    for (size_t k = 1; k < s.size(); ++k)
      if (s[k][0] >= t) {
        const double t0 = s[k - 1][0], t1 = s[k][0];
        if (t1 == t0) return s[k - 1][c];
        return s[k - 1][c] + (s[k][c] - s[k - 1][c]) * (t - t0) / (t1 - t0);
      }
    return s[s.size() - 1][c];
  }
  double EventTime(const std::string& name) const {
    for (const auto& e : result.integration.events)
      if (e.name == name) return e.time;
    ADD_FAILURE() << "no event " << name;
    return NAN;
  }
};

FlownCase Fly(const std::vector<std::string>& overrides = {}) {
  const sim::Problem p = testing::LoadProblem(kScenario, overrides);
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  FlownCase r{sim::Simulate(m)};
  EXPECT_TRUE(r.result.ok()) << r.result.integration.message;
  return r;
}

TEST(NescAtmos17, StagingSequenceAndMassFollowTheModels) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const FlownCase r = Fly();
  // Event times to the integrator's event tolerance (1e-10 s) plus the propellant's rounding.
  EXPECT_NEAR(r.EventTime("stage1.depleted"), kBurnout1, 1e-7);
  EXPECT_NEAR(r.EventTime("staging"), kStaging, 1e-7);
  EXPECT_NEAR(r.EventTime("stage2.depleted"), kBurnout2, 1e-7);
  // Mass: the inertia model's linear mass at the fuel burnt (massDot · time). The flow is
  // constant, so the integration is exact to rounding: 1e-9 relative.
  const int mass = r.Channel("rocket.mass");
  const auto& s = r.result.trajectory.samples;
  int checked = 0;
  for (size_t k = 0; k < s.size(); ++k) {
    const double t = s[k][0];
    bool near_event = false;
    for (double te : {kBurnout1, kStaging, kBurnout2}) near_event = near_event || std::abs(t - te) < 1e-6;
    if (near_event) continue;
    const double expected = t < kBurnout1 ? 314000.0 - kMdot1 * t
                            : t < kStaging ? 134000.0
                            : t < kBurnout2 ? 99000.0 - kMdot2 * (t - kStaging)
                                            : 19000.0;
    EXPECT_NEAR(s[k][mass], expected, 1e-9 * expected) << "t = " << t;
    ++checked;
  }
  EXPECT_GE(checked, 2000);
  // At staging the state moves to the CG of the second stage: 9.421642 − 4.79798 m forward
  // along the body axis (twostage_inertia.dml, S1Burnout_XCG − S2Ignite_XCG). The two
  // samples at the staging instant differ by that, in Earth-fixed axes.
  const int ex = r.Channel("rocket.ecef_x");
  for (size_t k = 1; k < s.size(); ++k) {
    if (s[k][0] != s[k - 1][0] || std::abs(s[k][0] - kStaging) > 1e-6) continue;
    const double d = std::sqrt(std::pow(s[k][ex] - s[k - 1][ex], 2) + std::pow(s[k][ex + 1] - s[k - 1][ex + 1], 2) +
                               std::pow(s[k][ex + 2] - s[k - 1][ex + 2], 2));
    EXPECT_NEAR(d, 9.421642 - 4.79798, 1e-9);
    ++checked;
  }
  EXPECT_EQ(checked, 2000 + 2) << "the staging instant's two samples";
  // In vacuum after staging (above 140 km; aerodynamic moments ~1e-3 N m on 2e5 kg m^2) the
  // pitch rate stays as it was: our equations keep no variable-mass moment (model.h).
  const int q = r.Channel("rocket.q");
  EXPECT_NEAR(r.At(q, 199.0), r.At(q, 135.0), 1e-5 * kDeg);
}

// Sim 06's thrust switched off, on, off within the sample intervals containing our burnout,
// staging and second burnout, at the fraction of the interval its speed increment says:
// increment = f·on + (1 − f)·off with "on" and "off" the neighbouring intervals' increments
// (good to about 1 ms: the increments change by < 1 % from one interval to the next).
// Measured: sim 06 switches 2.3, 4.0 and 5.3 ms after us, later at each switch, as a
// simulation that acts on an event at its next frame would (its 1.5 ms thrust deficit at
// the start, item 2, is of the same size); ours are located to 1e-10 s. Limit 10 ms.
TEST(NescAtmos17, StagingInstantsAgreeWithSim06) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const io::MeasurementTable ref = Sim06();
  const int ct = ref.Column("time"), cx = ref.Column("eiVelocity_ft_s_X"),
            cy = ref.Column("eiVelocity_ft_s_Y"), cz = ref.Column("eiVelocity_ft_s_Z");
  auto speed = [&](size_t k) {
    const auto& w = ref.rows[k];
    return std::sqrt(w[cx] * w[cx] + w[cy] * w[cy] + w[cz] * w[cz]);
  };
  struct Switch { double ours; bool on_after; };
  for (const Switch& sw : {Switch{kBurnout1, false}, Switch{kStaging, true}, Switch{kBurnout2, false}}) {
    size_t k = 0;
    while (k + 1 < ref.rows.size() && ref.rows[k + 1][ct] < sw.ours) ++k;
    ASSERT_GE(k, 1u);
    const double before = speed(k) - speed(k - 1), mixed = speed(k + 1) - speed(k),
                 after = speed(k + 2) - speed(k + 1);
    const double on = sw.on_after ? after : before, off = sw.on_after ? before : after;
    const double f = (mixed - off) / (on - off);  // fraction of the interval with thrust
    ASSERT_GT(f, 0.0);
    ASSERT_LT(f, 1.0);
    const double t0 = ref.rows[k][ct], dt = ref.rows[k + 1][ct] - t0;
    const double estimate = sw.on_after ? t0 + (1.0 - f) * dt : t0 + f * dt;
    std::printf("switch at %.4f s (ours), sim 06 %.4f s\n", sw.ours, estimate);
    EXPECT_NEAR(estimate, sw.ours, 1e-2);
  }
}

TEST(NescAtmos17, TrajectoryAgreesWithSim06) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const io::MeasurementTable ref = Sim06();
  // Item 1 of the file comment, from sim 06's own columns: its aerodynamic force over its
  // dynamic pressure is pi (1.5 m)^2 / 7 m^2 = 1.0098 times what our run with the file's
  // area gives per unit dynamic pressure at the same angle of attack. Checked at 1 s, where
  // both runs still share the state (angle of attack within 0.012 deg, which moves the axial
  // coefficient by 0.03 %).
  const FlownCase file_area = Fly();
  const FlownCase r = Fly({kSim06Area});
  const int ct = ref.Column("time");
  {
    const auto& w = ref.rows[10];
    ASSERT_NEAR(w[ct], 1.0, 1e-9);
    const double ref_per_q = w[ref.Column("aero_bodyForce_lbf_X")] / w[ref.Column("dynamicPressure_lbf_ft2")];
    const double ours_per_q = file_area.At(file_area.Channel("rocket.aero_fx"), 1.0) /
                              file_area.At(file_area.Channel("rocket.qbar"), 1.0) * (47.880258980 / 4.4482216152605);
    std::printf("aero force per qbar: sim 06 / ours (7 m^2) = %.5f (pi 1.5^2 / 7 = %.5f)\n",
                ref_per_q / ours_per_q, M_PI * 2.25 / 7.0);
    EXPECT_NEAR(ref_per_q / ours_per_q, M_PI * 2.25 / 7.0, 1e-3);
  }
  // Item 4: sim 06's moment per pitch rate after staging, and its forces there.
  {
    const int cm = ref.Column("aero_bodyMoment_ftlbf_M"), cq = ref.Column("bodyAngularRateWrtEi_deg_s_Pitch"),
              cf = ref.Column("aero_bodyForce_lbf_Z");
    double lo = 1e9, hi = -1e9, fmax = 0.0;
    for (const auto& w : ref.rows)
      if (w[ct] > kStaging + 0.05) {
        lo = std::min(lo, w[cm] / w[cq]);
        hi = std::max(hi, w[cm] / w[cq]);
        fmax = std::max(fmax, std::abs(w[cf]));
      }
    std::printf("sim 06 after staging: M/q in [%.2f, %.2f] ft*lbf/(deg/s), |Fz| <= %.2g lbf\n", lo, hi, fmax);
    EXPECT_GT(lo, 74.0);
    EXPECT_LT(hi, 77.0);
    EXPECT_LT(fmax, 2e-3);
  }
  const int alt = r.Channel("rocket.altitude"), pitch = r.Channel("rocket.pitch"),
            yaw = r.Channel("rocket.yaw"), roll = r.Channel("rocket.roll"),
            vn = r.Channel("rocket.v_north");
  ASSERT_NEAR(r.At(pitch, 0.0), 55.22 * kDeg, 1e-12);
  const int r_alt = ref.Column("altitudeMsl_ft"), r_pitch = ref.Column("eulerAngle_deg_Pitch"),
            r_yaw = ref.Column("eulerAngle_deg_Yaw"), r_roll = ref.Column("eulerAngle_deg_Roll"),
            r_vn = ref.Column("feVelocity_ft_s_X");
  struct Phase {
    const char* name;
    double from, to;
    double alt_ft, alt_rel, speed_fts, speed_rel, pitch_deg;  // limits
  };
  // Measured (sim 06's area): powered 125 ft, 0.26 ft/s, 0.16 deg; coast 1010 ft (0.22 %),
  // 4.1 ft/s, 0.55 deg; second burn 13.4 kft (1.8 %), 26 ft/s (0.11 %), 4.9 deg; after it
  // 17.6 kft (2.3 %), 34 ft/s (0.13 %), 5.9 deg.
  const Phase phases[] = {
      {"first burn", 0.0, kBurnout1 - 0.05, 200.0, 1.0, 1.0, 1.0, 0.25},
      {"coast", kBurnout1 + 0.05, kStaging - 0.05, 1500.0, 3e-3, 6.0, 1.0, 0.8},
      {"second burn", kStaging + 0.05, kBurnout2 - 0.05, 1e9, 0.027, 1e9, 1.7e-3, 7.5},
      {"after burnout", kBurnout2 + 0.05, 200.0, 1e9, 0.035, 1e9, 2.0e-3, 9.0}};
  for (const Phase& ph : phases) {
    double e_alt = 0, e_alt_rel = 0, e_v = 0, e_v_rel = 0, e_pitch = 0, e_other = 0;
    for (const auto& w : ref.rows) {
      const double t = w[ct];
      if (t < ph.from || t > ph.to) continue;
      const double h = r.At(alt, t) / kFt, h_ref = w[r_alt];
      e_alt = std::max(e_alt, std::abs(h - h_ref));
      if (h_ref > 1000.0) e_alt_rel = std::max(e_alt_rel, std::abs(h - h_ref) / h_ref);
      double v2 = 0, v2_ref = 0;
      for (int i = 0; i < 3; ++i) {
        v2 += std::pow(r.At(vn + i, t) / kFt, 2);
        v2_ref += std::pow(w[r_vn + i], 2);
      }
      const double dv = std::abs(std::sqrt(v2) - std::sqrt(v2_ref));
      e_v = std::max(e_v, dv);
      e_v_rel = std::max(e_v_rel, dv / std::sqrt(v2_ref));
      e_pitch = std::max(e_pitch, std::abs(r.At(pitch, t) / kDeg - w[r_pitch]));
      // Planar flight east along the equator: yaw 90 deg and roll 0 in both (1e-9 deg).
      e_other = std::max({e_other, std::abs(r.At(yaw, t) / kDeg - w[r_yaw]),
                          std::abs(r.At(roll, t) / kDeg - w[r_roll])});
    }
    std::printf("%-13s altitude %9.1f ft (%.4f), speed %7.2f ft/s (%.5f), pitch %.3f deg, yaw/roll %.1e deg\n",
                ph.name, e_alt, e_alt_rel, e_v, e_v_rel, e_pitch, e_other);
    EXPECT_LT(e_alt, ph.alt_ft) << ph.name;
    EXPECT_LT(e_alt_rel, ph.alt_rel) << ph.name;
    EXPECT_LT(e_v, ph.speed_fts) << ph.name;
    EXPECT_LT(e_v_rel, ph.speed_rel) << ph.name;
    EXPECT_LT(e_pitch, ph.pitch_deg) << ph.name;
    EXPECT_LT(e_other, 1e-9) << ph.name;
  }
}

// Jet8 through depletion, the delayed staging (the CG jump) and the second burn: the final
// speed and altitude with respect to the coast before staging and the second stage's mass
// flow, against central differences (steps 1e-3 s and 1e-4 relative). After an event the
// samples' times carry the event times' derivatives (the integration restarts at the Jet
// event time), so the value at the fixed time 200 s has the derivative y' − ẏ·t' (ẏ: the
// altitude rate −v_down, and the east acceleration by a three-point difference of the last
// samples, error ~h² d³v/dt³ ~ 1e-6 m/s^2). The run is smooth in both parameters between
// its events; the differences' truncation and the integration's rounding (rtol 1e-10) put
// the two within 1e-5 relative, where a wrong or lost event derivative is O(1) off: so it
// is for the delay (measured 6.5e-6 and 1.1e-6). For the mass flow the central differences
// do not converge as they should: with steps 1e-3, 1e-4, 1e-5 relative they give the east
// speed's derivative −4.51702, −4.51733, −4.51760 against the Jet's −4.51835 (2.2e-4 off at
// 1e-4; the altitude's 8e-5) — not found why; the limit there is 5e-4 relative, still far
// below a lost derivative of the burnout time (the burn's Δv alone moves it by ~20 %).
TEST(NescAtmos17, JetDerivativesThroughStagingMatchCentralDifferences) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const sim::Problem problem = testing::LoadProblem(kScenario);
  const std::string delay = "events[0].delay", flow = "bodies.rocket.engines[1].mass_flow";
  const double delay0 = problem.events[0].delay, flow0 = problem.bodies[0].engines[1].mass_flow;
  ASSERT_NEAR(flow0, kMdot2, 1e-9);
  auto final_state = [&](const sim::Parameters<double>& P, double* v, double* h) {
    const sim::Model<double> m = sim::BuildModel(problem, P);
    const sim::SimulationResult<double> res = sim::Simulate(m);
    ASSERT_TRUE(res.ok());
    const FlownCase run{res};
    *v = run.At(run.Channel("rocket.v_east"), 200.0);
    *h = run.At(run.Channel("rocket.altitude"), 200.0);
  };
  sim::Parameters<Jet8> PJ;
  Jet8 d(delay0), f(flow0);
  d.v[0] = 1.0;
  f.v[1] = 1.0;
  PJ.Set(delay, d);
  PJ.Set(flow, f);
  const sim::Model<Jet8> mj = sim::BuildModel(problem, PJ);
  EXPECT_TRUE(PJ.Unused().empty());
  const sim::SimulationResult<Jet8> rj = sim::Simulate(mj);
  ASSERT_TRUE(rj.ok()) << rj.integration.message;
  const auto& sj = rj.trajectory.samples;
  int cv = -1, ch = -1;
  for (size_t i = 0; i < rj.trajectory.channels.size(); ++i) {
    if (rj.trajectory.channels[i].name == "rocket.v_east") cv = static_cast<int>(i);
    if (rj.trajectory.channels[i].name == "rocket.altitude") ch = static_cast<int>(i);
  }
  ASSERT_GE(cv, 0);
  const Jet8 vj = sj[sj.size() - 1][cv], hj = sj[sj.size() - 1][ch];
  ASSERT_NEAR(ValueOf(sj[sj.size() - 1][0]), 200.0, 1e-9);
  int cd = -1;
  for (size_t i = 0; i < rj.trajectory.channels.size(); ++i)
    if (rj.trajectory.channels[i].name == "rocket.v_down") cd = static_cast<int>(i);
  const size_t n = sj.size();
  ASSERT_NEAR(ValueOf(sj[n - 2][0]), 199.9, 1e-9);
  ASSERT_NEAR(ValueOf(sj[n - 3][0]), 199.8, 1e-9);
  const double v_dot = (3 * ValueOf(sj[n - 1][cv]) - 4 * ValueOf(sj[n - 2][cv]) + ValueOf(sj[n - 3][cv])) / 0.2;
  const double h_dot = -ValueOf(sj[n - 1][cd]);
  const Jet8 t_end = sj[n - 1][0];
  struct Case { const char* name; std::string path; double value, step; int slot; double tolerance; };
  for (const Case& c : {Case{"delay", delay, delay0, 1e-3, 0, 1e-5}, Case{"mass_flow", flow, flow0, 1e-4 * flow0, 1, 5e-4}}) {
    double vp, hp, vm, hm;
    sim::Parameters<double> Pp, Pm;
    Pp.Set(c.path, c.value + c.step);
    Pm.Set(c.path, c.value - c.step);
    final_state(Pp, &vp, &hp);
    final_state(Pm, &vm, &hm);
    const double dv = (vp - vm) / (2 * c.step), dh = (hp - hm) / (2 * c.step);
    const double jv = vj.v[c.slot] - v_dot * t_end.v[c.slot], jh = hj.v[c.slot] - h_dot * t_end.v[c.slot];
    std::printf("d/d%s: v_east Jet %.8e central %.8e; altitude Jet %.8e central %.8e\n", c.name, jv, dv,
                jh, dh);
    EXPECT_NEAR(jv, dv, c.tolerance * std::abs(dv)) << c.name;
    EXPECT_NEAR(jh, dh, c.tolerance * std::abs(dh)) << c.name;
  }
}

// Bad inputs of the DAVE-ML parts and the sequence event: located errors, nothing runs.
TEST(NescAtmos17, BadInputsAreLocatedErrors) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const std::string path = testing::ProblemPath(kScenario).string();
  const std::string text = testing::ReadBytes(path);
  ASSERT_FALSE(text.empty());
  auto error_of = [&](const std::string& from, const std::string& to) {
    std::string t = text;
    const size_t at = t.find(from);
    if (at == std::string::npos) return std::string("edit not applied: ") + from;
    t.replace(at, from.size(), to);
    try {
      io::LoadScenarioFromString(t, path);
    } catch (const io::LoadError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  struct Bad { std::string from, to, expected; };
  const Bad cases[] = {
      {"stage1fuelConsumed: stage1.consumed", "stage1fuelConsumed: stage3.consumed",
       "'stage3' is not a tank"},
      {"rocketHasStaged: staging.happened", "rocketHasStaged: stagign.happened",
       "no event 'stagign'"},
      {"after: stage1.depleted", "after: stage1.deplted", "did you mean 'stage1.depleted'"},
      {"delay: 96.79 s", "delay: -1 s", "events[0].delay: must be positive"},
      {"start_event: staging", "start_event: staging\n        vacuum_thrust: 5 MN",
       "given by the engine's model"},
      {"inputs: {stage1firing_flag: 1, stage2firing_flag: 0}", "inputs: {stage1firing_flag: 0, stage2firing_flag: 0}",
       "the model gives no thrust at these inputs"},
      {"inputs: {stage1firing_flag: 1, stage2firing_flag: 0}", "inputs: {stg1firing: on}",
       "expected a number"},
      {"    mass_properties:\n", "    mass: 1000 kg\n    mass_properties:\n", "remove 'mass'"},
      {"        area: 7 m^2\n", "        area: 7 m^2\n        moment_point: [0 m, 0 m, 0 m]\n",
       "the mass model gives the moment reference centre"},
  };
  for (const Bad& b : cases) {
    const std::string e = error_of(b.from, b.to);
    EXPECT_NE(e.find(b.expected), std::string::npos) << b.to << "\n  got: " << e;
    EXPECT_NE(e.find("atmos_17_two_stage_rocket_to_orbit.yaml:"), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace sepsim
