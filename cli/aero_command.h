// `sepsim aero check FILE.dml` and `sepsim aero export FILE.dml --grid … --out TABLE.yaml`:
// a DAVE-ML model's own check cases, and the evaluation of a model on a grid into our table
// format (io/aero_table_file.h), with its provenance written in the file.
#pragma once

#include <string>
#include <vector>

namespace sepsim::cli {

struct AeroCheckOptions {
  std::string file;
  double tolerance = 1e-6;  ///< absolute, for check outputs without their own <tol>
  bool verbose = false;     ///< print every compared signal, not only failures
};
/// Prints one line per check case (PASS/FAIL) and each failing signal.
/// Exit status: 0 every case passes, 1 a case fails, 2 the file cannot be read or has none.
int AeroCheckCommand(const AeroCheckOptions& options);

struct AeroExportOptions {
  std::string file;
  /// "INPUT=START:STOP:STEP" or "INPUT=v1,v2,…", in the input's own units (DAVE-ML
  /// variable name or varID); one per table axis, first = slowest. "A+B=…": one axis that
  /// sets inputs A and B to the same value (named "A+B" in the table).
  std::vector<std::string> grids;
  /// Model outputs to tabulate (name or varID); default: the AIAA force and moment
  /// coefficients the model defines (CL, CD, CY, Cl, Cm, Cn).
  std::vector<std::string> outputs;
  /// "INPUT=VALUE" fixed inputs (e.g. flap deflections); others keep their initial values.
  std::vector<std::string> fixed;
  /// Grid axes (their INPUT as written in --grid, e.g. "DWFL+DWFR") whose effect alone is
  /// tabulated: each value is the model at the point minus the model with those axes'
  /// inputs at their values off the grid (--fix, else initial): an increment table that
  /// adds to a table exported without those axes.
  std::vector<std::string> increments;
  /// "SPAN,CHORD": model variables holding the lengths its rate derivatives are normalised
  /// by (HL-20: BSPAN,CBAR), written as the table's damping_reference.
  std::string damping_reference;
  std::string out;                     ///< table file to write
  std::string interpolation = "linear";  ///< linear | cubic (written into the table)
};
/// Exit status: 0 written, 1 an evaluation failed, 2 bad arguments or file.
int AeroExportCommand(const AeroExportOptions& options);

}  // namespace sepsim::cli
