// Monte Carlo benchmarks on the NESC example study (problems/examples/montecarlo_nesc.yaml:
// check-case 10 cannonball, 90 s flights, rtol 1e-8):
//   * BM_Sample: one sample (draw, build, simulate, summary figures) — the cost of the
//     physics and the per-sample bookkeeping without the batch machinery;
//   * BM_Study/threads:K: a whole study of 200 samples through RunMonteCarlo (log on disk,
//     merge, table, statistics) on K threads: samples per second, per core, and the
//     overhead against 200 × BM_Sample;
//   * BM_Efficiency: the same study on 1 then 2 threads; efficiency = rate(2) / (2 rate(1)).
//   * every benchmark on both studies (study:0 NESC, study:1 three-element), and
//     BM_Efficiency also times the samples alone (batch overhead).
// Run: build/release/bench/montecarlo_bench  (on an otherwise idle machine: the efficiency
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

// The studies: 0 = the NESC cannonball (200 samples), 1 = the three-element separation of
// the rate target (problems/examples/montecarlo_shuttle.yaml, 60 samples: ≈ 2 s per
// study on one core). Needs ../shared/data (the HL-20 model) for study 1.
struct BenchStudy {
  const char* file;
  uint64_t samples;
};
constexpr BenchStudy kStudies[] = {{"/problems/examples/montecarlo_nesc.yaml", 200},
                                   {"/problems/examples/montecarlo_shuttle.yaml", 60}};

const optimize::Study& GetStudy(int which) {
  static const optimize::Study* studies[2] = {nullptr, nullptr};
  if (!studies[which]) {
    optimize::StudyOptions o;
    o.samples = kStudies[which].samples;
    studies[which] = new optimize::Study(
        optimize::LoadStudy(std::string(SEPSIM_SOURCE_DIR) + kStudies[which].file, o));
  }
  return *studies[which];
}

// Runs the whole study in a fresh folder; returns the wall time [s].
double RunStudy(int which, int threads) {
  const fs::path dir = fs::temp_directory_path() /
                       ("sepsim_mc_bench_" + std::to_string(::getpid()) + "_" + std::to_string(threads));
  fs::remove_all(dir);
  optimize::MonteCarloOptions o;
  o.out_dir = dir.string();
  o.threads = threads;
  o.fsync = optimize::FsyncPolicy::kPeriodic;
  const auto start = std::chrono::steady_clock::now();
  const optimize::MonteCarloResult r = optimize::RunMonteCarlo(GetStudy(which), o);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  benchmark::DoNotOptimize(r.records.size());
  fs::remove_all(dir);
  return seconds;
}

// The samples of the study one after the other without the batch machinery [s].
double RunSamplesAlone(int which) {
  const optimize::Study& study = GetStudy(which);
  const auto start = std::chrono::steady_clock::now();
  for (uint64_t i = 0; i < kStudies[which].samples; ++i) {
    const optimize::SampleRecord r = optimize::RunSample(study, i);
    benchmark::DoNotOptimize(r.values.data());
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void BM_Sample(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const optimize::Study& study = GetStudy(which);
  uint64_t index = 0;
  for (auto _ : state) {
    const optimize::SampleRecord r = optimize::RunSample(study, index++ % kStudies[which].samples);
    benchmark::DoNotOptimize(r.values.data());
  }
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Sample)->ArgName("study")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_Study(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  double total = 0.0;
  for (auto _ : state) {
    const double s = RunStudy(which, threads);
    state.SetIterationTime(s);
    total += s;
  }
  const double rate = static_cast<double>(kStudies[which].samples * state.iterations()) / total;
  state.counters["samples_per_s"] = rate;
  state.counters["samples_per_s_per_core"] = rate / threads;
}
BENCHMARK(BM_Study)
    ->ArgNames({"study", "threads"})
    ->Args({0, 1})->Args({0, 2})->Args({1, 1})->Args({1, 2})
    ->UseManualTime()->Unit(benchmark::kMillisecond)->Iterations(3);

// In one run, so that the ratios see the same machine load: the samples alone, the study
// on 1 and on 2 threads. efficiency = rate(2) / (2 rate(1)); overhead = study(1) / alone − 1.
void BM_Efficiency(benchmark::State& state) {
  const int which = static_cast<int>(state.range(0));
  double alone = 0.0, one = 0.0, two = 0.0;
  for (auto _ : state) {
    alone += RunSamplesAlone(which);
    one += RunStudy(which, 1);
    two += RunStudy(which, 2);
  }
  const double n = static_cast<double>(kStudies[which].samples * state.iterations());
  state.counters["rate_alone"] = n / alone;
  state.counters["rate_1_thread"] = n / one;
  state.counters["rate_2_threads"] = n / two;
  state.counters["efficiency_2_threads"] = one / (2.0 * two);
  state.counters["batch_overhead"] = one / alone - 1.0;
}
BENCHMARK(BM_Efficiency)->ArgName("study")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
