// `sepsim calibrate STUDY.yaml --out DIR` and `sepsim synth STUDY.yaml [--out DIR]`.
#pragma once

#include <string>

namespace sepsim::cli {

struct CalibrateOptions {
  std::string study;
  std::string out_dir = "out/calibrate";
};
/// Writes DIR/estimates.csv, DIR/covariance.csv (when the covariance exists), DIR/fit.json,
/// DIR/overrides.txt, DIR/report.txt and a calibrated copy of each interference table whose
/// values were unknowns. Exit status: 0 solved (covariance or not), 1 solver or simulation
/// failure, 2 invalid study or data (message names file and line).
int CalibrateCommand(const CalibrateOptions& options);

}  // namespace sepsim::cli
