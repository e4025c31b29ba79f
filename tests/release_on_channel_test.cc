// Joint phases that end when an output channel crosses a value (`until: [{channel: NAME,
// threshold: V, direction: rising|falling}]`): located as an event of the integrator, with
// the event time's derivatives, like the hinge-angle release.
//
// * On the vacuum simple hinge a condition on the channel `aux_hinge.theta` is the hinge-
//   angle condition by another route (the channel formed by the outputs, not the mechanism's
//   own event function): the same release time and the same Jet derivatives, and both
//   derivatives agree with central differences.
// * On the first paper's abort case (HL-20 aerodynamics, ../shared/data) the auxiliary is
//   released at its angle of attack α = 20°, as the paper releases it: at the event α is the
//   threshold to the event tolerance, and d t_release / d p (threshold, auxiliary mass, core
//   thrust) agrees with central differences.
// * A condition already true when its phase starts fires at once, in either direction.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/core/scalar.h"
#include "sim/dynamics/simulate.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

constexpr double kDeg = M_PI / 180.0;

int ChannelIndex(const sim::Trajectory<double>& tr, const std::string& name) {
  for (size_t i = 0; i < tr.channels.size(); ++i)
    if (tr.channels[i].name == name) return static_cast<int>(i);
  ADD_FAILURE() << "no channel " << name;
  return 0;
}

struct Release {
  double time = NAN;        ///< [s] the event's time
  double channel = NAN;     ///< the watched channel at the event (SI), before the switch
  double channel_rate = NAN;  ///< its rate there (finite difference of the neighbours)
  std::string event;
};

// The first phase change of joint `joint` in a double run of `p`.
Release RunRelease(const sim::Problem& p, const std::string& joint, const std::string& channel,
                   const sim::Parameters<double>& P = {}) {
  const sim::Model<double> m = sim::BuildModel(p, P);
  sim::MultibodySystem<double> sys(m);
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  EXPECT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  Release out;
  for (const sim::EventRecord& e : r.events)
    if (e.name.rfind(joint + ".phase0.", 0) == 0) {
      out.time = e.time;
      out.event = e.name;
      break;
    }
  const sim::Trajectory<double>& tr = sys.trajectory();
  const int c = ChannelIndex(tr, channel);
  for (size_t k = 1; k + 1 < tr.samples.size(); ++k)
    if (tr.samples[k][0] == out.time) {
      out.channel = tr.samples[k][c];
      out.channel_rate = (tr.samples[k][c] - tr.samples[k - 1][c]) /
                         (tr.samples[k][0] - tr.samples[k - 1][0]);
      break;
    }
  return out;
}

// The release time as a Jet: the time channel of the trajectory's sample at the event
// (the integrator gives it d t_e / d p by the implicit function theorem).
Jet8 JetReleaseTime(const sim::Problem& p, const std::string& joint,
                    const std::vector<std::string>& paths) {
  sim::Parameters<double> known;
  sim::BuildModel(p, known);
  sim::Parameters<Jet8> P;
  for (size_t i = 0; i < paths.size(); ++i) {
    EXPECT_TRUE(known.Known().count(paths[i])) << "not a parameter: " << paths[i];
    Jet8 v(known.Known().at(paths[i]));
    v.v[i] = 1.0;
    P.Set(paths[i], v);
  }
  const sim::Model<Jet8> m = sim::BuildModel(p, P);
  sim::MultibodySystem<Jet8> sys(m);
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  EXPECT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  double t_e = NAN;
  for (const sim::EventRecord& e : r.events)
    if (e.name.rfind(joint + ".phase0.", 0) == 0) {
      t_e = e.time;
      break;
    }
  for (size_t k = 0; k < sys.trajectory().samples.size(); ++k)
    if (sys.trajectory().samples[k][0].a == t_e) return sys.trajectory().samples[k][0];
  ADD_FAILURE() << "no sample at the release of " << joint;
  return Jet8(NAN);
}

// d t_release / d path by central differences (relative step `rel`).
double CentralReleaseDerivative(const sim::Problem& p, const std::string& joint,
                                const std::string& channel, const std::string& path, double rel) {
  sim::Parameters<double> known;
  sim::BuildModel(p, known);
  const double v0 = known.Known().at(path);
  const double h = rel * std::abs(v0);
  sim::Parameters<double> up, down;
  up.Set(path, v0 + h);
  down.Set(path, v0 - h);
  return (RunRelease(p, joint, channel, up).time - RunRelease(p, joint, channel, down).time) /
         (2 * h);
}

TEST(ReleaseOnChannel, HingeAngleChannelIsTheAngleCondition) {
  const sim::Problem by_angle = testing::LoadProblem("examples/simple_hinge.yaml");
  const sim::Problem by_channel = testing::LoadProblem(
      "examples/simple_hinge.yaml",
      {"joints.aux_hinge.phases[0].until[0]={channel: aux_hinge.theta, threshold: 20 deg}"});
  const Release a = RunRelease(by_angle, "aux_hinge", "aux_hinge.theta");
  const Release c = RunRelease(by_channel, "aux_hinge", "aux_hinge.theta");
  EXPECT_EQ(a.event, "aux_hinge.phase0.angle");
  EXPECT_EQ(c.event, "aux_hinge.phase0.channel");
  std::printf("angle condition %.12f s, channel condition %.12f s\n", a.time, c.time);
  ASSERT_GT(a.time, 0.5);
  // Both are located to the file's event tolerance (1e-12 s) on the same dense output, and
  // the two event functions are the same expression of the state: within 2e-12 s.
  EXPECT_NEAR(c.time, a.time, 2e-12);
  EXPECT_NEAR(c.channel, 20 * kDeg, 1e-9);

  // d t_release / d (threshold, auxiliary mass, pitch inertia): Jet of the channel
  // condition = Jet of the angle condition = central differences.
  const std::vector<std::string> paths = {"joints.aux_hinge.phases[0].until[0].threshold",
                                          "bodies.aux.mass", "bodies.aux.inertia.yy"};
  const Jet8 ja = JetReleaseTime(by_angle, "aux_hinge", paths);
  const Jet8 jc = JetReleaseTime(by_channel, "aux_hinge", paths);
  EXPECT_NEAR(jc.a, c.time, 1e-12);
  for (size_t i = 0; i < paths.size(); ++i) {
    const double fd = CentralReleaseDerivative(by_channel, "aux_hinge", "aux_hinge.theta",
                                               paths[i], 1e-4);
    std::printf("d t/d %s: channel Jet %.10g, angle Jet %.10g, central %.10g\n", paths[i].c_str(),
                jc.v[i], ja.v[i], fd);
    // The two Jets differ only by rounding in the event function's two evaluations.
    EXPECT_NEAR(jc.v[i], ja.v[i], 1e-9 * std::abs(ja.v[i]));
    // Central differences at 1e-4 relative: truncation ~1e-8 · t''' of the figure, event
    // location 1e-12 s / (2h) ≤ 1e-8 relative for these parameters; 1e-6 relative holds both.
    EXPECT_NEAR(jc.v[i], fd, 1e-6 * std::abs(fd)) << paths[i];
    EXPECT_GT(std::abs(fd), 1e-12);
  }
}

TEST(ReleaseOnChannel, AbortReleasedAtTwentyDegreesAngleOfAttack) {
  SEPSIM_REQUIRE_SHARED_DATA();
  // The case's core attitude law is switched off (zero gains) for the derivatives: its gimbal
  // saturates at +8 deg before the release, and the time it reaches the limit is not an event
  // (the law's position limit is a switch inside the right-hand side), so neither the Jet nor
  // the differences see a smooth function there (measured with the law on: the mass and
  // thrust entries differ by 4e-4 and 4e-3 relative while the threshold's agrees to 3e-9).
  // Tighter tolerances than the file's 1e-9, so the differences resolve 1e-6 relative.
  const sim::Problem p = testing::LoadProblem(
      "abort_mach1p63.yaml",
      {"joints.aux_hinge.phases[0].until[0]={channel: aux.alpha, threshold: 20 deg}",
       "control.core_hold.pitch.kd=0", "control.core_hold.yaw.kd=0", "integrator.rtol=1e-11",
       "integrator.atol=1e-11", "integrator.event_tolerance=1e-12 s",
       // on the DAVE-ML model, smooth in α: the tables are piecewise linear in α and Mach,
       // and central differences straddling a cell boundary are off by 1e-4 (measured)
       "aero_source=daveml"});
  const Release r = RunRelease(p, "aux_hinge", "aux.alpha");
  ASSERT_TRUE(std::isfinite(r.time)) << "no release";
  EXPECT_EQ(r.event, "aux_hinge.phase0.channel");
  std::printf("released at %.9f s at alpha %.9f deg (rate %.3f deg/s)\n", r.time,
              r.channel / kDeg, r.channel_rate / kDeg);
  // Located to the event tolerance on the dense output: the channel there is the threshold
  // to |α̇| · tol plus the dense output's own error (~rtol); 1e-7 rad covers both.
  EXPECT_NEAR(r.channel, 20 * kDeg, 1e-7);
  EXPECT_GT(r.channel_rate, 0.0);  // crossed upwards

  const std::vector<std::string> paths = {"joints.aux_hinge.phases[0].until[0].threshold",
                                          "bodies.aux.mass", "bodies.core.engines[0].vacuum_thrust"};
  const Jet8 j = JetReleaseTime(p, "aux_hinge", paths);
  // The Jet run's value arithmetic takes a few paths of its own in the DAVE-ML model and so
  // a few other steps: its event time agrees to ~1e-9 s (measured 1.2e-9), not to the bit.
  EXPECT_NEAR(j.a, r.time, 1e-8);
  for (size_t i = 0; i < paths.size(); ++i) {
    const double fd = CentralReleaseDerivative(p, "aux_hinge", "aux.alpha", paths[i], 1e-4);
    std::printf("d t/d %s: Jet %.10g, central %.10g\n", paths[i].c_str(), j.v[i], fd);
    // Step 1e-4 relative: event location (1e-12 s) / 2h and the truncation are ≤ 1e-7 of
    // these derivatives; the table lookups of the HL-20 model are piecewise linear, whose
    // kinks within ±h cost up to ~h relative (measured: 5e-9, 5e-5, 1e-5): 1e-4 relative.
    EXPECT_NEAR(j.v[i], fd, 1e-4 * std::abs(fd)) << paths[i];
    EXPECT_GT(std::abs(fd), 1e-12);
  }
}

TEST(ReleaseOnChannel, AConditionAlreadyTrueFiresAtTheStart) {
  // Falling: θ = 0 ≤ 20° already holds; rising: θ = 0 ≥ −1° already holds.
  for (const char* cond : {"{channel: aux_hinge.theta, threshold: 20 deg, direction: falling}",
                           "{channel: aux_hinge.theta, threshold: -1 deg}"}) {
    const sim::Problem p = testing::LoadProblem(
        "examples/simple_hinge.yaml", {std::string("joints.aux_hinge.phases[0].until[0]=") + cond});
    const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
    sim::MultibodySystem<double> sys(m);
    EXPECT_EQ(sys.data().mechanism.joints[0].phase, 1) << cond;
  }
  // Not yet true: still attached at the start.
  const sim::Problem p = testing::LoadProblem(
      "examples/simple_hinge.yaml",
      {"joints.aux_hinge.phases[0].until[0]={channel: aux_hinge.theta, threshold: -1 deg, "
       "direction: falling}"});
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  sim::MultibodySystem<double> sys(m);
  EXPECT_EQ(sys.data().mechanism.joints[0].phase, 0);
}

TEST(ReleaseOnChannel, UnknownChannelIsRefusedWhenTheModelIsBuilt) {
  const sim::Problem p = testing::LoadProblem(
      "examples/simple_hinge.yaml",
      {"joints.aux_hinge.phases[0].until[0]={channel: aux.alpah, threshold: 20 deg}"});
  try {
    sim::BuildModel(p, sim::Parameters<double>());
    ADD_FAILURE() << "built";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()),
              "joint 'aux_hinge': a release condition on unknown channel 'aux.alpah'");
  }
}

}  // namespace
}  // namespace sepsim
