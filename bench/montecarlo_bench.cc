// Monte Carlo benchmarks on the NESC example study (problems/examples/montecarlo_nesc.yaml:
// check-case 10 cannonball, 90 s flights, rtol 1e-8):
//   * BM_Sample: one sample (draw, build, simulate, summary figures) — the cost of the
//     physics and the per-sample bookkeeping without the batch machinery;
//   * BM_Study/threads:K: a whole study of 200 samples through RunMonteCarlo (log on disk,
//     merge, table, statistics) on K threads: samples per second, per core, and the
//     overhead against 200 × BM_Sample;
//   * BM_Efficiency: the same study on 1 then 2 threads; efficiency = rate(2) / (2 rate(1)).
// Run: build/bench/bench/montecarlo_bench  (on an otherwise idle machine: the efficiency
// is meaningless while other jobs share the cores).
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "optimize/montecarlo_study.h"

namespace {

using namespace sepsim;
namespace fs = std::filesystem;

constexpr uint64_t kSamples = 200;

const optimize::Study& NescStudy() {
  static const optimize::Study study = [] {
    optimize::StudyOptions o;
    o.samples = kSamples;
    return optimize::LoadStudy(std::string(SEPSIM_SOURCE_DIR) +
                                   "/problems/examples/montecarlo_nesc.yaml",
                               o);
  }();
  return study;
}

// Runs the whole study in a fresh folder; returns the wall time [s].
double RunStudy(int threads) {
  const fs::path dir = fs::temp_directory_path() /
                       ("sepsim_mc_bench_" + std::to_string(::getpid()) + "_" + std::to_string(threads));
  fs::remove_all(dir);
  optimize::MonteCarloOptions o;
  o.out_dir = dir.string();
  o.threads = threads;
  o.fsync = optimize::FsyncPolicy::kPeriodic;
  const auto start = std::chrono::steady_clock::now();
  const optimize::MonteCarloResult r = optimize::RunMonteCarlo(NescStudy(), o);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  benchmark::DoNotOptimize(r.records.size());
  fs::remove_all(dir);
  return seconds;
}

void BM_Sample(benchmark::State& state) {
  const optimize::Study& study = NescStudy();
  uint64_t index = 0;
  for (auto _ : state) {
    const optimize::SampleRecord r = optimize::RunSample(study, index++ % kSamples);
    benchmark::DoNotOptimize(r.values.data());
  }
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Sample)->Unit(benchmark::kMillisecond);

void BM_Study(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  double total = 0.0;
  for (auto _ : state) {
    const double s = RunStudy(threads);
    state.SetIterationTime(s);
    total += s;
  }
  const double rate = static_cast<double>(kSamples * state.iterations()) / total;
  state.counters["samples_per_s"] = rate;
  state.counters["samples_per_s_per_core"] = rate / threads;
}
BENCHMARK(BM_Study)->Arg(1)->Arg(2)->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_Efficiency(benchmark::State& state) {
  double one = 0.0, two = 0.0;
  for (auto _ : state) {
    one += RunStudy(1);
    two += RunStudy(2);
  }
  state.counters["rate_1_thread"] = static_cast<double>(kSamples * state.iterations()) / one;
  state.counters["rate_2_threads"] = static_cast<double>(kSamples * state.iterations()) / two;
  state.counters["efficiency_2_threads"] = one / (2.0 * two);
}
BENCHMARK(BM_Efficiency)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
