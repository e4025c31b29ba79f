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

namespace {

// Splits "<number> [unit]" into the number and the unit text ("" when bare).
bool SplitQuantity(const std::string& text, double* number, std::string* unit) {
  const std::string t = io::TrimBlanks(text);
  char* end = nullptr;
  *number = std::strtod(t.c_str(), &end);
  if (end == t.c_str() || !std::isfinite(*number)) return false;
  *unit = io::TrimBlanks(std::string(end));
  return true;
}

}  // namespace

std::optional<SweepAxis> ParseSweepAxis(const std::string& text, const PathLookup& lookup,
                                        std::string* error) {
  const auto eq = text.find('=');
  if (eq == std::string::npos) {
    *error = "--vary '" + text + "': expected PATH=START:STOP:STEP";
    return std::nullopt;
  }
  SweepAxis axis;
  axis.path = io::TrimBlanks(text.substr(0, eq));
  const std::string range = text.substr(eq + 1);
  std::vector<std::string> parts;
  size_t from = 0;
  for (;;) {
    const auto colon = range.find(':', from);
    parts.push_back(range.substr(from, colon == std::string::npos ? std::string::npos : colon - from));
    if (colon == std::string::npos) break;
    from = colon + 1;
  }
  const std::string where = "--vary " + text;
  if (axis.path.empty() || parts.size() != 3) {
    *error = where + ": expected PATH=START:STOP:STEP (e.g. 'joints.aux_hinge.release_angle=10 deg:30 deg:5 deg')";
    return std::nullopt;
  }
  double number[3];
  std::string unit[3];
  for (int k = 0; k < 3; ++k) {
    if (!SplitQuantity(parts[k], &number[k], &unit[k])) {
      *error = where + ": '" + io::TrimBlanks(parts[k]) + "' is not a number with an optional unit";
      return std::nullopt;
    }
  }
  // The unit: the first one written; the others must have its dimension.
  std::optional<io::Unit> u;
  for (int k = 0; k < 3; ++k) {
    if (unit[k].empty()) continue;
    std::string unit_error;
    std::optional<io::Unit> uk = io::ParseUnit(unit[k], &unit_error);
    if (!uk) {
      *error = where + ": " + unit_error;
      return std::nullopt;
    }
    if (!u) {
      u = uk;
      axis.unit = unit[k];
    } else if (uk->dimension != u->dimension) {
      *error = where + ": '" + unit[k] + "' is " + io::DimensionName(uk->dimension) + " but '" +
               axis.unit + "' is " + io::DimensionName(u->dimension);
      return std::nullopt;
    }
    if (uk->factor != u->factor) number[k] = number[k] * uk->factor / u->factor;  // first unit
  }
  if (u) axis.si_per_unit = u->factor;
  for (size_t from_p = 0;;) {  // linked paths: "A,B"
    const auto comma = axis.path.find(',', from_p);
    const std::string p = io::TrimBlanks(axis.path.substr(
        from_p, comma == std::string::npos ? std::string::npos : comma - from_p));
    if (p.empty()) {
      *error = where + ": an empty path in '" + axis.path + "'";
      return std::nullopt;
    }
    if (std::find(axis.paths.begin(), axis.paths.end(), p) != axis.paths.end()) {
      *error = where + ": '" + p + "' is listed twice";
      return std::nullopt;
    }
    axis.paths.push_back(p);
    if (comma == std::string::npos) break;
    from_p = comma + 1;
  }
  if (lookup) {
    for (const std::string& p : axis.paths) {
      std::optional<PathInfo> info = lookup(p);
      if (!info) {
        *error = where + ": '" + p + "' is not a parameter of the scenario (see sepsim params)";
        return std::nullopt;
      }
      if (u && info->dimension && *info->dimension != u->dimension) {
        *error = where + ": '" + axis.unit + "' is " + io::DimensionName(u->dimension) + " but " +
                 p + " is " + io::DimensionName(*info->dimension);
        return std::nullopt;
      }
    }
  }
  const double start = number[0], stop = number[1], step = number[2];
  if (step == 0.0 || (stop - start) * step < 0.0) {
    *error = where + ": STEP must be non-zero and go from START towards STOP";
    return std::nullopt;
  }
  const double count = std::floor((stop - start) / step + 1e-9);
  if (count > 1e6) {
    *error = where + ": more than a million values";
    return std::nullopt;
  }
  for (long k = 0; k <= static_cast<long>(count); ++k) axis.values.push_back(start + k * step);
  return axis;
}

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
