// The right-hand side with joints allocates nothing: MultibodySystem::Derivative
// of a core with two hinged auxiliaries (10 constraint rows), in double and Jet8, called
// repeatedly; every call after the first must leave the heap allocation count unchanged.
// malloc, calloc and realloc are interposed (glibc only, not under AddressSanitizer, which
// owns malloc): that counts operator new (libstdc++ calls malloc) and Eigen's aligned
// allocations of dynamic-size temporaries (Eigen calls malloc directly). The interposition
// only counts, so the other tests of this binary are unaffected.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "sim/dynamics/multibody_system.h"
#include "testing/cluster_system.h"

#include "testing/malloc_counter.h"  // g_mallocs, SEPSIM_COUNT_MALLOC

namespace sepsim {
namespace {

#ifdef SEPSIM_COUNT_MALLOC

constexpr double kDeg = M_PI / 180.0;

/// Core with two revolute-hinged auxiliaries (both attached at the start: 10 rows).
sim::Problem TwoAuxCluster() {
  sim::Problem p = testing::VacuumProblem();
  p.bodies.push_back(testing::PlainBody("core", 2.2e5, 5.8e5, 1.36e7, 1.36e7));
  p.bodies[0].initial.rate_B = {0.01, 0.02, -0.005};
  for (int k = 0; k < 2; ++k) {
    const std::string name = "aux" + std::to_string(k + 1);
    const double roll = M_PI * k;
    p.bodies.push_back(testing::PlainBody(name, 4.3e4, 2.6e5, 6.7e6, 6.7e6));
    sim::JointProblem j = testing::Hinge(name + "_hinge", "core", name, roll,
                                         testing::RolledCorePoint(roll, -18.0, -4.0),
                                         testing::RefFromBody(-12.0, 0.0, 3.5),
                                         (15.0 + 2.5 * k) * kDeg);
    j.theta_rate = 20.0 * kDeg;
    p.joints.push_back(j);
  }
  p.stop_time = 1.0;
  return p;
}

/// Jet8 model with every derivative direction seeded on a scenario parameter.
sim::Model<Jet8> JetModel(const sim::Problem& p) {
  sim::Parameters<double> known;
  sim::BuildModel(p, known);
  sim::Parameters<Jet8> jp;
  int k = 0;
  for (const auto& [path, value] : known.Known()) {
    if (k == kJetSize) break;
    Jet8 j(value);
    j.v[k++] = 1.0;
    jp.Set(path, j);
  }
  return sim::BuildModel(p, jp);
}

/// Allocations during calls 2…calls of Derivative (the first may set up caches).
template <typename T>
long AllocationsAfterFirstCall(const sim::Model<T>& model, int calls) {
  sim::MultibodySystem<T> system(model);
  VectorX<T> xdot(model.StateSize());
  EXPECT_TRUE(system.Derivative(model.start_time, model.x0, &xdot).ok);
  EXPECT_EQ(system.data().mechanism.num_rows, 10);  // both hinges attached: 2 × 5 rows
  // Vary the state a little so no call is a trivial repeat of the previous one.
  VectorX<T> x = model.x0;
  const long before = g_mallocs.load();
  for (int i = 1; i < calls; ++i) {
    x[10] += T(1e-4);  // core roll rate
    if (!system.Derivative(model.start_time, x, &xdot).ok) return -1;
  }
  return g_mallocs.load() - before;
}

TEST(JointAllocation, CounterSeesHeapAllocations) {
  // The interposition is live: without this the test below could not fail.
  const long before = g_mallocs.load();
  std::vector<double>* v = new std::vector<double>(100);
  const long after = g_mallocs.load();
  delete v;
  EXPECT_GE(after - before, 2);
  const long e0 = g_mallocs.load();
  Eigen::MatrixXd m(7, 7);
  m.setZero();
  EXPECT_GE(g_mallocs.load() - e0, 1);
}

TEST(JointAllocation, RightHandSideWithJointsAllocatesNothingDouble) {
  const sim::Model<double> model = sim::BuildModel(TwoAuxCluster(), sim::Parameters<double>());
  EXPECT_EQ(AllocationsAfterFirstCall(model, 50), 0);
}

TEST(JointAllocation, RightHandSideWithJointsAllocatesNothingJet8) {
  const sim::Model<Jet8> model = JetModel(TwoAuxCluster());
  EXPECT_EQ(AllocationsAfterFirstCall(model, 50), 0);
}

#endif

}  // namespace
}  // namespace sepsim
