// Cluster mechanics benchmarks: a core with N hinged auxiliaries, 10 s, vacuum,
// no gravity, DOPRI5 at rtol = atol = 1e-8; double and Jet<double, 8>; cost per
// right-hand side; growth from 1 to 5 auxiliaries.
// Run: build/bench/bench/cluster_bench  (recorded results: BENCHMARKS.md)
// Heap allocations per right-hand side (goal: none): malloc, calloc and realloc
// are interposed (glibc), which counts operator new (it calls malloc) and Eigen's own
// aligned allocations of dynamic-size temporaries (they call malloc directly).
//
// The auxiliaries sit around the core at AHINGE = 360°/N·k, each on an aft revolute hinge
// with an initial relative pitch rate of 20 deg/s (Table 3's release rate), released at its
// own THETAR = 15° + 2.5°·k, so every run goes through N release events. Masses and
// inertias are Table 3 scale (SI).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <string>

#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/simulate.h"
#include "testing/cluster_system.h"

#include "testing/malloc_counter.h"  // g_mallocs, SEPSIM_COUNT_MALLOC

namespace {

using namespace sepsim;
constexpr double kDeg = M_PI / 180.0;

sim::Problem Cluster(int n_aux) {
  sim::Problem p = testing::VacuumProblem();
  p.integrator.rtol = 1e-8;
  p.integrator.atol = 1e-8;
  p.integrator.event_tolerance = 1e-10;
  p.output.interval = 0.1;
  p.stop_time = 10.0;
  p.mechanism.drift = sim::DriftControl::kBaumgarte;  // projection: below
  p.bodies.push_back(testing::PlainBody("core", 2.2e5, 5.8e5, 1.36e7, 1.36e7));
  for (int k = 0; k < n_aux; ++k) {
    const std::string name = "aux" + std::to_string(k + 1);
    const double roll = 2.0 * M_PI * k / n_aux;
    p.bodies.push_back(testing::PlainBody(name, 4.3e4, 2.6e5, 6.7e6, 6.7e6));
    sim::JointProblem j = testing::Hinge(name + "_hinge", "core", name, roll,
                                         testing::RolledCorePoint(roll, -18.0, -4.0),
                                         testing::RefFromBody(-12.0, 0.0, 3.5),
                                         (15.0 + 2.5 * k) * kDeg);
    j.theta_rate = 20.0 * kDeg;
    p.joints.push_back(j);
  }
  return p;
}

template <typename T>
sim::Parameters<T> NoParameters() {
  return sim::Parameters<T>();
}

// Runs `model` in the benchmark loop; counters steps and rhs of the (identical) runs.
void RunLoop(benchmark::State& state, const sim::Model<double>& model) {
  long steps = 0, rhs = 0;
  for (auto _ : state) {
    const auto r = sim::Simulate(model);
    steps = r.integration.stats.steps;
    rhs = r.integration.stats.evaluations;
    benchmark::DoNotOptimize(r.integration.x_final.data());
  }
  state.counters["steps"] = steps;
  state.counters["rhs"] = rhs;
}

// Worst position drift of any joint [m] over the output samples of one run.
double WorstDrift(const sim::Model<double>& model) {
  const auto r = sim::Simulate(model);
  double drift = 0.0;
  for (size_t c = 0; c < r.trajectory.channels.size(); ++c)
    if (r.trajectory.channels[c].name.find("drift_position") != std::string::npos)
      for (const auto& row : r.trajectory.samples) drift = std::max(drift, row[c]);
  return drift;
}

void BM_ClusterRun(benchmark::State& state) {
  RunLoop(state, sim::BuildModel(Cluster(state.range(0)), NoParameters<double>()));
}
BENCHMARK(BM_ClusterRun)->DenseRange(1, 5, 1)->Unit(benchmark::kMillisecond);

// What sets the step count (BENCHMARKS.md): the attached phase's steps are
// limited by the Baumgarte terms, not by the motion. Arguments: N, ω_n [1/s]
// (mechanism.stabilization; default 10). Counters: steps, right-hand sides, and the worst
// position drift of any joint while attached [m].
void BM_ClusterRunStabilization(benchmark::State& state) {
  sim::Problem p = Cluster(static_cast<int>(state.range(0)));
  p.mechanism.stabilization = static_cast<double>(state.range(1));
  const sim::Model<double> model = sim::BuildModel(p, NoParameters<double>());
  RunLoop(state, model);
  state.counters["drift_m"] = WorstDrift(model);
}
BENCHMARK(BM_ClusterRunStabilization)
    ->ArgsProduct({{2}, {0, 1, 2, 5, 10}})
    ->Unit(benchmark::kMillisecond);

// The same run with drift control by projection (mechanism.drift: projection): no
// Baumgarte terms, the attached joints' state put back on the constraints after every
// step (one extra right-hand side per attached step). Counters as BM_ClusterRun, plus the
// worst drift at the output samples while attached [m].
sim::Problem ProjectedCluster(int n_aux) {
  sim::Problem p = Cluster(n_aux);
  p.mechanism.drift = sim::DriftControl::kProjection;
  return p;
}

void BM_ClusterRunProjection(benchmark::State& state) {
  const sim::Model<double> model =
      sim::BuildModel(ProjectedCluster(static_cast<int>(state.range(0))), NoParameters<double>());
  RunLoop(state, model);
  state.counters["drift_m"] = WorstDrift(model);
}
BENCHMARK(BM_ClusterRunProjection)->DenseRange(1, 5, 1)->Unit(benchmark::kMillisecond);

// The dynamics alone, as the prototype was measured: projection, and output
// samples only at the start and the end (a run records ≈ 175 channels every 0.1 s
// otherwise, a quarter of its cost).
sim::Problem DynamicsOnlyCluster(int n_aux) {
  sim::Problem p = ProjectedCluster(n_aux);
  p.output.interval = p.stop_time;
  return p;
}

void BM_ClusterDynamicsOnly(benchmark::State& state) {
  RunLoop(state, sim::BuildModel(DynamicsOnlyCluster(static_cast<int>(state.range(0))),
                                 NoParameters<double>()));
}
BENCHMARK(BM_ClusterDynamicsOnly)->DenseRange(1, 5, 1)->Unit(benchmark::kMillisecond);

/// The cluster with all 8 Jet directions seeded (masses, inertias and THETARs).
enum class Variant { kBaumgarte, kProjection, kDynamicsOnly };

sim::Model<Jet8> JetCluster(int n_aux, Variant variant = Variant::kBaumgarte) {
  const sim::Problem p = variant == Variant::kBaumgarte    ? Cluster(n_aux)
                         : variant == Variant::kProjection ? ProjectedCluster(n_aux)
                                                           : DynamicsOnlyCluster(n_aux);
  sim::Parameters<double> known;
  sim::BuildModel(p, known);  // records every parameter path with its nominal value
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

// The same run in Jet8.
void JetRunLoop(benchmark::State& state, const sim::Model<Jet8>& model) {
  long steps = 0;
  for (auto _ : state) {
    const auto r = sim::Simulate(model);
    steps = r.integration.stats.steps;
    benchmark::DoNotOptimize(r.integration.x_final.data());
  }
  state.counters["steps"] = steps;
}

void BM_ClusterRunJet8(benchmark::State& state) { JetRunLoop(state, JetCluster(state.range(0))); }
BENCHMARK(BM_ClusterRunJet8)->DenseRange(1, 5, 1)->Unit(benchmark::kMillisecond);

void BM_ClusterRunProjectionJet8(benchmark::State& state) {
  JetRunLoop(state, JetCluster(state.range(0), Variant::kProjection));
}
BENCHMARK(BM_ClusterRunProjectionJet8)->DenseRange(1, 5, 1)->Unit(benchmark::kMillisecond);

void BM_ClusterDynamicsOnlyJet8(benchmark::State& state) {
  JetRunLoop(state, JetCluster(state.range(0), Variant::kDynamicsOnly));
}
BENCHMARK(BM_ClusterDynamicsOnlyJet8)->DenseRange(1, 5, 1)->Unit(benchmark::kMillisecond);

// One right-hand side of the attached cluster (joint rows, Schur complement, solve).
template <typename T>
void RhsLoop(benchmark::State& state, const sim::Model<T>& model) {
  sim::MultibodySystem<T> system(model);
  VectorX<T> xdot(model.StateSize());
  for (auto _ : state) {
    system.Derivative(model.start_time, model.x0, &xdot);
    benchmark::DoNotOptimize(xdot.data());
  }
}

void BM_ClusterRhs(benchmark::State& state) {
  RhsLoop(state, sim::BuildModel(Cluster(state.range(0)), NoParameters<double>()));
}
BENCHMARK(BM_ClusterRhs)->DenseRange(1, 5, 1)->Unit(benchmark::kMicrosecond);

void BM_ClusterRhsJet8(benchmark::State& state) { RhsLoop(state, JetCluster(state.range(0))); }
BENCHMARK(BM_ClusterRhsJet8)->DenseRange(1, 5, 1)->Unit(benchmark::kMicrosecond);

#ifdef SEPSIM_COUNT_MALLOC
// Heap allocations per right-hand side of the attached cluster, after a first call
// (counter allocs_per_rhs; goal 0).
template <typename T>
void AllocationLoop(benchmark::State& state, const sim::Model<T>& model) {
  sim::MultibodySystem<T> system(model);
  VectorX<T> xdot(model.StateSize());
  system.Derivative(model.start_time, model.x0, &xdot);
  long allocations = 0, calls = 0;
  for (auto _ : state) {
    const long before = g_mallocs.load(std::memory_order_relaxed);
    system.Derivative(model.start_time, model.x0, &xdot);
    allocations += g_mallocs.load(std::memory_order_relaxed) - before;
    ++calls;
    benchmark::DoNotOptimize(xdot.data());
  }
  state.counters["allocs_per_rhs"] = static_cast<double>(allocations) / static_cast<double>(calls);
}

void BM_ClusterRhsAllocations(benchmark::State& state) {
  AllocationLoop(state, sim::BuildModel(Cluster(state.range(0)), NoParameters<double>()));
}
BENCHMARK(BM_ClusterRhsAllocations)->Arg(2)->Unit(benchmark::kMicrosecond);

void BM_ClusterRhsAllocationsJet8(benchmark::State& state) {
  AllocationLoop(state, JetCluster(state.range(0)));
}
BENCHMARK(BM_ClusterRhsAllocationsJet8)->Arg(2)->Unit(benchmark::kMicrosecond);
#endif

}  // namespace

BENCHMARK_MAIN();
