// DAVE-ML (AIAA S-119, DAVEfunc 2.0) reader: XML → sim::DavemlModel.
//
// Parses with pugixml: fileHeader (name, fileVersion, description), variableDef (varID,
// name, units, initialValue, minValue, maxValue, isInput, isOutput, isStdAIAA, MathML
// calculation), breakpointDef, griddedTableDef, ungriddedTableDef, function (with
// independentVarRef / dependentVarRef and a functionDefn holding a table definition, a
// table reference or an inline table; or the simple independentVarPts / dependentVarPts
// form), and checkData (staticShot: checkInputs, checkOutputs with tol, internalValues).
// The MathML subset and the evaluation semantics are documented in
// sim/aero/daveml_model.h. Elements not needed for evaluation (provenance, references,
// modification records) are skipped; an unknown MathML element is an error.
//
// Every error names the file, the 1-based line (from pugixml's byte offset) and the
// element: "HL20_aero.dml:8262: function 'X': unknown breakpoint set 'Y'".
#pragma once

#include <stdexcept>
#include <string>

#include "sim/aero/daveml_model.h"

namespace sepsim::io {

class DavemlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Read and flatten a DAVE-ML file. @throws DavemlError ("file:line: message")
sim::DavemlModel ReadDavemlFile(const std::string& path);

/// The same from text; `file_name` is used in messages. @throws DavemlError
sim::DavemlModel ReadDavemlString(const std::string& xml, const std::string& file_name);

}  // namespace sepsim::io
