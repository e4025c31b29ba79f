// The scalar list's second Jet width (built only with the CMake option SEPSIM_JET4, preset
// `jet4`): a hinged release flown with ceres::Jet<double, 4> gives the values of the double
// run and the derivatives of the Jet8 run, so a width added to sim/core/default_scalars.h
// is a working simulator, not only one that links.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/scenario.h"
#include "sim/dynamics/simulate.h"

namespace sepsim {
namespace {

template <typename J>
sim::SimulationResult<J> RunSeeded(const sim::Problem& problem, const std::vector<std::string>& paths) {
  sim::Parameters<double> known;
  sim::BuildModel(problem, known);  // records every input's value by path
  sim::Parameters<J> params;
  for (size_t i = 0; i < paths.size(); ++i) {
    EXPECT_TRUE(known.Known().count(paths[i])) << paths[i];
    J x(known.Known().at(paths[i]));
    x.v[i] = 1.0;
    params.Set(paths[i], x);
  }
  return sim::Simulate(sim::BuildModel(problem, params));
}

TEST(ScalarList, Jet4RunEqualsTheJet8RunOnAHingedRelease) {
  const sim::Problem problem =
      io::LoadScenario(std::string(SEPSIM_SOURCE_DIR) + "/problems/examples/simple_hinge.yaml");
  // A release angle, a mass, an inertia and an initial rate: derivatives through the joint
  // solver, the release event and free flight.
  const std::vector<std::string> paths = {"joints.aux_hinge.phases[0].until[0].threshold",
                                          "bodies.aux.mass", "bodies.aux.inertia.yy",
                                          "joints.aux_hinge.theta_rate"};
  const sim::SimulationResult<double> d = sim::Simulate(sim::BuildModel(problem, sim::Parameters<double>{}));
  const sim::SimulationResult<Jet4> j4 = RunSeeded<Jet4>(problem, paths);
  const sim::SimulationResult<Jet8> j8 = RunSeeded<Jet8>(problem, paths);
  ASSERT_TRUE(d.ok() && j4.ok() && j8.ok());
  const VectorX<double>& xd = d.integration.x_final;
  const VectorX<Jet4>& x4 = j4.integration.x_final;
  const VectorX<Jet8>& x8 = j8.integration.x_final;
  ASSERT_EQ(x4.size(), xd.size());
  ASSERT_EQ(x8.size(), xd.size());
  int nonzero = 0;
  for (int k = 0; k < xd.size(); ++k) {
    // Values: both Jet runs do the same operations on the value parts, so the same doubles.
    // The double run takes value-only paths (a different order of the same sums in the joint
    // solver), so it agrees to rounding: 4e-14 relative at most here, the same steps taken.
    EXPECT_EQ(x4[k].a, x8[k].a) << "state " << k;
    EXPECT_NEAR(x4[k].a, xd[k], 1e-12 * (1.0 + std::abs(xd[k]))) << "state " << k;
    for (int i = 0; i < 4; ++i) {
      // Derivatives: each slot is computed lane by lane with the same operations in both
      // widths (bit for bit here); only a different vectorisation of a reduction could
      // change the last bits.
      EXPECT_NEAR(x4[k].v[i], x8[k].v[i], 1e-12 * (1.0 + std::abs(x8[k].v[i])))
          << paths[i] << ", state " << k;
      if (x8[k].v[i] != 0.0) ++nonzero;
    }
    for (int i = 4; i < 8; ++i) EXPECT_EQ(x8[k].v[i], 0.0);
  }
  EXPECT_GT(nonzero, 20) << "the seeds must reach the final state";
}

}  // namespace
}  // namespace sepsim
