// The reader of calibration study files (`sepsim calibrate`, `sepsim synth`; format:
// optimize/STUDY.md): which scenarios, which unknowns (dotted paths, `[*]` expands to every
// index), which data sets (captive trajectories and traverses, CSV), the solver settings,
// and optionally how to make synthetic data (truth values, seeded noise, sample times and
// traverse grids), as the plain io::CalibrationStudySpec (io/calibration_study_spec.h).
// The data files themselves are read by optimize::LoadStudy, which also checks what only
// the study's code knows (that a traverse's interference entry makes a model).
#pragma once

#include <string>

#include "io/calibration_study_spec.h"
#include "io/yaml_reader.h"

namespace sepsim::io {

/// Reads a calibration study file and loads its scenarios (not the data files). Errors are
/// collected in *context (created for `path`) and left there for the caller's checks,
/// except those after which nothing can be read (the file does not open, is not UTF-8 or
/// not YAML, is not a map), which are thrown.
/// @throws LoadError ("file:line:column: message")
CalibrationStudySpec ReadCalibrationStudy(ReadContext* context, const std::string& path);

}  // namespace sepsim::io
