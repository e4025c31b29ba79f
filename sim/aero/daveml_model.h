// Evaluation model of an AIAA S-119 (DAVE-ML 2.0) function file, over T = double or Jet8.
//
// A DAVE-ML file defines variables (variableDef): inputs (isInput), constants
// (initialValue), MathML calculations, and outputs of functions (gridded or ungridded
// tables of other variables). io/daveml_reader.h parses the XML into this model; here the
// definitions become ONE flat program: each variable's calculation or function is a block
// of instructions on numbered slots (slot v = variable v, then temporaries), and the blocks
// are concatenated in topological order of their dependencies (a cycle is an error). An
// evaluation is one pass over the instructions on a preallocated slot vector
// (DavemlWorkspace<T>, one per thread) — no allocation per evaluation.
//
// Semantics (DAVE-ML 2.0 reference, https://daveml.org):
//   * An input keeps the value the caller wrote, or its initialValue (else 0);
//     minValue/maxValue clamp a variable after it is set or computed (e.g. the HL-20
//     trueAirspeed minValue = 0.5 f_s).
//   * Functions: each independentVarRef clamps its variable to [min, max] (defaulting to
//     the breakpoint range) unless extrapolate="min|max|both" allows linear extrapolation
//     of the end cell on that side; interpolate="linear" (default) or "cubicSpline" (all
//     axes; our C¹ cubic Hermite, table.h), "floor", "ceiling", "discrete" (nearest) snap
//     the input to a breakpoint. Gridded values: last breakpoint set varies fastest.
//   * Ungridded tables: NEAREST data point (each coordinate scaled by its data range);
//     piecewise constant, zero derivative. Linear-on-simplex is not implemented.
//   * MathML: plus, minus (unary/binary), times, divide, power, sin, cos, tan, arcsin,
//     arccos, arctan, csymbol atan2, abs, exp, ln, log (base 10, or <logbase>), root/sqrt,
//     floor, ceiling, max, min, piecewise/piece/otherwise, lt, leq, gt, geq, eq, neq, and,
//     or, not, xor; constants pi, exponentiale, true, false. Relations and logic give 1/0;
//     a piecewise with no true piece and no otherwise is NaN. All branches of a piecewise
//     are evaluated (flattened), the selected one is copied.
//   * Autodiff: comparisons, cell lookup and clamps read values only (ValueOf); sqrt and
//     power(x, 0.5) use SafeSqrt (derivative 0 instead of ∞ at 0); power with a constant
//     integer exponent is repeated multiplication (finite derivative at 0).
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "sim/aero/table.h"
#include "sim/core/default_scalars.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

enum class DavemlOp : unsigned char {
  kConst, kCopy, kPlus, kMinus, kNeg, kTimes, kDivide, kPow, kPowConst,
  kSin, kCos, kTan, kAsin, kAcos, kAtan, kAtan2, kAbs, kExp, kLn, kLog10, kSqrt,
  kFloor, kCeil, kMax, kMin, kLt, kLeq, kGt, kGeq, kEq, kNeq, kAnd, kOr, kNot, kXor,
  kPiecewise, kFunction, kLimit,
  kBank,  ///< several gridded functions on the same axis lookups at once (Specialized)
  // Specialized only: two-argument sum and product without the argument loop, and
  // a0 + a1·a2 (a product feeding one sum, rounded as the two instructions were).
  kAdd2, kMul2, kMulAdd,
  kMulAddBatch  ///< independent kMulAdds in one loop: args (dst, a0, a1, a2) per entry
};

/// One instruction: slots[dst] = op(slots[args[arg0 … arg0 + nargs)]).
struct DavemlInstruction {
  DavemlOp op = DavemlOp::kConst;
  int dst = 0;
  int arg0 = 0;        ///< first argument in DavemlModel::args
  int nargs = 0;
  double k = 0.0;      ///< kConst value, kPowConst exponent; kPiecewise: 1 if it has otherwise
  double lo = 0.0, hi = 0.0;  ///< kLimit bounds (±inf when absent)
  int function = -1;   ///< kFunction: index into functions; kBank: index into banks
};

struct DavemlVariable {
  std::string var_id;       ///< varID (unique)
  std::string name;         ///< name attribute (AIAA standard name when isStdAIAA)
  std::string units;        ///< e.g. "deg", "f_s", "nd"
  std::string description;
  bool is_input = false;
  bool is_output = false;
  bool is_std_aiaa = false;
  std::optional<double> initial_value;
  std::optional<double> min_value, max_value;
  int source_line = 0;      ///< line of the variableDef (for messages)
};

/// A block of the program: the definition of one variable (its calculation or function).
struct DavemlBlock {
  int variable = -1;                 ///< the variable it defines
  std::vector<DavemlInstruction> code;
  std::vector<int> reads;            ///< variables read (dependencies)
  std::string what;                  ///< "calculation of X" / "function F" (messages)
};

struct DavemlFunction {
  std::string name;
  int output = -1;                   ///< dependent variable slot
  struct Input {
    int variable = -1;
    double lo = 0.0, hi = 0.0;       ///< clamp range of the input (±inf: extrapolate)
    enum class Snap { kNone, kFloor, kCeiling, kNearest } snap = Snap::kNone;
    /// Gridded: the shared axis lookup this input uses (Finalize): inputs of equal
    /// variable, clamp range, snap, breakpoints, extrapolation and interpolation share
    /// one, located once per evaluation.
    int axis_key = -1;
  };
  std::vector<Input> inputs;
  bool gridded = true;
  bool keyed = false;                ///< gridded with every input's axis_key set (Finalize)
  GriddedTable table;                ///< gridded: axes in input order
  /// Ungridded: points (row-major, one row of inputs.size() coordinates) and values.
  std::vector<double> points, point_values, point_scale;
};

/// Gridded functions that share every axis lookup (same inputs, breakpoints, clamps and
/// interpolation), evaluated together: the weights once, then one pass over the node box
/// with the functions' values interleaved (values[node · outputs.size() + j]), each sum in
/// the order GriddedTable::Combine uses — the same result to the bit.
struct DavemlBank {
  int function = -1;          ///< a member, whose inputs and axes the lookups use
  std::vector<int> outputs;   ///< output slot of each member
  std::vector<double> values; ///< node-major, member-minor
  /// Empty, or per member a slot its sum is added to (s[out] = s[addend] + Σ, a slot that
  /// holds 0 for members without one): Collapse chains the banks of a sum this way, so a
  /// sum over several banks needs no separate additions (the same result to the bit as
  /// adding the banks' outputs afterwards, in chain order).
  std::vector<int> addends;
  /// The outputs are the consecutive slots first_output … first_output + m − 1
  /// (Specialized's last step places every bank so; EvaluateBank stores them in one sweep).
  int first_output = -1;
};

/// What DavemlModel::Specialized did (counts before → after).
struct DavemlSpecialization {
  int instructions_before = 0, instructions_after = 0;
  int functions_before = 0, functions_after = 0;  ///< function evaluations per run
  int folded_functions = 0;   ///< constant: evaluated once at specialisation
  int sliced_functions = 0;   ///< lost their constant axes (a lower-dimensional table)
  int banks = 0, banked_functions = 0;
  int copies_removed = 0, products_fused = 0;
  int batches = 0;  ///< kMulAddBatch instructions (independent fused sums run as one)
  int collapsed = 0;  ///< instructions absorbed into polynomials of bank outputs (Collapse)
};

/// One signal of a check case (checkInputs / checkOutputs / internalValues).
struct DavemlCheckSignal {
  std::string name;     ///< signalName or varID as written in the file
  bool is_var_id = false;  ///< given as <varID> (else <signalName>: a variable's name)
  std::string units;
  double value = 0.0;
  std::optional<double> tolerance;  ///< absolute (<tol>)
};

struct DavemlCheckCase {
  std::string name;
  std::vector<DavemlCheckSignal> inputs, outputs, internals;
};

/// Status of an evaluation: ok, or the first failing function and why.
struct DavemlStatus {
  bool ok = true;
  std::string message;
};

class DavemlModel;

/// Per-thread values of every slot, initialised from the model's initial values.
template <typename T>
struct DavemlWorkspace {
  DavemlWorkspace() = default;
  explicit DavemlWorkspace(const DavemlModel& model);
  std::vector<T> slots;
  /// Per axis key: its weights and the evaluation (stamp) that located them.
  std::vector<TableAxisWeights<T>> axis_weights;
  std::vector<unsigned> axis_stamp;
  unsigned stamp = 0;
  std::vector<T> bank_sums;  ///< the largest bank's sums (kBank)
};

/// A parsed, flattened and sorted DAVE-ML model (constant; evaluate with a workspace).
class DavemlModel {
 public:
  std::string file;        ///< where it came from (messages)
  std::string name;        ///< fileHeader name
  std::string file_version;
  std::string description;
  std::vector<DavemlVariable> variables;
  std::vector<DavemlFunction> functions;
  std::vector<DavemlBlock> blocks;    ///< as parsed; Finalize() flattens them into program
  std::vector<int> args;              ///< argument slots of all instructions
  std::vector<DavemlInstruction> program;
  std::vector<DavemlCheckCase> check_cases;
  int num_slots = 0;                  ///< variables + temporaries
  int num_axis_keys = 0;              ///< distinct gridded-function axis lookups (Finalize)
  std::vector<DavemlBank> banks;      ///< Specialized: functions evaluated together
  int max_bank_size = 0;
  /// Specialized: every slot's value before an evaluation (the folded constants); empty:
  /// the variables' initial values.
  std::vector<double> initial_slots;
  DavemlSpecialization specialization;  ///< Specialized: what it did

  /// Index of a variable by varID, else by name; −1 if absent.
  int FindVariable(const std::string& id_or_name) const;
  /// Index of a variable by name, else by varID; −1 if absent.
  int FindVariableByName(const std::string& name_or_id) const;
  /// A new temporary slot.
  int NewTemp() { return num_slots++; }
  /// Sort the blocks topologically, add the min/max limits and build `program`.
  /// @throws std::invalid_argument on a cycle or a variable defined twice (names them)
  void Finalize();

  /// A copy that computes the same values of `needed` slots faster when only the input
  /// variables `varying` change between evaluations (a body's bound inputs) and every
  /// other input keeps its initial value, or the value given in `constants` (slot, value):
  ///  * everything that depends on constants only is evaluated once (folded);
  ///  * a gridded function with constant inputs becomes the table of its other inputs,
  ///    interpolated along the constant axes once (exact: the interpolation is a tensor
  ///    product, linear in the values — e.g. the HL-20's flap tables of (deflection,
  ///    Mach) at a fixed flap become tables of Mach);
  ///  * what `needed` does not depend on is dropped;
  ///  * gridded functions on the same axis lookups form banks (DavemlBank);
  ///  * copies are read through, a product read once by a sum is fused with it (kMulAdd),
  ///    two-argument sums and products skip the argument loop; the program is ordered by
  ///    dependency level and the independent kMulAdds of a level run as one batch.
  ///  * sums of polynomials in one variable whose coefficients are bank outputs become one
  ///    polynomial whose coefficients are new bank outputs (Collapse); a coefficient that
  ///    is a sum over several banks is formed inside them (DavemlBank::addends);
  ///  * each bank's outputs sit in consecutive slots (PlaceBankOutputs).
  /// Evaluate on the copy gives the needed slots of Evaluate on the original to rounding
  /// (sums formed in another order: ≈ 1e-16 of the HL-20 coefficients). The original is
  /// unchanged; when the model cannot be evaluated at its initial values the copy is not
  /// specialised.
  DavemlModel Specialized(const std::vector<int>& varying,
                          const std::vector<std::pair<int, double>>& constants,
                          const std::vector<int>& needed) const;

  /// Run the program on ws (inputs already written into ws->slots[variable]).
  /// @tparam T double or Jet8
  template <typename T>
  DavemlStatus Evaluate(DavemlWorkspace<T>* ws) const;

 private:
  template <typename T>
  DavemlStatus EvaluateFunction(const DavemlFunction& f, DavemlWorkspace<T>* ws) const;
  /// Keyed gridded f: its inputs' shared lookups, made now if this evaluation has not yet.
  template <typename T>
  DavemlStatus LocateKeyed(const DavemlFunction& f, DavemlWorkspace<T>* ws,
                           const TableAxisWeights<T>** weights) const;
  template <typename T>
  DavemlStatus EvaluateBank(const DavemlBank& bank, DavemlWorkspace<T>* ws) const;
  void AssignAxisKeys();
  /// Specialized's last pass: copies read through, products fused into sums, binary ops.
  static void Peephole(DavemlModel* s, const std::vector<int>& needed,
                       const std::vector<char>& varying);
  /// Peephole's step before Schedule: sums of polynomials in one variable whose
  /// coefficients are bank outputs become one polynomial with new bank outputs.
  static void Collapse(DavemlModel* s, const std::vector<int>& needed,
                       const std::vector<char>& varying);
  /// Peephole's step after Collapse: the program ordered by dependency level, kMulAdd
  /// batches.
  static void Schedule(DavemlModel* s);
  /// Peephole's last step: each bank's outputs in consecutive slots (first_output).
  static void PlaceBankOutputs(DavemlModel* s);
};

#define SEPSIM_DECLARE_DAVEML_EVAL(T)   \
  extern template struct DavemlWorkspace<T>; \
  extern template DavemlStatus DavemlModel::Evaluate(DavemlWorkspace<T>*) const;
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_DAVEML_EVAL)
#undef SEPSIM_DECLARE_DAVEML_EVAL

/// Result of one compared signal of a check case.
struct DavemlCheckLine {
  std::string signal;
  double expected = 0.0, actual = 0.0, tolerance = 0.0;
  bool pass = true;
  bool internal = false;  ///< an internalValues entry (informative, not a pass criterion)
};
struct DavemlCheckCaseResult {
  std::string name;
  bool pass = true;
  std::string error;      ///< unknown signal names, evaluation errors
  std::vector<DavemlCheckLine> lines;
};

/// Run every staticShot of the model with double. checkOutputs are compared at their
/// <tol> (absolute; `default_tolerance` when a signal has none); internalValues are
/// compared at `default_tolerance` too but are reported only (the HL-20 file says its
/// internal dumps came from another tool and differ slightly).
std::vector<DavemlCheckCaseResult> RunDavemlCheckCases(const DavemlModel& model,
                                                       double default_tolerance = 1e-6);

}  // namespace sepsim::sim
