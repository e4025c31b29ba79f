// Body outlines, named points, plumes and pilot stations (bodies.<b>.geometry)
// and what to monitor (clearance:), as plain double data. Paths and schema: io/SCENARIO.md
// ("Geometry and clearance"); the shapes' model: sim/geometry/outline.h, GEOMETRY.md.
#pragma once

#include <string>
#include <vector>

#include "sim/geometry/outline.h"

namespace sepsim::sim {

/// bodies.<b>.geometry: the body's shapes as given in the file.
struct GeometryProblem {
  /// body: body axes from the CG (x fwd, y right, z down); reference: (station, butt line,
  /// waterline) like `cg`, converted by BuildModel with the body's cg:
  /// x = −(STA − STA_cg), y = BL − BL_cg, z = −(WL − WL_cg); directions flip x and z;
  /// Euler angles of primitives are always relative to body axes.
  enum class Coordinates { kBody, kReference } coordinates = Coordinates::kBody;
  BodyGeometryProblem shapes;  ///< in `coordinates` (lengths SI, angles rad)
  bool empty() const {
    return shapes.outline.primitives.empty() && shapes.clearance_points.empty() &&
           shapes.plumes.empty() && shapes.pilot_stations.empty();
  }
};

/// One monitored clearance. kPair: outline of `body` to outline of `other`; kPoint: named
/// point `feature` of `body` to the outline of `other`; kPlume: plume `feature` of `body`
/// to the outline of `other`.
struct ClearanceMonitorProblem {
  enum class Kind { kPair, kPoint, kPlume } kind = Kind::kPair;
  std::string body;
  std::string feature;  ///< point or plume name (kPoint, kPlume)
  std::string other;
};

/// clearance: which clearances become channels, and the recontact event.
struct ClearanceProblem {
  /// Empty lists with `defaults`: every pair of bodies with outlines, every named point to
  /// every other body with an outline, every plume to every other body with an outline.
  bool defaults = true;
  std::vector<ClearanceMonitorProblem> monitors;  ///< explicit (used when !defaults)
  /// A falling crossing of 0 of a pair clearance after the pair's joints are all free (or
  /// after the start if no joint connects the pair) is an event "recontact.<a>.<b>".
  bool recontact_event = true;
  bool stop_on_recontact = false;  ///< the recontact event stops the run
};

}  // namespace sepsim::sim
