#include "cli/synth_command.h"

#include <iostream>

#include "optimize/calibration_study.h"

namespace sepsim::cli {

int SynthCommand(const SynthOptions& opt) {
  optimize::StudyFile study;
  try {
    study = optimize::ReadStudyFile(opt.study);
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  try {
    for (const std::string& f : optimize::Synthesize(study, opt.out_dir)) std::cout << "wrote " << f << "\n";
  } catch (const optimize::StudyError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "sepsim synth: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace sepsim::cli
