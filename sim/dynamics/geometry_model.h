// The geometry part of Model<T>: compiled outlines, named points, plumes and
// pilot stations per body (body axes from the CG), and the monitored clearances with their
// recontact arming. Shapes are double (derivatives are w.r.t. the poses, GEOMETRY.md).
// Built by BuildGeometryModel (clearance_channels_impl.h) from problem.h's
// GeometryProblem / ClearanceProblem.
#pragma once

#include <string>
#include <vector>

#include "sim/core/eigen_types.h"
#include "sim/geometry/outline.h"
#include "sim/geometry/primitive.h"

namespace sepsim::sim {

struct PlumeModel {
  std::string name;
  Outline outline;  ///< one frustum in the firing body's axes (PlumeOutline), fixed shape
  PlumeProblem problem;  ///< in the firing body's axes from the CG (SI, radians)
  /// The shape changes during the run (boundary from the ambient pressure, or turned by
  /// its engine's gimbal): PlumeShapeAt at each evaluation instead of `outline`.
  bool varies = false;
};

struct NamedPointModel {
  std::string name;
  Vector3<double> p_B = Vector3<double>::Zero();  ///< [m] body axes from the CG
};

struct BodyGeometryModel {
  Outline outline;                        ///< empty: the body has no outline
  std::vector<NamedPointModel> points;    ///< clearance points
  std::vector<PlumeModel> plumes;         ///< shown while their engine(s) thrust > 0
  std::vector<NamedPointModel> stations;  ///< pilot stations
};

/// One clearance channel.
struct ClearanceMonitorModel {
  enum class Kind { kPair, kPoint, kPlume } kind = Kind::kPair;
  int body = -1;     ///< index of the body with the outline / point / plume
  int feature = -1;  ///< point or plume index in that body (kPoint, kPlume)
  int other = -1;    ///< the body whose outline is measured against
  std::string channel;  ///< "<a>.<b>.clearance", "<a>.<point>.<b>.clearance", …
  std::vector<int> joints;  ///< kPair: joints connecting the two bodies (release arming)
};

/// A plume that pushes another body (PlumeImpingementProblem::enabled): one per plume and
/// other body with an outline.
struct ImpingementModel {
  int body = -1;   ///< the firing body
  int plume = -1;  ///< plume index in that body
  int other = -1;  ///< the body pushed
  std::string channel;  ///< "<a>.<plume>.<b>" (channels <channel>.impingement_fx, …)
  int rings = 8, sectors = 24;
};

struct GeometryModel {
  std::vector<BodyGeometryModel> bodies;  ///< per body, in body order
  std::vector<ClearanceMonitorModel> monitors;
  std::vector<ImpingementModel> impingements;
  bool has_stations = false;
  bool empty() const { return monitors.empty() && !has_stations && impingements.empty(); }
};

}  // namespace sepsim::sim
