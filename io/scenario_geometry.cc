#include "io/scenario_geometry.h"

#include <set>
#include <stdexcept>
#include <string>

#include "io/units.h"
#include "sim/geometry/clearance.h"
#include "sim/geometry/plume.h"
#include "sim/geometry/primitive.h"

namespace sepsim::io {

namespace {

using sim::ClearanceMonitorProblem;
using sim::GeometryProblem;
using sim::PrimitiveProblem;

std::string Index(const std::string& path, size_t i) { return path + "[" + std::to_string(i) + "]"; }

// A list under `key` of m; calls f(MapReader element, path, index) for each map element.
template <typename F>
void ForEachListElement(MapReader& m, const std::string& key, const char* what, F f) {
  const YAML::Node node = m.Node(key);
  if (!node.IsDefined() || node.IsNull()) return;
  const std::string path = ChildPath(m.path(), key);
  if (!node.IsSequence()) {
    m.context()->Error(node.Mark(), path, path + ": expected a list of " + what);
    return;
  }
  for (size_t i = 0; i < node.size(); ++i) {
    const std::string p = Index(path, i);
    if (!node[i].IsMap()) {
      m.context()->Error(node[i].Mark(), p, p + ": expected a section (key: value, ...)");
      continue;
    }
    MapReader e(m.context(), node[i], p);
    f(e, p, i);
    e.CheckUnknownKeys();
  }
}

std::array<double, 3> RequiredVector3(MapReader& m, const std::string& key, const Dimension& d) {
  std::optional<std::array<double, 3>> v = m.OptionalVector<3>(key, d);
  if (!v) {
    if (!m.Has(key)) m.MissingKey(key);
    return {0.0, 0.0, 0.0};
  }
  return *v;
}

void ReadEuler(MapReader& m, std::array<double, 3>* euler) {
  MapReader e = m.Map("euler");
  (*euler)[0] = e.Quantity("roll", dim::kAngle, 0.0);
  (*euler)[1] = e.Quantity("pitch", dim::kAngle, 0.0);
  (*euler)[2] = e.Quantity("yaw", dim::kAngle, 0.0);
  e.CheckUnknownKeys();
}

// One outline element: {name: ..., <kind>: {...}} with exactly one kind.
void ReadPrimitive(MapReader& m, const std::string& path, PrimitiveProblem* p) {
  const size_t errors_before = m.context()->diagnostics().size();
  p->name = m.String("name", "");
  static const char* kKinds[] = {"capsule", "sphere", "frustum", "cone", "ellipsoid", "box"};
  std::string kind;
  int count = 0;
  for (const char* k : kKinds)
    if (m.Has(k)) {
      kind = k;
      ++count;
    }
  if (count != 1) {
    m.context()->Error(m.mark(), path,
                       path + ": give exactly one of capsule, sphere, frustum (or cone), "
                              "ellipsoid, box");
    return;
  }
  MapReader s = m.Map(kind);
  using K = PrimitiveProblem::Kind;
  if (kind == "capsule") {
    p->kind = K::kCapsule;
    p->end0_B = RequiredVector3(s, "from", dim::kLength);
    p->end1_B = RequiredVector3(s, "to", dim::kLength);
    p->radius = s.RequiredQuantity("radius", dim::kLength).value_or(0.0);
  } else if (kind == "sphere") {
    p->kind = K::kCapsule;
    p->end0_B = p->end1_B = RequiredVector3(s, "center", dim::kLength);
    p->radius = s.RequiredQuantity("radius", dim::kLength).value_or(0.0);
  } else if (kind == "frustum" || kind == "cone") {
    p->kind = K::kFrustum;
    p->end0_B = RequiredVector3(s, "from", dim::kLength);
    p->end1_B = RequiredVector3(s, "to", dim::kLength);
    p->radius0 = s.RequiredQuantity("radius_from", dim::kLength).value_or(0.0);
    p->radius1 = s.Quantity("radius_to", dim::kLength, 0.0);
  } else if (kind == "ellipsoid") {
    p->kind = K::kEllipsoid;
    p->center_B = RequiredVector3(s, "center", dim::kLength);
    p->half_extents = RequiredVector3(s, "semi_axes", dim::kLength);
    ReadEuler(s, &p->euler);
  } else {
    p->kind = K::kBox;
    p->center_B = RequiredVector3(s, "center", dim::kLength);
    p->half_extents = RequiredVector3(s, "half_extents", dim::kLength);
    p->radius = s.Quantity("rounding", dim::kLength, 0.0);
    ReadEuler(s, &p->euler);
  }
  s.CheckUnknownKeys();
  // Sizes may be placeholders after an error in this element.
  if (m.context()->diagnostics().size() != errors_before) return;
  try {
    sim::CompilePrimitive(*p);
  } catch (const std::invalid_argument& e) {
    m.context()->SubtreeError(m.mark(), path, path + ": " + e.what());
  }
}

bool CheckName(MapReader& m, const std::string& path, const std::string& name,
               std::set<std::string>* seen) {
  if (name.empty()) return false;
  if (!seen->insert(name).second) {
    m.Error("name", path + ".name: duplicate name '" + name + "' in this body's geometry");
    return false;
  }
  if (name.find('.') != std::string::npos) {
    m.Error("name", path + ".name: '" + name + "' must not contain '.' (it becomes a channel name)");
    return false;
  }
  return true;
}

const std::vector<std::pair<std::string, GeometryProblem::Coordinates>> kCoordinates = {
    {"body", GeometryProblem::Coordinates::kBody},
    {"reference", GeometryProblem::Coordinates::kReference}};

const std::vector<std::pair<std::string, sim::PlumeBoundaryProblem::Model>> kPlumeBoundaryModels = {
    {"fixed_cone", sim::PlumeBoundaryProblem::Model::kFixedCone},
    {"prandtl_meyer", sim::PlumeBoundaryProblem::Model::kPrandtlMeyer}};

nlohmann::ordered_json Vec(const std::array<double, 3>& v) {
  return nlohmann::ordered_json::array({v[0], v[1], v[2]});
}

}  // namespace

void ReadBodyGeometry(MapReader m, GeometryProblem* g, size_t engine_count) {
  if (!m.present()) return;
  g->coordinates = m.Enum<GeometryProblem::Coordinates>("coordinates", kCoordinates,
                                                        GeometryProblem::Coordinates::kBody);
  sim::BodyGeometryProblem& s = g->shapes;
  std::set<std::string> names;
  ForEachListElement(m, "outline", "primitives", [&](MapReader& e, const std::string& p, size_t) {
    PrimitiveProblem prim;
    ReadPrimitive(e, p, &prim);
    if (!prim.name.empty()) CheckName(e, p, prim.name, &names);
    s.outline.primitives.push_back(prim);
  });
  ForEachListElement(m, "clearance_points", "points", [&](MapReader& e, const std::string& p, size_t) {
    sim::ClearancePointProblem c;
    c.name = e.RequiredString("name").value_or("");
    CheckName(e, p, c.name, &names);
    c.position_B = RequiredVector3(e, "position", dim::kLength);
    s.clearance_points.push_back(c);
  });
  ForEachListElement(m, "pilot_stations", "stations", [&](MapReader& e, const std::string& p, size_t) {
    sim::PilotStationProblem c;
    c.name = e.RequiredString("name").value_or("");
    CheckName(e, p, c.name, &names);
    c.position_B = RequiredVector3(e, "position", dim::kLength);
    s.pilot_stations.push_back(c);
  });
  ForEachListElement(m, "plumes", "plumes", [&](MapReader& e, const std::string& p, size_t) {
    const size_t errors_before = e.context()->diagnostics().size();
    sim::PlumeProblem c;
    c.name = e.RequiredString("name").value_or("");
    CheckName(e, p, c.name, &names);
    c.exit_B = RequiredVector3(e, "exit", dim::kLength);
    c.direction_B = e.Vector<3>("direction", dim::kDimensionless, c.direction_B);
    c.exit_radius = e.Quantity("exit_radius", dim::kLength, 0.0);
    c.engine = static_cast<int>(e.Integer("engine", -1, -1, 1000));
    if (c.engine >= 0 && static_cast<size_t>(c.engine) >= engine_count)
      e.Error("engine", ChildPath(p, "engine") + ": engine " + std::to_string(c.engine) +
                            " does not exist (the body has " + std::to_string(engine_count) +
                            " engines, numbered from 0)");
    MapReader bm = e.Map("boundary");
    sim::PlumeBoundaryProblem& bd = c.boundary;
    bd.model = bm.Enum<sim::PlumeBoundaryProblem::Model>("model", kPlumeBoundaryModels, bd.model);
    const bool fixed = bd.model == sim::PlumeBoundaryProblem::Model::kFixedCone;
    if (!fixed) {
      bd.exit_mach = bm.RequiredQuantity("exit_mach", dim::kDimensionless).value_or(0.0);
      bd.exit_pressure = bm.RequiredQuantity("exit_pressure", dim::kPressure).value_or(0.0);
      bd.gamma = bm.Quantity("gamma", dim::kDimensionless, bd.gamma);
      bd.nozzle_half_angle = bm.Quantity("nozzle_half_angle", dim::kAngle, bd.nozzle_half_angle);
      bd.max_half_angle = bm.Quantity("max_half_angle", dim::kAngle, bd.max_half_angle);
    }
    bm.CheckUnknownKeys();
    // A fixed cone needs its half-angle; a boundary from the ambient pressure finds it.
    c.half_angle = fixed ? e.RequiredQuantity("half_angle", dim::kAngle).value_or(0.0)
                         : e.Quantity("half_angle", dim::kAngle, 0.0);
    c.length = e.RequiredQuantity("length", dim::kLength).value_or(0.0);
    const YAML::Node imp = e.Node("impingement");
    if (imp.IsDefined() && imp.IsScalar()) {
      c.impingement.enabled = e.Bool("impingement", false);
    } else {
      MapReader im = e.Map("impingement");
      c.impingement.enabled = im.Bool("enabled", im.present());
      c.impingement.rings = static_cast<int>(im.Integer("rings", c.impingement.rings, 1, 1000));
      c.impingement.sectors = static_cast<int>(im.Integer("sectors", c.impingement.sectors, 1, 1000));
      im.CheckUnknownKeys();
    }
    if (e.context()->diagnostics().size() == errors_before) {
      try {
        sim::PlumeOutline(c);
        const std::string bad = sim::ValidatePlumeBoundary(bd);
        if (!bad.empty()) throw std::invalid_argument("plume '" + c.name + "': " + bad);
      } catch (const std::invalid_argument& ex) {
        e.context()->SubtreeError(e.mark(), p, p + ": " + ex.what());
      }
    }
    s.plumes.push_back(c);
  });
  m.CheckUnknownKeys();
}

void ReadClearance(MapReader m, const std::vector<sim::BodyProblem>& bodies,
                   sim::ClearanceProblem* c) {
  if (!m.present()) return;
  c->defaults = m.Bool("defaults", !(m.Has("pairs") || m.Has("points") || m.Has("plumes")));
  MapReader r = m.Map("recontact");
  c->recontact_event = r.Bool("event", c->recontact_event);
  c->stop_on_recontact = r.Bool("stop", c->stop_on_recontact);
  r.CheckUnknownKeys();
  auto body = [&](const std::string& name) -> const sim::BodyProblem* {
    for (const sim::BodyProblem& b : bodies)
      if (b.name == name) return &b;
    return nullptr;
  };
  auto check_body = [&](MapReader& e, const std::string& key, const std::string& p,
                        bool needs_outline) -> const sim::BodyProblem* {
    const std::optional<std::string> name = e.RequiredString(key);
    if (!name) return nullptr;
    const sim::BodyProblem* b = body(*name);
    if (!b) {
      e.Error(key, ChildPath(p, key) + ": no body '" + *name + "' in bodies");
    } else if (needs_outline && b->geometry.shapes.outline.primitives.empty()) {
      e.Error(key, ChildPath(p, key) + ": body '" + *name + "' has no geometry.outline");
      return nullptr;
    }
    return b;
  };
  ForEachListElement(m, "pairs", "pairs {a, b}", [&](MapReader& e, const std::string& p, size_t) {
    ClearanceMonitorProblem mon;
    mon.kind = ClearanceMonitorProblem::Kind::kPair;
    const sim::BodyProblem* a = check_body(e, "a", p, true);
    const sim::BodyProblem* b = check_body(e, "b", p, true);
    if (!a || !b) return;
    if (a == b) return e.Error("b", p + ": a pair needs two different bodies");
    mon.body = a->name;
    mon.other = b->name;
    c->monitors.push_back(mon);
  });
  for (const char* key : {"points", "plumes"}) {
    const bool point = std::string(key) == "points";
    ForEachListElement(m, key, point ? "{body, point, other}" : "{body, plume, other}",
                       [&](MapReader& e, const std::string& p, size_t) {
      ClearanceMonitorProblem mon;
      mon.kind = point ? ClearanceMonitorProblem::Kind::kPoint : ClearanceMonitorProblem::Kind::kPlume;
      const sim::BodyProblem* a = check_body(e, "body", p, false);
      const std::optional<std::string> feature = e.RequiredString(point ? "point" : "plume");
      const sim::BodyProblem* b = check_body(e, "other", p, true);
      if (!a || !b || !feature) return;
      if (a == b) return e.Error("other", p + ": 'other' must be another body");
      bool found = false;
      if (point) {
        for (const auto& q : a->geometry.shapes.clearance_points) found |= q.name == *feature;
      } else {
        for (const auto& q : a->geometry.shapes.plumes) found |= q.name == *feature;
      }
      if (!found)
        return e.Error(point ? "point" : "plume", p + ": body '" + a->name + "' has no " +
                                                      (point ? "clearance point '" : "plume '") +
                                                      *feature + "'");
      mon.body = a->name;
      mon.feature = *feature;
      mon.other = b->name;
      c->monitors.push_back(mon);
    });
  }
  m.CheckUnknownKeys();
}

nlohmann::ordered_json GeometryJson(const GeometryProblem& g) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["coordinates"] = g.coordinates == GeometryProblem::Coordinates::kBody ? "body" : "reference";
  ordered_json outline = ordered_json::array();
  for (const PrimitiveProblem& p : g.shapes.outline.primitives) {
    ordered_json e;
    if (!p.name.empty()) e["name"] = p.name;
    auto euler = [&] {
      return ordered_json{{"roll", p.euler[0]}, {"pitch", p.euler[1]}, {"yaw", p.euler[2]}};
    };
    switch (p.kind) {
      case PrimitiveProblem::Kind::kCapsule:
        e["capsule"] = {{"from", Vec(p.end0_B)}, {"to", Vec(p.end1_B)}, {"radius", p.radius}};
        break;
      case PrimitiveProblem::Kind::kFrustum:
        e["frustum"] = {{"from", Vec(p.end0_B)}, {"to", Vec(p.end1_B)},
                        {"radius_from", p.radius0}, {"radius_to", p.radius1}};
        break;
      case PrimitiveProblem::Kind::kEllipsoid:
        e["ellipsoid"] = {{"center", Vec(p.center_B)}, {"semi_axes", Vec(p.half_extents)},
                          {"euler", euler()}};
        break;
      case PrimitiveProblem::Kind::kBox:
        e["box"] = {{"center", Vec(p.center_B)}, {"half_extents", Vec(p.half_extents)},
                    {"rounding", p.radius}, {"euler", euler()}};
        break;
    }
    outline.push_back(e);
  }
  j["outline"] = outline;
  ordered_json points = ordered_json::array(), stations = ordered_json::array(),
               plumes = ordered_json::array();
  for (const auto& p : g.shapes.clearance_points)
    points.push_back({{"name", p.name}, {"position", Vec(p.position_B)}});
  for (const auto& p : g.shapes.pilot_stations)
    stations.push_back({{"name", p.name}, {"position", Vec(p.position_B)}});
  for (const auto& p : g.shapes.plumes) {
    ordered_json e = {{"name", p.name}, {"exit", Vec(p.exit_B)}, {"direction", Vec(p.direction_B)},
                      {"exit_radius", p.exit_radius}, {"half_angle", p.half_angle},
                      {"length", p.length}};
    // Only what is not the default, so that the resolved JSON of a fixed cone stays as it was.
    if (p.engine >= 0) e["engine"] = p.engine;
    const sim::PlumeBoundaryProblem& b = p.boundary;
    if (b.model != sim::PlumeBoundaryProblem::Model::kFixedCone)
      e["boundary"] = {{"model", "prandtl_meyer"}, {"exit_mach", b.exit_mach},
                       {"exit_pressure", b.exit_pressure}, {"gamma", b.gamma},
                       {"nozzle_half_angle", b.nozzle_half_angle},
                       {"max_half_angle", b.max_half_angle}};
    if (p.impingement.enabled)
      e["impingement"] = {{"enabled", true}, {"rings", p.impingement.rings},
                          {"sectors", p.impingement.sectors}};
    plumes.push_back(e);
  }
  j["clearance_points"] = points;
  j["pilot_stations"] = stations;
  j["plumes"] = plumes;
  return j;
}

nlohmann::ordered_json ClearanceJson(const sim::ClearanceProblem& c) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["defaults"] = c.defaults;
  ordered_json pairs = ordered_json::array(), points = ordered_json::array(),
               plumes = ordered_json::array();
  for (const ClearanceMonitorProblem& m : c.monitors) {
    switch (m.kind) {
      case ClearanceMonitorProblem::Kind::kPair:
        pairs.push_back({{"a", m.body}, {"b", m.other}});
        break;
      case ClearanceMonitorProblem::Kind::kPoint:
        points.push_back({{"body", m.body}, {"point", m.feature}, {"other", m.other}});
        break;
      case ClearanceMonitorProblem::Kind::kPlume:
        plumes.push_back({{"body", m.body}, {"plume", m.feature}, {"other", m.other}});
        break;
    }
  }
  j["pairs"] = pairs;
  j["points"] = points;
  j["plumes"] = plumes;
  j["recontact"] = {{"event", c.recontact_event}, {"stop", c.stop_on_recontact}};
  return j;
}

}  // namespace sepsim::io
