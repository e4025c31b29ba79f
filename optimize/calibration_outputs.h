// The output folder of a calibration (`sepsim calibrate`, `sepsim.calibrate` in Python):
// estimates, covariance, fit statistics, the calibrated values as --set lines, the report,
// the calibrated interference tables and the data vs model tables (optimize/STUDY.md).
#pragma once

#include <string>
#include <vector>

#include "optimize/calibrate.h"
#include "optimize/calibration_study.h"

namespace sepsim::optimize {

struct CalibrationOutputs {
  std::vector<std::string> tables;  ///< calibrated interference table files written
  std::string report;               ///< the text of report.txt (FormatReport)
};

/// Writes into `out_dir` (created): estimates.csv, covariance.csv (when the covariance
/// exists), fit.json, overrides.txt (and per scenario covariance.KEY.csv, overrides.KEY.txt
/// when the study spans several), report.txt, BODY.ENTRY.calibrated.yaml for each
/// interference table whose values were unknowns, and fit_<data set>.csv.
/// @throws std::exception on an I/O error.
CalibrationOutputs WriteCalibrationOutputs(const StudyFile& s, const CalibrationStudy& study,
                                           const CalibrationResult& r, const std::string& out_dir);

}  // namespace sepsim::optimize
