// `sepsim synth STUDY.yaml [--out DIR]`: synthetic data sets from the study's synth section.
#pragma once

#include <string>

namespace sepsim::cli {

struct SynthOptions {
  std::string study;
  std::string out_dir;  ///< empty: the data files named in the study
};
/// Exit status: 0 written, 2 invalid study, 1 a truth simulation failed.
int SynthCommand(const SynthOptions& options);

}  // namespace sepsim::cli
