#include "cli/calibrate_command.h"

#include <iostream>
#include <string>

#include "optimize/calibrate.h"
#include "optimize/calibration_outputs.h"
#include "optimize/calibration_study.h"
#include "sim/core/cancel.h"

namespace sepsim::cli {
int CalibrateCommand(const CalibrateOptions& opt) {
  optimize::StudyFile s;
  optimize::CalibrationStudy study;
  try {
    s = optimize::ReadStudyFile(opt.study);
    study = optimize::LoadStudy(s);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  optimize::CalibrationResult r;
  const auto interrupted = [] {
    if (!sim::CancelRequested()) return false;
    std::cerr << "sepsim calibrate: interrupted; no outputs written\n";
    return true;
  };
  try {
    r = optimize::Calibrate(study);
  } catch (const std::invalid_argument& e) {
    if (interrupted()) return 130;
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    if (interrupted()) return 130;
    std::cerr << "sepsim calibrate: " << e.what() << "\n";
    return 1;
  }
  if (interrupted()) return 130;
  try {
    const optimize::CalibrationOutputs outputs = optimize::WriteCalibrationOutputs(s, study, r, opt.out_dir);
    for (const std::string& t : outputs.tables) std::cout << "wrote " << t << "\n";
    std::cout << outputs.report << "outputs in " << opt.out_dir << "\n";
  } catch (const std::exception& e) {
    std::cerr << "sepsim calibrate: writing the outputs: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace sepsim::cli
