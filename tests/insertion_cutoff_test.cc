// An insertion cutoff as scenario data: a model event on a channel (the body's inertial
// speed, or its altitude), not stopping the run, that commands the engine's cutoff
// (cutoff.event). Through the full simulation (BuildModel → MultibodySystem → DOPRI5), in
// vacuum without gravity with a constant-thrust, constant-Isp engine (the rocket equation in
// closed form, c = g0 Isp, ṁ = T/c, m(t) = m0 − ṁ t):
//   v(t) = v0 + c ln(m0/m(t))                      → the speed target v_t is reached at
//   t_c = (m0/ṁ) (1 − exp(−(v_t − v0)/c)),        dt_c/dv_t = 1/v̇ = m(t_c)/T;
//   x(t) = v0 t + c (t − (m/ṁ) ln(m0/m))           → the altitude target h at x(t_h) = h,
//   dt_h/dh = 1/v(t_h).
// The thresholds are parameters (events[i].threshold): the event time carries their
// derivatives (implicit-function theorem), and so does the cutoff it commands. A linear
// tail-off over t_tail burns ṁ t_tail/2 more: after it v = v_t + c ln(m_c/(m_c − ṁ t_tail/2)).
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "sim/dynamics/simulate.h"
#include "testing/cluster_system.h"

namespace sepsim {
namespace {

using sim::Parameters;
using sim::Problem;

constexpr double kG0 = 9.80665;
// Ours: a stage with 60 % propellant, 2 g at the start; the target inside the burn.
constexpr double kFull = 1.0e4, kCapacity = 6.0e3, kThrust = 2.0e5, kIsp = 300.0;
constexpr double kV0 = 500.0;       // [m/s] initial speed along the thrust
constexpr double kTarget = 2000.0;  // [m/s] inertial speed at cutoff
constexpr double kTail = 0.1;       // [s] linear tail-off

// The stage flying along body x = simulation x (or up: `vertical`), cut off at the event
// `insertion` on `channel` crossing `threshold` (rising).
Problem StageProblem(const std::string& channel, double threshold, bool vertical) {
  Problem p = testing::VacuumProblem();
  sim::BodyProblem b = testing::PlainBody("stage", kFull, 2.0e4, 5.0e4, 5.0e4);
  b.tanks.push_back({"main", kCapacity, kCapacity});
  b.empty.cg_reference = b.cg_reference;
  b.empty.Ixx = 1.0e4, b.empty.Iyy = 2.0e4, b.empty.Izz = 2.0e4;
  if (vertical) {
    b.initial.euler = {0.0, M_PI / 2, 0.0};
    b.initial.velocity_ned = {0.0, 0.0, -kV0};
  } else {
    b.initial.velocity_ned = {kV0, 0.0, 0.0};
  }
  sim::EngineProblem e;
  e.position_reference = testing::RefFromBody(-5.0, 0.0, 0.0);
  e.vacuum_thrust = kThrust;
  e.isp = kIsp;
  e.tanks = {"main"};
  e.cutoff = sim::EngineProblem::Cutoff::kLinear;
  e.cutoff_event = "insertion";
  e.cutoff_time_constant = kTail;
  b.engines.push_back(e);
  p.bodies.push_back(b);
  sim::EventProblem ev;
  ev.name = "insertion";
  ev.channel = channel;
  ev.threshold = threshold;
  ev.direction = sim::EventProblem::Direction::kRising;
  ev.stop = false;
  p.events.push_back(ev);
  p.stop_time = 60.0;
  p.output.interval = 1.0;
  return p;
}

struct Rocket {
  double c = kG0 * kIsp, mdot = kThrust / (kG0 * kIsp);
  double Mass(double t) const { return kFull - mdot * t; }
  double Speed(double t) const { return kV0 + c * std::log(kFull / Mass(t)); }
  double Distance(double t) const {
    const double m = Mass(t);
    return kV0 * t + c * (t - m / mdot * std::log(kFull / m));
  }
  double TimeOfSpeed(double v) const { return kFull / mdot * (1.0 - std::exp(-(v - kV0) / c)); }
  double TimeOfDistance(double h) const {
    double t = h / kV0;
    for (int i = 0; i < 50; ++i) t -= (Distance(t) - h) / Speed(t);
    return t;
  }
};

struct Flight {
  double t_c = 0.0, dt_dthreshold = 0.0, v_final = 0.0, m_final = 0.0;
};

// The cutoff time (the cutoff trigger's time) and its derivative w.r.t. the event
// threshold (Jet8), the final speed and mass (double run).
Flight Fly(const std::string& channel, double threshold, bool vertical, bool jet) {
  Flight out;
  const Problem p = StageProblem(channel, threshold, vertical);
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  sim::MultibodySystem<double> sys(m);
  const auto r = sim::Integrate(sys, m.start_time, m.x0, m.stop_time, m.integrator);
  EXPECT_NE(r.status, sim::IntegrationStatus::kFailed) << r.message;
  EXPECT_EQ(r.events.size(), 1u);
  EXPECT_TRUE(sys.data().triggers[0].fired);
  out.t_c = sys.data().triggers[0].time;
  out.v_final = r.x_final.segment<3>(3).norm();
  out.m_final = r.x_final[m.tanks[0].state] + kFull - kCapacity;
  if (!jet) return out;
  Parameters<Jet8> PJ;
  PJ.Set("events[0].threshold", Jet8(threshold, 0));
  const sim::Model<Jet8> mj = sim::BuildModel(p, PJ);
  EXPECT_TRUE(PJ.Unused().empty());
  sim::MultibodySystem<Jet8> sj(mj);
  const auto rj = sim::Integrate(sj, mj.start_time, mj.x0, mj.stop_time, mj.integrator);
  EXPECT_NE(rj.status, sim::IntegrationStatus::kFailed) << rj.message;
  out.dt_dthreshold = sj.data().triggers[0].time.v[0];
  return out;
}

// Tolerances: the event is located to event_tolerance = 1e-12 s on dense output of a
// DOPRI5 solution at rtol = atol = 1e-11 (VacuumProblem), whose speed and distance carry a
// global error of at most a few 1e-11 relative over the burn; a relative error ε of the
// speed moves the crossing by ε·v/v̇ (2000 m/s over ≈ 33 m/s²: 60 s per unit ε), of the
// distance by ε·h/v (30 km over ≈ 1,300 m/s: 23 s): with ε ≤ 3e-11 the times within 2e-9 s
// (measured: 5e-10 s and 2e-10 s).
// The derivative is the Newton step's −(∂g/∂v_t)/ġ = 1/v̇ with ġ from the dense output
// (a central difference over 1e-4 of the step: relative error ~1e-8): within 1e-6
// relative, and the central difference of the runs (h = 1 m/s: truncation (h/2)²·v⃛/v̇
// ~1e-9) within the same.
TEST(InsertionCutoff, SpeedTargetLocatedWithItsDerivative) {
  const Rocket rk;
  const Flight r = Fly("stage.inertial_speed", kTarget, false, true);
  const double t_c = rk.TimeOfSpeed(kTarget);
  const double dt_dv = rk.Mass(t_c) / kThrust;
  const double h = 1.0;
  const double fd = (Fly("stage.inertial_speed", kTarget + h, false, false).t_c -
                     Fly("stage.inertial_speed", kTarget - h, false, false).t_c) / (2 * h);
  std::printf("cutoff %.12f s (closed form %.12f); dt/dv Jet %.10e, central %.10e, m/T %.10e\n",
              r.t_c, t_c, r.dt_dthreshold, fd, dt_dv);
  EXPECT_NEAR(r.t_c, t_c, 2e-9);
  EXPECT_NEAR(r.dt_dthreshold, dt_dv, 1e-6 * dt_dv);
  EXPECT_NEAR(fd, dt_dv, 1e-6 * dt_dv);
  // The tail-off: ṁ t_tail / 2 more propellant, the rocket equation from the cutoff on.
  const double m_c = rk.Mass(t_c), m_f = m_c - rk.mdot * kTail / 2.0;
  const double v_f = kTarget + rk.c * std::log(m_c / m_f);
  std::printf("after the tail-off: v %.9f m/s (closed form %.9f), m %.9f kg (%.9f)\n", r.v_final,
              v_f, r.m_final, m_f);
  EXPECT_NEAR(r.m_final, m_f, 1e-9 * m_f);
  EXPECT_NEAR(r.v_final, v_f, 1e-9 * v_f);
}

TEST(InsertionCutoff, AltitudeTargetLocatedWithItsDerivative) {
  const Rocket rk;
  const double target = 30000.0;  // [m] ours: inside the burn (t ≈ 34 s)
  const Flight r = Fly("stage.altitude", target, true, true);
  const double t_h = rk.TimeOfDistance(target);
  std::printf("cutoff at altitude: %.12f s (closed form %.12f); dt/dh Jet %.10e, 1/v %.10e\n",
              r.t_c, t_h, r.dt_dthreshold, 1.0 / rk.Speed(t_h));
  EXPECT_NEAR(r.t_c, t_h, 2e-9);
  EXPECT_NEAR(r.dt_dthreshold, 1.0 / rk.Speed(t_h), 1e-6 / rk.Speed(t_h));
}

}  // namespace
}  // namespace sepsim
