// The phases part of the joint solver (joint_solver.h): the mechanism's setup (Finalize),
// the joints' kinematic outputs θ, θ̇, L1, L̇1, the event functions of the phase
// conditions, the phase changes, and the assembly of a child's initial state. Included by
// one .cc per scalar type (joint_phases_double.cc, joint_phases_jet.cc).
#pragma once

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "sim/core/rotation.h"
#include "sim/core/scalar.h"
#include "sim/mechanics/joint_kinematics.h"
#include "sim/mechanics/joint_solver.h"
#include "sim/mechanics/linkage_geometry.h"

namespace sepsim::sim {

// ---------------------------------------------------------------------------------------
// Model setup.

template <typename T>
int MechanismModel<T>::FindJoint(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == joint_name) return static_cast<int>(i);
  return -1;
}

template <typename T>
void MechanismModel<T>::Finalize() {
  max_rows = 0;
  events.clear();
  has_load_conditions = false;
  has_channel_conditions = false;
  using Kind = typename JointCondition<T>::Kind;
  for (int j = 0; j < static_cast<int>(joints.size()); ++j) {
    JointModel<T>& jm = joints[j];
    if (jm.phases.empty()) throw std::invalid_argument("joint '" + jm.name + "' has no phases");
    if (jm.parent < 0 || jm.child < 0 || jm.parent == jm.child)
      throw std::invalid_argument("joint '" + jm.name + "' needs two different bodies");
    jm.max_rows = 0;
    for (int p = 0; p < static_cast<int>(jm.phases.size()); ++p) {
      const JointPhase<T>& ph = jm.phases[p];
      jm.max_rows = std::max(jm.max_rows, RowCount(ph.type));
      if (p + 1 < static_cast<int>(jm.phases.size()) && ph.until.empty())
        throw std::invalid_argument("joint '" + jm.name + "': phase " + std::to_string(p) +
                                    " has no condition, so the phases after it never start");
      // A switch to more rows would need an impulse to make the velocities consistent.
      if (p > 0 && RowCount(ph.type) > RowCount(jm.phases[p - 1].type))
        throw std::invalid_argument("joint '" + jm.name + "': phase " + std::to_string(p) + " (" +
                                    JointTypeName(ph.type) + ") constrains more than phase " +
                                    std::to_string(p - 1) + " (" +
                                    JointTypeName(jm.phases[p - 1].type) +
                                    "); joints may only loosen (that needs no impulse)");
      if (p + 1 == static_cast<int>(jm.phases.size()) && !ph.until.empty())
        throw std::invalid_argument("joint '" + jm.name + "': the last phase has conditions but "
                                    "no phase follows it (add a phase, e.g. free)");
      for (int c = 0; c < static_cast<int>(ph.until.size()); ++c) {
        const JointCondition<T>& cond = ph.until[c];
        if (cond.kind == Kind::kOnEvent) continue;
        if (cond.kind == Kind::kLoad) has_load_conditions = true;
        if (cond.kind == Kind::kChannel) has_channel_conditions = true;
        static const char* kNames[] = {"angle", "time", "load", "link_length", "event", "channel"};
        JointEventRef ref;
        ref.joint = j;
        ref.phase = p;
        ref.condition = c;
        ref.name = jm.name + ".phase" + std::to_string(p) + "." + kNames[static_cast<int>(cond.kind)];
        events.push_back(ref);
      }
    }
    jm.l1.Finalize();
    max_rows += jm.max_rows;
    if constexpr (IsJet<T>::value) {  // the geometry's values, and whether that is all it has
      jm.geometry_is_value = true;
      const auto take = [&](const T& x, double* value) {
        *value = x.a;
        jm.geometry_is_value = jm.geometry_is_value && x.v.isZero(0.0);
      };
      for (int i = 0; i < 3; ++i) {
        take(jm.p_PoJp_P[i], &jm.p_PoJp_P_value[i]);
        take(jm.p_CoJc_C[i], &jm.p_CoJc_C_value[i]);
        for (int k = 0; k < 3; ++k) {
          take(jm.R_PJp(i, k), &jm.R_PJp_value(i, k));
          take(jm.R_CJc(i, k), &jm.R_CJc_value(i, k));
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------
// Kinematic outputs, event functions, phase changes.

template <typename T>
void UpdateJointKinematics(const MechanismModel<T>& mech, const JointBodies<T>& bodies,
                           const T& t, const VectorX<T>& x, MechanismData<T>* mdp,
                           bool bodies_evaluated) {
  MechanismData<T>& md = *mdp;
  for (int b = 0; b < bodies.count(); ++b) {
    if (bodies_evaluated)
      mech_detail::BodyKinematicsFromState(x, JointBodyOffset(b), bodies.R_WB(b), &md.bodies[b]);
    else
      mech_detail::BodyKinematicsFromState(x, JointBodyOffset(b), &md.bodies[b]);
  }
  for (int j = 0; j < static_cast<int>(mech.joints.size()); ++j) {
    const JointModel<T>& jm = mech.joints[j];
    mech_detail::JointKinematics(jm, md.bodies[jm.parent], md.bodies[jm.child], &md.joints[j]);
  }
}

template <typename T>
T JointLoadComponent(const JointState<T>& s, JointLoad load) {
  switch (load) {
    case JointLoad::kForceX: return s.F_Jp[0];
    case JointLoad::kForceY: return s.F_Jp[1];
    case JointLoad::kForceZ: return s.F_Jp[2];
    case JointLoad::kMomentX: return s.M_Jp[0];
    case JointLoad::kMomentY: return s.M_Jp[1];
    case JointLoad::kMomentZ: return s.M_Jp[2];
    case JointLoad::kT1: return s.t1;
    case JointLoad::kT2: return s.t2;
  }
  return T(0.0);
}

template <typename T>
void MechanismEventFunctions(const MechanismModel<T>& mech, const T& t, const VectorX<T>& x,
                             MechanismData<T>* mdp) {
  using Kind = typename JointCondition<T>::Kind;
  MechanismData<T>& md = *mdp;
  if (mech.events.empty()) return;
  // θ or L1 of the joints whose armed conditions read them (that alone, not the whole
  // JointKinematics), from their two bodies' poses, each body once. Not all joints: event
  // functions are evaluated at every step end, and once the joints have released nothing
  // is armed. Only the pose (R_WB, p_W) of md.bodies: θ and L1 read nothing else, and
  // every reader of the rates forms the whole kinematics first (ApplyJointReactions,
  // ProjectOntoJoints, UpdateJointKinematics).
  std::fill(md.body_fresh.begin(), md.body_fresh.end(), 0);
  auto body_kinematics = [&](int b) {
    if (md.body_fresh[b]) return;
    mech_detail::Kin<T>& k = md.bodies[b];
    const int o = JointBodyOffset(b);
    k.R_WB = RotationFromQuaternion(Vector4<T>(x.template segment<4>(o + 6)));
    k.p_W = x.template segment<3>(o);
    md.body_fresh[b] = 1;
  };
  for (int e = 0; e < static_cast<int>(mech.events.size()); ++e) {
    const JointEventRef& ref = mech.events[e];
    JointState<T>& js = md.joints[ref.joint];
    if (js.phase != ref.phase) {
      md.event_values[e] = T(-1.0);  // not armed: constant, never crosses
      continue;
    }
    const JointCondition<T>& c = mech.joints[ref.joint].phases[ref.phase].until[ref.condition];
    const JointModel<T>& jm = mech.joints[ref.joint];
    if (c.kind == Kind::kAngle || c.kind == Kind::kLinkLength) {
      body_kinematics(jm.parent);
      body_kinematics(jm.child);
    }
    const mech_detail::Kin<T>& A = md.bodies[jm.parent];
    const mech_detail::Kin<T>& B = md.bodies[jm.child];
    switch (c.kind) {
      case Kind::kAngle:  // θ alone (the same expression as JointKinematics')
        js.theta = mech_detail::JointAngle(jm, A.R_WB, B.R_WB);
        md.event_values[e] = js.theta - c.threshold;
        break;
      case Kind::kTime: md.event_values[e] = t - c.threshold; break;
      case Kind::kLinkLength:
        js.l1 = SafeNorm(mech_detail::JointPointOffset(jm, A, B));
        md.event_values[e] = js.l1 - c.threshold;
        break;
      case Kind::kLoad: md.event_values[e] = -c.sign * JointLoadComponent(js, c.load); break;
      case Kind::kOnEvent: md.event_values[e] = T(-1.0); break;
      case Kind::kChannel: md.event_values[e] = T(-1.0); break;  // the owner fills it in
    }
  }
}

template <typename T>
bool AdvanceJointPhase(const MechanismModel<T>& mech, int j, MechanismData<T>* md,
                       std::vector<std::string>* emitted) {
  JointState<T>& js = md->joints[j];
  const JointModel<T>& jm = mech.joints[j];
  if (js.phase + 1 >= static_cast<int>(jm.phases.size())) return false;
  ++js.phase;
  js.type = jm.phases[js.phase].type;
  if (emitted) {
    emitted->push_back(jm.name + ".phase" + std::to_string(js.phase));
    if (js.type == JointType::kFree) emitted->push_back(jm.name + ".released");
  }
  return true;
}

template <typename T>
std::string AssembleJointChild(const MechanismModel<T>& mech, const T& t0, int j,
                               const T& theta0, const T& theta_dot0, VectorX<T>* x) {
  const JointModel<T>& jm = mech.joints[j];
  const int oa = JointBodyOffset(jm.parent), ob = JointBodyOffset(jm.child);
  mech_detail::Kin<T> A;
  mech_detail::BodyKinematicsFromState(*x, oa, &A);
  const Matrix3<T> R_WJp = A.R_WB * jm.R_PJp;
  const Matrix3<T> R_WJc = R_WJp * RotY(theta0);
  const Matrix3<T> R_WB = R_WJc * jm.R_CJc.transpose();
  const Vector3<T> p_Jp_W = A.p_W + A.R_WB * jm.p_PoJp_P;
  const JointType type = jm.phases[0].type;
  Vector3<T> p_Jc_W = p_Jp_W;
  T l, ld, ldd;
  jm.l1.Evaluate(t0, &l, &ld, &ldd);
  if (type == JointType::kLinkage) {
    mechanics::LinkageGeometry<T> g{jm.l2, jm.la, jm.lc, jm.p_CoJc_C[0], jm.p_CoJc_C[2]};
    const mechanics::LinkageSolution<T> s = mechanics::SolveLinkage(theta0, l, g);
    if (s.status != mechanics::LinkageStatus::kOk) {
      mechanics::LinkageGeometry<double> gd{ValueOf(jm.l2), ValueOf(jm.la), ValueOf(jm.lc),
                                            ValueOf(jm.p_CoJc_C[0]), ValueOf(jm.p_CoJc_C[2])};
      return "joint '" + jm.name + "': " +
             mechanics::DescribeLinkageStatus(s.status, ValueOf(theta0), ValueOf(l), gd);
    }
    p_Jc_W = p_Jp_W + R_WJp * s.p_P1Q1_K;
  } else if (type == JointType::kDistance) {
    // Q1 straight outboard of P1 (−z_Jp) at L1: the only placement a single link defines.
    p_Jc_W = p_Jp_W - R_WJp.col(2) * l;
  }
  const Vector3<T> p_B = p_Jc_W - R_WB * jm.p_CoJc_C;
  x->template segment<3>(ob) = p_B;
  x->template segment<4>(ob + 6) = QuaternionFromRotation(R_WB);

  // Velocities: the child moves with the parent, turning at θ̇0 about y_Jp relative to it
  // (exact for the point joints, whose joint points coincide and do not slide).
  const Vector3<T> w_B_W = A.w_W + R_WJp.col(1) * theta_dot0;
  const Vector3<T> v_Jc = A.v_W + A.w_W.cross(Vector3<T>(p_Jc_W - A.p_W));
  Vector3<T> v_B = v_Jc + w_B_W.cross(Vector3<T>(p_B - p_Jc_W));
  Vector3<T> w_B_B = R_WB.transpose() * w_B_W;
  if (type == JointType::kDistance) v_B += R_WJp.col(2) * (-ld);
  x->template segment<3>(ob + 3) = v_B;
  x->template segment<3>(ob + 10) = w_B_B;
  if (type != JointType::kLinkage) return "";

  // Linkage: the rows at velocity level, ċ = G ν = 0 for the child's 6 velocities, plus
  // y_Jp·(ω_B − ω_A) = θ̇0 — a 6 × 6 system (regular away from dead points).
  mech_detail::Kin<T> B;
  mech_detail::BodyKinematicsFromState(*x, ob, &B);
  const mech_detail::Stabilisation<T> st{0.0, 0.0};
  ConstraintRow<T> rows[5];
  Eigen::Matrix<T, 6, 6> K = Eigen::Matrix<T, 6, 6>::Zero();
  Vector6<T> rhs = Vector6<T>::Zero();
  for (int it = 0; it < 2; ++it) {  // ċ is affine in ν_B: one Newton step is exact
    mech_detail::JointRows(jm, type, A, B, t0, st, rows);
    for (int r = 0; r < 5; ++r) {
      K.row(r) = rows[r].G[1].transpose();
      rhs[r] = -rows[r].cdot;
    }
    K.row(5).template head<3>().setZero();
    K.row(5).template tail<3>() = (B.R_WB.transpose() * R_WJp.col(1)).transpose();
    rhs[5] = theta_dot0 - R_WJp.col(1).dot(B.w_W - A.w_W);
    const Eigen::FullPivLU<Eigen::Matrix<T, 6, 6>> lu(K);
    if (!lu.isInvertible())
      return "joint '" + jm.name + "': the linkage velocities are not determined (dead point)";
    const Vector6<T> dnu = lu.solve(rhs);
    Vector3<T> v = x->template segment<3>(ob + 3), w = x->template segment<3>(ob + 10);
    v += dnu.template head<3>();
    w += dnu.template tail<3>();
    x->template segment<3>(ob + 3) = v;
    x->template segment<3>(ob + 10) = w;
    mech_detail::BodyKinematicsFromState(*x, ob, &B);
  }
  return "";
}

template <typename T>
void RelativePlacement(const Vector3<T>& p_i_W, const Matrix3<T>& R_WI, const Vector3<T>& p_j_W,
                       const Matrix3<T>& R_WJ, Vector3<T>* p_IJ_I, Vector3<T>* euler_IJ) {
  *p_IJ_I = R_WI.transpose() * Vector3<T>(p_j_W - p_i_W);
  *euler_IJ = Euler321FromRotation(Matrix3<T>(R_WI.transpose() * R_WJ));
}
#define SEPSIM_DEFINE_JOINT_PHASES(T)                                                         \
  template void UpdateJointKinematics(const MechanismModel<T>&, const JointBodies<T>&,        \
                                      const T&, const VectorX<T>&, MechanismData<T>*, bool);  \
  template void MechanismEventFunctions(const MechanismModel<T>&, const T&, const VectorX<T>&, \
                                        MechanismData<T>*);                                   \
  template T JointLoadComponent(const JointState<T>&, JointLoad);                              \
  template bool AdvanceJointPhase(const MechanismModel<T>&, int, MechanismData<T>*,           \
                                  std::vector<std::string>*);                                  \
  template std::string AssembleJointChild(const MechanismModel<T>&, const T&, int, const T&,  \
                                          const T&, VectorX<T>*);                              \
  template void RelativePlacement(const Vector3<T>&, const Matrix3<T>&, const Vector3<T>&,     \
                                  const Matrix3<T>&, Vector3<T>*, Vector3<T>*);                \
  template struct MechanismModel<T>;

}  // namespace sepsim::sim
