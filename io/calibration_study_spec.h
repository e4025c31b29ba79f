// Calibration study specs: the plain data of a calibration study file (`sepsim calibrate`,
// `sepsim synth`; format: optimize/STUDY.md), read by io/calibration_study_reader.h and run
// by optimize/calibrate.h. Values are SI (radians) unless a field says otherwise.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/study_specs.h"
#include "sim/problem/problem.h"

namespace sepsim::io {

/// A Gaussian prior on an unknown, added as the residual (x − value)/sigma.
struct Prior {
  double value = 0.0;  ///< [SI]
  double sigma = 1.0;  ///< [SI] > 0
};

/// An unknown of the calibration: any numeric input by dotted path.
struct Unknown {
  std::string path;                   ///< e.g. "bodies.aux1.aero.coefficients.CD"
  double initial = 0.0;               ///< [SI] start value of the solver
  std::optional<double> lower, upper; ///< [SI] bounds
  std::optional<Prior> prior;
  std::string origin;                 ///< where it was declared ("study.yaml:12"), for messages
  /// Scenario key: the unknown is read only by the data sets of that scenario (e.g. the
  /// auxiliary's mass, which differs between two scenarios whose bodies share a name);
  /// empty: by every data set whose scenario reads the path (one value for all of them).
  std::string scenario;
};

/// Robust loss of a data set; the scale is in units of the normalized residual (σ).
struct RobustLoss {
  enum class Kind { kNone, kHuber, kCauchy } kind = Kind::kNone;
  double scale = 1.0;  ///< [σ] Huber: quadratic below, linear above; Cauchy: ρ = a² log(1 + s/a²)
};

/// A channel used from a data file and its measurement standard deviation.
struct ChannelSigma {
  std::string name;    ///< column name = simulator channel name (captive) or increment name
  double sigma = 1.0;  ///< [SI unit of the channel; rad for angles] > 0
};

/// One entry of the `data` list; its file is read by optimize::LoadStudy.
struct DataSetSpec {
  std::string name;
  bool captive = true;           ///< type: captive | traverse
  std::string scenario;          ///< key into CalibrationStudySpec::scenarios
  std::string file;              ///< resolved data file
  std::vector<ChannelSigma> channels;
  std::vector<std::string> placement;  ///< traverse: placement columns
  std::string body, entry;             ///< traverse: interference entry
  SourceLocation entry_at;             ///< traverse: the `entry` key's value
  RobustLoss loss;
  std::string origin;            ///< "study.yaml:line:col"
  /// Where the study names the data file, each channel and each placement column
  /// ("study.yaml:line:col"), for the errors about the file: it does not open, a column
  /// is not in its header.
  std::string file_origin;
  std::vector<std::string> channel_origins;    ///< parallel to channels
  std::vector<std::string> placement_origins;  ///< parallel to placement
};

/// The `solver` section as written: only what the file sets (the rest keeps the solver's
/// defaults, optimize::SolverSettings).
struct CalibrationSolverSpec {
  enum class Strategy { kLevenbergMarquardt, kDogleg };
  std::optional<Strategy> strategy;
  std::optional<int> max_iterations;
  std::optional<double> function_tolerance;   ///< [-]
  std::optional<double> gradient_tolerance;   ///< [-]
  std::optional<double> parameter_tolerance;  ///< [-]
  std::optional<double> rank_tolerance;       ///< [-]
  /// `derivatives`: true for central_difference, false for jet.
  std::optional<bool> central_differences;
  std::optional<bool> log_progress;
};

struct SynthCaptive {
  double start = 0.0, stop = 0.0, step = 0.0;  ///< [s] sample times start, start+step, … ≤ stop
};
struct SynthTraverse {
  std::vector<std::map<std::string, double>> points;  ///< SI (rad); the grid's product
};
/// The `synth` section: how `sepsim synth` makes synthetic data.
struct SynthSpec {
  bool present = false;
  uint64_t seed = 1;
  std::map<std::string, double> truth;  ///< path → SI value (the rest: scenario values)
  std::map<std::string, SynthCaptive> captive;    ///< by data set name
  std::map<std::string, SynthTraverse> traverse;  ///< by data set name
};

/// A calibration study file, read by ReadCalibrationStudy (io/calibration_study_reader.h).
struct CalibrationStudySpec {
  std::string file;
  std::string name;
  std::map<std::string, std::string> scenario_files;  ///< key → resolved scenario file
  std::map<std::string, sim::Problem> scenarios;      ///< key → loaded scenario
  std::vector<Unknown> unknowns;
  std::vector<DataSetSpec> data;
  CalibrationSolverSpec solver;
  SynthSpec synth;
};

}  // namespace sepsim::io
