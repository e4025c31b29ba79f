// Body geometry as plain data: outlines, named clearance points, plume cones and pilot
// stations, in SI units and radians, filled by the io layer from the scenario file
// (schema: sim/geometry/GEOMETRY.md). Nothing here depends on the scalar type T; the
// geometry functions (primitive.h, clearance.h, pilot_acceleration.h) read these
// through CompileOutline / PlumeOutline.
//
// Model. A body's outline is the union of convex analytic primitives fixed in the body:
//   capsule    {x : dist(x, segment p0 p1) ≤ r}           (a sphere when p0 = p1)
//   frustum    solid truncated cone, axis p0 → p1, radii r0 at p0 and r1 at p1, flat
//              caps (a cone when one radius is 0, a cylinder when r0 = r1)
//   ellipsoid  {x : Σ (x_i/e_i)² ≤ 1} in the primitive's axes, centre c
//   box        half-extents h in the primitive's axes, edges and corners rounded with
//              radius ρ ≤ min h (the box is (inner box h − ρ) ⊕ ball(ρ))
// All coordinates are body axes (x forward, y right, z down; origin at the body's
// reference point, the CG — the origin whose pose the dynamics integrate). The io layer
// converts station / butt line / waterline input once (x = −(STA − STA_cg),
// y = BL − BL_cg, z = −(WL − WL_cg)), see GEOMETRY.md.
//
// A plume boundary is a frustum from the nozzle exit (radius r_e) along the exhaust
// direction, widening with half-angle θ over a length L: far radius r_e + L tan θ. θ is
// fixed, or follows the ambient pressure (PlumeBoundaryProblem, sim/geometry/plume.h).
#pragma once

#include <array>
#include <string>
#include <vector>

namespace sepsim::sim {

/// One convex primitive of an outline, in body axes.
struct PrimitiveProblem {
  enum class Kind { kCapsule, kFrustum, kEllipsoid, kBox } kind = Kind::kCapsule;
  std::string name;  ///< optional, for messages and reports
  // Capsule and frustum.
  std::array<double, 3> end0_B{0.0, 0.0, 0.0};  ///< [m] axis end p0
  std::array<double, 3> end1_B{0.0, 0.0, 0.0};  ///< [m] axis end p1 (capsule: may equal p0)
  double radius = 0.0;   ///< [m] capsule radius; box edge/corner rounding radius ρ
  double radius0 = 0.0;  ///< [m] frustum radius at p0 (0: apex)
  double radius1 = 0.0;  ///< [m] frustum radius at p1 (0: apex)
  // Ellipsoid and box.
  std::array<double, 3> center_B{0.0, 0.0, 0.0};      ///< [m] centre c
  std::array<double, 3> half_extents{0.0, 0.0, 0.0};  ///< [m] semi-axes e / half-extents h
  /// [rad] roll, pitch, yaw of the primitive's axes relative to body axes (3-2-1:
  /// R_BP = Rz(yaw) Ry(pitch) Rx(roll)).
  std::array<double, 3> euler{0.0, 0.0, 0.0};
};

/// A body outline: the union of its primitives (empty: the body has no outline).
struct OutlineProblem {
  std::vector<PrimitiveProblem> primitives;
};

/// A named point fixed in a body (e.g. the auxiliary's tail corners, the body-flap tip),
/// whose signed distance to every other body's outline is reported.
struct ClearancePointProblem {
  std::string name;
  std::array<double, 3> position_B{0.0, 0.0, 0.0};  ///< [m] body axes from the CG
};

/// How a plume's boundary half-angle is found (sim/geometry/plume.h).
struct PlumeBoundaryProblem {
  /// kFixedCone: the given half_angle whatever the altitude. kPrandtlMeyer: the initial
  /// inclination of an underexpanded jet's boundary at the nozzle lip,
  /// θ = ν(M_j) − ν(M_e) + θ_n, with M_j the Mach number of the exit flow expanded
  /// isentropically from p_e to the ambient pressure p_a (plume.h), in [0, max_half_angle].
  enum class Model { kFixedCone, kPrandtlMeyer } model = Model::kFixedCone;
  double exit_mach = 0.0;          ///< [-] M_e > 1, nozzle exit Mach number
  double exit_pressure = 0.0;      ///< [Pa] p_e > 0, nozzle exit static pressure
  double gamma = 1.2;              ///< [-] ratio of specific heats of the exhaust, > 1
  double nozzle_half_angle = 0.0;  ///< [rad] θ_n, nozzle wall angle at the lip, [0, 90°)
  double max_half_angle = 1.3962634015954636;  ///< [rad] cap (default 80°), (0, 90°)
};

/// Impingement of a plume on the other bodies' outlines (sim/geometry/impingement.h).
struct PlumeImpingementProblem {
  bool enabled = false;  ///< default off: the plume exerts no force
  int rings = 8;         ///< rays over the exit disc: rings × sectors, equal areas
  int sectors = 24;
};

/// The plume boundary of one nozzle, a frustum from the exit. Reported while the firing
/// body's engines thrust (engine < 0) or while its engine `engine` does (thrust > 0);
/// the firing test belongs to the caller. A plume of an engine turns with the engine's
/// gimbal about the engine's gimbal point.
struct PlumeProblem {
  std::string name;
  int engine = -1;  ///< index in the body's engines (−1: the body's engines as a whole)
  std::array<double, 3> exit_B{0.0, 0.0, 0.0};         ///< [m] centre of the nozzle exit
  std::array<double, 3> direction_B{-1.0, 0.0, 0.0};   ///< [-] exhaust flow direction (normalised)
  double exit_radius = 0.0;  ///< [m] r_e (0: the cone's apex is at the exit)
  double half_angle = 0.0;   ///< [rad] θ, 0 ≤ θ < π/2 (kFixedCone)
  double length = 0.0;       ///< [m] L > 0
  PlumeBoundaryProblem boundary;
  PlumeImpingementProblem impingement;
};

/// A crewed station whose specific force (in g, body axes) is reported.
struct PilotStationProblem {
  std::string name;
  std::array<double, 3> position_B{0.0, 0.0, 0.0};  ///< [m] body axes from the CG
};

/// Everything geometric about one body.
struct BodyGeometryProblem {
  OutlineProblem outline;
  std::vector<ClearancePointProblem> clearance_points;
  std::vector<PlumeProblem> plumes;
  std::vector<PilotStationProblem> pilot_stations;
};

}  // namespace sepsim::sim
