#include "tests/fuzz/fuzz_targets.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "io/aero_table_file.h"
#include "io/daveml_reader.h"
#include "io/measurement_table.h"
#include "io/run_output.h"
#include "io/scenario.h"
#include "io/scenario_parameters.h"
#include "io/units.h"
#include "io/yaml_reader.h"
#include "optimize/calibration_study.h"
#include "optimize/design_study.h"
#include "optimize/montecarlo_study.h"
#include "optimize/sweep.h"
#include "sim/aero/daveml_model.h"
#include "sim/aero/table.h"
#include "sim/dynamics/simulate.h"

namespace sepsim::fuzz {

namespace fs = std::filesystem;

namespace {

std::string& Outcome() {
  static std::string outcome;
  return outcome;
}

// The outcome of a message: its first line, digits and quoted text removed, so that the same
// error at another place or with another value is not new.
void SetOutcome(const std::string& message) {
  std::string o;
  bool quoted = false;
  for (char c : message.substr(0, message.find('\n'))) {
    if (c == '\'') quoted = !quoted;
    if (!quoted && !std::isdigit(static_cast<unsigned char>(c))) o += c;
    if (o.size() >= 120) break;
  }
  // Strip the location: everything up to the first ": " after a "::" pattern of digits.
  const size_t at = o.find(":: ");
  Outcome() = at == std::string::npos ? o : o.substr(at + 3);
}

// A finding: report it like a crash so that either driver stops and keeps the input.
[[noreturn]] void Finding(const char* target, const std::string& what) {
  std::fprintf(stderr, "\n==sepsim-fuzz== %s: %s\n", target, what.c_str());
  std::fflush(stderr);
  std::abort();
}

// Every line of an error about a file must say where: "file:LINE:COLUMN: " (or "file:LINE: "
// for a row of a data file) or the command-line override it came from.
// Scanned by hand: std::regex matches recursively, one stack frame per character, and a
// message of a few ten thousand characters (a mutated file that quotes a long line)
// overflowed the stack.
bool LineLocated(const std::string& line) {
  if (line.rfind("--set ", 0) == 0 || line.rfind("--vary ", 0) == 0) return true;
  auto digits = [&](size_t i) {  // end of a run of digits at i (i when none)
    while (i < line.size() && line[i] >= '0' && line[i] <= '9') ++i;
    return i;
  };
  for (size_t p = line.find(':'); p != std::string::npos; p = line.find(':', p + 1)) {
    size_t e = digits(p + 1);
    if (e == p + 1) continue;
    if (e < line.size() && line[e] == ':' && digits(e + 1) > e + 1) e = digits(e + 1);
    if (line.compare(e, 2, ": ") == 0) return true;
  }
  return false;
}

bool Located(const std::string& message) {
  std::istringstream lines(message);
  std::string line;
  bool any = false;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    any = true;
    if (!LineLocated(line)) return false;
  }
  return any;
}

void Rejected(const char* target, const std::string& message, Counts* counts) {
  if (!Located(message)) Finding(target, "an error without a location:\n" + message);
  ++counts->rejected;
  SetOutcome(message);
}

// A LoadError is located diagnostic by diagnostic (a message may quote a line break).
void Rejected(const char* target, const io::LoadError& e, Counts* counts) {
  for (const io::Diagnostic& d : e.diagnostics()) {
    if (d.line <= 0 && d.location.rfind("--set ", 0) != 0)
      Finding(target, "an error without a location:\n" + d.ToString());
  }
  ++counts->rejected;
  SetOutcome(e.what());
}

std::string SourceDir() { return SEPSIM_SOURCE_DIR; }

// A copy of the project's problems/ and data/ folders made of symbolic links (real
// folders, linked files) in a private temporary folder, so that a target can put its input
// where a shipped study or data file lives — the files it names resolve as they would —
// without touching the source tree. shared/ beside it links the reference data.
const fs::path& Mirror() {
  static const fs::path root = [] {
    const fs::path r = fs::temp_directory_path() / ("sepsim_fuzz_" + std::to_string(::getpid()));
    fs::remove_all(r);
    fs::create_directories(r / "sepsim");
    std::error_code ec;
    fs::create_directory_symlink(fs::absolute(fs::path(SourceDir()) / ".." / "shared"), r / "shared", ec);
    for (const char* top : {"problems", "data"}) {
      const fs::path from = fs::path(SourceDir()) / top;
      for (auto it = fs::recursive_directory_iterator(from); it != fs::recursive_directory_iterator(); ++it) {
        const fs::path to = r / "sepsim" / top / fs::relative(it->path(), from);
        if (it->is_directory()) {
          fs::create_directories(to);
        } else {
          fs::create_directories(to.parent_path());
          fs::create_symlink(fs::absolute(it->path()), to);
        }
      }
    }
    std::atexit([] { std::error_code e; fs::remove_all(fs::temp_directory_path() / ("sepsim_fuzz_" + std::to_string(::getpid())), e); });
    return r / "sepsim";
  }();
  return root;
}

// Puts `text` at `relative` in the mirror as a regular file (replacing the link there).
std::string PlaceInMirror(const std::string& relative, const std::string& text) {
  const fs::path path = Mirror() / relative;
  std::error_code ec;
  fs::remove(path, ec);
  std::ofstream(path, std::ios::binary) << text;
  return path.string();
}

// Runs the problem for at most 0.2 s of simulated time and 2,000 steps, with at most 20
// output samples: every accepted input is flown, and none takes long.
void RunBounded(sim::Problem problem, const sim::Parameters<double>& parameters, Counts* counts) {
  const double span = problem.stop_time - problem.start_time;
  problem.stop_time = problem.start_time + std::min(span, 0.2);
  problem.integrator.max_steps = std::min(problem.integrator.max_steps, 2000L);
  problem.output.interval = std::max(problem.output.interval, (problem.stop_time - problem.start_time) / 20);
  try {
    const sim::Model<double> model = sim::BuildModel(problem, parameters);
    const sim::SimulationResult<double> result = sim::Simulate(model);
    // The run's outputs as `sepsim run` makes them (the UTF-8 of names, non-finite values).
    std::ostringstream csv;
    io::WriteTimeHistoryCsv(result.trajectory, model.output_units, csv);
    (void)io::RunSummary(model, result, "fuzz").dump();
    ++counts->accepted;
    Outcome() = result.ok() ? "accepted" : "accepted, run failed";
  } catch (const std::exception& e) {
    ++counts->model_errors;
    SetOutcome(std::string("model: ") + e.what());
  }
}

// ---------------------------------------------------------------- the targets

void Scenario(const std::string& input, Counts* counts) {
  // Named as if in problems/, so that the files a shipped scenario names resolve.
  const std::string file = (fs::path(SourceDir()) / "problems" / "fuzz.yaml").string();
  sim::Problem problem;
  try {
    problem = io::LoadScenarioFromString(input, file);
  } catch (const io::LoadError& e) {
    return Rejected("scenario", e, counts);
  } catch (const std::exception& e) {
    return Rejected("scenario", e.what(), counts);
  }
  RunBounded(problem, {}, counts);
}

// The base scenario of the command-line grammars.
const std::string& BaseScenarioFile() {
  static const std::string f = (fs::path(SourceDir()) / "problems" / "examples" / "simple_hinge.yaml").string();
  return f;
}
const std::string& BaseScenarioText() {
  static const std::string text = [] {
    std::ifstream in(BaseScenarioFile());
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }();
  return text;
}

std::vector<std::string> Lines(const std::string& input, size_t max_lines) {
  std::vector<std::string> lines;
  std::istringstream in(input);
  std::string line;
  while (lines.size() < max_lines && std::getline(in, line)) lines.push_back(line);
  return lines;
}

// --set PATH=VALUE: each line of the input is one assignment on the base scenario.
void Set(const std::string& input, Counts* counts) {
  sim::Problem problem;
  try {
    problem = io::LoadScenarioFromString(BaseScenarioText(), BaseScenarioFile(), Lines(input, 8));
  } catch (const io::LoadError& e) {
    return Rejected("set", e, counts);
  } catch (const std::exception& e) {
    return Rejected("set", e.what(), counts);
  }
  RunBounded(problem, {}, counts);
}

// --vary PATH=START:STOP:STEP: each line is one axis on the base scenario; the first run of
// the grid is flown.
void Vary(const std::string& input, Counts* counts) {
  static const sim::Problem base = io::LoadScenario(BaseScenarioFile());
  static const io::PathLookup lookup = io::ScenarioPathLookup(BaseScenarioFile(), {}, base);
  std::vector<optimize::SweepAxis> axes;
  for (const std::string& line : Lines(input, 4)) {
    std::string error;
    std::optional<optimize::SweepAxis> axis = optimize::ParseSweepAxis(line, lookup, &error);
    if (!axis) {
      // The command prints "--vary TEXT: error": the grammar's errors say what, not where.
      if (error.empty()) Finding("vary", "a refused axis without a message: " + line);
      ++counts->rejected;
      SetOutcome(error);
      return;
    }
    axes.push_back(*axis);
  }
  if (axes.empty()) return;
  sim::Parameters<double> parameters;
  for (const optimize::SweepAxis& a : axes) {
    if (a.values.empty()) Finding("vary", "an accepted axis without values: " + a.path);
    for (const std::string& p : a.paths) parameters.Set(p, a.values.front() * a.si_per_unit);
  }
  RunBounded(base, parameters, counts);
}

// Unit strings: the input as a quantity of several dimensions; a mass is flown as the
// auxiliary's mass.
void Units(const std::string& input, Counts* counts) {
  const std::string text = input.substr(0, input.find('\n'));
  std::string error;
  const std::optional<io::Quantity> any = io::ParseAnyQuantity(text, &error);
  for (const io::Dimension& d : {io::dim::kMass, io::dim::kLength, io::dim::kAngle, io::dim::kTime,
                                 io::dim::kInertia, io::dim::kAngularRate, io::dim::kDimensionless}) {
    const io::QuantityResult r = io::ParseQuantity(text, d);
    (void)r;
  }
  std::string unit_error;
  (void)io::ParseUnit(text, &unit_error);
  if (!any) {
    if (error.empty()) Finding("units", "a refused quantity without a message: " + text);
    ++counts->rejected;
    SetOutcome(error);
    return;
  }
  if (any->dimension == io::dim::kMass) {
    try {
      const sim::Problem problem =
          io::LoadScenarioFromString(BaseScenarioText(), BaseScenarioFile(), {"bodies.aux.mass=" + text});
      RunBounded(problem, {}, counts);
    } catch (const std::exception& e) {
      Rejected("units", e.what(), counts);
    }
    return;
  }
  ++counts->accepted;
  Outcome() = "accepted " + io::DimensionName(any->dimension);
}

// Our table format, as the interference table of the staging case: read, then looked up
// inside, on and beyond every axis, under the file's out-of-range policy.
void Table(const std::string& input, Counts* counts) {
  const std::string file = (fs::path(SourceDir()) / "data" / "aero" / "fuzz_table.yaml").string();
  sim::TableSet set;
  try {
    set = io::ReadAeroTableString(input, file);
  } catch (const std::exception& e) {
    return Rejected("table", e.what(), counts);
  }
  std::vector<double> x(set.axes.size());
  for (const double where : {-1.0, 0.0, 0.5, 1.0, 2.0}) {
    for (size_t k = 0; k < set.axes.size(); ++k) {
      const std::vector<double>& b = set.axes[k].breakpoints;
      x[k] = b.front() + where * (b.back() - b.front()) + (where < 0 ? -1.0 : where > 1 ? 1.0 : 0.0);
    }
    for (const sim::TableSet::Output& o : set.outputs) {
      double y = 0.0;
      (void)o.table.Evaluate(x.data(), &y);
    }
  }
  ++counts->accepted;
  Outcome() = "accepted";
}

// DAVE-ML: read, then the model's program run once on its default inputs.
void Daveml(const std::string& input, Counts* counts) {
  const std::string file = (fs::path(SourceDir()) / "data" / "aero" / "fuzz.dml").string();
  sim::DavemlModel model;
  try {
    model = io::ReadDavemlString(input, file);
  } catch (const std::exception& e) {
    return Rejected("daveml", e.what(), counts);
  }
  sim::DavemlWorkspace<double> ws(model);
  const sim::DavemlStatus status = model.Evaluate(&ws);
  ++counts->accepted;
  Outcome() = status.ok ? "accepted" : "accepted, evaluation failed";
}

// Monte Carlo study, placed where the shipped ones are; sample 0 is drawn and flown. The
// study's nominal run (its figures are checked against it) is bounded by max_steps.
void MonteCarlo(const std::string& input, Counts* counts) {
  const std::string file = PlaceInMirror("problems/examples/fuzz_montecarlo.yaml", input);
  optimize::Study study;
  try {
    optimize::StudyOptions options;
    options.extra_overrides = {"integrator.max_steps=2000"};
    study = optimize::LoadStudy(file, options);
  } catch (const io::LoadError& e) {
    return Rejected("montecarlo", e, counts);
  } catch (const std::exception& e) {
    return Rejected("montecarlo", e.what(), counts);
  }
  try {
    RunBounded(study.problem, optimize::SampleParameters(study, 0), counts);
  } catch (const std::exception& e) {
    ++counts->model_errors;
    SetOutcome(std::string("sample: ") + e.what());
  }
}

// Design study, placed beside design_hinge.yaml; the scenario is flown at the nominal design.
void Design(const std::string& input, Counts* counts) {
  const std::string file = (Mirror() / "problems" / "examples" / "fuzz_design.yaml").string();
  optimize::DesignStudy study;
  try {
    study = optimize::LoadDesignStudyFromString(input, file, {"integrator.max_steps=2000"});
  } catch (const io::LoadError& e) {
    return Rejected("design", e, counts);
  } catch (const std::exception& e) {
    return Rejected("design", e.what(), counts);
  }
  RunBounded(study.problem, {}, counts);
}

// Calibration study, placed beside the shipped ones in data/calibration; with its data
// files read, each captive data set's scenario is flown.
void CalibrationStudyAt(const char* target, const std::string& file, Counts* counts) {
  optimize::StudyFile s;
  optimize::CalibrationStudy study;
  try {
    s = optimize::ReadStudyFile(file);
    study = optimize::LoadStudy(s);
  } catch (const std::exception& e) {
    return Rejected(target, e.what(), counts);
  }
  if (study.captive.empty()) {
    ++counts->accepted;
    Outcome() = "accepted";
    return;
  }
  // Every captive data set is flown; the input counts once, as its first run came out.
  Counts runs;
  std::string first;
  for (const optimize::CaptiveTrajectoryData& d : study.captive) {
    RunBounded(d.problem, {}, &runs);
    if (first.empty()) first = Outcome();
  }
  Outcome() = first;
  if (runs.model_errors) ++counts->model_errors;
  else ++counts->accepted;
}

void Calibration(const std::string& input, Counts* counts) {
  CalibrationStudyAt("calibration", PlaceInMirror("data/calibration/fuzz_calibration.yaml", input), counts);
}

// The CSV data files: the captive trajectory of the shipped captive study replaced by the
// input, read on its own and through the study.
void Csv(const std::string& input, Counts* counts) {
  const std::string csv = PlaceInMirror("data/calibration/captive_aux_separation.csv", input);
  try {
    (void)io::ReadMeasurementTable(csv);
  } catch (const std::exception& e) {
    Rejected("csv", e.what(), counts);
  }
  CalibrationStudyAt("csv", (Mirror() / "data" / "calibration" / "captive_study.yaml").string(), counts);
}

}  // namespace

const std::vector<Target>& Targets() {
  static const std::vector<Target> targets = {
      {"scenario", "scenario", &Scenario},       {"set", "set", &Set},
      {"vary", "vary", &Vary},                   {"units", "units", &Units},
      {"table", "table", &Table},                {"daveml", "daveml", &Daveml},
      {"montecarlo", "montecarlo", &MonteCarlo}, {"design", "design", &Design},
      {"calibration", "calibration", &Calibration}, {"csv", "csv", &Csv},
  };
  return targets;
}

const Target* FindTarget(const std::string& name) {
  for (const Target& t : Targets())
    if (name == t.name) return &t;
  return nullptr;
}

const std::string& LastOutcome() { return Outcome(); }

}  // namespace sepsim::fuzz
