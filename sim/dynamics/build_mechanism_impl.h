// BuildMechanism<T>: the joints of the Problem → MechanismModel<T>, and the assembly of
// the children's initial states. Included by sim/dynamics/build_model_impl.h (one TU per
// scalar type). Every number is read through Parameters<T>::Get by its dotted path.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/core/rotation.h"
#include "sim/dynamics/model.h"
#include "sim/dynamics/joints.h"
#include "sim/mechanics/linkage_geometry.h"

namespace sepsim::sim {

namespace build_detail {

/// Point in a body's reference coordinates (station aft, BL right, WL up) → body axes
/// from its CG (x = −station, y = BL, z = −WL).
template <typename T>
Vector3<T> BodyPointFromReference(const Vector3<T>& p_ref, const BodyModel<T>& body) {
  const Vector3<T> d = p_ref - body.p_RefCg_Ref;
  return Vector3<T>(-d[0], d[1], -d[2]);
}

template <typename T>
Vector3<T> JointVec3(const Parameters<T>& P, const std::string& path,
                     const std::array<double, 3>& v) {
  return Vector3<T>(P.Get(Path(path, 0), v[0]), P.Get(Path(path, 1), v[1]),
                    P.Get(Path(path, 2), v[2]));
}

inline bool ParseJointLoad(const std::string& s, JointLoad* load) {
  static const char* kNames[] = {"force_x",  "force_y",  "force_z", "moment_x",
                                 "moment_y", "moment_z", "t1",      "t2"};
  for (int i = 0; i < 8; ++i)
    if (s == kNames[i]) {
      *load = static_cast<JointLoad>(i);
      return true;
    }
  return false;
}

}  // namespace build_detail

/// Builds model->mechanism from problem.joints and assembles the children's initial
/// states into model->x0 (which must hold every body's own initial state).
/// @throws std::invalid_argument naming the joint for an unknown body, type or load, a
///         linkage without assembly, or an assembled state that violates another joint.
template <typename T>
void BuildMechanism(const Problem& problem, const Parameters<T>& P, Model<T>* m) {
  using Kind = typename JointCondition<T>::Kind;
  MechanismModel<T>& mech = m->mechanism;
  mech.joints.clear();
  // auto: projection wherever it can run (explicit methods), Baumgarte for CVODE.
  const bool cvode = problem.integrator.method == IntegratorMethod::kCvode;
  mech.project = problem.mechanism.drift == DriftControl::kProjection ||
                 (problem.mechanism.drift == DriftControl::kAuto && !cvode);
  const double wn = mech.project ? 0.0 : problem.mechanism.stabilization;
  if (!(wn >= 0.0)) throw std::invalid_argument("mechanism.stabilization must be >= 0");
  if (mech.project && cvode)
    throw std::invalid_argument(
        "mechanism.drift: projection needs an explicit integrator (dopri5, merson or rk4): "
        "CVODE would restart its multistep history after every projected step");
  mech.baumgarte_alpha = wn;
  mech.baumgarte_beta = wn;
  std::vector<T> theta0, theta_dot0;
  for (const JointProblem& jp : problem.joints) {
    const std::string path = "joints." + jp.name;
    auto fail = [&](const std::string& what) {
      throw std::invalid_argument("joint '" + jp.name + "': " + what);
    };
    JointModel<T> j;
    j.name = jp.name;
    j.parent = m->FindBody(jp.parent);
    j.child = m->FindBody(jp.child);
    if (j.parent < 0) fail("unknown parent body '" + jp.parent + "'");
    if (j.child < 0) fail("unknown child body '" + jp.child + "'");
    const T roll = P.Get(path + ".roll", jp.roll);
    j.R_PJp = RotX(roll);
    j.R_CJc.setIdentity();
    j.p_PoJp_P = build_detail::BodyPointFromReference(
        build_detail::JointVec3(P, path + ".parent_point", jp.parent_point), m->bodies[j.parent]);
    j.p_CoJc_C = build_detail::BodyPointFromReference(
        build_detail::JointVec3(P, path + ".child_point", jp.child_point), m->bodies[j.child]);
    // Link lengths are parameters only of joints that have links (a distance or linkage
    // phase: L1; a linkage phase: L2, LA, LC), so the parameter list is what the model uses.
    bool any_link = false, any_linkage = false;
    for (const JointPhaseProblem& php : jp.phases) {
      any_link = any_link || IsLinkType(php.type);
      any_linkage = any_linkage || php.type == JointType::kLinkage;
    }
    auto link = [&](bool used, const std::string& key, double nominal) {
      return used ? P.Get(path + "." + key, nominal) : T(nominal);
    };
    j.l1.l0 = link(any_link, "l1", jp.l1);
    j.l1.ld0 = link(any_link, "l1_rate", jp.l1_rate);
    j.l1.t0 = ValueOf(m->start_time);
    if (jp.l1dd_times.size() != jp.l1dd_values.size())
      fail("l1dd_times and l1dd_values differ in length");
    j.l1.knot_times = jp.l1dd_times;
    for (std::size_t k = 0; k < jp.l1dd_values.size(); ++k)
      j.l1.knot_accel.push_back(link(
          any_link, Path("l1dd.values", static_cast<int>(k)), jp.l1dd_values[k]));
    j.l2 = link(any_linkage, "l2", jp.l2);
    j.la = link(any_linkage, "la", jp.la);
    j.lc = link(any_linkage, "lc", jp.lc);
    if (jp.phases.empty()) fail("no phases");
    for (std::size_t p = 0; p < jp.phases.size(); ++p) {
      const JointPhaseProblem& php = jp.phases[p];
      JointPhase<T> ph;
      ph.type = php.type;
      for (std::size_t c = 0; c < php.until.size(); ++c) {
        const JointConditionProblem& cp = php.until[c];
        JointCondition<T> cond;
        cond.kind = static_cast<Kind>(static_cast<int>(cp.kind));
        // Angle, time, link-length and channel conditions have a threshold (a parameter).
        if (cond.kind == Kind::kAngle || cond.kind == Kind::kTime ||
            cond.kind == Kind::kLinkLength || cond.kind == Kind::kChannel)
          cond.threshold = P.Get(Path(Path(path + ".phases", static_cast<int>(p)) + ".until",
                                      static_cast<int>(c)) + ".threshold",
                                 cp.threshold);
        if (cond.kind == Kind::kLoad && !build_detail::ParseJointLoad(cp.load, &cond.load))
          fail("unknown load '" + cp.load + "' (force_x … moment_z, t1, t2)");
        cond.sign = cp.sign >= 0.0 ? 1.0 : -1.0;
        cond.event = cp.event;
        cond.channel_name = cp.channel;  // its index: BuildModel, once the channels are known
        cond.direction = cp.direction >= 0.0 ? 1.0 : -1.0;
        ph.until.push_back(cond);
      }
      j.phases.push_back(ph);
    }
    if (j.phases[0].type == JointType::kLinkage) {
      if (!(ValueOf(j.l1.l0) > 0.0 && ValueOf(j.l2) > 0.0 && ValueOf(j.la) > 0.0 &&
            ValueOf(j.lc) >= 0.0))
        fail("linkage lengths must satisfy l1 > 0, l2 > 0, la > 0, lc >= 0");
    }
    theta0.push_back(P.Get(path + ".theta", jp.theta));
    theta_dot0.push_back(P.Get(path + ".theta_rate", jp.theta_rate));
    mech.joints.push_back(j);
  }
  mech.Finalize();

  // Assembly, in joint order: a child is placed from its parent's (possibly assembled)
  // state. A linkage that cannot close at θ(0), L1(0) is rejected with the lengths.
  for (std::size_t j = 0; j < problem.joints.size(); ++j) {
    if (!problem.joints[j].assemble) continue;
    const std::string msg =
        AssembleJointChild(*m, static_cast<int>(j), theta0[j], theta_dot0[j], &m->x0);
    if (!msg.empty()) throw std::invalid_argument(msg);
  }
  // Every joint must hold at the start (two joints on one child, assemble: false).
  if (!mech.joints.empty()) {
    Data<T> data(*m);
    for (std::size_t b = 0; b < m->bodies.size(); ++b) {
      data.bodies[b].a_W.setZero();
      data.bodies[b].alpha_B.setZero();
      data.bodies[b].R_WB = RotationFromQuaternion(
          Vector4<T>(m->x0.template segment<4>(m->BodyOffset(static_cast<int>(b)) + 6)));
    }
    const RhsStatus s = ApplyJointReactions(*m, m->start_time, m->x0, &data);
    if (!s.ok) throw std::invalid_argument("initial state: " + s.message);
    for (std::size_t j = 0; j < mech.joints.size(); ++j) {
      const JointState<T>& js = data.mechanism.joints[j];
      // 1e-6 m / 1e-6 rad: far above the assembly's rounding (~1e-12 relative to the
      // vehicle size), far below anything a user would call attached.
      if (ValueOf(js.drift_position) > 1e-6 || ValueOf(js.drift_angle) > 1e-6)
        throw std::invalid_argument(
            "joint '" + mech.joints[j].name + "' does not hold in the initial state (position "
            "error " + std::to_string(ValueOf(js.drift_position)) + " m, angle error " +
            std::to_string(ValueOf(js.drift_angle)) + " rad): set assemble: true or fix the "
            "initial states");
    }
  }
}

}  // namespace sepsim::sim
