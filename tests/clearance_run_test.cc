// Clearance, recontact, pilot-station and summary figures of whole runs against
// hand-computed motion: bodies in vacuum with no gravity move at constant velocity (or
// constant thrust), so every clearance has a closed form.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sim/dynamics/clearance_channels_impl.h"

#include "io/run_output.h"
#include "io/scenario.h"
#include "sim/dynamics/simulate.h"
#include "sim/geometry/pilot_acceleration.h"

namespace sepsim {
namespace {

using sim::Parameters;
using sim::Problem;

sim::PrimitiveProblem Sphere(double r) {
  sim::PrimitiveProblem p;
  p.kind = sim::PrimitiveProblem::Kind::kCapsule;
  p.radius = r;
  return p;
}

// A: capsule along body y, axis (0, ±L, 0), radius rA, at rest at the origin.
// B: sphere of radius rB starting at (X0, Y, 0), velocity (−V, 0, 0) (flat Earth, no
// gravity, vacuum). For Y > L the distance is sqrt((X0 − V t)² + (Y − L)²) − rA − rB.
constexpr double kL = 1.0, kRa = 0.5, kRb = 0.7, kX0 = 20.03, kV = 10.0;

Problem Flyby(double Y) {
  Problem p;
  p.name = "flyby";
  p.gravity.g0 = 0.0;
  p.atmosphere.model = sim::AtmosphereProblem::Model::kNone;
  sim::BodyProblem a;
  a.name = "a";
  sim::PrimitiveProblem cap = Sphere(kRa);
  cap.end0_B = {0.0, -kL, 0.0};
  cap.end1_B = {0.0, kL, 0.0};
  a.geometry.shapes.outline.primitives.push_back(cap);
  a.initial.altitude = 1000.0;
  sim::BodyProblem b = a;
  b.name = "b";
  b.geometry.shapes.outline.primitives = {Sphere(kRb)};
  b.initial.position_W = {kX0, Y, -1000.0};
  b.initial.velocity_ned = {-kV, 0.0, 0.0};
  b.geometry.shapes.clearance_points.push_back({"tip", {kRb, 0.0, 0.0}});
  p.bodies = {a, b};
  p.stop_time = 4.0;
  p.output.interval = 0.1;
  p.integrator.rtol = 1e-10;
  p.integrator.atol = 1e-10;
  return p;
}

double AnalyticClearance(double t, double Y) {
  return std::hypot(kX0 - kV * t, Y - kL) - kRa - kRb;
}

template <typename T>
int Column(const sim::Trajectory<T>& tr, const std::string& name) {
  for (size_t c = 0; c < tr.channels.size(); ++c)
    if (tr.channels[c].name == name) return static_cast<int>(c);
  return -1;
}

// The clearance channel at every sample equals the closed form. Tolerance 1e-9 m: the
// straight-line motion is integrated exactly up to round-off (DOPRI5 is exact for linear
// x(t)), GJK's certified gap is 1e-10 m.
TEST(ClearanceRun, PairAndPointClearanceFollowTheClosedForm) {
  const double Y = 3.0;
  const Problem p = Flyby(Y);
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const auto& tr = r.trajectory;
  const int c = Column(tr, "a.b.clearance");
  const int cp = Column(tr, "b.tip.a.clearance");
  ASSERT_GE(c, 0);
  ASSERT_GE(cp, 0);
  EXPECT_LT(Column(tr, "a.b.plume_clearance"), 0);
  ASSERT_GT(tr.samples.size(), 30u);
  for (const auto& row : tr.samples) {
    const double t = row[0];
    EXPECT_NEAR(row[c], AnalyticClearance(t, Y), 1e-9) << "t = " << t;
    // The point (rB, 0, 0) of B (unrotated) to A's capsule: distance from (X0 − V t + rB, Y)
    // to the segment, less rA.
    EXPECT_NEAR(row[cp], std::hypot(kX0 - kV * t + kRb, Y - kL) - kRa, 1e-9) << "t = " << t;
  }
  EXPECT_TRUE(r.integration.events.empty());  // Y − L > rA + rB: no contact
}

// The summary's minimum clearance and its time against the closed form: minimum
// Y − L − rA − rB at t* = X0/V = 2.003 s, between the 0.1 s samples. The parabola through
// the three samples around the minimum misses the quartic term of
// c(t) ≈ c* + V²τ²/(2d) − V⁴τ⁴/(8d³) (d = Y − L): measured 3.4e-5 m in value and
// 1.6e-4 s in time, against 2.3e-4 m for the bare sampled minimum at 2.0 s. Tolerances
// 1e-4 m and 1e-3 s; the test also asserts the refined value beats the sampled one.
TEST(ClearanceRun, SummaryMinimumClearanceAndTime) {
  const double Y = 3.0;
  const Problem p = Flyby(Y);
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok());
  const nlohmann::json s = io::RunSummary(m, r, "test");
  const auto& mc = s.at("min_clearance").at("a.b.clearance");
  const double exact = Y - kL - kRa - kRb;
  EXPECT_NEAR(mc.at("min_m").get<double>(), exact, 1e-4);
  EXPECT_NEAR(mc.at("time_s").get<double>(), kX0 / kV, 1e-3);
  EXPECT_LT(std::abs(mc.at("min_m").get<double>() - exact), AnalyticClearance(2.0, Y) - exact);
  EXPECT_TRUE(s.at("recontact").is_null());
  EXPECT_TRUE(s.at("release_times").empty());
  std::printf("min clearance %.9f m at %.6f s (exact %.9f m at %.6f s)\n",
              mc.at("min_m").get<double>(), mc.at("time_s").get<double>(), exact, kX0 / kV);
}

// Recontact: Y − L < rA + rB, so B hits A when (X0 − V t)² + (Y − L)² = (rA + rB)²:
// t_c = (X0 − sqrt((rA + rB)² − (Y − L)²)) / V. No joints: armed from the start. The event
// is located to the integrator's event tolerance (1e-10 s); tolerance 1e-8 s.
TEST(ClearanceRun, RecontactEventAtTheAnalyticContactTime) {
  const double Y = 1.5;
  const double tc = (kX0 - std::sqrt(std::pow(kRa + kRb, 2) - std::pow(Y - kL, 2))) / kV;
  const Problem p = Flyby(Y);
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r.integration.events.size(), 1u);
  EXPECT_EQ(r.integration.events[0].name, "recontact.a.b");
  EXPECT_NEAR(r.integration.events[0].time, tc, 1e-8);
  std::printf("recontact at %.12f s, analytic %.12f s (error %.1e s)\n", r.integration.events[0].time,
              tc, r.integration.events[0].time - tc);
  EXPECT_EQ(r.integration.status, sim::IntegrationStatus::kReachedEnd);  // reported, not a stop
  const nlohmann::json s = io::RunSummary(m, r, "test");
  EXPECT_EQ(s.at("recontact").at("pair").get<std::string>(), "a.b");
  EXPECT_NEAR(s.at("recontact").at("time_s").get<double>(), tc, 1e-8);
  EXPECT_LT(s.at("min_clearance").at("a.b.clearance").at("min_m").get<double>(), 0.0);
}

// Jet derivatives. The clearance channel w.r.t. the initial position Y and velocity of B:
// the analytic ∂c/∂Y = (Y − L)/ρ and ∂c/∂vx = −(X0 − V t) t/ρ... (vx = −V), and the
// recontact time (stop on recontact, Jet t_final) dt_c/dY and dt_c/dV vs central
// differences (h = 1e-5: truncation h² ~ 1e-10, the event's Newton step exact to its
// value tolerance). Tolerances 1e-7 relative.
TEST(ClearanceRun, JetDerivativesOfClearanceAndContactTime) {
  {
    const double Y = 3.0;
    const Problem p = Flyby(Y);
    Parameters<Jet8> jp;
    jp.Set("bodies.b.initial.position[1]", Jet8(Y, 0));
    jp.Set("bodies.b.initial.velocity_ned[0]", Jet8(-kV, 1));
    const sim::Model<Jet8> jm = sim::BuildModel(p, jp);
    const sim::SimulationResult<Jet8> jr = sim::Simulate(jm);
    ASSERT_TRUE(jr.ok());
    const int c = Column(jr.trajectory, "a.b.clearance");
    int checked = 0;
    for (const auto& row : jr.trajectory.samples) {
      const double t = row[0].a;
      const double dx = kX0 - kV * t, rho = std::hypot(dx, Y - kL);
      EXPECT_NEAR(row[c].v[0], (Y - kL) / rho, 1e-9) << t;
      EXPECT_NEAR(row[c].v[1], dx * t / rho, 1e-9) << t;  // x = X0 + vx t, ∂x/∂vx = t
      ++checked;
    }
    EXPECT_GT(checked, 30);
  }
  {
    const double Y = 1.5;
    Problem p = Flyby(Y);
    p.clearance.stop_on_recontact = true;
    auto contact_time = [&](double y, double vx) {
      Parameters<double> dp;
      dp.Set("bodies.b.initial.position[1]", y);
      dp.Set("bodies.b.initial.velocity_ned[0]", vx);
      const auto r = sim::Simulate(sim::BuildModel(p, dp));
      EXPECT_EQ(r.integration.status, sim::IntegrationStatus::kStoppedByEvent);
      return r.integration.t_final;
    };
    Parameters<Jet8> jp;
    jp.Set("bodies.b.initial.position[1]", Jet8(Y, 0));
    jp.Set("bodies.b.initial.velocity_ned[0]", Jet8(-kV, 1));
    const sim::SimulationResult<Jet8> jr = sim::Simulate(sim::BuildModel(p, jp));
    ASSERT_EQ(jr.integration.status, sim::IntegrationStatus::kStoppedByEvent);
    const Jet8 tc = jr.integration.t_final;
    const double h = 1e-5;
    const double dY = (contact_time(Y + h, -kV) - contact_time(Y - h, -kV)) / (2 * h);
    const double dV = (contact_time(Y, -kV + h) - contact_time(Y, -kV - h)) / (2 * h);
    // Analytic: t_c = (X0 − s)/V, s = sqrt(R² − (Y − L)²): ∂t_c/∂Y = (Y − L)/(s V);
    // with vx = −V, ∂t_c/∂vx = t_c / V.
    const double s = std::sqrt(std::pow(kRa + kRb, 2) - std::pow(Y - kL, 2));
    EXPECT_NEAR(tc.v[0], (Y - kL) / (s * kV), 1e-7);
    EXPECT_NEAR(tc.v[1], tc.a / kV, 1e-7);
    EXPECT_NEAR(tc.v[0], dY, 1e-6);
    EXPECT_NEAR(tc.v[1], dV, 1e-6);
    std::printf("dtc/dY: Jet %.10f analytic %.10f central %.10f; dtc/dvx: Jet %.10f analytic "
                "%.10f central %.10f\n", tc.v[0], (Y - kL) / (s * kV), dY, tc.v[1], tc.a / kV, dV);
  }
}

// Pilot station on a body under constant thrust F along body x (engine at the CG, vacuum:
// no back-pressure term) spinning at r about its principal z axis (torque-free, so r is
// constant and α = 0). Specific force at the station (Lx, Ly, 0) in body axes:
//   n = (F/m − r² Lx, −r² Ly, 0) / g0,
// constant in time; gravity g0 = 9.80665 drops out of the specific force. Tolerance 1e-10
// g (round-off of the rotation and the quaternion normalisation). Jet: ∂n_x/∂m = −F/(m² g0).
TEST(ClearanceRun, PilotAccelerationUnderThrustAndSpin) {
  const double F = 2.0e4, mass = 1000.0, r = 0.8, Lx = 3.0, Ly = -1.2;
  Problem p;
  p.atmosphere.model = sim::AtmosphereProblem::Model::kNone;
  sim::BodyProblem b;
  b.name = "orbiter";
  b.mass = mass;
  b.Ixx = 500.0;
  b.Iyy = 800.0;
  b.Izz = 900.0;
  b.initial.altitude = 10000.0;
  b.initial.rate_B = {0.0, 0.0, r};
  sim::EngineProblem e;
  e.vacuum_thrust = F;
  e.direction_B = {1.0, 0.0, 0.0};
  b.engines.push_back(e);
  b.geometry.shapes.pilot_stations.push_back({"commander", {Lx, Ly, 0.0}});
  p.bodies = {b};
  p.stop_time = 2.0;
  p.output.interval = 0.25;
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  const sim::SimulationResult<double> res = sim::Simulate(m);
  ASSERT_TRUE(res.ok()) << res.integration.message;
  const int nx = Column(res.trajectory, "orbiter.commander.pilot_nx");
  ASSERT_GE(nx, 0);
  const double g0 = sim::kStandardGravity;
  for (const auto& row : res.trajectory.samples) {
    EXPECT_NEAR(row[nx], (F / mass - r * r * Lx) / g0, 1e-10) << row[0];
    EXPECT_NEAR(row[nx + 1], -r * r * Ly / g0, 1e-10) << row[0];
    EXPECT_NEAR(row[nx + 2], 0.0, 1e-10) << row[0];
  }
  const nlohmann::json s = io::RunSummary(m, res, "test");
  const double n_norm = std::hypot((F / mass - r * r * Lx) / g0, r * r * Ly / g0);
  EXPECT_NEAR(s.at("peak_pilot_acceleration").at("orbiter.commander").at("g").get<double>(), n_norm,
              1e-10);
  Parameters<Jet8> jp;
  jp.Set("bodies.orbiter.mass", Jet8(mass, 0));
  const sim::SimulationResult<Jet8> jr = sim::Simulate(sim::BuildModel(p, jp));
  ASSERT_TRUE(jr.ok());
  const Jet8 nxj = jr.trajectory.samples.back()[nx];
  EXPECT_NEAR(nxj.v[0], -F / (mass * mass * g0), 1e-12);
}

// A fixed joint released at t_r: the core (engine F along x) and the auxiliary (ahead of
// it, spheres) accelerate together at F/(m_c + m_a); after release the core gains on the
// coasting auxiliary by ½ (F/m_c)(t − t_r)², so with the gap c0 at release the recontact
// is at t_r + sqrt(2 c0 m_c / F). While attached the recontact event function is held at
// +1 (not armed). Tolerance 1e-6 s: the Baumgarte-stabilised joint keeps the attached
// pair rigid to ~1e-10 m, the event is located to 1e-10 s.
TEST(ClearanceRun, RecontactAfterReleaseAndReleaseTime) {
  const double F = 1.0e4, mc = 1000.0, ma = 200.0, tr = 0.5, D = 3.0, rc = 1.0, ra = 0.8;
  Problem p;
  p.gravity.g0 = 0.0;
  p.atmosphere.model = sim::AtmosphereProblem::Model::kNone;
  sim::BodyProblem core;
  core.name = "core";
  core.mass = mc;
  core.Ixx = core.Iyy = core.Izz = 1000.0;
  core.initial.altitude = 1000.0;
  sim::EngineProblem e;
  e.vacuum_thrust = F;
  core.engines.push_back(e);
  core.geometry.shapes.outline.primitives = {Sphere(rc)};
  sim::BodyProblem aux;
  aux.name = "aux";
  aux.mass = ma;
  aux.Ixx = aux.Iyy = aux.Izz = 100.0;
  aux.initial.altitude = 1000.0;
  aux.geometry.shapes.outline.primitives = {Sphere(ra)};
  p.bodies = {core, aux};
  sim::JointProblem j;
  j.name = "hinge";
  j.parent = "core";
  j.child = "aux";
  j.parent_point = {-D, 0.0, 0.0};  // station −D: D ahead of the core's CG (x = −station)
  j.child_point = {0.0, 0.0, 0.0};
  sim::JointPhaseProblem fixed;
  fixed.type = sim::JointType::kFixed;
  sim::JointConditionProblem at;
  at.kind = sim::JointConditionProblem::Kind::kTime;
  at.threshold = tr;
  fixed.until.push_back(at);
  sim::JointPhaseProblem free_phase;
  free_phase.type = sim::JointType::kFree;
  j.phases = {fixed, free_phase};
  p.joints.push_back(j);
  p.stop_time = 3.0;
  p.output.interval = 0.05;
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  const double gap0 = (m.x0.segment<3>(13) - m.x0.segment<3>(0)).norm() - rc - ra;
  ASSERT_NEAR(m.x0[13] - m.x0[0], D, 1e-12);  // the auxiliary is ahead
  // Not armed while attached.
  {
    sim::MultibodySystem<double> sys(m);
    VectorX<double> g(sys.Events().size());
    sys.EventFunctions(m.start_time, m.x0, &g);
    int k = -1;
    for (size_t i = 0; i < sys.Events().size(); ++i)
      if (sys.Events()[i].name == "recontact.core.aux") k = static_cast<int>(i);
    ASSERT_GE(k, 0);
    EXPECT_EQ(g[k], 1.0);
  }
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const double t_contact = tr + std::sqrt(2.0 * gap0 * mc / F);
  const nlohmann::json s = io::RunSummary(m, r, "test");
  ASSERT_FALSE(s.at("recontact").is_null()) << s.dump(2);
  EXPECT_NEAR(s.at("recontact").at("time_s").get<double>(), t_contact, 1e-6);
  ASSERT_EQ(s.at("release_times").size(), 1u);
  EXPECT_NEAR(s.at("release_times")[0].at("time_s").get<double>(), tr, 1e-9);
  EXPECT_TRUE(s.at("release_times")[0].at("released").get<bool>());
  EXPECT_TRUE(s.at("peak_loads").contains("hinge"));
  // While attached the joint carries the auxiliary's share: |F_hinge| = ma F/(mc + ma).
  EXPECT_NEAR(s.at("peak_loads").at("hinge").at("peak_hinge_force").at("N").get<double>(),
              ma * F / (mc + ma), 1e-6 * F);
  std::printf("gap at release %.6f m, recontact %.9f s (analytic %.9f s)\n", gap0,
              s.at("recontact").at("time_s").get<double>(), t_contact);
  // After release the event function is the pair clearance alone (MonitorClearance, no
  // right-hand side): at every recorded sample it equals the sampled clearance channel bit
  // for bit (the same poses, the same distance code).
  {
    sim::MultibodySystem<double> sys(m);
    sim::SimulationResult<double> again = sim::Simulate(m);
    int cc = -1;
    for (size_t c = 0; c < again.trajectory.channels.size(); ++c)
      if (again.trajectory.channels[c].name == "core.aux.clearance") cc = static_cast<int>(c);
    ASSERT_GE(cc, 0);
    int k = -1;
    for (size_t i = 0; i < sys.Events().size(); ++i)
      if (sys.Events()[i].name == "recontact.core.aux") k = static_cast<int>(i);
    ASSERT_GE(k, 0);
    int checked = 0;
    for (const auto& row : again.trajectory.samples) {
      if (row[0] <= tr + 1e-9) continue;
      VectorX<double> x(m.StateSize());
      for (int i = 0; i < m.StateSize(); ++i) x[i] = 0.0;
      // Rebuild the state from the sampled positions and quaternions of both bodies.
      for (int b = 0; b < 2; ++b) {
        const std::string n = b == 0 ? "core" : "aux";
        int cx = -1;
        for (size_t c = 0; c < again.trajectory.channels.size(); ++c)
          if (again.trajectory.channels[c].name == n + ".x") cx = static_cast<int>(c);
        ASSERT_GE(cx, 0);
        for (int a = 0; a < 3; ++a) x[m.BodyOffset(b) + a] = row[cx + a];
        x[m.BodyOffset(b) + 6] = 1.0;  // no rotation in this run (no torques)
      }
      EXPECT_EQ(sim::MonitorClearance(m, x, 0), row[cc]) << row[0];
      ++checked;
    }
    EXPECT_GT(checked, 10);
  }
}

}  // namespace
}  // namespace sepsim
