// Reading the DAVE-ML parts of a body: its mass model (bodies.<b>.mass_properties, the
// mass, CG and inertia as functions of the propellant used and of configuration events;
// sim/dynamics/daveml_mass.h) and engines whose thrust and mass flow come from a DAVE-ML
// propulsion model (bodies.<b>.engines[i].model). Both files are read here; the engine's
// model is evaluated once, at load, at its constant inputs (thrust and massDot become the
// engine's plain data).
#pragma once

#include "io/yaml_reader.h"
#include "sim/problem/problem.h"

namespace sepsim::io {

/// bodies.<b>.mass_properties: {model: daveml, file, inputs, outputs}. Loads the file.
void ReadMassModel(MapReader m, sim::BodyProblem* b);

/// With a mass model: the body's mass, inertia and CG at the start (every tank at its
/// initial propellant, no configuration event yet), for the checks that need them and the
/// resolved scenario. Errors are reported at `m` (the body's section).
void SetInitialMassProperties(MapReader& m, sim::BodyProblem* b);

/// bodies.<b>.engines[i].model: {file, inputs: {name: number}, thrust: [X, Y, Z output
/// names], mass_flow: name}; fills vacuum_thrust, direction_B and mass_flow of `e`.
void ReadEngineModel(MapReader m, sim::EngineProblem* e);

}  // namespace sepsim::io
