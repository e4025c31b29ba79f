// What the parts of the joint solver (joint_solver.h) share, inline: the bodies'
// kinematics from the state, the 3-vector kernels of the row formulas, the point pair of a
// joint and its hinge angle θ. Internal to sim/mechanics (namespace mech_detail).
#pragma once

#include <cmath>
#include <vector>

#include "sim/core/eigen_types.h"
#include "sim/core/rotation.h"
#include "sim/core/scalar.h"
#include "sim/mechanics/joint_solver.h"
#include "sim/mechanics/mechanism.h"

namespace sepsim::sim::mech_detail {

template <typename T>
using Kin = MechanismBodyKinematics<T>;

/// The Jet × Jet 3-vector kernels of the rows, out of line for a Jet: each is a few hundred
/// bytes of code called many times per right-hand side, where inlined copies would make
/// one joint's rows ≈ 35 KB of straight-line code, more than the 32 KB level-1 instruction
/// cache, so every joint would miss all of it again. Inline for double. a × b, R v, Rᵀ v,
/// and Rᵀ S (R_BA = R_Bᵀ R_A).
template <typename T>
SEPSIM_NOINLINE SEPSIM_FLATTEN Vector3<T> JetCross(const Vector3<T>& a, const Vector3<T>& b) {
  return a.cross(b);
}
template <typename T>
SEPSIM_NOINLINE SEPSIM_FLATTEN Vector3<T> JetTimes(const Matrix3<T>& R, const Vector3<T>& v) {
  return R * v;
}
template <typename T>
SEPSIM_NOINLINE SEPSIM_FLATTEN Vector3<T> JetTransposeTimes(const Matrix3<T>& R,
                                                                      const Vector3<T>& v) {
  return R.transpose() * v;
}
template <typename T>
SEPSIM_NOINLINE SEPSIM_FLATTEN Matrix3<T> JetTransposeTimes(const Matrix3<T>& R,
                                                                      const Matrix3<T>& S) {
  return R.transpose() * S;
}
template <typename T>
SEPSIM_ALWAYS_INLINE Vector3<T> CrossOf(const Vector3<T>& a, const Vector3<T>& b) {
  if constexpr (IsJet<T>::value) return JetCross(a, b);
  else return a.cross(b);
}
template <typename T>
SEPSIM_ALWAYS_INLINE Vector3<T> Times(const Matrix3<T>& R, const Vector3<T>& v) {
  if constexpr (IsJet<T>::value) return JetTimes(R, v);
  else return R * v;
}
template <typename T, typename M>
SEPSIM_ALWAYS_INLINE M TransposeTimes(const Matrix3<T>& R, const M& v) {
  if constexpr (IsJet<T>::value) return JetTransposeTimes(R, v);
  else return R.transpose() * v;
}

/// Body kinematics from body b's state at offset o of x, with the attitude R_WB given
/// (the bodies' evaluation formed it from the same quaternion) or formed here.
template <typename T>
void BodyKinematicsFromState(const VectorX<T>& x, int o, const Matrix3<T>& R_WB, Kin<T>* k) {
  k->R_WB = R_WB;
  k->p_W = x.template segment<3>(o);
  k->v_W = x.template segment<3>(o + 3);
  k->w_B = x.template segment<3>(o + 10);
  k->w_W = Times(k->R_WB, k->w_B);
}

template <typename T>
void BodyKinematicsFromState(const VectorX<T>& x, int o, Kin<T>* k) {
  BodyKinematicsFromState(x, o, RotationFromQuaternion(Vector4<T>(x.template segment<4>(o + 6))), k);
}

/// I_B⁻¹ v of body b (body axes). A diagonal inertia takes one product per axis: the same
/// values, bit for bit (the general product only adds exact zeros). Inline for double (a
/// few products per row side); for a Jet out of line and flattened (g++ would otherwise
/// call out of line for each Jet product here).
template <typename T>
SEPSIM_ALWAYS_INLINE Vector3<T> InverseInertiaTimesInline(const JointBodies<T>& bodies, int b,
                                                          const Vector3<T>& v) {
  const Matrix3<T>& I_inv_B = bodies.I_inv_B(b);
  if (bodies.inertia_diagonal(b))
    return Vector3<T>(I_inv_B(0, 0) * v[0], I_inv_B(1, 1) * v[1], I_inv_B(2, 2) * v[2]);
  return I_inv_B * v;
}
template <typename T>
SEPSIM_FLATTEN Vector3<T> JetInverseInertiaTimes(const JointBodies<T>& bodies, int b,
                                                 const Vector3<T>& v) {
  return InverseInertiaTimesInline(bodies, b, v);
}
template <typename T>
SEPSIM_ALWAYS_INLINE Vector3<T> InverseInertiaTimes(const JointBodies<T>& bodies, int b,
                                                    const Vector3<T>& v) {
  if constexpr (IsJet<T>::value) return JetInverseInertiaTimes(bodies, b, v);
  else return InverseInertiaTimesInline(bodies, b, v);
}

/// a × b for a of the model's geometry (a T, or its double value) and b a T.
template <typename P, typename T>
SEPSIM_ALWAYS_INLINE Vector3<T> Cross(const Vector3<P>& a, const Vector3<T>& b) {
  return Vector3<T>(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

/// A parent point P and a child point Q and their relative motion (joint_rows_impl.h):
/// r_P = R_A p_AoP_A, r_Q = R_B p_BoQ_B, r_AQ = d + r_P, d = p_B + r_Q − p_A − r_P,
/// ḋ = v_B + ω_B × r_Q − v_A − ω_A × r_P, κ = ω_B × (ω_B × r_Q) − ω_A × (ω_A × r_P).
template <typename T>
struct PointPair {
  Vector3<T> rP, rQ, rAQ, d, dd, kappa;
};

template <typename T, typename P>
SEPSIM_FLATTEN PointPair<T> MakePointPair(const Kin<T>& A, const Vector3<P>& p_AoP_A, const Kin<T>& B,
                           const Vector3<P>& p_BoQ_B, bool with_kappa = true) {
  PointPair<T> pp;
  pp.rP = A.R_WB * p_AoP_A;
  pp.rQ = B.R_WB * p_BoQ_B;
  pp.d = B.p_W + pp.rQ - A.p_W - pp.rP;
  const Vector3<T> wQ = CrossOf(B.w_W, pp.rQ), wP = CrossOf(A.w_W, pp.rP);  // once, for ḋ and κ
  pp.dd = B.v_W + wQ - A.v_W - wP;
  if (with_kappa)
    pp.kappa = CrossOf(B.w_W, wQ) - CrossOf(A.w_W, wP);
  else
    pp.kappa.setZero();  // (not read: projection rows)
  pp.rAQ = pp.d + pp.rP;
  return pp;
}

/// The Baumgarte rates of the rows (γ = −(c̈ − G a) − 2α ċ − β² c).
template <typename T>
struct Stabilisation {
  double alpha, beta;
  /// false: rows for the projection, G, c and ċ only (γ and its bias terms are not formed).
  bool acceleration = true;
  T Gamma(const T& bias, const T& c, const T& cdot) const {
    if (alpha == 0.0 && beta == 0.0) return -bias;  // projection: no feedback terms
    return -bias - (2.0 * alpha) * cdot - (beta * beta) * c;
  }
};

/// θ of a joint, the pitch of Jc relative to Jp about y_Jp, from the bodies' attitudes.
/// RotY(θ) = [[c, 0, s], [0, 1, 0], [−s, 0, c]]: both sine and both cosine entries of
/// R_JpJc = R_WJpᵀ R_WJc, so small out-of-plane errors do not bias θ. Only those four
/// entries (x and z axes of Jp and Jc in W): the event functions evaluate θ at every step
/// end.
template <typename T, typename P>
T JointAngleWith(const Matrix3<T>& R_WA, const Matrix3<T>& R_WB, const Matrix3<P>& R_PJp,
                 const Matrix3<P>& R_CJc) {
  using std::atan2;
  const Vector3<T> xp = R_WA * R_PJp.col(0), zp = R_WA * R_PJp.col(2);
  const Vector3<T> xc = R_WB * R_CJc.col(0), zc = R_WB * R_CJc.col(2);
  return atan2(xp.dot(zc) - zp.dot(xc), xp.dot(xc) + zp.dot(zc));
}

template <typename T>
T JointAngle(const JointModel<T>& jm, const Matrix3<T>& R_WA, const Matrix3<T>& R_WB) {
  if constexpr (IsJet<T>::value)
    if (jm.geometry_is_value) return JointAngleWith(R_WA, R_WB, jm.R_PJp_value, jm.R_CJc_value);
  return JointAngleWith(R_WA, R_WB, jm.R_PJp, jm.R_CJc);
}

/// d = Q1 − P1 in W (the joint's own points; L1 = |d|), as MakePointPair forms it.
template <typename T>
Vector3<T> JointPointOffset(const JointModel<T>& jm, const Kin<T>& A, const Kin<T>& B) {
  const Vector3<T> rP = A.R_WB * jm.p_PoJp_P, rQ = B.R_WB * jm.p_CoJc_C;
  return B.p_W + rQ - A.p_W - rP;
}

/// θ, θ̇, L1, L̇1 of a joint from the bodies' kinematics.
template <typename T>
void JointKinematics(const JointModel<T>& jm, const Kin<T>& A, const Kin<T>& B,
                     JointState<T>* js) {
  js->theta = JointAngle(jm, A.R_WB, B.R_WB);
  js->theta_dot = Vector3<T>(A.R_WB * jm.R_PJp.col(1)).dot(B.w_W - A.w_W);
  const PointPair<T> pp = MakePointPair(A, jm.p_PoJp_P, B, jm.p_CoJc_C);
  js->l1 = SafeNorm(pp.d);
  js->l1_dot = ValueOf(js->l1) > 0.0 ? T(pp.d.dot(pp.dd) / js->l1) : T(0.0);
}

/// Whether any joint is in a phase with rows (not free).
template <typename T>
bool AnyJointAttached(const MechanismData<T>& md) {
  for (const JointState<T>& js : md.joints)
    if (RowCount(js.type) > 0) return true;
  return false;
}

// The rows part (joint_rows_impl.h; instantiated in joint_rows_*.cc), and the two loops
// around it, inline in each part that forms rows (one call per joint, as within one part).

/// Writes the rows of joint `jm` of type `type` into rows[0…RowCount(type)), with the
/// joint's points and axes p_P, p_C, R_PJp, R_CJc (jm's, or their double values).
template <typename T, typename P>
void JointRowsWith(const JointModel<T>& jm, JointType type, const Kin<T>& A, const Kin<T>& B,
                   const T& t, const Stabilisation<T>& st, const Vector3<P>& p_P,
                   const Vector3<P>& p_C, const Matrix3<P>& R_PJp, const Matrix3<P>& R_CJc,
                   ConstraintRow<T>* rows);

/// Writes the rows of joint `jm` of type `type` into rows[0…RowCount(type)). A Jet joint
/// whose geometry carries no derivatives takes its double values (Jet × double products
/// instead of Jet × Jet).
template <typename T>
SEPSIM_ALWAYS_INLINE void JointRows(const JointModel<T>& jm, JointType type, const Kin<T>& A,
                                    const Kin<T>& B, const T& t, const Stabilisation<T>& st,
                                    ConstraintRow<T>* rows) {
  if (type == JointType::kFree) return;
  if constexpr (IsJet<T>::value) {
    if (jm.geometry_is_value) {
      JointRowsWith(jm, type, A, B, t, st, jm.p_PoJp_P_value, jm.p_CoJc_C_value, jm.R_PJp_value,
                    jm.R_CJc_value, rows);
      return;
    }
  }
  JointRowsWith(jm, type, A, B, t, st, jm.p_PoJp_P, jm.p_CoJc_C, jm.R_PJp, jm.R_CJc, rows);
}

/// Step 1: the rows of every joint in its current phase, from the kinematics in
/// md->bodies, with the Baumgarte rates `st`; sets each joint's row_begin / row_count and
/// md->num_rows.
template <typename T>
SEPSIM_ALWAYS_INLINE void AllJointRows(const MechanismModel<T>& mech, const T& t,
                                       const Stabilisation<T>& st, MechanismData<T>* md) {
  int n = 0;
  for (int j = 0; j < static_cast<int>(mech.joints.size()); ++j) {
    const JointModel<T>& jm = mech.joints[j];
    JointState<T>& js = md->joints[j];
    js.row_begin = n;
    js.row_count = RowCount(js.type);
    if (js.row_count == 0) continue;  // free: no rows (rows may be empty: no &rows[n])
    JointRows(jm, js.type, md->bodies[jm.parent], md->bodies[jm.child], t, st, &md->rows[n]);
    for (int r = n; r < n + js.row_count; ++r) {
      md->rows[r].body[0] = jm.parent;
      md->rows[r].body[1] = jm.child;
    }
    n += js.row_count;
  }
  md->num_rows = n;
}

}  // namespace sepsim::sim::mech_detail
