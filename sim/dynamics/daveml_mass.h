// Mass properties of a body from a DAVE-ML mass model (AIAA S-119): mass, inertia and CG
// as functions of the propellant each tank has used and of discrete configuration flags
// (e.g. "the first stage is gone"), evaluated at every right-hand side.
//
// The model is read in io/ (MassModelProblem, sim/problem/propulsion_problem.h); here its
// names become slots. Inputs, in SI, are bound to
//   <tank>.consumed    capacity − propellant of a tank [kg]
//   <tank>.propellant  the propellant of a tank [kg]
//   <event>.happened   0 before the named event was handled, 1 from then on
//   a number           a constant, in the input's own units
// Outputs (AIAA standard names by default, any variable by `outputs`):
//   mass  totalMass                       I_xx, I_yy, I_zz  bodyMomentOfInertia_Roll|Pitch|Yaw
//   I_xy, I_xz, I_yz  bodyProductOfInertia_XY|ZX|YZ (as tabulated: I = [[xx, −xy, −xz], …])
//   the moment reference centre's station  vrsPositionOfMrc (aft of the nose)
//   the CG from that centre, body axes     bodyPositionOfCmWrtMrc_X|Y|Z (x forward, z down)
// so the CG in the vehicle's reference coordinates (station aft, butt line right,
// waterline up) is (x_mrc − Δx, Δy, −Δz), and the body's aerodynamic moments, given about
// the moment reference centre, are carried to the CG with −Δ × F (sim/dynamics/model.h).
// Units are converted from the model's (kg, slug, lbm; kgm2, slugft2; m, ft, in).
//
// Defined, and instantiated for the scalar list (sim/core/default_scalars.h), in
// daveml_mass.cc.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "sim/aero/daveml_model.h"
#include "sim/core/default_scalars.h"
#include "sim/core/eigen_types.h"
#include "sim/core/scalar.h"

namespace sepsim::sim {

struct MassModelProblem;

/// One bound input of a DAVE-ML mass model.
struct DavemlMassInput {
  std::string model_input;  ///< variable name or varID as bound
  int slot = -1;            ///< DAVE-ML variable slot
  enum class Kind { kConstant, kConsumed, kPropellant, kEvent } kind = Kind::kConstant;
  std::string name;         ///< tank (kConsumed, kPropellant) or event (kEvent) name
  double scale = 1.0;       ///< [model unit per SI unit] (kConsumed, kPropellant)
  double constant = 0.0;    ///< [model units] (kConstant)
};

/// The outputs the mass properties come from (slots, −1 absent) and their model → SI factors.
enum DavemlMassOutput : int { kMassOut, kIxxOut, kIyyOut, kIzzOut, kIxyOut, kIxzOut, kIyzOut,
                              kMrcOut, kCgXOut, kCgYOut, kCgZOut, kNumMassOutputs };
/// The keys of MassModelProblem::output_map ("mass", "xx", …, "moment_reference", "cg_x", …).
extern const char* const kMassOutputKeys[kNumMassOutputs];

struct DavemlMassModel {
  std::string source;  ///< the file, for messages
  std::shared_ptr<const DavemlModel> daveml;
  std::vector<DavemlMassInput> inputs;
  std::array<int, kNumMassOutputs> outputs{};
  std::array<double, kNumMassOutputs> to_si{};  ///< SI per model unit
};

/// The mass properties given by the model at one evaluation (SI).
template <typename T>
struct DavemlMassValues {
  T mass{0.0};                                ///< [kg]
  Matrix3<T> I_B = Matrix3<T>::Identity();    ///< [kg m^2] about the CG, body axes
  bool inertia_diagonal = true;               ///< the products are exactly zero
  Vector3<T> p_RefCg_Ref = Vector3<T>::Zero();  ///< [m] CG, reference coordinates
  Vector3<T> p_MrcCg_B = Vector3<T>::Zero();  ///< [m] CG from the moment reference, body axes
};

/// Resolve the bindings of a body's mass model (MassModelProblem::daveml must be loaded).
/// `tanks`: the body's tank names (every tank of the scenario may be named).
/// @throws std::invalid_argument naming the body and the offending name or unit
DavemlMassModel BuildDavemlMass(const MassModelProblem& problem, const std::string& body_name,
                                const std::vector<std::string>& tank_names);

/// Evaluate: `input_si[i]` is the SI value of inputs[i] (unused for constants).
/// @returns ok, or what failed (a non-finite or non-positive mass or moment of inertia)
template <typename T>
DavemlStatus EvaluateDavemlMass(const DavemlMassModel& m, const std::vector<T>& input_si,
                                DavemlWorkspace<T>* ws, DavemlMassValues<T>* out);

#define SEPSIM_DECLARE_DAVEML_MASS(T)                                                        \
  extern template DavemlStatus EvaluateDavemlMass(const DavemlMassModel&, const std::vector<T>&, \
                                                  DavemlWorkspace<T>*, DavemlMassValues<T>*);
SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_DAVEML_MASS)
#undef SEPSIM_DECLARE_DAVEML_MASS

}  // namespace sepsim::sim
