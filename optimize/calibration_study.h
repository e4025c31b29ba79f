// Calibration studies as optimize/ runs them: the study file read by
// io/calibration_study_reader.h into io::CalibrationStudySpec, its data files loaded
// (LoadStudy) and synthetic data made (Synthesize). Schema: optimize/STUDY.md. Errors name
// "file:line:column" (study) or "file:line" (data).
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/calibration_study_spec.h"
#include "optimize/calibrate.h"
#include "sim/problem/problem.h"

namespace sepsim::optimize {

class StudyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

using io::DataSetSpec;
using io::SynthCaptive;
using io::SynthSpec;
using io::SynthTraverse;
using StudyFile = io::CalibrationStudySpec;

/// Reads a study file and its scenarios (io/calibration_study_reader.h, not the data
/// files) and checks that each traverse's interference entry makes a model.
/// @throws io::LoadError with every error, one "file:line:column: message" per line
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
