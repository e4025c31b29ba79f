// Free-flight benchmarks on NASA check-case 9 (cannonball over the rotating WGS-84 Earth):
//   * wall time of one 30 s run with double, and with Jet<double, 8> (8 derivatives);
//   * DOPRI5 against CVODE at equal end-point error;
//   * heap allocations inside the right-hand side (goal: none).
// Run: build/bench/bench/free_flight_bench  (see BENCHMARKS.md for recorded results).
#include <atomic>
#include <cstdlib>
#include <iostream>
#include <new>

#include <benchmark/benchmark.h>

#include "io/scenario.h"
#include "testing/malloc_counter.h"  // g_mallocs, SEPSIM_COUNT_MALLOC
#include "sim/dynamics/simulate.h"


namespace {

using namespace sepsim;

const sim::Problem& Case9() {
  static const sim::Problem problem = io::LoadScenario(
      std::string(SEPSIM_SOURCE_DIR) + "/problems/nesc/atmos_09_eastward_cannonball.yaml", {});
  return problem;
}

sim::Problem WithMethod(const std::string& method, double tol) {
  sim::Problem p = Case9();
  p.integrator.method = sim::IntegratorMethodFromName(method);
  p.integrator.rtol = tol;
  p.integrator.atol = tol;
  return p;
}

// state.range(0) = 1: outputs only at the start and the end (output.interval = the run),
// which separates the cost of recording 301 samples of every channel from the dynamics.
sim::Problem Case9Outputs(bool end_only) {
  sim::Problem p = Case9();
  if (end_only) p.output.interval = p.stop_time - p.start_time;
  return p;
}

void BM_Case9Double(benchmark::State& state) {
  const sim::Model<double> model =
      sim::BuildModel(Case9Outputs(state.range(0) == 1), sim::Parameters<double>());
  long steps = 0;
  for (auto _ : state) {
    const auto r = sim::Simulate(model);
    steps = r.integration.stats.steps;
    benchmark::DoNotOptimize(r.integration.x_final.data());
  }
  state.counters["steps"] = steps;
}
BENCHMARK(BM_Case9Double)->ArgName("end_only")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Case9Jet8(benchmark::State& state) {
  sim::Parameters<double> known;
  sim::BuildModel(Case9(), known);
  sim::Parameters<Jet8> jp;
  int k = 0;
  for (const char* path : {"bodies.ball.mass", "bodies.ball.aero.coefficients.CD",
                           "bodies.ball.initial.velocity_ned[0]", "bodies.ball.initial.velocity_ned[1]",
                           "bodies.ball.initial.velocity_ned[2]", "bodies.ball.initial.latitude",
                           "bodies.ball.initial.longitude", "bodies.ball.initial.altitude"}) {
    Jet8 j(known.Known().at(path));
    j.v[k++] = 1.0;
    jp.Set(path, j);
  }
  const sim::Model<Jet8> model = sim::BuildModel(Case9Outputs(state.range(0) == 1), jp);
  for (auto _ : state) {
    const auto r = sim::Simulate(model);
    benchmark::DoNotOptimize(r.integration.x_final.data());
  }
}
BENCHMARK(BM_Case9Jet8)->ArgName("end_only")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

// DOPRI5 and CVODE each at a tolerance; the end-point error against a DOPRI5 run at
// 1e-13 is a counter, so equal-error pairs can be read off the table.
void BM_Case9Method(benchmark::State& state, const std::string& method) {
  const double tol = std::pow(10.0, -static_cast<double>(state.range(0)));
  static const VectorX<double> truth =
      sim::Simulate(sim::BuildModel(WithMethod("dopri5", 1e-13), sim::Parameters<double>()))
          .integration.x_final;
  const sim::Model<double> model = sim::BuildModel(WithMethod(method, tol), sim::Parameters<double>());
  double err = 0.0;
  long evals = 0;
  for (auto _ : state) {
    const auto r = sim::Simulate(model);
    err = (r.integration.x_final.head<3>() - truth.head<3>()).norm();
    evals = r.integration.stats.evaluations;
  }
  state.counters["pos_err_m"] = err;
  state.counters["rhs_evals"] = evals;
}
BENCHMARK_CAPTURE(BM_Case9Method, dopri5, std::string("dopri5"))->DenseRange(6, 12, 2)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Case9Method, cvode, std::string("cvode"))->DenseRange(6, 12, 2)->Unit(benchmark::kMillisecond);

#ifdef SEPSIM_COUNT_MALLOC
// Heap allocations per right-hand-side evaluation (after the system is built): malloc,
// calloc and realloc counted (the shared counter; operator new and Eigen both end there).
void BM_RhsAllocations(benchmark::State& state) {
  const sim::Model<double> model = sim::BuildModel(Case9(), sim::Parameters<double>());
  sim::MultibodySystem<double> system(model);
  VectorX<double> xdot(model.StateSize());
  system.Derivative(model.start_time, model.x0, &xdot);
  const long before = g_mallocs.load(std::memory_order_relaxed);
  long calls = 0;
  for (auto _ : state) {
    system.Derivative(model.start_time, model.x0, &xdot);
    benchmark::DoNotOptimize(xdot.data());
    ++calls;
  }
  state.counters["allocs_per_rhs"] =
      double(g_mallocs.load(std::memory_order_relaxed) - before) / std::max(1L, calls);
}
BENCHMARK(BM_RhsAllocations);
#endif

}  // namespace

BENCHMARK_MAIN();
