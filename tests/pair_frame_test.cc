// The pair's frame of the proximity increments (sim/aero/interference.h) in a whole run: the
// first paper's staging case (problems/staging_mach4.yaml: an auxiliary on an aft hinge
// above the core, with its ILLUSTRATIVE increments) with the auxiliary moved to other clock
// positions around the core — beside it (90°), below it (180°), at 7:30 (−135°), its hinge
// and the auxiliary rolled with it — flies the same relative motion, rotated by the clock
// angle, with the same table: every coordinate of the table is measured in the plane of the
// pair and the increments act in it.
//
// For the clock positions to be the same problem nothing else may distinguish directions
// about the core's axis: the core is made axisymmetric (CG on its axis, Iyy = Izz, Ixz = 0,
// no aerodynamics of its own; its two engines, outline and plume already are), the flow is
// along its axis (level flight at α = β = 0, as the case flies), gravity is 0, and the air
// is an exponential atmosphere with a scale height of 1e12 m at the same q and speed of
// sound (the auxiliary's altitude differs by up to 100 m between the clock positions over
// the run: 1e-10 of q).
//
// Tolerance: the runs differ in the rounding of the rotated state, in the steps the
// integrator takes (its error norm weighs world components, which the rotation mixes). The release time agrees to TOL_RELEASE and the relative motion to
// TOL_POSITION / TOL_ATTITUDE below (measured differences are printed); both are far
// below the effect of the increments: read in the core's axes instead (the table of an
// auxiliary above the core applied below it), the motion differs by centimetres and more.
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "sim/core/rotation.h"
#include "sim/dynamics/model.h"
#include "sim/dynamics/simulate.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct RelativeRun {
  std::vector<double> time;
  std::vector<Vector3<double>> r_C;  // [m] aux CG from core CG, core axes
  std::vector<Matrix3<double>> R_CA; // aux attitude in core axes
  std::vector<double> dz_over_l, dalpha, clock;
  double release = -1.0;
};

RelativeRun Fly(double clock_deg) {
  const double phi = clock_deg * kDeg;
  const std::string y = std::to_string(8.5 * std::sin(phi)), z = std::to_string(8.5 * std::cos(phi));
  sim::Problem p = testing::LoadProblem(
      "staging_mach4.yaml",
      {"gravity.g0=0 m/s^2", "atmosphere.model=exponential",
       "atmosphere.temperature=256.9 K", "atmosphere.match_dynamic_pressure=49.1 psf",
       "bodies.core.cg=[53.0 ft, 0 ft, 0 ft]", "bodies.core.inertia.yy=10000000 slug*ft^2",
       "bodies.core.inertia.xz=0 slug*ft^2", "joints.aux_hinge.roll=" + std::to_string(clock_deg) + " deg",
       // the hinge on the core's skin at that clock position (as five_auxiliary_cluster.yaml)
       "joints.aux_hinge.parent_point=[103.5 ft, " + y + " ft, " + z + " ft]",
       // the core's attitude hold off: its pitch and yaw channels (3-2-1 Euler angles, two
       // engines side by side) are not symmetric under a roll of the cluster
       "control.core_hold.pitch.kd=0", "control.core_hold.yaw.kd=0",
       // on the DAVE-ML model (smooth in α): the tables' 1° cells put slope breaks in the
       // loads at which the rotated runs' step sequences part by more than the tolerances
       "aero_source=daveml"});
  p.bodies[0].aero.model = sim::AeroProblem::Model::kNone;  // the core: no aerodynamics of its own
  // Uniform air in effect (set past the reader, which allows scale heights up to 1e7 m):
  // over the ~100 m the auxiliary moves, 1e12 m changes q by 1e-10.
  p.atmosphere.scale_height = 1e12;
  const sim::Model<double> m = sim::BuildModel(p, sim::Parameters<double>());
  const sim::SimulationResult<double> res = sim::Simulate(m);
  EXPECT_TRUE(res.ok()) << res.integration.message;
  auto col = [&](const std::string& n) {
    for (size_t c = 0; c < res.trajectory.channels.size(); ++c)
      if (res.trajectory.channels[c].name == n) return static_cast<int>(c);
    ADD_FAILURE() << "no channel " << n;
    return 0;
  };
  const int cx = col("core.x"), ax = col("aux.x"), ce = col("core.roll"), ae = col("aux.roll");
  const int dz = col("aux.near_core.dz_over_l"), da = col("aux.near_core.dalpha"),
            ck = col("aux.near_core.clock");
  RelativeRun r;
  for (const std::vector<double>& row : res.trajectory.samples) {
    // Only the regular output times (event samples fall at slightly different times).
    const double k = row[0] / 0.02;
    if (std::abs(k - std::round(k)) > 1e-9) continue;
    const Matrix3<double> R_NC = RotationFromEuler321(row[ce], row[ce + 1], row[ce + 2]);
    const Matrix3<double> R_NA = RotationFromEuler321(row[ae], row[ae + 1], row[ae + 2]);
    const Vector3<double> d(row[ax] - row[cx], row[ax + 1] - row[cx + 1], row[ax + 2] - row[cx + 2]);
    r.time.push_back(row[0]);
    // Rotated back by the clock angle: the same for every clock position.
    const Matrix3<double> R_back = RotationFromEuler321(-phi, 0.0, 0.0);
    r.r_C.push_back(R_back * R_NC.transpose() * d);
    r.R_CA.push_back(R_back * R_NC.transpose() * R_NA);
    r.dz_over_l.push_back(row[dz]);
    r.dalpha.push_back(row[da]);
    r.clock.push_back(row[ck]);
  }
  for (const auto& e : res.integration.events)
    if (e.name.find("aux_hinge") != std::string::npos && r.release < 0.0) r.release = e.time;
  return r;
}

constexpr double TOL_RELEASE = 1e-7;   // [s]
constexpr double TOL_POSITION = 1e-5;  // [m]
constexpr double TOL_ATTITUDE = 1e-6;  // [-] direction cosines

TEST(PairFrame, AuxiliaryAtAnotherClockPositionFliesTheSameRelativeMotion) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const RelativeRun ref = Fly(0.0);
  ASSERT_GT(ref.release, 0.0);
  ASSERT_GT(ref.time.size(), 150u);
  for (double clock : {90.0, 180.0, -135.0}) {
    const RelativeRun r = Fly(clock);
    ASSERT_EQ(r.time.size(), ref.time.size()) << clock;
    EXPECT_NEAR(r.release, ref.release, TOL_RELEASE) << clock;
    double worst_r = 0.0, worst_R = 0.0;
    for (size_t k = 0; k < ref.time.size(); ++k) {
      ASSERT_EQ(r.time[k], ref.time[k]);
      worst_r = std::max(worst_r, (r.r_C[k] - ref.r_C[k]).cwiseAbs().maxCoeff());
      worst_R = std::max(worst_R, (r.R_CA[k] - ref.R_CA[k]).cwiseAbs().maxCoeff());
      EXPECT_NEAR(r.dz_over_l[k], ref.dz_over_l[k], 1e-6);
      EXPECT_NEAR(r.dalpha[k], ref.dalpha[k], TOL_ATTITUDE);  // rad
      // The pair's plane is at the clock position (rad, wrapped): B stays in it.
      EXPECT_NEAR(std::remainder(r.clock[k] - clock * kDeg, 2.0 * M_PI), 0.0, TOL_ATTITUDE) << clock;
    }
    std::printf("clock %g deg: release %+.2e s, relative position %.2e m, attitude %.2e\n", clock,
                r.release - ref.release, worst_r, worst_R);
    EXPECT_LT(worst_r, TOL_POSITION) << "clock " << clock;
    EXPECT_LT(worst_R, TOL_ATTITUDE) << "clock " << clock;
  }
  // The relative motion is not trivially the same: the auxiliary moves metres from its
  // mated position relative to the core over the run.
  EXPECT_GT((ref.r_C.back() - ref.r_C.front()).norm(), 3.0);
}

}  // namespace
}  // namespace sepsim
