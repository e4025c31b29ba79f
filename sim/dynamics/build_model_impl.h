// BuildModel<T>: Problem (plain double) + parameters by path → Model<T>.
// The paths mirror the scenario file's keys (io/SCENARIO.md).
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sim/core/rotation.h"
#include "sim/dynamics/environment_eval.h"
#include "sim/dynamics/model.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/build_mechanism_impl.h"
#include "sim/dynamics/clearance_channels_impl.h"

namespace sepsim::sim {

template <typename T>
int Model<T>::FindBody(const std::string& body_name) const {
  for (size_t i = 0; i < bodies.size(); ++i)
    if (bodies[i].name == body_name) return static_cast<int>(i);
  return -1;
}

namespace build_detail {

template <typename T>
Vector3<T> Vec3(const Parameters<T>& P, const std::string& path, const std::array<double, 3>& v) {
  return Vector3<T>(P.Get(Path(path, 0), v[0]), P.Get(Path(path, 1), v[1]),
                    P.Get(Path(path, 2), v[2]));
}

inline Vector3<double> Vec3d(const std::array<double, 3>& v) { return {v[0], v[1], v[2]}; }

inline EnvironmentModel BuildEnvironment(const Problem& pr) {
  EnvironmentModel e;
  e.shape = pr.earth.shape;
  e.rotating = pr.earth.rotating && pr.earth.shape != EarthProblem::Shape::kFlat;
  e.earth.equatorial_radius = pr.earth.equatorial_radius;
  e.earth.inverse_flattening =
      pr.earth.shape == EarthProblem::Shape::kWgs84 ? pr.earth.inverse_flattening : 0.0;
  e.earth.rotation_rate = e.rotating ? pr.earth.omega : 0.0;
  e.earth.gravitational_parameter = pr.earth.mu;
  e.gravity = pr.gravity.model;
  e.g0 = pr.gravity.g0;
  e.zonal.mu = pr.earth.mu;
  e.zonal.radius = pr.gravity.reference_radius;
  e.zonal.j2 = pr.gravity.j2;
  const bool j234 = pr.gravity.model == GravityProblem::Model::kJ2J3J4;
  e.zonal.j3 = j234 ? pr.gravity.j3 : 0.0;
  e.zonal.j4 = j234 ? pr.gravity.j4 : 0.0;
  e.relief.g0 = pr.gravity.g0;
  e.relief.radius = pr.earth.equatorial_radius;
  e.atmosphere = pr.atmosphere.model;
  e.exponential.scale_height = pr.atmosphere.scale_height;
  e.exponential.reference_altitude = pr.atmosphere.reference_altitude;
  e.exponential.reference_density = pr.atmosphere.reference_density;
  if (pr.atmosphere.temperature) e.exponential.temperature = *pr.atmosphere.temperature;
  e.wind.steady_N = Vec3d(pr.wind.steady_ned);
  e.wind.shear_N = Vec3d(pr.wind.shear_ned);
  e.wind.reference_altitude = pr.wind.shear_reference_altitude;
  return e;
}

/// Aerodynamic uncertainty (io/SCENARIO.md, bodies.NAME.aero.scale / .bias): each
/// coefficient C ← scale·C + bias, read at ap.scale.C and ap.bias.C for every coefficient
/// the body's model has. The constant model's coefficients take them here; a database's
/// outputs at every evaluation (DatabaseAeroAdjustment), and only when one was given, so a
/// body without uncertainty evaluates exactly as before. A table model's values are
/// parameters too: ap.<output>.values[k] (k row-major, last axis fastest, as in the file).
template <typename T>
void BuildAeroAdjustment(const AeroProblem& a, const std::string& ap, const Parameters<T>& P,
                         BodyModel<T>* m) {
  const auto nominal = [](const std::map<std::string, double>& given, const char* name, double dflt) {
    const auto it = given.find(name);
    return it == given.end() ? dflt : it->second;
  };
  const bool given = !a.coefficient_scale.empty() || !a.coefficient_bias.empty() ||
                     P.AnySetUnder(ap + ".scale.") || P.AnySetUnder(ap + ".bias.");
  if (a.model == AeroProblem::Model::kConstant) {
    ConstantAeroModel<T>& c = m->aero;
    const std::pair<const char*, T*> coefficients[] = {
        {"CA", &c.CA}, {"CY", &c.CY}, {"CN", &c.CN}, {"CD", &c.CD}, {"CL", &c.CL}, {"CS", &c.CYw},
        {"Cl", &c.Cl}, {"Cm", &c.Cm}, {"Cn", &c.Cn}, {"Clp", &c.Clp}, {"Cmq", &c.Cmq}, {"Cnr", &c.Cnr}};
    for (const auto& [name, value] : coefficients) {
      const T s = P.Get(ap + ".scale." + name, nominal(a.coefficient_scale, name, 1.0));
      const T b = P.Get(ap + ".bias." + name, nominal(a.coefficient_bias, name, 0.0));
      if (given) *value = s * *value + b;
    }
    return;
  }
  if (!m->aero_db.enabled) return;
  DatabaseAeroAdjustment<T>& adj = m->aero_adjust;
  adj.scaled = given;
  for (int o = 0; o < kNumAeroOutputs; ++o) {
    adj.scale[o] = T(1.0);
    adj.bias[o] = T(0.0);
    if (m->aero_db.outputs[o] < 0) continue;
    const char* name = kAeroOutputNames[o];
    adj.scale[o] = P.Get(ap + ".scale." + name, nominal(a.coefficient_scale, name, 1.0));
    adj.bias[o] = P.Get(ap + ".bias." + name, nominal(a.coefficient_bias, name, 0.0));
  }
  if (!m->aero_db.table) return;
  const TableSet& set = *m->aero_db.table;
  std::vector<std::vector<T>> values(set.outputs.size());
  bool any = false;
  for (int o = 0; o < kNumAeroOutputs; ++o) {
    const int k = m->aero_db.outputs[o];
    if (k < 0 || !values[k].empty()) continue;
    const std::string vp = ap + "." + set.outputs[k].name + ".values";
    const bool set_here = P.AnySetUnder(vp + "[");
    const std::vector<double>& v = set.outputs[k].table.values();
    if (set_here) values[k].reserve(v.size());
    for (size_t j = 0; j < v.size(); ++j) {
      const T x = P.Get(Path(vp, static_cast<int>(j)), v[j]);
      if (set_here) values[k].push_back(x);
    }
    any = any || set_here;
  }
  if (any) adj.table_values = std::move(values);
}

template <typename T>
BodyModel<T> BuildBody(const BodyProblem& bp, const Parameters<T>& P) {
  const std::string b = "bodies." + bp.name;
  BodyModel<T> m;
  m.name = bp.name;
  // A DAVE-ML mass model gives mass, inertia and CG (bp holds its values at the start): no
  // paths of their own, so a study that sets one is told the path is not read.
  const bool own = !bp.mass_model.enabled;
  m.mass = own ? P.Get(b + ".mass", bp.mass) : T(bp.mass);
  const std::string in = b + ".inertia";
  auto get = [&](const std::string& path, double v) { return own ? P.Get(path, v) : T(v); };
  const T Ixx = get(in + ".xx", bp.Ixx), Iyy = get(in + ".yy", bp.Iyy),
          Izz = get(in + ".zz", bp.Izz), Ixy = get(in + ".xy", bp.Ixy),
          Ixz = get(in + ".xz", bp.Ixz), Iyz = get(in + ".yz", bp.Iyz);
  m.I_B << Ixx, -Ixy, -Ixz, -Ixy, Iyy, -Iyz, -Ixz, -Iyz, Izz;
  m.I_inv_B = m.I_B.inverse();
  m.inertia_diagonal = IsExactlyZero(Ixy) && IsExactlyZero(Ixz) && IsExactlyZero(Iyz);
  m.p_RefCg_Ref = own ? Vec3(P, b + ".cg", bp.cg_reference)
                      : Vector3<T>(T(bp.cg_reference[0]), T(bp.cg_reference[1]), T(bp.cg_reference[2]));
  const AeroProblem& a = bp.aero;
  const std::string ap = b + ".aero";
  m.aero.enabled = a.model == AeroProblem::Model::kConstant;
  m.aero_ref.area = P.Get(ap + ".reference.area", a.reference_area);
  m.aero_ref.span = P.Get(ap + ".reference.span", a.reference_span);
  m.aero_ref.chord = P.Get(ap + ".reference.chord", a.reference_chord);
  // Moment reference point: reference coordinates → body axes from the CG
  // (x = −Δstation, y = ΔBL, z = −ΔWL).
  const Vector3<T> p_Mrc_Ref =
      Vec3(P, ap + ".reference.moment_point", a.moment_reference_ref.value_or(bp.cg_reference));
  const Vector3<T> d_Ref = p_Mrc_Ref - m.p_RefCg_Ref;
  m.aero_ref.p_CgRef_B = Vector3<T>(-d_Ref[0], d_Ref[1], -d_Ref[2]);
  const std::string c = ap + ".coefficients";
  m.aero.CA = P.Get(c + ".CA", a.CA);
  m.aero.CY = P.Get(c + ".CY", a.CY);
  m.aero.CN = P.Get(c + ".CN", a.CN);
  m.aero.CD = P.Get(c + ".CD", a.CD);
  m.aero.CL = P.Get(c + ".CL", a.CL);
  m.aero.CYw = P.Get(c + ".CS", a.CS);
  m.aero.Cl = P.Get(c + ".Cl", a.Cl);
  m.aero.Cm = P.Get(c + ".Cm", a.Cm);
  m.aero.Cn = P.Get(c + ".Cn", a.Cn);
  const std::string d = ap + ".damping";
  m.aero.Clp = P.Get(d + ".Clp", a.Clp);
  m.aero.Cmq = P.Get(d + ".Cmq", a.Cmq);
  m.aero.Cnr = P.Get(d + ".Cnr", a.Cnr);
  m.aero.min_airspeed = a.min_airspeed_for_damping;
  m.propulsion = BuildBodyPropulsion(bp, m.p_RefCg_Ref, P);
  if (a.model == AeroProblem::Model::kTable || a.model == AeroProblem::Model::kDaveml)
    m.aero_db = BuildDatabaseAero(a, bp.name);
  BuildAeroAdjustment(a, ap, P, &m);
  return m;
}

/// Initial 13-state of a body from its geodetic (or flat) position, NED velocity,
/// Euler angles and body rates.
template <typename T>
void InitialBodyState(const EnvironmentModel& env, const T& t0, const BodyProblem& bp,
                      const Parameters<T>& P, VectorX<T>* x, int o) {
  const std::string ip = "bodies." + bp.name + ".initial";
  const InitialStateProblem& ic = bp.initial;
  const T lat = P.Get(ip + ".latitude", ic.latitude);
  const T lon = P.Get(ip + ".longitude", ic.longitude);
  const T alt = P.Get(ip + ".altitude", ic.altitude);
  const Vector3<T> v_N = Vec3(P, ip + ".velocity_ned", ic.velocity_ned);
  const T roll = P.Get(ip + ".euler.roll", ic.euler[0]);
  const T pitch = P.Get(ip + ".euler.pitch", ic.euler[1]);
  const T yaw = P.Get(ip + ".euler.yaw", ic.euler[2]);
  const Vector3<T> rate(P.Get(ip + ".rates.p", ic.rate_B[0]), P.Get(ip + ".rates.q", ic.rate_B[1]),
                        P.Get(ip + ".rates.r", ic.rate_B[2]));
  Vector3<T> p_W, v_W;
  Matrix3<T> R_WN;
  if (env.shape == EarthProblem::Shape::kFlat) {
    p_W = Vector3<T>(P.Get(ip + ".position[0]", ic.position_W[0]),
                     P.Get(ip + ".position[1]", ic.position_W[1]), T(-alt));
    R_WN.setIdentity();
    v_W = v_N;
  } else {
    const Matrix3<T> R_WE = RotationEciFromEcef(t0, env.earth.rotation_rate);
    const Vector3<T> p_E = EcefFromGeodetic(lat, lon, alt, env.earth);
    p_W = R_WE * p_E;
    R_WN = R_WE * RotationEcefFromNed(lat, lon);
    const Vector3<T> w_E_W(T(0.0), T(0.0), T(env.earth.rotation_rate));
    v_W = R_WN * v_N + w_E_W.cross(p_W);
  }
  const Matrix3<T> R_WB = R_WN * RotationFromEuler321(roll, pitch, yaw);
  Vector3<T> w_B = rate;
  if (ic.rate_relative_to_earth) {
    const Vector3<T> w_E_W(T(0.0), T(0.0), T(env.earth.rotation_rate));
    w_B += R_WB.transpose() * w_E_W;
  }
  x->template segment<3>(o) = p_W;
  x->template segment<3>(o + 3) = v_W;
  x->template segment<4>(o + 6) = QuaternionFromRotation(R_WB);
  x->template segment<3>(o + 10) = w_B;
}

/// Body axes from the CG of a point given in reference coordinates (station aft, butt line
/// right, waterline up), as body_propulsion.cc does.
template <typename T>
Vector3<T> BodyFromReference(const Vector3<T>& p_ref, const Vector3<T>& p_RefCg_Ref) {
  const Vector3<T> d = p_ref - p_RefCg_Ref;
  return Vector3<T>(-d[0], d[1], -d[2]);
}

template <typename T>
int AddTrigger(Model<T>* m, const std::string& event, const T& delay) {
  TriggerModel<T> tr;
  tr.event = event;
  tr.delay = delay;
  m->triggers.push_back(tr);
  return static_cast<int>(m->triggers.size()) - 1;
}

template <typename T>
int BodyIndex(const Model<T>& m, const std::string& name, const std::string& path) {
  const int b = m.FindBody(name);
  if (b < 0) throw std::invalid_argument(path + ": no body '" + name + "'");
  return b;
}

/// The parameters springs.<name>.…: point_a[k], point_b[k], free_length, stroke, stiffness,
/// preload, force.values[k].
template <typename T>
BodySpringModel<T> BuildSpring(const SpringProblem& sp, const Model<T>& m, const Parameters<T>& P) {
  const std::string p = "springs." + sp.name;
  BodySpringModel<T> s;
  s.name = sp.name;
  s.body_a = BodyIndex(m, sp.body_a, p + ".body_a");
  s.body_b = BodyIndex(m, sp.body_b, p + ".body_b");
  if (s.body_a == s.body_b) throw std::invalid_argument(p + ": a spring needs two different bodies");
  SpringModel<T>& k = s.spring;
  k.p_AoSa_A = BodyFromReference(Vec3(P, p + ".point_a", sp.point_a_reference),
                                 m.bodies[s.body_a].p_RefCg_Ref);
  k.p_BoSb_B = BodyFromReference(Vec3(P, p + ".point_b", sp.point_b_reference),
                                 m.bodies[s.body_b].p_RefCg_Ref);
  k.free_length = P.Get(p + ".free_length", sp.free_length);
  k.stroke = P.Get(p + ".stroke", sp.stroke);
  if (sp.law == SpringProblem::Law::kLinear) {
    k.kind = SpringModel<T>::Kind::kLinear;
    k.stiffness = P.Get(p + ".stiffness", sp.stiffness);
    k.preload = P.Get(p + ".preload", sp.preload);
  } else {
    k.kind = SpringModel<T>::Kind::kTable;
    k.force.x = sp.force.breakpoints;
    for (size_t i = 0; i < sp.force.values.size(); ++i)
      k.force.y.push_back(P.Get(Path(p + ".force.values", static_cast<int>(i)), sp.force.values[i]));
    k.force.out_of_range = Extrapolation::kHold;
  }
  const std::string e = ValidateSpring(k);
  if (!e.empty()) throw std::invalid_argument(p + ": " + e);
  return s;
}

/// Event-started engine cutoffs, thrusters and throttle schedules of
/// every body become triggers.
template <typename T>
void BuildPropulsionTriggers(const Problem& problem, Model<T>* m) {
  for (size_t b = 0; b < problem.bodies.size(); ++b) {
    const BodyProblem& bp = problem.bodies[b];
    BodyPropulsionModel<T>& prop = m->bodies[b].propulsion;
    for (size_t i = 0; i < bp.engines.size(); ++i)
      if (!bp.engines[i].cutoff_event.empty() && bp.engines[i].cutoff != EngineProblem::Cutoff::kNone)
        prop.cutoff_trigger[i] = AddTrigger(m, bp.engines[i].cutoff_event, T(0.0));
    for (size_t i = 0; i < bp.engines.size(); ++i)
      if (!bp.engines[i].start_event.empty())
        prop.ignition_trigger[i] = AddTrigger(m, bp.engines[i].start_event, T(0.0));
    for (size_t j = 0; j < bp.thrusters.size(); ++j)
      if (!bp.thrusters[j].fire_event.empty())
        prop.fire_trigger[j] = AddTrigger(m, bp.thrusters[j].fire_event, T(0.0));
    if (bp.throttle.enabled && !bp.throttle.start_event.empty())
      prop.start_trigger = AddTrigger(m, bp.throttle.start_event, T(0.0));
  }
}

/// Tanks (states from extra_base + extra_state_size on), the variable mass properties of
/// the bodies that carry them and the engines' feeds. Paths (prefix bodies.<name>.):
/// tanks[i].capacity, .propellant; empty.cg[k], empty.inertia.xx … yz; engines[i].isp
/// (body_propulsion.cc).
template <typename T, typename ParamsOfBody>
void BuildTanks(const Problem& problem, const ParamsOfBody& params_of_body, int extra_base, Model<T>* m) {
  for (size_t b = 0; b < problem.bodies.size(); ++b) {
    const BodyProblem& bp = problem.bodies[b];
    if (bp.tanks.empty()) continue;
    const Parameters<T>& P = params_of_body(static_cast<int>(b));
    const std::string pre = "bodies." + bp.name;
    BodyModel<T>& body = m->bodies[b];
    MassPropertiesModel<T>& mm = body.mass_model;
    mm.enabled = true;
    mm.capacity = T(0.0);
    for (size_t i = 0; i < bp.tanks.size(); ++i) {
      const TankProblem& tp = bp.tanks[i];
      const std::string p = Path(pre + ".tanks", static_cast<int>(i));
      TankModel<T> tank;
      tank.name = tp.name;
      tank.body = static_cast<int>(b);
      tank.state = extra_base + m->extra_state_size++;
      tank.capacity = P.Get(p + ".capacity", tp.capacity);
      tank.initial = P.Get(p + ".propellant", tp.propellant);
      if (!(ValueOf(tank.capacity) > 0.0))
        throw std::invalid_argument(p + ".capacity: must be positive");
      if (!(ValueOf(tank.initial) >= 0.0 && ValueOf(tank.initial) <= ValueOf(tank.capacity)))
        throw std::invalid_argument(p + ".propellant: must be within [0, capacity]");
      for (const TankModel<T>& other : m->tanks)
        if (other.name == tank.name)
          throw std::invalid_argument(p + ": duplicate tank name '" + tank.name + "'");
      mm.capacity += tank.capacity;
      mm.tanks.push_back(static_cast<int>(m->tanks.size()));
      m->tanks.push_back(tank);
    }
    if (bp.mass_model.enabled) continue;  // the DAVE-ML model gives the mass properties (below)
    mm.empty_mass = body.mass - mm.capacity;
    if (!(ValueOf(mm.empty_mass) > 0.0))
      throw std::invalid_argument(pre + ": the tanks' capacity leaves no empty mass (mass " +
                                  std::to_string(ValueOf(body.mass)) + " kg)");
    mm.I_full_B = body.I_B;
    const std::string in = pre + ".empty.inertia";
    const EmptyMassProblem& e = bp.empty;
    const T Ixx = P.Get(in + ".xx", e.Ixx), Iyy = P.Get(in + ".yy", e.Iyy),
            Izz = P.Get(in + ".zz", e.Izz), Ixy = P.Get(in + ".xy", e.Ixy),
            Ixz = P.Get(in + ".xz", e.Ixz), Iyz = P.Get(in + ".yz", e.Iyz);
    mm.I_empty_B << Ixx, -Ixy, -Ixz, -Ixy, Iyy, -Iyz, -Ixz, -Iyz, Izz;
    mm.inertia_diagonal = body.inertia_diagonal && IsExactlyZero(Ixy) && IsExactlyZero(Ixz) &&
                          IsExactlyZero(Iyz);
    mm.cg_empty_B = BodyFromReference(Vec3(P, pre + ".empty.cg", e.cg_reference), body.p_RefCg_Ref);
    mm.cg_moves = ValueOf(mm.cg_empty_B.norm()) > 0.0;
    if (mm.cg_moves) {
      // Joint, spring and outline points are held from the full CG (model.h).
      for (const JointProblem& jp : problem.joints)
        if (jp.parent == bp.name || jp.child == bp.name)
          throw std::invalid_argument(pre + ".empty.cg: a moving CG is not supported on a body "
                                      "with joints (joint '" + jp.name + "'); give the full CG");
      for (const SpringProblem& sp : problem.springs)
        if (sp.body_a == bp.name || sp.body_b == bp.name)
          throw std::invalid_argument(pre + ".empty.cg: a moving CG is not supported on a body "
                                      "with springs (spring '" + sp.name + "')");
      if (!bp.geometry.empty())
        throw std::invalid_argument(pre + ".empty.cg: a moving CG is not supported on a body "
                                    "with geometry");
    }
  }
  // DAVE-ML mass models (sim/dynamics/daveml_mass.h): the tanks and switches their inputs
  // read. The CG moves with the model's output, so the same restrictions as a moving CG.
  std::vector<std::string> tank_names;
  for (const TankModel<T>& tank : m->tanks) tank_names.push_back(tank.name);
  for (size_t b = 0; b < problem.bodies.size(); ++b) {
    const BodyProblem& bp = problem.bodies[b];
    if (!bp.mass_model.enabled) continue;
    const std::string pre = "bodies." + bp.name + ".mass_properties";
    MassPropertiesModel<T>& mm = m->bodies[b].mass_model;
    mm.enabled = true;
    mm.cg_moves = true;
    mm.daveml = std::make_shared<const DavemlMassModel>(BuildDavemlMass(bp.mass_model, bp.name, tank_names));
    mm.daveml_source.clear();
    for (const DavemlMassInput& in : mm.daveml->inputs) {
      int src = -1;
      if (in.kind == DavemlMassInput::Kind::kEvent) {
        src = static_cast<int>(m->mass_switches.size());
        m->mass_switches.push_back({static_cast<int>(b), AddTrigger(m, in.name, T(0.0))});
      } else if (in.kind != DavemlMassInput::Kind::kConstant) {
        for (size_t k = 0; k < m->tanks.size(); ++k)
          if (m->tanks[k].name == in.name) src = static_cast<int>(k);
      }
      mm.daveml_source.push_back(src);
    }
    for (const JointProblem& jp : problem.joints)
      if (jp.parent == bp.name || jp.child == bp.name)
        throw std::invalid_argument(pre + ": a mass model is not supported on a body with joints "
                                    "(joint '" + jp.name + "')");
    for (const SpringProblem& sp : problem.springs)
      if (sp.body_a == bp.name || sp.body_b == bp.name)
        throw std::invalid_argument(pre + ": a mass model is not supported on a body with "
                                    "springs (spring '" + sp.name + "')");
    if (!bp.geometry.empty())
      throw std::invalid_argument(pre + ": a mass model is not supported on a body with geometry");
  }
  // Engine feeds: tank names in order of use; a tank on another body needs a joint between
  // the two bodies (the cross-feed line is open while one of them is attached).
  for (size_t b = 0; b < problem.bodies.size(); ++b) {
    const BodyProblem& bp = problem.bodies[b];
    bool any = false;
    for (const EngineProblem& ep : bp.engines) any = any || !ep.tanks.empty();
    if (!any) continue;
    BodyModel<T>& body = m->bodies[b];
    body.engine_feeds.resize(bp.engines.size());
    for (size_t i = 0; i < bp.engines.size(); ++i) {
      const std::string p = Path("bodies." + bp.name + ".engines", static_cast<int>(i)) + ".tank";
      for (const std::string& name : bp.engines[i].tanks) {
        EngineFeed feed;
        for (size_t k = 0; k < m->tanks.size(); ++k)
          if (m->tanks[k].name == name) feed.tank = static_cast<int>(k);
        if (feed.tank < 0) throw std::invalid_argument(p + ": no tank '" + name + "'");
        const int tb = m->tanks[feed.tank].body;
        if (tb != static_cast<int>(b)) {
          const std::string& other = problem.bodies[tb].name;
          for (size_t j = 0; j < problem.joints.size(); ++j) {
            const JointProblem& jp = problem.joints[j];
            if ((jp.parent == bp.name && jp.child == other) ||
                (jp.parent == other && jp.child == bp.name))
              feed.joints.push_back(static_cast<int>(j));
          }
          if (feed.joints.empty())
            throw std::invalid_argument(p + ": tank '" + name + "' is on body '" + other +
                                        "': a cross-feed needs a joint between '" + other +
                                        "' and '" + bp.name + "'");
        }
        body.engine_feeds[i].push_back(feed);
      }
    }
  }
}

/// The problem with the core's undisturbed reference appended as its last body
/// (PerformanceProblem): a copy of the core named <core>_undisturbed without interference
/// increments or geometry (so no clearance, plume or recontact channels), its tanks and
/// controllers copied under <name>_undisturbed. No joint or spring names it, so nothing
/// but its own engines, thrusters, aerodynamics, controllers and gravity acts on it.
/// @throws std::invalid_argument when the core's engines draw from another body's tank
inline Problem WithUndisturbedReference(const Problem& in) {
  const std::string& core = in.performance.core;
  const auto it = std::find_if(in.bodies.begin(), in.bodies.end(),
                               [&](const BodyProblem& b) { return b.name == core; });
  if (it == in.bodies.end()) throw std::invalid_argument("performance.core: no body '" + core + "'");
  Problem p = in;
  BodyProblem ref = *it;
  const std::string suffix = "_undisturbed";
  ref.name = core + suffix;
  ref.aero.interference.clear();
  ref.geometry = GeometryProblem{};
  for (TankProblem& tank : ref.tanks) tank.name += suffix;
  for (size_t i = 0; i < ref.engines.size(); ++i)
    for (std::string& name : ref.engines[i].tanks) {
      const bool own = std::any_of(it->tanks.begin(), it->tanks.end(),
                                   [&](const TankProblem& t) { return t.name == name; });
      if (!own)
        throw std::invalid_argument("performance.core: engine " + std::to_string(i) + " of '" + core +
                                    "' draws from tank '" + name + "' of another body; the "
                                    "undisturbed reference carries only the core's own propellant");
      name += suffix;
    }
  for (const ControllerProblem& cp : in.controllers) {
    if (cp.body != core) continue;
    ControllerProblem copy = cp;
    copy.name += suffix;
    copy.body = ref.name;
    p.controllers.push_back(copy);
  }
  p.bodies.push_back(std::move(ref));
  return p;
}

/// The reference's parameters: every value set under the core's paths (bodies.<core>.…,
/// control.<core's controller>.…) under the reference's names, so a dispersed or seeded
/// core input is the same input of both. Read into a Parameters of its own: the reference's
/// paths are not paths of the scenario (sepsim params lists the core's).
template <typename T>
Parameters<T> ReferenceParameters(const Problem& in, const Parameters<T>& P) {
  const std::string suffix = "_undisturbed";
  std::vector<std::pair<std::string, std::string>> prefixes = {
      {"bodies." + in.performance.core + ".", "bodies." + in.performance.core + suffix + "."}};
  for (const ControllerProblem& cp : in.controllers)
    if (cp.body == in.performance.core)
      prefixes.push_back({"control." + cp.name + ".", "control." + cp.name + suffix + "."});
  Parameters<T> out;
  for (const auto& [path, value] : P.Values())
    for (const auto& [from, to] : prefixes)
      if (path.compare(0, from.size(), from) == 0) out.Set(to + path.substr(from.size()), value);
  return out;
}

}  // namespace build_detail

template <typename T>
Model<T> BuildModel(const Problem& problem_in, const Parameters<T>& P) {
  // The core's undisturbed reference, when asked for, is the last body; it reads the
  // core's parameters under its own name (P_ref).
  const bool reference = !problem_in.performance.core.empty();
  const Problem problem_with_reference =
      reference ? build_detail::WithUndisturbedReference(problem_in) : Problem();
  const Problem& problem = reference ? problem_with_reference : problem_in;
  const Parameters<T> P_ref = reference ? build_detail::ReferenceParameters(problem_in, P) : Parameters<T>();
  const int ref_index = reference ? static_cast<int>(problem.bodies.size()) - 1 : -1;
  const auto params_of_body = [&](int b) -> const Parameters<T>& { return b == ref_index ? P_ref : P; };
  Model<T> m;
  m.name = problem.name;
  m.env = build_detail::BuildEnvironment(problem);
  for (size_t b = 0; b < problem.bodies.size(); ++b)
    m.bodies.push_back(build_detail::BuildBody(problem.bodies[b], params_of_body(static_cast<int>(b))));
  if (m.bodies.empty()) throw std::invalid_argument("the problem has no bodies");
  if (reference) {
    m.performance_core = m.FindBody(problem_in.performance.core);
    m.performance_reference = ref_index;
  }
  // Proximity increments refer to other bodies by name.
  for (size_t b = 0; b < problem.bodies.size(); ++b)
    for (const InterferenceProblem& ip : problem.bodies[b].aero.interference) {
      const int other = m.FindBody(ip.relative_to);
      if (other == static_cast<int>(b))
        throw std::invalid_argument("bodies." + problem.bodies[b].name + ".aero.interference." +
                                    ip.name + ": relative_to names the body itself");
      m.bodies[b].interference.push_back(BuildInterference(ip, problem.bodies[b].name, other, P));
    }
  m.start_time = P.Get("start_time", problem.start_time);
  m.stop_time = problem.stop_time;
  // An acceleration limit drives its body's throttle level: a body without a schedule gets
  // the default one (level 1, no table, throttle.h), so that its level is a state.
  for (size_t c = 0; c < problem.controllers.size(); ++c) {
    const ControllerProblem& cp = problem.controllers[c];
    if (cp.law != ControllerProblem::Law::kAccelerationLimit) continue;
    const std::string path = "control." + cp.name;
    BodyPropulsionModel<T>& prop = m.bodies[build_detail::BodyIndex(m, cp.body, path + ".body")].propulsion;
    if (prop.acceleration_limit >= 0)
      throw std::invalid_argument(path + ": body '" + cp.body + "' has another acceleration limit ('" +
                                  problem.controllers[prop.acceleration_limit].name + "')");
    if (std::none_of(prop.throttled.begin(), prop.throttled.end(), [](char t) { return t != 0; }))
      throw std::invalid_argument(path + ".body: body '" + cp.body + "' has no throttled engine");
    prop.acceleration_limit = static_cast<int>(c);
    prop.has_throttle = true;
  }
  // Throttle levels are states after the bodies'.
  const int extra_base = kBodyStateSize * static_cast<int>(m.bodies.size());
  for (BodyModel<T>& body : m.bodies)
    if (body.propulsion.has_throttle)
      body.propulsion.throttle_state = extra_base + m.extra_state_size++;
  // Triggers, springs, controllers (states after the throttles').
  build_detail::BuildPropulsionTriggers(problem, &m);
  for (const SpringProblem& sp : problem.springs)
    m.springs.push_back(build_detail::BuildSpring(sp, m, P));
  for (const ControllerProblem& cp : problem.controllers) {
    const std::string path = "control." + cp.name;
    const int b = build_detail::BodyIndex(m, cp.body, path + ".body");
    const Parameters<T>& PC = params_of_body(b);
    ControllerModel<T> c = BuildController(cp, problem.bodies[b], PC);
    c.body = b;
    if (c.StateSize() > 0) {
      c.state = extra_base + m.extra_state_size;
      m.extra_state_size += c.StateSize();
    }
    if (!cp.enable_event.empty())
      c.enable_trigger =
          build_detail::AddTrigger(&m, cp.enable_event, PC.Get(path + ".enable_delay", cp.enable_delay));
    m.controllers.push_back(c);
  }
  for (size_t i = 0; i < problem.events.size(); ++i) {
    const EventProblem& ep = problem.events[i];
    if (ep.after.empty()) continue;
    const std::string path = "events[" + std::to_string(i) + "].delay";
    const T delay = P.Get(path, ep.delay);
    if (!(ValueOf(delay) > 0.0)) throw std::invalid_argument(path + ": must be positive");
    m.sequence_events.push_back({ep.name, build_detail::AddTrigger(&m, ep.after, delay)});
  }
  for (size_t k = 0; k < m.triggers.size(); ++k)
    if (ValueOf(m.triggers[k].delay) != 0.0) m.delayed_triggers.push_back(static_cast<int>(k));
  // Tanks (states after the controllers'), variable mass properties, engine feeds.
  build_detail::BuildTanks(problem, params_of_body, extra_base, &m);
  m.x0.resize(m.StateSize());
  for (size_t b = 0; b < problem.bodies.size(); ++b)
    build_detail::InitialBodyState(m.env, m.start_time, problem.bodies[b], params_of_body(static_cast<int>(b)),
                                   &m.x0, m.BodyOffset(static_cast<int>(b)));
  for (const BodyModel<T>& body : m.bodies)
    if (body.propulsion.throttle_state >= 0)
      m.x0[body.propulsion.throttle_state] = body.propulsion.throttle.initial_level;
  for (const ControllerModel<T>& c : m.controllers)
    if (c.state >= 0) ControllerInitialStates(c, m.x0.data() + c.state);
  for (const TankModel<T>& tank : m.tanks) m.x0[tank.state] = tank.initial;
  // Joints; the children's initial states are assembled from their parents'.
  BuildMechanism(problem, P, &m);
  // Attitude references from the (assembled) initial state: the initial attitude,
  // or Euler angles w.r.t. the local NED axes at the start.
  if (!m.controllers.empty()) {
    Data<T> data(m);
    for (ControllerModel<T>& c : m.controllers) {
      EvaluateBody(m, c.body, m.start_time, m.x0, &data);
      const BodyData<T>& bd = data.bodies[c.body];
      c.R_WRef = c.reference_from_initial
                     ? bd.R_WB
                     : Matrix3<T>(bd.R_WN * RotationFromEuler321(c.reference_euler[0],
                                                                 c.reference_euler[1],
                                                                 c.reference_euler[2]));
    }
  }

  // Appendix B: ρ0 chosen so that q̄ equals q0 at the start for the first body.
  if (problem.atmosphere.model == AtmosphereProblem::Model::kExponential &&
      problem.atmosphere.match_dynamic_pressure) {
    // Values only: the environment's constants are double (see EnvironmentModel).
    const double q0 = *problem.atmosphere.match_dynamic_pressure;
    m.env.exponential.reference_density = 1.0;
    Data<T> data(m);
    EvaluateBody(m, 0, m.start_time, m.x0, &data);
    EvaluateAirData(m, 0, m.x0, &data.bodies[0]);
    const double V = ValueOf(data.bodies[0].aero_in.airspeed);
    if (V <= 0.0)
      throw std::invalid_argument("atmosphere.match_dynamic_pressure needs a moving first body");
    const double rho_at_start = ValueOf(data.bodies[0].density);  // with ρ0 = 1
    m.env.exponential.reference_density = ReferenceDensityForDynamicPressure(q0, V) / rho_at_start;
  }

  // Integrator settings.
  const IntegratorProblem& ip = problem.integrator;
  m.integrator.method = ip.method;
  m.integrator.rtol = ip.rtol;
  m.integrator.atol = ip.atol;
  m.integrator.fixed_step = ip.fixed_step;
  m.integrator.max_step = ip.max_step;
  m.integrator.max_steps = ip.max_steps;
  m.integrator.event_tolerance = ip.event_tolerance;
  m.integrator.output_interval = problem.output.interval;
  m.output_units = problem.output.units;

  // Outlines, clearance monitors (channels) and the recontact events.
  BuildGeometryModel(problem, &m);

  // Events on channels, and joint conditions on channels.
  const std::vector<Channel> channels = ModelChannels(m);
  for (JointModel<T>& jm : m.mechanism.joints)
    for (JointPhase<T>& ph : jm.phases)
      for (JointCondition<T>& cond : ph.until) {
        if (cond.kind != JointCondition<T>::Kind::kChannel) continue;
        for (size_t c = 0; c < channels.size(); ++c)
          if (channels[c].name == cond.channel_name) cond.channel = static_cast<int>(c);
        if (cond.channel < 0)
          throw std::invalid_argument("joint '" + jm.name + "': a release condition on unknown "
                                      "channel '" + cond.channel_name + "'");
      }
  for (const EventProblem& ep : problem.events) {
    if (!ep.after.empty()) continue;  // a sequence event (Model::sequence_events)
    EventModel e;
    e.name = ep.name;
    for (size_t c = 0; c < channels.size(); ++c)
      if (channels[c].name == ep.channel) e.channel = static_cast<int>(c);
    if (e.channel < 0) throw std::invalid_argument("event '" + ep.name + "': unknown channel '" + ep.channel + "'");
    e.threshold = ep.threshold;
    e.direction = ep.direction == EventProblem::Direction::kRising    ? EventDirection::kRising
                  : ep.direction == EventProblem::Direction::kFalling ? EventDirection::kFalling
                                                                      : EventDirection::kEither;
    e.stop = ep.stop;
    m.events.push_back(e);
  }
  // Thresholds as T: the scenario's events at their paths, the geometry's (recontact) as
  // they are.
  for (const EventModel& e : m.events) m.event_threshold.push_back(T(e.threshold));
  size_t k = m.events.size();
  for (size_t i = problem.events.size(); i-- > 0;) {
    if (!problem.events[i].after.empty()) continue;
    --k;
    m.event_threshold[k] = P.Get("events[" + std::to_string(i) + "].threshold", problem.events[i].threshold);
  }
  return m;
}

}  // namespace sepsim::sim
