#include "optimize/sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "io/atomic_write.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "io/text.h"
#include "io/units.h"
#include "optimize/sample_store.h"
#include "optimize/montecarlo_study.h"
#include "sim/dynamics/simulate.h"

namespace sepsim::optimize {

namespace fs = std::filesystem;

std::vector<std::vector<double>> SweepGrid(const std::vector<SweepAxis>& axes) {
  std::vector<std::vector<double>> grid;
  if (axes.empty()) return grid;
  size_t total = 1;
  for (const SweepAxis& a : axes) total *= a.values.size();
  grid.reserve(total);
  for (size_t k = 0; k < total; ++k) {
    std::vector<double> row(axes.size());
    size_t rest = k;
    for (size_t a = axes.size(); a-- > 0;) {
      row[a] = axes[a].values[rest % axes[a].values.size()];
      rest /= axes[a].values.size();
    }
    grid.push_back(std::move(row));
  }
  return grid;
}

SweepResult RunSweep(const sim::Problem& problem, const std::vector<SweepAxis>& axes,
                     const SweepOptions& options) {
  const fs::path dir(options.out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the output folder: " + ec.message());
  {
    io::WriteFileAtomic(dir / "resolved.json", io::ResolvedScenarioJson(problem) + "\n");
  }
  const std::vector<std::vector<double>> grid = SweepGrid(axes);
  std::vector<std::vector<std::pair<std::string, double>>> figures(grid.size());
  std::vector<SampleRecord> records(grid.size());

  const SampleFunction fn = [&](uint64_t k) {
    SampleRecord r;
    sim::Parameters<double> params;
    nlohmann::json varied = nlohmann::json::object();
    for (size_t a = 0; a < axes.size(); ++a) {
      for (const std::string& p : axes[a].paths) params.Set(p, grid[k][a] * axes[a].si_per_unit);
      varied[axes[a].Column()] = grid[k][a];
    }
    const fs::path run_dir = dir / ("run_" + std::to_string(k));
    io::BeginRunOutputs(run_dir, nullptr);
    io::WriteFileAtomic(run_dir / "parameters.json",
                        nlohmann::json{{"run", k}, {"varied", varied}}.dump(2) + "\n");
    sim::Model<double> model;
    try {
      model = sim::BuildModel(problem, params);
      CheckDispersedModel(model);
    } catch (const std::exception& e) {
      r.ok = false;
      r.reason = std::string("model: ") + e.what();
      return r;
    }
    const sim::SimulationResult<double> result = sim::Simulate(model);
    const nlohmann::json summary = io::FinishRunOutputs(run_dir, model, result, options.tool_version);
    if (!result.ok()) {
      r.ok = false;
      r.reason = "integration failed: " + result.integration.message;
      return r;
    }
    figures[k] = SummaryFigures(summary, false);  // each run writes its own slot
    return r;
  };
  std::vector<uint64_t> indices(grid.size());
  for (size_t k = 0; k < grid.size(); ++k) indices[k] = k;
  BatchOptions batch;
  batch.threads = options.threads;
  batch.progress = options.progress;
  batch.on_record = [&records](const SampleRecord& r) { records[r.index] = r; };
  SweepResult result;
  result.batch = RunBatch(indices, fn, batch);
  result.runs = grid.size();

  // Figure columns: union in order of first appearance.
  std::map<std::string, size_t> column_of;
  for (const auto& run : figures) {
    for (const auto& [name, value] : run) {
      if (column_of.emplace(name, result.figures.size()).second) result.figures.push_back(name);
    }
  }
  std::string table = "run,status";
  for (const SweepAxis& a : axes) table += "," + io::CsvField(a.Column());
  for (const std::string& f : result.figures) table += "," + io::CsvField(f);
  table += ",reason\n";
  for (size_t k = 0; k < grid.size(); ++k) {
    const SampleRecord& r = records[k];
    if (!r.ok) ++result.failed;
    table += std::to_string(k) + (r.ok ? ",ok" : ",failed");
    for (double v : grid[k]) table += "," + FormatExact(v);
    std::vector<double> row(result.figures.size(), std::numeric_limits<double>::quiet_NaN());
    for (const auto& [name, value] : figures[k]) row[column_of[name]] = value;
    for (double v : row) table += "," + FormatExact(v);
    table += "," + io::CsvField(r.reason) + "\n";
  }
  io::WriteFileAtomic(dir / "sweep.csv", table);
  return result;
}

}  // namespace sepsim::optimize
