// Joints and mechanisms of a scenario as plain double data (SI, radians), as the io layer
// parses them. BuildModel reads every number through its dotted path (listed per field,
// `joints.<name>.…`). Schema: io/SCENARIO.md ("Joints and mechanisms"); the paper's mechanisms:
// sim/mechanics/NOTES_JOINTS.md.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "sim/mechanics/joint_type.h"

namespace sepsim::sim {

/// A condition ending a joint phase.
struct JointConditionProblem {
  enum class Kind { kAngle, kTime, kLoad, kLinkLength, kEvent, kChannel } kind = Kind::kAngle;
  /// [rad | s | m | SI unit of the channel] angle / time / link length / channel value;
  /// path joints.<j>.phases[p].until[c].threshold
  double threshold = 0.0;
  /// kChannel: an output channel by name (e.g. "aux.alpha"); fires when it crosses
  /// `threshold` upwards (direction +1: value ≥ threshold) or downwards (−1: value ≤ threshold).
  std::string channel;
  double direction = 1.0;
  /// kLoad: force_x … moment_z (parent on child at the child pivot, parent joint axes:
  /// x along the core axis forward, z towards the core), t1, t2 (compression +).
  std::string load = "force_x";
  double sign = 1.0;   ///< kLoad: sign of the load while the joint holds (+1 compression)
  std::string event;   ///< kEvent: a model event name, "<joint>.released", "<joint>.phase<k>"
};

struct JointPhaseProblem {
  JointType type = JointType::kRevolute;
  std::vector<JointConditionProblem> until;  ///< any ends the phase; the last phase: none
};

struct JointProblem {
  std::string name;    ///< e.g. "aux1_hinge"
  std::string parent;  ///< body name (the core)
  std::string child;   ///< body name (the auxiliary)
  /// [rad] AHINGE: roll of the auxiliary's position from the core's 12 o'clock (−z),
  /// right-handed about core +x. Parent joint axes = core axes rolled by it. Path .roll
  double roll = 0.0;
  /// [m] core pivot P1 and auxiliary pivot Q1 in each body's reference coordinates
  /// (station aft, butt line right, waterline up; as BodyProblem::cg_reference).
  /// Paths .parent_point[i], .child_point[i].
  std::array<double, 3> parent_point{0.0, 0.0, 0.0};
  std::array<double, 3> child_point{0.0, 0.0, 0.0};
  /// Links (linkage: all; distance: l1 only) [m]: .l1, .l1_rate [m/s], .l2, .la, .lc.
  double l1 = 0.0, l1_rate = 0.0, l2 = 0.0, la = 0.0, lc = 0.0;
  /// L1DD(t) knots: times [s] from the start (first 0), values [m/s²] (.l1dd.values[k]);
  /// piecewise linear, held after the last knot. Empty: L1DD = 0.
  std::vector<double> l1dd_times, l1dd_values;
  /// Initial hinge angle θ(0) [rad] and rate θ̇(0) [rad/s] (.theta, .theta_rate).
  double theta = 0.0, theta_rate = 0.0;
  /// true: the child's initial state is computed from the parent's and the joint (its own
  /// `initial` block is ignored); false: it is taken as given (must satisfy the joint).
  bool assemble = true;
  std::vector<JointPhaseProblem> phases;
};

/// How the position- and velocity-level constraint errors (drift) are held down
/// (mechanism.drift; docs/ARCHITECTURE.md).
enum class DriftControl {
  kAuto,        ///< projection with an explicit integrator, Baumgarte with CVODE
  kBaumgarte,   ///< feedback in the accelerations, rate mechanism.stabilization
  kProjection,  ///< the state moved onto the constraints after every integrator step
};

/// Settings of the constraint solver.
struct MechanismProblem {
  DriftControl drift = DriftControl::kAuto;  ///< mechanism.drift
  /// [1/s] Baumgarte rate ω_n (α = β = ω_n): mechanism.stabilization (kBaumgarte only)
  double stabilization = 10.0;
};

}  // namespace sepsim::sim
