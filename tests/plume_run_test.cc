// Plumes in whole runs against hand-computed motion: the impingement load of an engine's
// plume on a plate behind it moves the plate as F = J = the engine's thrust says, and the
// clearance channel of a Prandtl–Meyer plume follows the boundary at the run's pressure.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "sim/dynamics/simulate.h"
#include "sim/geometry/plume.h"

namespace sepsim {
namespace {

using sim::Parameters;
using sim::Problem;

template <typename T>
int Column(const sim::Trajectory<T>& tr, const std::string& name) {
  for (size_t c = 0; c < tr.channels.size(); ++c)
    if (tr.channels[c].name == name) return static_cast<int>(c);
  return -1;
}

// The core (engine F along +x at its CG, exhaust −x) and a 10 m × 10 m plate 10 m behind
// it, both at rest, no gravity, vacuum. The plume: engine 0's, exit 1 m aft, radius 1 m,
// no spreading, 50 m long; the plate is larger than the jet and normal to it, so it takes
// the whole momentum flux J = F: a_plate = −F/m_p, x_p(t) = −10 − F t²/(2 m_p) while the
// core gains F t²/(2 m_c); the gap grows to 25 m within the plume's 50 m. Impingement off:
// the plate stays at rest.
constexpr double kF = 2.0e4, kMc = 1000.0, kMp = 2000.0;

Problem CoreAndPlate(bool impingement) {
  Problem p;
  p.name = "plate";
  p.gravity.g0 = 0.0;
  p.atmosphere.model = sim::AtmosphereProblem::Model::kNone;
  sim::BodyProblem core;
  core.name = "core";
  core.mass = kMc;
  core.Ixx = core.Iyy = core.Izz = 1000.0;
  core.initial.altitude = 1000.0;
  sim::EngineProblem e;
  e.vacuum_thrust = kF;
  e.direction_B = {1.0, 0.0, 0.0};
  core.engines.push_back(e);
  sim::PrimitiveProblem ball;
  ball.kind = sim::PrimitiveProblem::Kind::kCapsule;
  ball.radius = 0.5;
  core.geometry.shapes.outline.primitives = {ball};
  sim::PlumeProblem plume;
  plume.name = "jet";
  plume.engine = 0;
  plume.exit_B = {-1.0, 0.0, 0.0};
  plume.direction_B = {-1.0, 0.0, 0.0};
  plume.exit_radius = 1.0;
  plume.half_angle = 0.0;
  plume.length = 50.0;
  plume.impingement.enabled = impingement;
  plume.impingement.rings = 4;
  plume.impingement.sectors = 8;
  core.geometry.shapes.plumes = {plume};
  sim::BodyProblem plate;
  plate.name = "plate";
  plate.mass = kMp;
  plate.Ixx = plate.Iyy = plate.Izz = 100.0;
  plate.initial.altitude = 1000.0;  // flat Earth: z = −altitude; x, y from position_W
  plate.initial.position_W = {-10.0, 0.0, -1000.0};
  sim::PrimitiveProblem box;
  box.kind = sim::PrimitiveProblem::Kind::kBox;
  box.half_extents = {0.05, 5.0, 5.0};
  plate.geometry.shapes.outline.primitives = {box};
  p.bodies = {core, plate};
  p.stop_time = 1.0;
  p.output.interval = 0.1;
  p.integrator.rtol = 1e-10;
  p.integrator.atol = 1e-10;
  return p;
}

// Tolerance 1e-8 m/s, m: the load is constant (every ray hits the face, u·n = −1), so the
// motion is a parabola that DOPRI5 integrates exactly up to round-off.
TEST(PlumeRun, ImpingementOnAPlatePushesItWithTheThrust) {
  const sim::Model<double> m = sim::BuildModel(CoreAndPlate(true), Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const auto& tr = r.trajectory;
  const int x = Column(tr, "plate.x"), vx = Column(tr, "plate.vx"), cx = Column(tr, "core.x");
  const int fx = Column(tr, "core.jet.plate.impingement_fx");
  const int my = Column(tr, "core.jet.plate.impingement_m");
  ASSERT_GE(x, 0);
  ASSERT_GE(fx, 0);
  ASSERT_GE(my, 0);
  EXPECT_LT(Column(tr, "plate.jet.core.impingement_fx"), 0);  // the plate has no plume
  for (const auto& row : tr.samples) {
    const double t = row[0];
    EXPECT_NEAR(row[vx], -kF * t / kMp, 1e-8) << t;
    EXPECT_NEAR(row[x], -10.0 - 0.5 * kF * t * t / kMp, 1e-8) << t;
    EXPECT_NEAR(row[cx], 0.5 * kF * t * t / kMc, 1e-8) << t;
    EXPECT_NEAR(row[fx], -kF, 1e-9 * kF) << t;
    EXPECT_NEAR(row[my], 0.0, 1e-9 * kF) << t;  // the jet is on the plate's CG line
  }
  // Off (the default): the plate does not move.
  const sim::SimulationResult<double> off =
      sim::Simulate(sim::BuildModel(CoreAndPlate(false), Parameters<double>()));
  ASSERT_TRUE(off.ok());
  EXPECT_EQ(off.trajectory.samples.back()[vx], 0.0);
  EXPECT_LT(Column(off.trajectory, "core.jet.plate.impingement_fx"), 0);
  // Jet through the whole run: ∂v_plate(1 s)/∂F = −t/m_p (tolerance: round-off).
  Parameters<Jet8> jp;
  jp.Set("bodies.core.engines[0].vacuum_thrust", Jet8(kF, 0));
  const sim::SimulationResult<Jet8> jr = sim::Simulate(sim::BuildModel(CoreAndPlate(true), jp));
  ASSERT_TRUE(jr.ok()) << jr.integration.message;
  EXPECT_NEAR(jr.trajectory.samples.back()[vx].v[0], -1.0 / kMp, 1e-12);
}

// A Prandtl–Meyer plume in the US 1976 atmosphere: the clearance channel of a sphere beside
// it is the hand distance to the cone of the boundary angle at the recorded pressure,
// (ρ − r_e − s tan θ) cos θ − r, and it changes with altitude as the boundary does.
// Tolerance 1e-8 m (GJK gap 1e-10 m; the pressure channel is the one the plume reads).
TEST(PlumeRun, GrowingPlumeClearanceChannelFollowsThePressure) {
  Problem p = CoreAndPlate(false);
  p.atmosphere.model = sim::AtmosphereProblem::Model::kUs1976;
  p.bodies[0].initial.altitude = 30000.0;
  sim::PlumeProblem& plume = p.bodies[0].geometry.shapes.plumes[0];
  plume.boundary.model = sim::PlumeBoundaryProblem::Model::kPrandtlMeyer;
  plume.boundary.exit_mach = 4.0;
  plume.boundary.exit_pressure = 20000.0;
  plume.boundary.gamma = 1.4;
  sim::PrimitiveProblem ball;
  ball.kind = sim::PrimitiveProblem::Kind::kCapsule;
  ball.radius = 1.0;
  p.bodies[1].geometry.shapes.outline.primitives = {ball};
  p.bodies[1].initial.altitude = 30000.0 - 12.0;  // 20 m aft of the exit, 12 m down
  p.bodies[1].initial.position_W = {-21.0, 0.0, -30000.0 + 12.0};
  p.stop_time = 0.2;
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const auto& tr = r.trajectory;
  const int c = Column(tr, "core.jet.plate.plume_clearance"), pa = Column(tr, "core.pressure");
  const int z = Column(tr, "plate.z"), cz = Column(tr, "core.z"), x = Column(tr, "plate.x"),
            cx = Column(tr, "core.x");
  ASSERT_GE(c, 0);
  ASSERT_GE(pa, 0);
  const auto& row = tr.samples.front();
  const double th = sim::PlumeHalfAngle(plume, row[pa]);
  EXPECT_GT(th, 10 * M_PI / 180);  // p_e/p_a ≈ 17 at 30 km
  const double s = (row[cx] - 1.0) - row[x], rho = row[z] - row[cz];
  EXPECT_NEAR(row[c], (rho - 1.0 - s * std::tan(th)) * std::cos(th) - 1.0, 1e-8);
  // Lower, the boundary is narrower and the clearance larger.
  p.bodies[0].initial.altitude = 20000.0;
  p.bodies[1].initial.altitude = 20000.0 - 12.0;
  p.bodies[1].initial.position_W[2] = -20000.0 + 12.0;
  const sim::SimulationResult<double> low = sim::Simulate(sim::BuildModel(p, Parameters<double>()));
  ASSERT_TRUE(low.ok());
  EXPECT_GT(low.trajectory.samples.front()[c], row[c] + 0.5);
}


// One plume per engine: the core has two engines, the plume belongs to engine 1 (F1 =
// F/4), cut off at 0.3 s (linear tail-off over 0.01 s) while engine 0 thrusts on. The
// plate takes F1 (not the body's thrust) until the cutoff, nothing after it, and the plume
// clearance is +inf once engine 1 is out.
TEST(PlumeRun, EnginePlumeFollowsItsOwnEngine) {
  Problem p = CoreAndPlate(true);
  sim::EngineProblem e1 = p.bodies[0].engines[0];
  e1.vacuum_thrust = kF / 4;
  e1.cutoff = sim::EngineProblem::Cutoff::kLinear;
  e1.cutoff_time = 0.3;
  e1.cutoff_time_constant = 0.01;
  p.bodies[0].engines.push_back(e1);
  p.bodies[0].geometry.shapes.plumes[0].engine = 1;
  const sim::Model<double> m = sim::BuildModel(p, Parameters<double>());
  const sim::SimulationResult<double> r = sim::Simulate(m);
  ASSERT_TRUE(r.ok()) << r.integration.message;
  const auto& tr = r.trajectory;
  const int fx = Column(tr, "core.jet.plate.impingement_fx");
  const int c = Column(tr, "core.jet.plate.plume_clearance");
  const int thrust = Column(tr, "core.thrust");
  ASSERT_GE(fx, 0);
  for (const auto& row : tr.samples) {
    const double t = row[0];
    if (t < 0.29) {
      EXPECT_NEAR(row[fx], -kF / 4, 1e-9 * kF) << t;
      EXPECT_TRUE(std::isfinite(row[c])) << t;
    } else if (t > 0.32) {
      EXPECT_EQ(row[fx], 0.0) << t;
      EXPECT_TRUE(std::isinf(row[c])) << t;
      EXPECT_NEAR(row[thrust], kF, 1e-9 * kF) << t;  // engine 0 still fires
    }
  }
}

}  // namespace
}  // namespace sepsim
