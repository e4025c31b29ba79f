// A body's aerodynamics from a database: one of our table files (sim/aero/TABLES.md) or a
// DAVE-ML model (sim/aero/daveml_model.h). Same inputs (AeroInputs) and outputs
// (AeroCoefficients: body axes about the moment reference point) as EvaluateConstantAero,
// plus a per-thread workspace and a status (a table with out_of_range: error can fail).
//
// Inputs. Each model input (DAVE-ML input variable, or table axis) is bound to one
// quantity of AeroInputs, converted from SI to the input's declared units:
//   alpha, beta [rad → deg|rad], mach [-], airspeed [m/s → f_s|ft_s|m_s|kt],
//   qbar [Pa → psf|lbf_ft2|Pa], p, q, r [rad/s → rad_s|deg_s] (air-relative body rates),
//   altitude [m → f|ft|m], control.<name> [rad → deg|rad] (AeroInputs::delta, in the order
//   of AeroProblem::controls), or a number (a constant in the input's units).
// Default bindings (when AeroProblem::input_map does not name the input), matched to a
// DAVE-ML variable's name or varID, or to a table axis name:
//   angleOfAttack|alpha → alpha, angleOfSideslip|beta → beta, mach → mach,
//   trueAirspeed|airspeed → airspeed, dynamicPressure|qbar → qbar,
//   bodyAngularRate_Roll|p → p, bodyAngularRate_Pitch|q → q, bodyAngularRate_Yaw|r → r,
//   altitudeMSL|altitudeAGL|heightOfCgWrtRwy|altitude → altitude (the HL-20's height
//   above the runway: at altitude its ground effect vanishes, HOB is clamped at 2.5).
// A DAVE-ML input left unbound keeps its initialValue (else 0), e.g. the HL-20 flaps; a
// table axis left unbound is an error.
//
// Outputs (coefficient → model variable; defaults in parentheses: DAVE-ML AIAA names /
// table output names):
//   CL (totalCoefficientOfLift / CL), CD (totalCoefficientOfDrag / CD),
//   CY (aeroBodyForceCoefficient_Y / CY), CX, CZ (aeroBodyForceCoefficient_X, _Z / CX, CZ),
//   CA, CN (tables only), CYw (wind-axis side force, tables only),
//   Cl, Cm, Cn (aeroBodyMomentCoefficient_Roll, _Pitch, _Yaw / Cl, Cm, Cn),
//   Clp, Clr, Cnp, Cnr, Cmq (tables only by default: damping per p b/2V, r b/2V, q c̄/2V).
// Force set (AeroProblem::axes; auto: body if any of CX, CZ, CA, CN exists, else wind if
// CYw exists, else stability):
//   body:      CA = CA or −CX, CN = CN or −CZ, CY
//   stability: CA = CD cosα − CL sinα, CN = CL cosα + CD sinα, CY body-axis (the HL-20,
//              TM-107580 convention: lift and drag in stability axes, side force in body)
//   wind:      F/(q̄S) = −CD x_w + CYw y_w − CL z_w (aero_model.h)
// Moments are body-axis about the model's moment reference point; AeroLoads transfers
// them to the CG with AeroReference::p_CgRef_B (the MRC from the CG). Damping outputs add
//   Cl += Clp p̂ + Clr r̂, Cm += Cmq q̂, Cn += Cnp p̂ + Cnr r̂, p̂ = p b/2V, q̂ = q c̄/2V, r̂ = r b/2V,
// V floored at min_airspeed; b and c̄ are the table's own `damping_reference` when it has
// one (sim/aero/TABLES.md), else the body's reference span and chord. DAVE-ML models usually
// contain their damping already.
// A table model may have increments: further tables, each over its own axes, whose outputs
// add to the main table's before scale and bias (an exported model split by surface).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sim/aero/aero_model.h"
#include "sim/aero/daveml_model.h"
#include "sim/aero/table.h"
#include "sim/core/default_scalars.h"
#include "sim/problem/problem.h"

namespace sepsim::sim {

enum class AeroQuantity { kConstant, kAlpha, kBeta, kMach, kAirspeed, kQbar, kP, kQ, kR, kAltitude, kControl };

/// The coefficients a database can provide (index into DatabaseAeroModel::outputs).
enum AeroOutput : int { kOutCL, kOutCD, kOutCY, kOutCYw, kOutCX, kOutCZ, kOutCA, kOutCN, kOutCl, kOutCm,
                        kOutCn, kOutClp, kOutClr, kOutCnp, kOutCnr, kOutCmq, kNumAeroOutputs };
/// Names of the AeroOutput entries ("CL", …, "Cmq").
extern const char* const kAeroOutputNames[kNumAeroOutputs];

enum class ForceAxes { kBody, kStability, kWind };

struct AeroInputBinding {
  std::string model_input;  ///< the DAVE-ML variable or table axis
  int target = -1;          ///< DAVE-ML variable slot, or table axis index
  AeroQuantity quantity = AeroQuantity::kConstant;
  int control = -1;         ///< index into AeroInputs::delta (kControl)
  double scale = 1.0;       ///< [model unit per SI unit]
  double constant = 0.0;    ///< [model units] (kConstant)
};

struct DatabaseAeroModel {
  bool enabled = false;
  std::string source;  ///< file, for messages and outputs
  std::shared_ptr<const DavemlModel> daveml;  ///< one of daveml / table
  std::shared_ptr<const TableSet> table;
  std::vector<AeroInputBinding> inputs;
  std::array<int, kNumAeroOutputs> outputs;  ///< DAVE-ML slot / table output, −1 absent
  /// Tables whose outputs add to the main table's (AeroProblem::increment_tables): each
  /// over its own axes, bound like the main table's.
  struct Increment {
    std::string source;
    std::shared_ptr<const TableSet> table;
    std::vector<AeroInputBinding> inputs;
    std::array<int, kNumAeroOutputs> outputs;  ///< table output, −1 absent
  };
  std::vector<Increment> increments;
  /// [m] the table's own damping reference lengths (TableSet::damping_span/chord); 0: the
  /// body's reference span and chord.
  double damping_span = 0.0, damping_chord = 0.0;
  ForceAxes axes = ForceAxes::kStability;
  double min_airspeed = 0.1524;  ///< [m/s] floor of V in the damping terms
};

/// Aerodynamic uncertainty and table values of one body's database, as parameters (Jets
/// in gradient runs): every coefficient the model gives becomes C ← scale·C + bias, applied
/// to the model's outputs (CL, CD, … as the model gives them, before the force-axis
/// conversion and before the damping outputs multiply the rates); a table model's values
/// set by path (bodies.<b>.aero.<output>.values[k]) replace the file's.
template <typename T>
struct DatabaseAeroAdjustment {
  bool scaled = false;  ///< a scale or bias was given; else they are skipped (1 and 0)
  std::array<T, kNumAeroOutputs> scale, bias;
  /// Per table output (index into TableSet::outputs): its values when one was set, else
  /// empty (the file's values); empty throughout when none was set.
  std::vector<std::vector<T>> table_values;
};

/// Status of a database evaluation.
struct AeroStatus {
  bool ok = true;
  std::string message;
};

/// Per-thread scratch of a database evaluation, allocated once.
template <typename T>
struct AeroWorkspace {
  DavemlWorkspace<T> daveml;
  void Init(const DatabaseAeroModel& m) {
    if (m.daveml) daveml = DavemlWorkspace<T>(*m.daveml);
  }
};

/// Resolve the bindings of a body's database (AeroProblem::daveml or ::table must be
/// loaded, see io/aero_table_file.h).
/// @throws std::invalid_argument naming the body and the offending name, unit or quantity
DatabaseAeroModel BuildDatabaseAero(const AeroProblem& a, const std::string& body_name);

/// The coefficient names a body's aerodynamics can be scaled and biased by: the constant
/// model's keys (CA, CY, CN, CD, CL, CS, Cl, Cm, Cn, Clp, Cmq, Cnr), or the coefficients a
/// database gives (the AeroOutput names it binds). None without aerodynamics.
/// @throws std::invalid_argument as BuildDatabaseAero
std::vector<std::string> AdjustableAeroCoefficients(const AeroProblem& a, const std::string& body_name);

/// Coefficients from the database. @tparam T double or Jet8
/// @param ref reference lengths used by the damping terms [m]
/// @param adjust scale, bias and table values of the body (nullptr: none)
/// @param out body-axis coefficients about the moment reference point
template <typename T>
AeroStatus EvaluateDatabaseAero(const DatabaseAeroModel& m, const AeroReference<T>& ref,
                                const AeroInputs<T>& in, AeroWorkspace<T>* ws,
                                AeroCoefficients<T>* out,
                                const DatabaseAeroAdjustment<T>* adjust = nullptr);

#define SEPSIM_DECLARE_DATABASE_AERO(T)                                                          \
  extern template AeroStatus EvaluateDatabaseAero(const DatabaseAeroModel&, const AeroReference<T>&, \
                                            const AeroInputs<T>&, AeroWorkspace<T>*,          \
                                            AeroCoefficients<T>*, const DatabaseAeroAdjustment<T>*);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_DATABASE_AERO)
#undef SEPSIM_DECLARE_DATABASE_AERO

/// SI → `units` factor for a quantity; false when the unit does not fit the quantity.
bool AeroUnitScale(AeroQuantity q, const std::string& units, double* scale);

}  // namespace sepsim::sim
