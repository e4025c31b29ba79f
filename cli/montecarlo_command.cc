#include "cli/montecarlo_command.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include "io/atomic_write.h"
#include "io/run_output.h"
#include "optimize/batch.h"
#include "optimize/dispersion.h"
#include "optimize/montecarlo_study.h"
#include "sim/dynamics/simulate.h"

namespace sepsim::cli {

namespace fs = std::filesystem;

CLI::App* AddMonteCarloCommand(CLI::App* app, MonteCarloOptions* opt) {
  CLI::App* cmd = app->add_subcommand(
      "montecarlo",
      "Monte Carlo dispersion study: runs the study's scenario for samples 0..N-1 with\n"
      "dispersed inputs; writes the per-sample table and the statistics into DIR");
  cmd->add_option("study", opt->study, "Study file (YAML): scenario, dispersions, figures, probabilities")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--out", opt->out_dir, "Output folder (created)")->required();
  cmd->add_option_function<uint64_t>(
      "-n,--samples", [opt](const uint64_t& n) { opt->samples = n; },
      "Number of samples (replaces the study's 'samples'; with --resume, extends the study)");
  cmd->add_option_function<uint64_t>(
      "--seed", [opt](const uint64_t& s) { opt->seed = s; },
      "Master seed (replaces the study's 'seed'; sample i depends only on seed and i)");
  cmd->add_option("-j,--threads", opt->threads,
                  "Worker threads (default: all cores; 1 per rank when mpirun starts several ranks)");
  cmd->add_flag("--resume", opt->resume,
                "Continue the study in DIR: finished samples are kept, the rest are run");
  cmd->add_option("-s,--set", opt->overrides,
                  "Override a scenario input: PATH=VALUE, after the study's 'set'; repeatable");
  cmd->footer(
      "Outputs in DIR:\n"
      "  samples.csv      one row per sample: index, status, dispersed inputs (SI),\n"
      "                   figures, failure reason; sorted by index, byte-identical for any\n"
      "                   thread or rank count and after --resume\n"
      "  statistics.json  mean, sigma, percentiles, probabilities with 95 % Wilson and\n"
      "                   Clopper-Pearson intervals, Spearman sensitivities, convergence\n"
      "  statistics.csv, probabilities.csv, sensitivity.csv, convergence.csv  (CSV views)\n"
      "  samples.log      crash-safe log (samples.rank<k>.log under mpirun)\n"
      "  study.yaml       the study as run (replay: sepsim run DIR/study.yaml --sample I)\n"
      "Examples:\n"
      "  sepsim montecarlo problems/examples/montecarlo_nesc.yaml --out out/mc\n"
      "  sepsim montecarlo STUDY.yaml --out out/mc --samples 10000 --threads 2\n"
      "  sepsim montecarlo STUDY.yaml --out out/mc --resume          # after a kill\n"
      "  mpirun -np 4 sepsim montecarlo STUDY.yaml --out out/mc      # shared folder\n"
      "  sepsim run out/mc/study.yaml --sample 17 --out out/sample17 # replay sample 17");
  return cmd;
}

int MonteCarloCommand(const MonteCarloOptions& opt) {
  const auto [rank, ranks] = optimize::RankFromEnvironment();
  optimize::Study study;
  try {
    optimize::StudyOptions so;
    so.samples = opt.samples;
    so.seed = opt.seed;
    so.extra_overrides = opt.overrides;
    study = optimize::LoadStudy(opt.study, so);
  } catch (const std::exception& e) {
    if (rank == 0) std::cerr << e.what() << "\n";
    return 2;
  }
  optimize::MonteCarloOptions mo;
  mo.out_dir = opt.out_dir;
  mo.threads = opt.threads >= 0 ? opt.threads : (ranks > 1 ? 1 : 0);
  mo.resume = opt.resume;
  mo.rank = rank;
  mo.ranks = ranks;
  mo.keep_records = false;  // the outputs are on disk
  optimize::ProgressLine line(stderr);
  if (rank == 0) mo.progress = [&line](const optimize::BatchProgress& p) { line(p); };
  optimize::MonteCarloResult r;
  try {
    r = optimize::RunMonteCarlo(study, mo);
  } catch (const std::exception& e) {
    line.Finish();
    std::cerr << (ranks > 1 ? "rank " + std::to_string(rank) + ": " : std::string()) << e.what()
              << "\n";
    return 2;
  }
  line.Finish();
  if (rank != 0) return 0;
  const fs::path out = fs::absolute(opt.out_dir);
  const nlohmann::json& stats = r.statistics;
  const size_t failed = stats["failed"].get<size_t>();
  const double rate = r.batch.elapsed_s > 0 ? static_cast<double>(r.batch.ran) / r.batch.elapsed_s : 0;
  std::printf("%s: %llu samples (%llu found done, %llu run here in %.2f s, %.1f samples/s%s), %zu failed\n",
              study.problem.name.c_str(), static_cast<unsigned long long>(study.samples),
              static_cast<unsigned long long>(r.resumed),
              static_cast<unsigned long long>(r.batch.ran), r.batch.elapsed_s, rate,
              ranks > 1 ? (" on rank 0 of " + std::to_string(ranks)).c_str() : "", failed);
  for (const optimize::Condition& c : study.probabilities) {
    const nlohmann::json& p = stats["probabilities"][c.name];
    std::printf("  P(%s) = %zu/%zu = %.4g, 95 %% CI [%.4g, %.4g] (Wilson)   %s\n", c.name.c_str(),
                p["events"].get<size_t>(), p["trials"].get<size_t>(),
                p["estimate"].is_number() ? p["estimate"].get<double>() : 0.0,
                p["wilson_95"][0].get<double>(), p["wilson_95"][1].get<double>(), c.text.c_str());
  }
  std::printf("table:      %s\nstatistics: %s\n", (out / "samples.csv").string().c_str(),
              (out / "statistics.json").string().c_str());
  return 0;
}

bool LoadSample(const std::string& study_file, uint64_t index, std::optional<uint64_t> seed,
                const std::vector<std::string>& overrides, sim::Problem* problem,
                sim::Parameters<double>* parameters, nlohmann::json* description) {
  optimize::Study study;
  try {
    optimize::StudyOptions so;
    so.seed = seed;
    so.extra_overrides = overrides;
    study = optimize::LoadStudy(study_file, so);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return false;
  }
  if (index >= study.samples) {
    std::cerr << "note: sample " << index << " is beyond the study's " << study.samples
              << " samples (drawn all the same: sample i depends only on the seed and i)\n";
  }
  std::map<std::string, double> inputs;
  try {
    inputs = optimize::DrawSample(study.spec, study.seed, index);
  } catch (const std::exception& e) {
    std::cerr << study_file << ": sample " << index << " cannot be drawn: " << e.what() << "\n";
    return false;
  }
  *problem = study.problem;
  *parameters = sim::Parameters<double>(inputs);
  nlohmann::json in = nlohmann::json::object();
  for (const auto& [path, value] : inputs) in[path] = value;
  *description = {{"study", study_file},
                  {"index", index},
                  {"seed", study.seed},
                  {"fingerprint", study.fingerprint},
                  {"inputs_si", in}};
  return true;
}

std::optional<std::vector<uint64_t>> WriteSampleRuns(const std::string& study_file,
                                                     std::optional<uint64_t> selected, uint64_t trails,
                                                     const fs::path& out_root) {
  optimize::Study study;
  try {
    study = optimize::LoadStudy(study_file, optimize::StudyOptions{});
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return std::nullopt;
  }
  if (selected && *selected >= study.samples) {
    std::cerr << "sepsim report: --sample " << *selected << ": the study has samples 0 to "
              << (study.samples ? study.samples - 1 : 0) << "\n";
    return std::nullopt;
  }
  std::vector<uint64_t> indices;
  for (uint64_t i = 0; i < std::min(trails, study.samples); ++i) indices.push_back(i);
  if (selected && *selected >= std::min(trails, study.samples)) indices.push_back(*selected);
  std::vector<uint64_t> written;
  for (const uint64_t index : indices) {
    const fs::path dir = out_root / ("sample_" + std::to_string(index));
    try {
      const std::map<std::string, double> inputs = optimize::DrawSample(study.spec, study.seed, index);
      const sim::Model<double> model = sim::BuildModel(study.problem, sim::Parameters<double>(inputs));
      optimize::CheckDispersedModel(model);
      nlohmann::json in = nlohmann::json::object();
      for (const auto& [path, value] : inputs) in[path] = value;
      const nlohmann::json description = {{"study", study_file},
                                          {"index", index},
                                          {"seed", study.seed},
                                          {"fingerprint", study.fingerprint},
                                          {"inputs_si", in}};
      io::BeginRunOutputs(dir, &study.problem);
      io::WriteFileAtomic(dir / "sample.json", description.dump(2) + "\n");
      const sim::SimulationResult<double> result = sim::Simulate(model);
      io::FinishRunOutputs(dir, model, result, SEPSIM_VERSION);
      written.push_back(index);
    } catch (const std::exception& e) {
      std::cerr << study_file << ": sample " << index << " not replayed: " << e.what() << "\n";
    }
  }
  return written;
}

}  // namespace sepsim::cli
