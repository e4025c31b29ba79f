// Calibration data: the captive trajectories and traverses read from measurement tables
// (io/measurement_table.h).
#include "optimize/calibrate.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "io/measurement_table.h"
#include "io/text.h"
#include "io/units.h"
#include "sim/dynamics/multibody_system.h"

namespace sepsim::optimize {

namespace {

// SI factor of a column unit; "", "-" and "1" are dimensionless.
io::Unit ColumnUnit(const std::string& unit, const std::string& where) {
  if (unit.empty() || unit == "-" || unit == "1") return io::Unit{1.0, io::dim::kDimensionless};
  std::string error;
  const std::optional<io::Unit> u = io::ParseUnit(unit, &error);
  if (!u) throw std::runtime_error(where + ": unit '" + unit + "': " + error);
  return *u;
}

// A column's value at row r, checked finite. "file:line: column 'x' is NaN".
double Finite(const io::MeasurementTable& t, size_t row, int col) {
  const double v = t.rows[row][col];
  if (!std::isfinite(v)) {
    throw std::runtime_error(t.file + ":" + std::to_string(t.lines[row]) + ": column '" +
                             t.names[col] + "' is " + (std::isnan(v) ? "NaN" : "infinite") +
                             " (row " + std::to_string(row + 1) + " of the data)");
  }
  return v;
}

// The model's output channels (names and SI units) of a scenario.
std::vector<sim::Channel> Channels(const sim::Problem& problem) {
  return sim::ModelChannels(sim::BuildModel(problem, sim::Parameters<double>()));
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Data files.

CaptiveTrajectoryData LoadCaptiveTrajectory(const std::string& name, const std::string& file,
                                            const sim::Problem& problem,
                                            const std::vector<ChannelSigma>& channels,
                                            RobustLoss loss) {
  const io::MeasurementTable t = io::ReadMeasurementTable(file);
  CaptiveTrajectoryData d;
  d.name = name;
  d.file = file;
  d.problem = problem;
  d.loss = loss;
  if (channels.empty()) throw std::runtime_error(file + ": data set '" + name + "' uses no channels");
  const int time_col = t.Column("time");
  if (time_col < 0) throw std::runtime_error(io::MissingColumnMessage(t, "time", "the measurement time"));
  const io::Unit time_unit = ColumnUnit(t.units[time_col], t.HeaderAt(time_col) + ": column 'time'");
  if (time_unit.dimension != io::dim::kTime)
    throw std::runtime_error(t.HeaderAt(time_col) + ": column 'time' has unit '" + t.units[time_col] + "', not a time");
  const std::vector<sim::Channel> model_channels = Channels(problem);
  std::vector<int> cols;
  std::vector<double> factor;
  std::ostringstream missing;
  int n_missing = 0;
  for (const ChannelSigma& c : channels) {
    const int col = t.Column(c.name);
    if (col < 0) {
      missing << (n_missing++ ? "\n" : "") << io::MissingColumnMessage(t, c.name, "a channel of the data set");
      continue;
    }
    if (!(c.sigma > 0.0) || !std::isfinite(c.sigma))
      throw std::runtime_error(file + ": channel '" + c.name + "': sigma must be positive and finite");
    const io::Unit u = ColumnUnit(t.units[col], t.HeaderAt(col) + ": column '" + c.name + "'");
    // The column's unit must have the dimension of the channel's (SI display) unit.
    const auto mc = std::find_if(model_channels.begin(), model_channels.end(),
                                 [&](const sim::Channel& m) { return m.name == c.name; });
    if (mc != model_channels.end() && !t.units[col].empty()) {
      const io::Unit cu = ColumnUnit(mc->si_unit, "channel '" + c.name + "'");
      if (cu.dimension != u.dimension) {
        throw std::runtime_error(t.HeaderAt(col) + ": column '" + c.name + "' has unit '" + t.units[col] +
                                 "' (" + io::DimensionName(u.dimension) + ") but the channel is " +
                                 io::DimensionName(cu.dimension) + " (" + mc->si_unit + ")");
      }
    }
    cols.push_back(col);
    factor.push_back(u.factor);
    d.channels.push_back(c.name);
  }
  if (n_missing) throw std::runtime_error(missing.str());
  const int rows = static_cast<int>(t.rows.size()), C = static_cast<int>(cols.size());
  d.times.resize(rows);
  d.measured.resize(rows, C);
  d.sigma.resize(C);
  for (int c = 0; c < C; ++c) d.sigma[c] = channels[c].sigma;
  for (int i = 0; i < rows; ++i) {
    d.times[i] = Finite(t, i, time_col) * time_unit.factor;
    if (i > 0 && d.times[i] < d.times[i - 1]) {
      throw std::runtime_error(file + ":" + std::to_string(t.lines[i]) + ": time " +
                               io::Num(t.rows[i][time_col], 12) + " is before the previous row's");
    }
    for (int c = 0; c < C; ++c) d.measured(i, c) = Finite(t, i, cols[c]) * factor[c];
  }
  d.lines = t.lines;
  return d;
}

double TraversePoint::Get(const std::string& name) const {
  const auto it = placement.find(name);
  if (it == placement.end())
    throw std::out_of_range("traverse point at line " + std::to_string(line) +
                            " has no placement coordinate '" + name + "'");
  return it->second;
}

TraverseData LoadTraverse(const std::string& name, const std::string& file,
                          const std::vector<std::string>& placement_names,
                          const std::vector<ChannelSigma>& channels,
                          std::shared_ptr<const TraverseModel> model, RobustLoss loss) {
  const io::MeasurementTable t = io::ReadMeasurementTable(file);
  TraverseData d;
  d.name = name;
  d.file = file;
  d.placement_names = placement_names;
  d.model = std::move(model);
  d.loss = loss;
  if (!d.model) throw std::runtime_error(file + ": data set '" + name + "' has no traverse model");
  std::vector<int> pcols, ccols;
  std::vector<double> pfactor, cfactor;
  std::ostringstream missing;
  int n_missing = 0;
  for (const std::string& p : placement_names) {
    const int col = t.Column(p);
    if (col < 0) {
      missing << (n_missing++ ? "\n" : "") << io::MissingColumnMessage(t, p, "a placement coordinate");
      continue;
    }
    pcols.push_back(col);
    pfactor.push_back(ColumnUnit(t.units[col], t.HeaderAt(col) + ": column '" + p + "'").factor);
  }
  for (const ChannelSigma& c : channels) {
    const int col = t.Column(c.name);
    if (col < 0) {
      missing << (n_missing++ ? "\n" : "") << io::MissingColumnMessage(t, c.name, "a measured increment");
      continue;
    }
    if (!(c.sigma > 0.0) || !std::isfinite(c.sigma))
      throw std::runtime_error(file + ": channel '" + c.name + "': sigma must be positive and finite");
    ccols.push_back(col);
    cfactor.push_back(ColumnUnit(t.units[col], t.HeaderAt(col) + ": column '" + c.name + "'").factor);
    d.channels.push_back(c.name);
  }
  if (n_missing) throw std::runtime_error(missing.str());
  if (d.channels.empty()) throw std::runtime_error(file + ": data set '" + name + "' uses no channels");
  const int rows = static_cast<int>(t.rows.size()), C = static_cast<int>(ccols.size());
  d.sigma.resize(C);
  for (int c = 0; c < C; ++c) d.sigma[c] = channels[c].sigma;
  d.measured.resize(rows, C);
  for (int i = 0; i < rows; ++i) {
    TraversePoint p;
    p.line = t.lines[i];
    for (size_t k = 0; k < pcols.size(); ++k)
      p.placement[placement_names[k]] = Finite(t, i, pcols[k]) * pfactor[k];
    for (int c = 0; c < C; ++c) d.measured(i, c) = Finite(t, i, ccols[c]) * cfactor[c];
    d.points.push_back(std::move(p));
  }
  return d;
}

}  // namespace sepsim::optimize
