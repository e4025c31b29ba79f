// The step loop allocates nothing: malloc is interposed (glibc only, not under
// AddressSanitizer, which owns malloc) and counted between the second and the
// second-to-last Output call of a run, which brackets every step but the last.
#include <gtest/gtest.h>

#include <vector>

#include "testing/malloc_counter.h"  // g_mallocs, SEPSIM_COUNT_MALLOC
#include "sim/integrators/integrator.h"
#include "testing/integrator_systems.h"

namespace sepsim::sim {
namespace {

#ifdef SEPSIM_COUNT_MALLOC

/// Kepler problem whose observer records the malloc count (without allocating).
template <typename T>
class CountingKepler : public testing::Kepler<T> {
 public:
  CountingKepler() { counts.reserve(100000); }
  void Output(const T& t, const VectorX<T>& x) override {
    if (counts.size() < counts.capacity()) counts.push_back(g_mallocs.load());
  }
  std::vector<long> counts;
};

template <typename T>
void CheckNoAllocation(IntegratorMethod method, double interval) {
  CountingKepler<T> sys;
  IntegratorOptions o;
  o.method = method;
  o.rtol = o.atol = 1e-9;
  o.fixed_step = 1e-2;
  o.output_interval = interval;
  const VectorX<double> xd = testing::KeplerStart(0.5);
  VectorX<T> x0(4);
  for (int i = 0; i < 4; ++i) x0[i] = T(xd[i]);
  const IntegrationResult<T> r = Integrate<T>(sys, T(0.0), x0, 6.283185307179586, o);
  ASSERT_EQ(r.status, IntegrationStatus::kReachedEnd) << r.message;
  ASSERT_GE(sys.counts.size(), 10u);
  EXPECT_EQ(sys.counts[sys.counts.size() - 2] - sys.counts[1], 0)
      << IntegratorMethodName(method) << ": allocations during " << r.stats.steps << " steps";
}

TEST(Allocation, StepLoopAllocatesNothing) {
  for (IntegratorMethod m :
       {IntegratorMethod::kDopri5, IntegratorMethod::kMerson, IntegratorMethod::kRk4}) {
    for (double interval : {0.0, 0.05}) {
      CheckNoAllocation<double>(m, interval);
      CheckNoAllocation<Jet8>(m, interval);
    }
  }
  // Not CVODE: its difference-quotient dense Jacobian clones an N_Vector at every
  // Jacobian update (cvLsDenseDQJac), outside our control.
}

#endif

}  // namespace
}  // namespace sepsim::sim
