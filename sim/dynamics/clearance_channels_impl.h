// Building the geometry model and its output channels (clearances, pilot
// specific force) and the recontact arming. Included by build_model_impl.h and
// channels_impl.h (one definition per scalar type through their .cc files).
//
// Channels (SI; US output in ft):
//   <a>.<b>.clearance               outline of a to outline of b [m] (a before b in body order)
//   <a>.<point>.<b>.clearance       named point of a to the outline of b [m]
//   <a>.<plume>.<b>.plume_clearance plume of a to the outline of b [m]; +inf while a's
//                                   engines do not thrust
//   <body>.<station>.pilot_nx|ny|nz specific force at a pilot station [g], body axes
// All T-valued: the clearance derivative is the envelope-theorem one (clearance.h), the
// pilot channels are differentiated through the accelerations.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sim/core/rotation.h"
#include "sim/dynamics/model.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/geometry/clearance.h"
#include "sim/geometry/pilot_acceleration.h"
#include "sim/geometry/impingement.h"
#include "sim/geometry/plume.h"

namespace sepsim::sim {

namespace geometry_detail {

inline std::array<double, 3> RefPointToBody(const std::array<double, 3>& ref,
                                            const Vector3<double>& cg) {
  return {-(ref[0] - cg[0]), ref[1] - cg[1], -(ref[2] - cg[2])};
}
inline std::array<double, 3> RefDirectionToBody(const std::array<double, 3>& d) {
  return {-d[0], d[1], -d[2]};
}

/// The body's shapes in body axes from the CG (GeometryProblem::coordinates).
inline BodyGeometryProblem ShapesInBodyAxes(const GeometryProblem& g, const Vector3<double>& cg) {
  BodyGeometryProblem s = g.shapes;
  if (g.coordinates == GeometryProblem::Coordinates::kBody) return s;
  for (PrimitiveProblem& p : s.outline.primitives) {
    p.end0_B = RefPointToBody(p.end0_B, cg);
    p.end1_B = RefPointToBody(p.end1_B, cg);
    p.center_B = RefPointToBody(p.center_B, cg);
  }
  for (ClearancePointProblem& c : s.clearance_points) c.position_B = RefPointToBody(c.position_B, cg);
  for (PilotStationProblem& c : s.pilot_stations) c.position_B = RefPointToBody(c.position_B, cg);
  for (PlumeProblem& p : s.plumes) {
    p.exit_B = RefPointToBody(p.exit_B, cg);
    p.direction_B = RefDirectionToBody(p.direction_B);
  }
  return s;
}

inline Vector3<double> V3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace geometry_detail

/// Fills model->geometry from the problem (after the bodies and the mechanism are built)
/// and appends the recontact events. @throws std::invalid_argument naming the body and
/// shape on an unusable outline, plume or monitor.
template <typename T>
void BuildGeometryModel(const Problem& problem, Model<T>* m) {
  using namespace geometry_detail;
  GeometryModel& g = m->geometry;
  const int nb = static_cast<int>(m->bodies.size());
  g.bodies.assign(nb, BodyGeometryModel());
  for (int b = 0; b < nb; ++b) {
    const BodyProblem& bp = problem.bodies[b];
    const Vector3<double> cg(ValueOf(m->bodies[b].p_RefCg_Ref[0]), ValueOf(m->bodies[b].p_RefCg_Ref[1]),
                             ValueOf(m->bodies[b].p_RefCg_Ref[2]));
    const BodyGeometryProblem s = ShapesInBodyAxes(bp.geometry, cg);
    BodyGeometryModel& bg = g.bodies[b];
    const std::string where = "bodies." + bp.name + ".geometry";
    try {
      bg.outline = CompileOutline(s.outline);
      for (const PlumeProblem& p : s.plumes) {
        if (p.engine >= static_cast<int>(m->bodies[b].propulsion.engines.size()))
          throw std::invalid_argument("plume '" + p.name + "': engine " + std::to_string(p.engine) +
                                      " does not exist (the body has " +
                                      std::to_string(m->bodies[b].propulsion.engines.size()) +
                                      " engines)");
        const std::string bad = ValidatePlumeBoundary(p.boundary);
        if (!bad.empty()) throw std::invalid_argument("plume '" + p.name + "': " + bad);
        PlumeModel pm;
        pm.name = p.name;
        pm.outline = PlumeOutline(p);
        pm.problem = p;
        pm.varies = p.engine >= 0 || p.boundary.model != PlumeBoundaryProblem::Model::kFixedCone;
        bg.plumes.push_back(pm);
      }
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(where + ": " + e.what());
    }
    for (const ClearancePointProblem& p : s.clearance_points)
      bg.points.push_back({p.name, V3(p.position_B)});
    for (const PilotStationProblem& p : s.pilot_stations) bg.stations.push_back({p.name, V3(p.position_B)});
    if (!bg.stations.empty()) g.has_stations = true;
  }
  for (int a = 0; a < nb; ++a)
    for (size_t k = 0; k < g.bodies[a].plumes.size(); ++k) {
      const PlumeProblem& pp = g.bodies[a].plumes[k].problem;
      if (!pp.impingement.enabled) continue;
      for (int b = 0; b < nb; ++b) {
        if (b == a || g.bodies[b].outline.empty()) continue;
        ImpingementModel im;
        im.body = a;
        im.plume = static_cast<int>(k);
        im.other = b;
        im.channel = m->bodies[a].name + "." + pp.name + "." + m->bodies[b].name;
        im.rings = pp.impingement.rings;
        im.sectors = pp.impingement.sectors;
        g.impingements.push_back(im);
      }
    }
  auto joints_between = [&](int a, int b) {
    std::vector<int> js;
    for (size_t j = 0; j < m->mechanism.joints.size(); ++j) {
      const auto& jm = m->mechanism.joints[j];
      if ((jm.parent == a && jm.child == b) || (jm.parent == b && jm.child == a))
        js.push_back(static_cast<int>(j));
    }
    return js;
  };
  auto add = [&](ClearanceMonitorModel::Kind kind, int body, int feature, int other) {
    ClearanceMonitorModel mon;
    mon.kind = kind;
    mon.body = body;
    mon.feature = feature;
    mon.other = other;
    const std::string& a = m->bodies[body].name;
    const std::string& o = m->bodies[other].name;
    switch (kind) {
      case ClearanceMonitorModel::Kind::kPair:
        mon.channel = a + "." + o + ".clearance";
        mon.joints = joints_between(body, other);
        break;
      case ClearanceMonitorModel::Kind::kPoint:
        mon.channel = a + "." + g.bodies[body].points[feature].name + "." + o + ".clearance";
        break;
      case ClearanceMonitorModel::Kind::kPlume:
        mon.channel = a + "." + g.bodies[body].plumes[feature].name + "." + o + ".plume_clearance";
        break;
    }
    for (const ClearanceMonitorModel& other_mon : g.monitors)
      if (other_mon.channel == mon.channel) return;  // listed and also a default
    g.monitors.push_back(mon);
  };
  const ClearanceProblem& cp = problem.clearance;
  if (cp.defaults) {
    for (int a = 0; a < nb; ++a)
      for (int b = a + 1; b < nb; ++b)
        if (!g.bodies[a].outline.empty() && !g.bodies[b].outline.empty())
          add(ClearanceMonitorModel::Kind::kPair, a, -1, b);
    for (int a = 0; a < nb; ++a)
      for (int b = 0; b < nb; ++b)
        if (a != b && !g.bodies[b].outline.empty())
          for (size_t k = 0; k < g.bodies[a].points.size(); ++k)
            add(ClearanceMonitorModel::Kind::kPoint, a, static_cast<int>(k), b);
    for (int a = 0; a < nb; ++a)
      for (int b = 0; b < nb; ++b)
        if (a != b && !g.bodies[b].outline.empty())
          for (size_t k = 0; k < g.bodies[a].plumes.size(); ++k)
            add(ClearanceMonitorModel::Kind::kPlume, a, static_cast<int>(k), b);
  }
  for (const ClearanceMonitorProblem& mp : cp.monitors) {
    const int a = m->FindBody(mp.body), b = m->FindBody(mp.other);
    const std::string what = "clearance: '" + mp.body + "' to '" + mp.other + "'";
    if (a < 0 || b < 0 || a == b) throw std::invalid_argument(what + ": needs two different bodies");
    if (g.bodies[b].outline.empty())
      throw std::invalid_argument(what + ": body '" + mp.other + "' has no outline");
    int feature = -1;
    if (mp.kind == ClearanceMonitorProblem::Kind::kPair) {
      if (g.bodies[a].outline.empty())
        throw std::invalid_argument(what + ": body '" + mp.body + "' has no outline");
      add(ClearanceMonitorModel::Kind::kPair, std::min(a, b), -1, std::max(a, b));
      continue;
    }
    const bool point = mp.kind == ClearanceMonitorProblem::Kind::kPoint;
    const int n = static_cast<int>(point ? g.bodies[a].points.size() : g.bodies[a].plumes.size());
    for (int k = 0; k < n; ++k)
      if ((point ? g.bodies[a].points[k].name : g.bodies[a].plumes[k].name) == mp.feature) feature = k;
    if (feature < 0)
      throw std::invalid_argument(what + ": no " + (point ? "point" : "plume") + " '" + mp.feature +
                                  "' in body '" + mp.body + "'");
    add(point ? ClearanceMonitorModel::Kind::kPoint : ClearanceMonitorModel::Kind::kPlume, a,
        feature, b);
  }
  if (!cp.recontact_event) return;
  // Recontact events: on the pair channels, falling through 0, armed after release.
  const std::vector<Channel> channels = ModelChannels(*m);
  for (size_t i = 0; i < g.monitors.size(); ++i) {
    const ClearanceMonitorModel& mon = g.monitors[i];
    if (mon.kind != ClearanceMonitorModel::Kind::kPair) continue;
    EventModel e;
    e.name = "recontact." + m->bodies[mon.body].name + "." + m->bodies[mon.other].name;
    for (size_t c = 0; c < channels.size(); ++c)
      if (channels[c].name == mon.channel) e.channel = static_cast<int>(c);
    e.threshold = 0.0;
    e.direction = EventDirection::kFalling;
    e.stop = problem.clearance.stop_on_recontact;
    e.recontact_monitor = static_cast<int>(i);
    m->events.push_back(e);
  }
  // The driver finds a crossing from the event values at the ends of a step; on a coast
  // (no forces) the error control lets the step grow to the whole run, which would step
  // over a dip of the clearance below 0. With recontact events, steps are therefore at
  // most one output interval (a dip shorter than that can still be missed).
  IntegratorOptions& io = m->integrator;
  const bool any = std::any_of(m->events.begin(), m->events.end(),
                               [](const EventModel& e) { return e.recontact_monitor >= 0; });
  if (any && io.output_interval > 0.0 && (io.max_step <= 0.0 || io.max_step > io.output_interval))
    io.max_step = io.output_interval;
}

/// True while the plume's engine (or, for a plume of no engine, the body's engines as a
/// whole) thrusts.
template <typename T>
bool PlumeFires(const PlumeModel& plume, const BodyData<T>& data) {
  const int e = plume.problem.engine;
  if (e < 0) return ValueOf(data.propulsion.engine_thrust) > 0.0;
  return e < static_cast<int>(data.propulsion.thrust_each.size()) &&
         ValueOf(data.propulsion.thrust_each[e]) > 0.0;
}

/// The plume's shape now: boundary at the firing body's ambient pressure, turned with its
/// engine's gimbal about the engine's gimbal point (sim/geometry/plume.h).
template <typename T>
PlumeShape<T> CurrentPlumeShape(const Model<T>& model, int body, const PlumeModel& plume,
                                const BodyData<T>& data) {
  const int e = plume.problem.engine;
  if (e < 0 || e >= static_cast<int>(data.propulsion.gimbal_each.size()))
    return PlumeShapeAt(plume.problem, data.pressure, Vector3<T>(Vector3<T>::Zero()), T(0.0), T(0.0));
  const Vector3<T>& g = model.bodies[body].propulsion.engines[e].p_CgE_B;
  return PlumeShapeAt(plume.problem, data.pressure, g, data.propulsion.gimbal_each[e][0],
                      data.propulsion.gimbal_each[e][1]);
}

/// The momentum flux J [N] of a plume (impingement.h): its engine entry's thrust (all n
/// engines of the mount), or the body's engine thrust for a plume of no engine.
template <typename T>
T PlumeMomentumFlux(const Model<T>& model, int body, const PlumeModel& plume, const BodyData<T>& data) {
  const int e = plume.problem.engine;
  if (e < 0) return data.propulsion.engine_thrust;
  if (e >= static_cast<int>(data.propulsion.thrust_each.size())) return T(0.0);
  return static_cast<double>(model.bodies[body].propulsion.engines[e].count) *
         data.propulsion.thrust_each[e];
}

/// The impingement load of model.geometry.impingements[i] on its other body: force and
/// moment about that body's CG, its body axes (zero while the plume does not fire).
template <typename T>
ImpingementLoads<T> EvaluateImpingement(const Model<T>& model, const VectorX<T>& x,
                                        const Data<T>& data, int i) {
  const ImpingementModel& im = model.geometry.impingements[i];
  const PlumeModel& pm = model.geometry.bodies[im.body].plumes[im.plume];
  const BodyData<T>& fd = data.bodies[im.body];
  if (!PlumeFires(pm, fd)) return ImpingementLoads<T>();
  auto pose = [&](int b) {
    BodyPose<T> p;
    p.R_WB = data.bodies[b].R_WB;
    p.p_WB = x.template segment<3>(model.BodyOffset(b));
    return p;
  };
  ImpingementOptions options;
  options.rings = im.rings;
  options.sectors = im.sectors;
  ImpingementLoads<T> l = PlumeImpingement(CurrentPlumeShape(model, im.body, pm, fd), pose(im.body),
                                           PlumeMomentumFlux(model, im.body, pm, fd),
                                           model.geometry.bodies[im.other].outline, pose(im.other),
                                           options);
  // A moving CG: the outline is in axes from the full CG (as the other models' arms).
  if (model.bodies[im.other].mass_model.cg_moves)
    l.M_B -= data.bodies[im.other].cg_shift_B.cross(l.F_B);
  return l;
}

/// Adds every plume's impingement load to the bodies it pushes (after each body's own
/// loads: it needs the firing bodies' thrust, gimbal and ambient pressure).
template <typename T>
void ApplyPlumeImpingement(const Model<T>& model, const VectorX<T>& x, Data<T>* data) {
  for (size_t i = 0; i < model.geometry.impingements.size(); ++i) {
    const ImpingementLoads<T> l = EvaluateImpingement(model, x, *data, static_cast<int>(i));
    BodyData<T>& bd = data->bodies[model.geometry.impingements[i].other];
    bd.F_total_W += bd.R_WB * l.F_B;
    bd.M_total_B += l.M_B;
  }
}

/// True once every joint connecting the monitored pair is free (at once if none does).
template <typename T>
bool RecontactArmed(const Model<T>& model, const Data<T>& data, int monitor) {
  for (int j : model.geometry.monitors[monitor].joints)
    if (data.mechanism.joints[j].type != JointType::kFree) return false;
  return true;
}

/// The value of a pair or point clearance monitor at state x alone (the poses from the
/// state: no forces, no other channel), equal to its channel in ComputeGeometryChannels.
/// EventFunctions uses it when every model event is such a clearance (recontact events),
/// so locating an event costs the clearances, not a whole right-hand side per call.
template <typename T>
T MonitorClearance(const Model<T>& model, const VectorX<T>& x, int monitor) {
  const ClearanceMonitorModel& mon = model.geometry.monitors[monitor];
  auto pose = [&](int b) {
    const int o = model.BodyOffset(b);
    BodyPose<T> p;
    p.R_WB = RotationFromQuaternion(Vector4<T>(x.template segment<4>(o + 6)));
    p.p_WB = x.template segment<3>(o);
    return p;
  };
  const BodyGeometryModel& ga = model.geometry.bodies[mon.body];
  const BodyGeometryModel& gb = model.geometry.bodies[mon.other];
  if (mon.kind == ClearanceMonitorModel::Kind::kPoint)
    return PointClearance(ga.points[mon.feature].p_B, pose(mon.body), gb.outline, pose(mon.other))
        .distance;
  return OutlineClearance(ga.outline, pose(mon.body), gb.outline, pose(mon.other)).distance;
}

/// Appends the geometry channels to c (see the file comment).
template <typename T>
void AppendGeometryChannels(const Model<T>& model, std::vector<Channel>* c) {
  const double kFt = 1.0 / 0.3048;
  for (const ClearanceMonitorModel& mon : model.geometry.monitors)
    c->push_back({mon.channel, "m", 1.0, "ft", kFt});
  for (size_t b = 0; b < model.geometry.bodies.size(); ++b)
    for (const NamedPointModel& s : model.geometry.bodies[b].stations)
      for (const char* a : {"pilot_nx", "pilot_ny", "pilot_nz"})
        c->push_back({model.bodies[b].name + "." + s.name + "." + a, "g", 1.0, "g", 1.0});
  const double kLbf = 1.0 / 4.4482216152605;
  for (const ImpingementModel& im : model.geometry.impingements) {
    for (const char* a : {"impingement_fx", "impingement_fy", "impingement_fz"})
      c->push_back({im.channel + "." + a, "N", 1.0, "lbf", kLbf});
    for (const char* a : {"impingement_l", "impingement_m", "impingement_n"})
      c->push_back({im.channel + "." + a, "N*m", 1.0, "ft*lbf", kLbf * kFt});
  }
}

/// Evaluates the geometry channels into out (after the other channels; data->bodies
/// already evaluated at (t, x); the accelerations are computed here when needed).
template <typename T>
void ComputeGeometryChannels(const Model<T>& model, const T& t, const VectorX<T>& x,
                             Data<T>* data, T* out) {
  const GeometryModel& g = model.geometry;
  if (g.empty()) return;
  int k = 0;
  auto pose = [&](int b) {
    BodyPose<T> p;
    p.R_WB = data->bodies[b].R_WB;
    p.p_WB = x.template segment<3>(model.BodyOffset(b));
    return p;
  };
  for (const ClearanceMonitorModel& mon : g.monitors) {
    const BodyGeometryModel& ga = g.bodies[mon.body];
    const BodyGeometryModel& gb = g.bodies[mon.other];
    switch (mon.kind) {
      case ClearanceMonitorModel::Kind::kPair:
        out[k++] = OutlineClearance(ga.outline, pose(mon.body), gb.outline, pose(mon.other)).distance;
        break;
      case ClearanceMonitorModel::Kind::kPoint:
        out[k++] = PointClearance(ga.points[mon.feature].p_B, pose(mon.body), gb.outline,
                                  pose(mon.other)).distance;
        break;
      case ClearanceMonitorModel::Kind::kPlume: {
        const PlumeModel& pm = ga.plumes[mon.feature];
        const BodyData<T>& fd = data->bodies[mon.body];
        if (!PlumeFires(pm, fd)) {
          out[k++] = T(std::numeric_limits<double>::infinity());
        } else if (!pm.varies) {
          out[k++] = OutlineClearance(gb.outline, pose(mon.other), pm.outline, pose(mon.body)).distance;
        } else {
          out[k++] = PlumeClearance(gb.outline, pose(mon.other), CurrentPlumeShape(model, mon.body, pm, fd),
                                    pose(mon.body)).distance;
        }
        break;
      }
    }
  }
  if (g.has_stations) {
    if (model.mechanism.joints.empty()) EvaluateAccelerations(model, t, x, data);
    for (size_t b = 0; b < g.bodies.size(); ++b) {
      if (g.bodies[b].stations.empty()) continue;
      const BodyData<T>& bd = data->bodies[b];
      const Vector3<T> w_B = x.template segment<3>(model.BodyOffset(static_cast<int>(b)) + 10);
      for (const NamedPointModel& s : g.bodies[b].stations) {
        const Vector3<T> n = PilotSpecificForce(bd.a_W, bd.alpha_B, w_B, bd.g_W, bd.R_WB, s.p_B);
        for (int i = 0; i < 3; ++i) out[k++] = n[i];
      }
    }
  }
  for (size_t i = 0; i < g.impingements.size(); ++i) {
    const ImpingementLoads<T> l = EvaluateImpingement(model, x, *data, static_cast<int>(i));
    for (int j = 0; j < 3; ++j) out[k++] = l.F_B[j];
    for (int j = 0; j < 3; ++j) out[k++] = l.M_B[j];
  }
}

}  // namespace sepsim::sim
