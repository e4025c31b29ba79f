// Calibration study files (YAML) for `sepsim calibrate` and `sepsim synth`: which
// scenarios, which unknowns (dotted paths, `[*]` expands to every index), which data sets
// (captive trajectories and traverses, CSV), the solver settings, and optionally how to
// make synthetic data (truth values, seeded noise, sample times and traverse grids).
// Schema: optimize/STUDY.md. Errors name "file:line:column" (study) or "file:line" (data).
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "optimize/calibrate.h"
#include "sim/problem/problem.h"

namespace sepsim::optimize {

class StudyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DataSetSpec {
  std::string name;
  bool captive = true;           ///< type: captive | traverse
  std::string scenario;          ///< key into StudyFile::scenarios
  std::string file;              ///< resolved data file
  std::vector<ChannelSigma> channels;
  std::vector<std::string> placement;  ///< traverse: placement columns
  std::string body, entry;             ///< traverse: interference entry
  RobustLoss loss;
  std::string origin;            ///< "study.yaml:line:col"
  /// Where the study names the data file, each channel and each placement column
  /// ("study.yaml:line:col"), for the errors about the file: it does not open, a column
  /// is not in its header.
  std::string file_origin;
  std::vector<std::string> channel_origins;    ///< parallel to channels
  std::vector<std::string> placement_origins;  ///< parallel to placement
};

struct SynthCaptive {
  double start = 0.0, stop = 0.0, step = 0.0;  ///< [s] sample times start, start+step, … ≤ stop
};
struct SynthTraverse {
  std::vector<std::map<std::string, double>> points;  ///< SI (rad); the grid's product
};
struct SynthSpec {
  bool present = false;
  uint64_t seed = 1;
  std::map<std::string, double> truth;  ///< path → SI value (the rest: scenario values)
  std::map<std::string, SynthCaptive> captive;    ///< by data set name
  std::map<std::string, SynthTraverse> traverse;  ///< by data set name
};

struct StudyFile {
  std::string file;
  std::string name;
  std::map<std::string, std::string> scenario_files;  ///< key → resolved scenario file
  std::map<std::string, sim::Problem> scenarios;      ///< key → loaded scenario
  std::vector<Unknown> unknowns;
  std::vector<DataSetSpec> data;
  SolverSettings solver;
  SynthSpec synth;
};

/// Reads and checks a study file and its scenarios (not the data files).
/// @throws StudyError with every error, one "file:line:column: message" per line
StudyFile ReadStudyFile(const std::string& path);

/// Loads the data files into a CalibrationStudy.
/// @throws StudyError at the study's line and column when a data file does not open or lacks
/// a column the study names; std::runtime_error naming the data file and line otherwise
CalibrationStudy LoadStudy(const StudyFile& study);

/// Makes the synthetic data sets of the study's synth section: simulates (captive) or
/// evaluates (traverse) the truth, adds N(0, σ²) noise from seeded streams (optimize/random.h,
/// stream "synth/<data set>/<channel>", sample = row), and writes each data set's file
/// (in `out_dir` when not empty, else at the study's path), with '#' lines saying how.
/// @return the files written
std::vector<std::string> Synthesize(const StudyFile& study, const std::string& out_dir = "");

}  // namespace sepsim::optimize
