// Definitions of the joint solver (joint_reactions.h); included by one .cc per scalar type.
#pragma once

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

#include "sim/core/rotation.h"
#include "sim/mechanics/joint_reactions.h"
#include "sim/mechanics/linkage_geometry.h"

namespace sepsim::sim {

// ---------------------------------------------------------------------------------------
// Model setup.

template <typename T>
void LengthProfile<T>::Finalize() {
  const std::size_t n = knot_times.size();
  if (knot_accel.size() != n)
    throw std::invalid_argument("L1DD profile: " + std::to_string(n) + " knot times but " +
                                std::to_string(knot_accel.size()) + " values");
  if (n > 0 && knot_times[0] != 0.0)
    throw std::invalid_argument("L1DD profile: the first knot time must be 0 (the start)");
  for (std::size_t k = 1; k < n; ++k)
    if (!(knot_times[k] > knot_times[k - 1]))
      throw std::invalid_argument("L1DD profile: knot times must increase");
  knot_l.assign(n, T(0.0));
  knot_ld.assign(n, T(0.0));
  if (n == 0) return;
  knot_l[0] = l0;
  knot_ld[0] = ld0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double h = knot_times[k + 1] - knot_times[k];
    const T s = (knot_accel[k + 1] - knot_accel[k]) / h;
    knot_ld[k + 1] = knot_ld[k] + knot_accel[k] * h + s * (h * h / 2.0);
    knot_l[k + 1] = knot_l[k] + knot_ld[k] * h + knot_accel[k] * (h * h / 2.0) + s * (h * h * h / 6.0);
  }
}

template <typename T>
void LengthProfile<T>::Evaluate(const T& t, T* l, T* ld, T* ldd) const {
  const T tau = t - T(t0);
  const std::size_t n = knot_times.size();
  if (n == 0) {
    *ldd = T(0.0);
    *ld = ld0;
    *l = l0 + ld0 * tau;
    return;
  }
  // Segment by value (a Jet run takes the same segment as the double run).
  const double v = ValueOf(tau);
  std::size_t k = 0;
  while (k + 1 < n && v >= knot_times[k + 1]) ++k;
  T s(0.0);
  if (k + 1 < n) s = (knot_accel[k + 1] - knot_accel[k]) / (knot_times[k + 1] - knot_times[k]);
  const T dt = tau - T(knot_times[k]);
  *ldd = knot_accel[k] + s * dt;
  *ld = knot_ld[k] + knot_accel[k] * dt + s * (dt * dt * 0.5);
  *l = knot_l[k] + knot_ld[k] * dt + knot_accel[k] * (dt * dt * 0.5) + s * (dt * dt * dt / 6.0);
}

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
        static const char* kNames[] = {"angle", "time", "load", "link_length", "event"};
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
// Rows.

// [perf] The row helpers are pure Jet arithmetic and flattened (SEPSIM_FLATTEN,
// sim/core/scalar.h: −5 % of a Jet8 cluster run). The solver's steps (AllJointRows …
// SolveSchur) are shared by ApplyJointReactions and ProjectOntoJoints and forced inline
// into both: out of line they cost ≈ 2 % of a double cluster run (a call per row).

namespace mech_detail {

template <typename T>
using Kin = MechanismBodyKinematics<T>;

/// [perf] The Jet × Jet 3-vector kernels of the rows, out of line for a Jet: each is a
/// few hundred bytes of code called many times per right-hand side, where inlined copies
/// made one joint's rows ≈ 35 KB of straight-line code, more than the 32 KB level-1
/// instruction cache, so every joint missed all of it again (callgrind --cache-sim: 25×
/// the double run's instruction-cache misses). Inline for double. a × b, R v, Rᵀ v, and
/// Rᵀ S (R_BA = R_Bᵀ R_A).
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

/// a × b for a of the model's geometry (a T, or its double value) and b a T.
template <typename P, typename T>
SEPSIM_ALWAYS_INLINE Vector3<T> Cross(const Vector3<P>& a, const Vector3<T>& b) {
  return Vector3<T>(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

/// A parent point P and a child point Q and their relative motion (header of
/// joint_reactions.h).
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

template <typename T>
SEPSIM_FLATTEN void PRow(const Kin<T>& A, const Kin<T>& B, const PointPair<T>& pp, const Vector3<T>& u,
          const Stabilisation<T>& st, ConstraintRow<T>* r) {
  r->kind = ConstraintRow<T>::Kind::kTranslation;
  r->head = ConstraintRow<T>::Head::kGeneral;
  r->G[0].template head<3>() = -u;
  r->G[0].template tail<3>() = A.R_WB.transpose() * Vector3<T>(-pp.rAQ.cross(u));
  r->G[1].template head<3>() = u;
  r->G[1].template tail<3>() = B.R_WB.transpose() * Vector3<T>(pp.rQ.cross(u));
  const Vector3<T> wu = A.w_W.cross(u);
  r->c = u.dot(pp.d);
  r->cdot = u.dot(pp.dd) + wu.dot(pp.d);
  if (!st.acceleration) {
    r->gamma = T(0.0);
    return;
  }
  const T bias = u.dot(pp.kappa) + 2.0 * wu.dot(pp.dd) + A.w_W.cross(wu).dot(pp.d);
  r->gamma = st.Gamma(bias, r->c, r->cdot);
}

/// What the O rows of a joint share, in the parent's axes (subscript A): R_BA = R_Bᵀ R_A
/// (column i: the parent's axis e_i in B's axes), the relative rate δω_A = ω_A − R_BAᵀ ω_B,
/// δω_A × ω_A and |δω|² (ω_A, ω_B the states' body rates).
template <typename T>
struct RateTerms {
  const Matrix3<T>* R_BA;
  Vector3<T> dw, dw_x_wA;
  T dw2;
};

template <typename T>
RateTerms<T> MakeRateTerms(const Kin<T>& A, const Kin<T>& B, const Matrix3<T>& R_BA,
                           const Stabilisation<T>& st) {
  RateTerms<T> rt;
  rt.R_BA = &R_BA;
  rt.dw = A.w_B - TransposeTimes(R_BA, B.w_B);
  if (st.acceleration) {  // (the bias terms only)
    rt.dw_x_wA = CrossOf(rt.dw, A.w_B);
    rt.dw2 = rt.dw.squaredNorm();
  } else {
    rt.dw_x_wA.setZero();
    rt.dw2 = T(0.0);
  }
  return rt;
}
/// (rt keeps a pointer to R_BA: not from a temporary.)
template <typename T>
RateTerms<T> MakeRateTerms(const Kin<T>& A, const Kin<T>& B, const Matrix3<T>&& R_BA,
                           const Stabilisation<T>& st) = delete;

/// The O row of u fixed in A and w fixed in B, both given in A's axes: u_A constant (the
/// joint geometry, a T or its double value), w_A = R_BAᵀ w_B. [perf] In A's axes the
/// parent's side is u_A × w_A itself and every dot product is basis-free, so only the
/// child's side takes a rotation (R_BA (u_A × w_A)); along W's axes each row took
/// R_Aᵀ(u×w), R_Bᵀ(u×w) and W-axis products of Jets (≈ 40 % more of its Jet work).
template <typename T, typename P>
SEPSIM_FLATTEN void ORow(const RateTerms<T>& rt, const Vector3<P>& u_A, const Vector3<T>& w_A,
                         const Stabilisation<T>& st, ConstraintRow<T>* r) {
  r->kind = ConstraintRow<T>::Kind::kRotation;
  r->head = ConstraintRow<T>::Head::kZero;
  const Vector3<T> uw = Cross(u_A, w_A);
  r->G[0].template head<3>().setZero();
  r->G[0].template tail<3>() = uw;
  r->G[1].template head<3>().setZero();
  r->G[1].template tail<3>() = -Times(*rt.R_BA, uw);
  r->c = u_A.dot(w_A);
  r->cdot = uw.dot(rt.dw);
  if (!st.acceleration) {
    r->gamma = T(0.0);
    return;
  }
  // c̈ − G a = d(u×w)/dt · δω = (u×w)·(δω×ω_A) − |δω|² c + (u·δω)(w·δω) (header of
  // joint_reactions.h): the same value as ((ω_A×u)×w + u×(ω_B×w))·δω, fewer products.
  r->gamma = st.Gamma(T(uw.dot(rt.dw_x_wA) - rt.dw2 * r->c + u_A.dot(rt.dw) * w_A.dot(rt.dw)),
                      r->c, r->cdot);
}

template <typename T>
SEPSIM_FLATTEN void DRow(const Kin<T>& A, const Kin<T>& B, const PointPair<T>& pp, const T& l, const T& ld,
          const T& ldd, const Stabilisation<T>& st, ConstraintRow<T>* r) {
  r->kind = ConstraintRow<T>::Kind::kLink;
  r->head = ConstraintRow<T>::Head::kGeneral;
  const T len = SafeNorm(pp.d);
  const Vector3<T> n = pp.d / len;
  r->G[0].template head<3>() = -n;
  r->G[0].template tail<3>() = A.R_WB.transpose() * Vector3<T>(-pp.rP.cross(n));
  r->G[1].template head<3>() = n;
  r->G[1].template tail<3>() = B.R_WB.transpose() * Vector3<T>(pp.rQ.cross(n));
  const T nd = n.dot(pp.dd);
  r->c = len - l;
  r->cdot = nd - ld;
  if (!st.acceleration) {
    r->gamma = T(0.0);
    return;
  }
  const T bias = n.dot(pp.kappa) + (pp.dd.squaredNorm() - nd * nd) / len - ldd;
  r->gamma = st.Gamma(bias, r->c, r->cdot);
}

/// Upper-link points of a linkage: P2 on the parent, Q2 on the child (body axes).
template <typename T>
void LinkagePoints(const JointModel<T>& jm, Vector3<T>* p_PoP2_P, Vector3<T>* p_CoQ2_C) {
  *p_PoP2_P = jm.p_PoJp_P + jm.R_PJp.col(0) * jm.lc;
  *p_CoQ2_C = jm.p_CoJc_C + jm.R_CJc.col(0) * jm.la;
}

/// The three point rows of a joint whose points P and Q coincide (fixed, revolute,
/// spherical), along the parent's body axes u_i = R_A e_i (header of joint_reactions.h,
/// P_A rows). Any basis fixed in the parent spans the same constraint d = 0 with the same
/// Baumgarte dynamics as the parent joint axes, and the reaction pair acts at Q on both
/// bodies (collinear: momentum conserved exactly). [perf] Formed together, in the parent's
/// axes: R_Aᵀ r_AQ, R_Aᵀ d, R_Aᵀ (ḋ + d × ω_A) and one bias vector instead of three rows'
/// cross products and dot products (≈ 60 % of three P(u) rows' Jet work). R_BA = R_Bᵀ R_A
/// (column i: u_i in B's axes) is the joint's, shared with its O rows (RateTerms).
template <typename T, typename P>
SEPSIM_FLATTEN void PointRowsA(const Kin<T>& A, const Vector3<P>& p_AoP_A, const Kin<T>& B,
                               const Vector3<P>& p_BoQ_B, const PointPair<T>& pp,
                               const Matrix3<T>& R_BA, const Stabilisation<T>& st,
                               ConstraintRow<T>* rows) {
  // In A's axes (subscript A; ω_A there is the state's body rate w_B):
  //   c = R_Aᵀ d,  r_AQ = c + p_AoP_A,  ċ = R_Aᵀ ḋ + c × ω_A,
  //   c̈ − G a = u·κ + 2 (ω_A×u)·ḋ + (ω_A×(ω_A×u))·d for each u_i
  //           = R_Aᵀ κ + 2 (R_Aᵀ ḋ) × ω_A − |ω_A|² c + ω_A (ω_A·c).
  const Matrix3<T>& R_A = A.R_WB;
  const Vector3<T>& w_A = A.w_B;
  const Vector3<T> c = TransposeTimes(R_A, pp.d);
  const Vector3<T> r_AQ_A = c + p_AoP_A;  // Q from A's CG
  const Vector3<T> dd_A = TransposeTimes(R_A, pp.dd);
  const Vector3<T> cdot = dd_A + CrossOf(c, w_A);
  Vector3<T> bias = Vector3<T>::Zero();
  if (st.acceleration)
    bias = TransposeTimes(R_A, pp.kappa) + 2.0 * CrossOf(dd_A, w_A) - w_A.squaredNorm() * c +
           w_A * T(w_A.dot(c));
  for (int i = 0; i < 3; ++i) {
    ConstraintRow<T>& r = rows[i];
    r.kind = ConstraintRow<T>::Kind::kTranslation;
    r.head = ConstraintRow<T>::Head::kGeneral;
    r.G[0].template head<3>() = -R_A.col(i);
    r.G[1].template head<3>() = R_A.col(i);
    // −R_Aᵀ (r_AQ × u_i) = −(R_Aᵀ r_AQ) × e_i; R_Bᵀ (r_Q × u_i) = p_BoQ_B × (R_Bᵀ u_i).
    const int j = (i + 1) % 3, k = (i + 2) % 3;  // (a × e_i)_j = a_k, (a × e_i)_k = −a_j
    r.G[0][3 + i] = T(0.0);
    r.G[0][3 + j] = -r_AQ_A[k];
    r.G[0][3 + k] = r_AQ_A[j];
    r.G[1].template tail<3>() = Cross(p_BoQ_B, Vector3<T>(R_BA.col(i)));
    r.c = c[i];
    r.cdot = cdot[i];
    r.gamma = st.acceleration ? st.Gamma(bias[i], r.c, r.cdot) : T(0.0);
  }
}

/// Writes the rows of joint `jm` of type `type` into rows[0…RowCount(type)), with the
/// joint's points and axes p_P, p_C, R_PJp, R_CJc (jm's, or their double values).
template <typename T, typename P>
void JointRowsWith(const JointModel<T>& jm, JointType type, const Kin<T>& A, const Kin<T>& B,
                   const T& t, const Stabilisation<T>& st, const Vector3<P>& p_P,
                   const Vector3<P>& p_C, const Matrix3<P>& R_PJp, const Matrix3<P>& R_CJc,
                   ConstraintRow<T>* rows) {
  const PointPair<T> pp = MakePointPair(A, p_P, B, p_C, st.acceleration);
  // The joint axes: the parent's in W for P rows along them (prismatic, planar, linkage);
  // for O rows in A's axes, the parent's as given (R_PJp) and the child's through R_BA.
  const auto parent_axis = [&](int k) { return Vector3<T>(A.R_WB * R_PJp.col(k)); };
  const auto child_axis_A = [&](const Matrix3<T>& R_BA, int k) {
    return Vector3<T>(R_BA.transpose() * R_CJc.col(k));
  };
  const Vector3<P> xp = R_PJp.col(0), zp = R_PJp.col(2);
  switch (type) {
    case JointType::kFree:
      return;
    case JointType::kFixed: {
      const Matrix3<T> R_BA = TransposeTimes(B.R_WB, A.R_WB);
      PointRowsA(A, p_P, B, p_C, pp, R_BA, st, &rows[0]);
      const RateTerms<T> rt = MakeRateTerms(A, B, R_BA, st);
      const Vector3<T> yc = child_axis_A(R_BA, 1), zc = child_axis_A(R_BA, 2);
      ORow(rt, xp, yc, st, &rows[3]);
      ORow(rt, zp, yc, st, &rows[4]);
      ORow(rt, xp, zc, st, &rows[5]);
      return;
    }
    case JointType::kRevolute: {
      const Matrix3<T> R_BA = TransposeTimes(B.R_WB, A.R_WB);
      PointRowsA(A, p_P, B, p_C, pp, R_BA, st, &rows[0]);
      const RateTerms<T> rt = MakeRateTerms(A, B, R_BA, st);
      const Vector3<T> yc = child_axis_A(R_BA, 1);
      ORow(rt, xp, yc, st, &rows[3]);
      ORow(rt, zp, yc, st, &rows[4]);
      return;
    }
    case JointType::kSpherical: {
      const Matrix3<T> R_BA = TransposeTimes(B.R_WB, A.R_WB);
      PointRowsA(A, p_P, B, p_C, pp, R_BA, st, &rows[0]);
      return;
    }
    case JointType::kPrismatic: {
      const Matrix3<T> R_BA = TransposeTimes(B.R_WB, A.R_WB);
      const RateTerms<T> rt = MakeRateTerms(A, B, R_BA, st);
      const Vector3<T> yc = child_axis_A(R_BA, 1), zc = child_axis_A(R_BA, 2);
      PRow(A, B, pp, parent_axis(1), st, &rows[0]);
      PRow(A, B, pp, parent_axis(2), st, &rows[1]);
      ORow(rt, xp, yc, st, &rows[2]);
      ORow(rt, zp, yc, st, &rows[3]);
      ORow(rt, xp, zc, st, &rows[4]);
      return;
    }
    case JointType::kPlanar: {
      const Matrix3<T> R_BA = TransposeTimes(B.R_WB, A.R_WB);
      const RateTerms<T> rt = MakeRateTerms(A, B, R_BA, st);
      const Vector3<T> yc = child_axis_A(R_BA, 1);
      PRow(A, B, pp, parent_axis(1), st, &rows[0]);
      ORow(rt, xp, yc, st, &rows[1]);
      ORow(rt, zp, yc, st, &rows[2]);
      return;
    }
    case JointType::kDistance: {
      T l, ld, ldd;
      jm.l1.Evaluate(t, &l, &ld, &ldd);
      DRow(A, B, pp, l, ld, ldd, st, &rows[0]);
      return;
    }
    case JointType::kLinkage: {
      const Matrix3<T> R_BA = TransposeTimes(B.R_WB, A.R_WB);
      const RateTerms<T> rt = MakeRateTerms(A, B, R_BA, st);
      const Vector3<T> yc = child_axis_A(R_BA, 1);
      PRow(A, B, pp, parent_axis(1), st, &rows[0]);
      ORow(rt, xp, yc, st, &rows[1]);
      ORow(rt, zp, yc, st, &rows[2]);
      T l, ld, ldd;
      jm.l1.Evaluate(t, &l, &ld, &ldd);
      DRow(A, B, pp, l, ld, ldd, st, &rows[3]);
      Vector3<T> p2, q2;
      LinkagePoints(jm, &p2, &q2);
      const PointPair<T> pp2 = MakePointPair(A, p2, B, q2, st.acceleration);
      DRow(A, B, pp2, jm.l2, T(0.0), T(0.0), st, &rows[4]);
      return;
    }
  }
}

/// Writes the rows of joint `jm` of type `type` into rows[0…RowCount(type)). [perf] A
/// Jet joint whose geometry carries no derivatives takes its double values (Jet × double
/// products: ≈ 3 % of a Jet8 cluster run).
template <typename T>
void JointRows(const JointModel<T>& jm, JointType type, const Kin<T>& A, const Kin<T>& B,
               const T& t, const Stabilisation<T>& st, ConstraintRow<T>* rows) {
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

/// θ of a joint, the pitch of Jc relative to Jp about y_Jp, from the bodies' attitudes.
/// RotY(θ) = [[c, 0, s], [0, 1, 0], [−s, 0, c]]: both sine and both cosine entries of
/// R_JpJc = R_WJpᵀ R_WJc, so small out-of-plane errors do not bias θ. [perf] Only those
/// four entries (x and z axes of Jp and Jc in W): the event functions evaluate θ at every
/// step end.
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

}  // namespace mech_detail

// ---------------------------------------------------------------------------------------
// The solver.

template <typename T>
void UpdateJointKinematics(const Model<T>& model, const T& t, const VectorX<T>& x,
                           Data<T>* data, bool bodies_evaluated) {
  MechanismData<T>& md = data->mechanism;
  for (int b = 0; b < static_cast<int>(model.bodies.size()); ++b) {
    if (bodies_evaluated)
      mech_detail::BodyKinematicsFromState(x, model.BodyOffset(b), data->bodies[b].R_WB, &md.bodies[b]);
    else
      mech_detail::BodyKinematicsFromState(x, model.BodyOffset(b), &md.bodies[b]);
  }
  for (int j = 0; j < static_cast<int>(model.mechanism.joints.size()); ++j) {
    const JointModel<T>& jm = model.mechanism.joints[j];
    mech_detail::JointKinematics(jm, md.bodies[jm.parent], md.bodies[jm.child], &md.joints[j]);
  }
}

namespace mech_detail {

/// Whether any joint is in a phase with rows (not free).
template <typename T>
bool AnyJointAttached(const MechanismData<T>& md) {
  for (const JointState<T>& js : md.joints)
    if (RowCount(js.type) > 0) return true;
  return false;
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

/// M⁻¹ Gᵀ of one side of a row (M_b = diag(m I₃, I_B)), value only (ConstraintRow).
/// [perf] For a Jet the derivatives of M⁻¹ Gᵀ per row and side were ≈ 1/5 of a Jet8
/// right-hand side while attached; M⁻¹ is applied per body instead (MinvGtLambdaPerBody).
template <typename T>
SEPSIM_ALWAYS_INLINE void RowMinvGt(const BodyModel<T>& body, ConstraintRow<T>* row, int s) {
  if constexpr (IsJet<T>::value) {
    const double mass = body.mass.a;
    for (int i = 0; i < 3; ++i) row->MinvGt[s][i] = row->G[s][i].a / mass;
    for (int i = 0; i < 3; ++i)
      row->MinvGt[s][3 + i] = body.I_inv_B(i, 0).a * row->G[s][3].a +
                              body.I_inv_B(i, 1).a * row->G[s][4].a +
                              body.I_inv_B(i, 2).a * row->G[s][5].a;
  } else {
    row->MinvGt[s].template head<3>() = row->G[s].template head<3>() / body.mass;
    row->MinvGt[s].template tail<3>() = InverseInertiaTimes(body, Vector3<T>(row->G[s].template tail<3>()));
  }
}

/// G_s · y (side s of a row, y a body's six-vector), and *w += G_sᵀ l (l a T or a double),
/// for a Jet: [perf] the zero translational parts of O rows take no Jet products (the same
/// values as the general products, which would add exact zeros).
template <typename T>
SEPSIM_ALWAYS_INLINE T RowSideDot(const ConstraintRow<T>& row, int s, const Vector6<T>& y) {
  using Head = typename ConstraintRow<T>::Head;
  const T tail = row.G[s].template tail<3>().dot(y.template tail<3>());
  if (row.head == Head::kZero) return tail;
  return tail + row.G[s].template head<3>().dot(y.template head<3>());
}

template <typename T, typename L>
SEPSIM_ALWAYS_INLINE void AddRowSide(const ConstraintRow<T>& row, int s, const L& l, Vector6<T>* w) {
  using Head = typename ConstraintRow<T>::Head;
  w->template tail<3>() += row.G[s].template tail<3>() * l;
  if (row.head == Head::kZero) return;
  w->template head<3>() += row.G[s].template head<3>() * l;
}

/// md->minv_gt_lambda[b] = M_b⁻¹ Σ_{rows r on b} G_r,bᵀ λ_r for the multipliers lambda(r)
/// (a T or a double). double: from the rows' M⁻¹Gᵀ. Jet: in Jet arithmetic throughout (the
/// derivatives of G, of M⁻¹ and of λ), M⁻¹ applied once per body rather than per row and
/// side (the rows' M⁻¹Gᵀ are values only).
template <typename T, typename Lambda>
SEPSIM_ALWAYS_INLINE void MinvGtLambdaPerBody(const std::vector<BodyModel<T>>& bodies,
                                              MechanismData<T>* md, Lambda&& lambda) {
  for (Vector6<T>& w : md->minv_gt_lambda) w.setZero();
  if constexpr (!IsJet<T>::value) {
    for (int r = 0; r < md->num_rows; ++r) {
      const ConstraintRow<T>& row = md->rows[r];
      for (int s = 0; s < 2; ++s) md->minv_gt_lambda[row.body[s]] += row.MinvGt[s] * lambda(r);
    }
  } else {
    std::fill(md->body_in_rows.begin(), md->body_in_rows.end(), 0);
    for (int r = 0; r < md->num_rows; ++r) {
      const ConstraintRow<T>& row = md->rows[r];
      const auto l = lambda(r);
      for (int s = 0; s < 2; ++s) {
        AddRowSide(row, s, l, &md->minv_gt_lambda[row.body[s]]);
        md->body_in_rows[row.body[s]] = 1;
      }
    }
    for (size_t b = 0; b < bodies.size(); ++b) {
      if (!md->body_in_rows[b]) continue;  // released from every joint: zero
      Vector6<T>& w = md->minv_gt_lambda[b];
      w.template head<3>() /= bodies[b].mass;
      w.template tail<3>() = InverseInertiaTimes(bodies[b], Vector3<T>(w.template tail<3>()));
    }
  }
}

/// Steps 3 and 4a: S = G M⁻¹ Gᵀ of the md->num_rows rows (their G and M⁻¹Gᵀ) and its
/// LDLᵀ, value part, in md->factor. !ok naming the joint when S is singular.
template <typename T>
SEPSIM_ALWAYS_INLINE RhsStatus FactorSchur(const MechanismModel<T>& mech, const T& t, MechanismData<T>* mdp) {
  MechanismData<T>& md = *mdp;
  const int n = md.num_rows;
  // 3. Schur complement S = G M⁻¹ Gᵀ (lower triangle), its value only, into the factor's
  //    storage: rows couple through shared bodies. All rows of a joint touch the same two
  //    bodies, so the shared sides are found once per pair of joints (a block of S); blocks
  //    of joints with no body in common are 0. A Jet's derivative parts of S are never
  //    formed: step 4 needs only Sₖ λ₀, which it gets as G (M⁻¹ Gᵀ λ₀).
  Eigen::MatrixXd& F = md.factor;
  const int num_joints = static_cast<int>(mech.joints.size());
  for (int ji = 0; ji < num_joints; ++ji) {
    const JointState<T>& bi = md.joints[ji];
    if (bi.row_count == 0) continue;
    const JointModel<T>& mi = mech.joints[ji];
    for (int jk = 0; jk <= ji; ++jk) {
      const JointState<T>& bk = md.joints[jk];
      if (bk.row_count == 0) continue;
      const JointModel<T>& mk = mech.joints[jk];
      const int side_i[2] = {mi.parent, mi.child}, side_k[2] = {mk.parent, mk.child};
      int pairs[4][2], num_pairs = 0;
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b)
          if (side_i[a] == side_k[b]) {
            pairs[num_pairs][0] = a;
            pairs[num_pairs][1] = b;
            ++num_pairs;
          }
      for (int i = bi.row_begin; i < bi.row_begin + bi.row_count; ++i) {
        const ConstraintRow<T>& ri = md.rows[i];
        const int k_end = ji == jk ? i + 1 : bk.row_begin + bk.row_count;
        for (int k = bk.row_begin; k < k_end; ++k) {
          const ConstraintRow<T>& rk = md.rows[k];
          if constexpr (IsJet<T>::value) {
            double sum = 0.0;
            for (int p = 0; p < num_pairs; ++p) {
              const Vector6<T>& g = ri.G[pairs[p][0]];
              const Eigen::Matrix<double, 6, 1>& w = rk.MinvGt[pairs[p][1]];
              double dot = 0.0;
              for (int e = 0; e < 6; ++e) dot += g[e].a * w[e];
              sum += dot;
            }
            F(i, k) = sum;
          } else {
            T sum(0.0);
            for (int p = 0; p < num_pairs; ++p) sum += ri.G[pairs[p][0]].dot(rk.MinvGt[pairs[p][1]]);
            F(i, k) = sum;
          }
        }
      }
    }
  }

  // 4. λ from S λ = rhs through an LDLᵀ of the value part of S only. For a Jet with N
  //    derivative directions, S = S₀ + Σₖ Sₖ εₖ and rhs = b₀ + Σₖ bₖ εₖ (ε² = 0); the
  //    ε-expansion of S λ = b with λ = λ₀ + Σₖ λₖ εₖ is, order by order,
  //        S₀ λ₀ = b₀,    S₀ λₖ = bₖ − Sₖ λ₀   (k = 1…N),
  //    so one factorization of S₀ (in double) and N + 1 substitutions give exactly the
  //    λ that Jet arithmetic through the factorization gives (up to rounding), at n³/6 +
  //    O(N n²) double operations instead of n³/6 Jet operations (each ~2N + 1 flops).
  //    For double (N = 0) this is the plain LDLᵀ solve. S is symmetric positive definite
  //    for independent rows. A pivot below 1e-10 of its diagonal means the row is
  //    (numerically) a combination of earlier rows: rounding alone leaves pivots ~1e-16
  //    relative, and a genuine mechanism near a dead point reaches 1e-10 only within
  //    ~1e-5 rad of it.
  for (int i = 0; i < n; ++i) md.diagonal[i] = F(i, i);
  for (int j = 0; j < n; ++j) {
    double d = F(j, j);
    for (int k = 0; k < j; ++k) d -= F(j, k) * F(j, k) * F(k, k);
    if (!(d > 1e-10 * md.diagonal[j])) {
      int joint = 0;
      while (joint + 1 < static_cast<int>(mech.joints.size()) &&
             md.joints[joint + 1].row_begin <= j)
        ++joint;
      return RhsStatus{false, "joint '" + mech.joints[joint].name + "' (" +
                                  JointTypeName(md.joints[joint].type) + ", row " +
                                  std::to_string(j - md.joints[joint].row_begin) +
                                  "): constraint rows are dependent (redundant joints between "
                                  "the same bodies, or a linkage at a dead point) at t = " +
                                  std::to_string(ValueOf(t)) + " s"};
    }
    F(j, j) = d;
    for (int i = j + 1; i < n; ++i) {
      double s = F(i, j);
      for (int k = 0; k < j; ++k) s -= F(i, k) * F(j, k) * F(k, k);
      F(i, j) = s / d;
    }
  }
  return RhsStatus{};
}

/// Step 4b: md->lambda from S λ = md->rhs through the factor of FactorSchur (for a Jet,
/// value and derivatives as explained at step 4). Uses md->lambda_value; for a Jet it
/// leaves M⁻¹ Gᵀ λ per body in md->minv_gt_lambda (double: MinvGtLambdaPerBody forms it).
/// With `free` (the bodies' unconstrained accelerations, a Jet only), the derivative parts
/// of md->rhs are those of γ alone: the −G a_free part is formed here, in the same pass
/// as Sₖ λ₀ (G (a_free + M⁻¹ Gᵀ λ₀), one six-vector product per row and side).
template <typename T>
SEPSIM_ALWAYS_INLINE void SolveSchur(const std::vector<BodyModel<T>>& bodies, MechanismData<T>* mdp,
                                     const std::vector<BodyData<T>>* free = nullptr) {
  MechanismData<T>& md = *mdp;
  const int n = md.num_rows;
  const Eigen::MatrixXd& F = md.factor;
  Eigen::VectorXd& x0 = md.lambda_value;
  // λ₀: L y = b₀, then D, then Lᵀ λ₀ = D⁻¹ y.
  for (int i = 0; i < n; ++i) {
    double s = ValueOf(md.rhs[i]);
    for (int k = 0; k < i; ++k) s -= F(i, k) * x0[k];
    x0[i] = s;
  }
  for (int i = 0; i < n; ++i) x0[i] /= F(i, i);
  for (int i = n - 1; i >= 0; --i) {
    double s = x0[i];
    for (int k = i + 1; k < n; ++k) s -= F(k, i) * x0[k];
    x0[i] = s;
  }
  if constexpr (IsJet<T>::value) {
    // λₖ for all k at once, in the derivative parts of md.lambda (N-wide vector operations):
    // bₖ − Sₖ λ₀, where Sₖ λ₀ is the derivative part of G (M⁻¹ Gᵀ λ₀) with λ₀ held
    // constant — per body M⁻¹ (Σ_rows Gᵀ_row λ₀_row) (MinvGtLambdaPerBody), then per row
    // G · that: 2 n six-vector products and one M⁻¹ per body instead of the n²/2 entries
    // of S in Jet arithmetic; then the same substitutions as λ₀.
    MinvGtLambdaPerBody(bodies, &md, [&](int r) { return x0[r]; });
    const std::vector<Vector6<T>>* y = &md.minv_gt_lambda;
    if (free) {
      for (size_t b = 0; b < bodies.size(); ++b) {
        const BodyData<T>& bd = (*free)[b];
        Vector6<T>& yb = md.y_lambda0[b];
        yb.template head<3>() = md.minv_gt_lambda[b].template head<3>() + bd.a_W;
        yb.template tail<3>() = md.minv_gt_lambda[b].template tail<3>() + bd.alpha_B;
      }
      y = &md.y_lambda0;
    }
    for (int r = 0; r < n; ++r) {
      const ConstraintRow<T>& row = md.rows[r];
      const T s_lambda0 = RowSideDot(row, 0, (*y)[row.body[0]]) + RowSideDot(row, 1, (*y)[row.body[1]]);
      md.lambda[r].v = md.rhs[r].v - s_lambda0.v;
    }
    for (int i = 0; i < n; ++i)
      for (int k = 0; k < i; ++k) md.lambda[i].v -= F(i, k) * md.lambda[k].v;
    for (int i = 0; i < n; ++i) md.lambda[i].v /= F(i, i);
    for (int i = n - 1; i >= 0; --i)
      for (int k = i + 1; k < n; ++k) md.lambda[i].v -= F(k, i) * md.lambda[k].v;
    for (int i = 0; i < n; ++i) md.lambda[i].a = x0[i];
    // M⁻¹ Gᵀ λ per body, from the M⁻¹ Gᵀ λ₀ just formed: λ = λ₀ + λ_ε with λ_ε a pure
    // derivative (value 0), and to first order in ε, M⁻¹ Gᵀ λ_ε = (M⁻¹ Gᵀ)₀ λ_ε — the
    // rows' value M⁻¹Gᵀ times the derivative parts of λ (8-wide axpys, no Jet products).
    // The value part is that of M⁻¹ Gᵀ λ₀, bit for bit.
    for (int r = 0; r < n; ++r) {
      const ConstraintRow<T>& row = md.rows[r];
      for (int s = 0; s < 2; ++s) {
        Vector6<T>& w = md.minv_gt_lambda[row.body[s]];
        for (int e = 0; e < 6; ++e) w[e].v += row.MinvGt[s][e] * md.lambda[r].v;
      }
    }
  } else {
    for (int i = 0; i < n; ++i) md.lambda[i] = x0[i];
  }
}

}  // namespace mech_detail

template <typename T>
RhsStatus ApplyJointReactions(const Model<T>& model, const T& t, const VectorX<T>& x,
                              Data<T>* data, bool loads) {
  const MechanismModel<T>& mech = model.mechanism;
  MechanismData<T>& md = data->mechanism;
  const bool attached = mech_detail::AnyJointAttached(md);
  // [perf] the bodies' kinematics only (and none once every joint has released: ≈ 4 % of
  // a Jet8 cluster run): θ, θ̇, L1, L̇1 (an atan2 and a point pair per joint) are outputs
  // and event values, not needed here (UpdateJointKinematics). R_WB as the bodies'
  // evaluation computed it from x (the same expression).
  if (attached)
    for (int b = 0; b < static_cast<int>(model.bodies.size()); ++b)
      mech_detail::BodyKinematicsFromState(x, model.BodyOffset(b), data->bodies[b].R_WB, &md.bodies[b]);
  const mech_detail::Stabilisation<T> st{mech.baumgarte_alpha, mech.baumgarte_beta};

  // 1. Rows of the joints in their current phases.
  mech_detail::AllJointRows(mech, t, st, &md);
  const int n = md.num_rows;
  // Accelerations finite, derivatives included (the integrators check values only).
  auto finite = [&]() -> RhsStatus {
    for (int b = 0; b < static_cast<int>(model.bodies.size()); ++b) {
      const BodyData<T>& bd = data->bodies[b];
      for (int i = 0; i < 3; ++i)
        if (!IsFiniteScalar(bd.a_W[i]) || !IsFiniteScalar(bd.alpha_B[i]))
          return RhsStatus{false, "non-finite acceleration of body '" + model.bodies[b].name +
                                      "' after the joint reactions at t = " +
                                      std::to_string(ValueOf(t)) + " s"};
    }
    return RhsStatus{};
  };
  if (n == 0) {  // every joint released: no reactions
    if (loads) JointLoadsFromMultipliers(model, data);
    return finite();
  }

  // 2. M⁻¹ Gᵀ per row and side; right-hand side γ − G a_free (a Jet: its value here, the
  //    derivatives of G a_free in SolveSchur's pass over the rows).
  for (int r = 0; r < n; ++r) {
    ConstraintRow<T>& row = md.rows[r];
    for (int s = 0; s < 2; ++s) mech_detail::RowMinvGt(model.bodies[row.body[s]], &row, s);
    if constexpr (IsJet<T>::value) {
      double ga = 0.0;
      for (int s = 0; s < 2; ++s) {
        const BodyData<T>& bd = data->bodies[row.body[s]];
        for (int i = 0; i < 3; ++i) ga += row.G[s][i].a * bd.a_W[i].a + row.G[s][3 + i].a * bd.alpha_B[i].a;
      }
      md.rhs[r] = row.gamma;
      md.rhs[r].a -= ga;
    } else {
      T ga(0.0);
      for (int s = 0; s < 2; ++s) {
        const BodyData<T>& bd = data->bodies[row.body[s]];
        ga += row.G[s].template head<3>().dot(bd.a_W) + row.G[s].template tail<3>().dot(bd.alpha_B);
      }
      md.rhs[r] = row.gamma - ga;
    }
  }

  // 3.–4. S λ = rhs (mech_detail::FactorSchur, SolveSchur).
  const RhsStatus factored = mech_detail::FactorSchur(mech, t, &md);
  if (!factored.ok) return factored;
  mech_detail::SolveSchur(model.bodies, &md, &data->bodies);

  // 5. a += M⁻¹ Gᵀ λ (a Jet: per body, as SolveSchur left it).
  if constexpr (IsJet<T>::value) {
    for (int b = 0; b < static_cast<int>(model.bodies.size()); ++b) {
      data->bodies[b].a_W += md.minv_gt_lambda[b].template head<3>();
      data->bodies[b].alpha_B += md.minv_gt_lambda[b].template tail<3>();
    }
  } else {
    for (int r = 0; r < n; ++r) {
      const ConstraintRow<T>& row = md.rows[r];
      for (int s = 0; s < 2; ++s) {
        BodyData<T>& bd = data->bodies[row.body[s]];
        bd.a_W += row.MinvGt[s].template head<3>() * md.lambda[r];
        bd.alpha_B += row.MinvGt[s].template tail<3>() * md.lambda[r];
      }
    }
  }

  if (loads) JointLoadsFromMultipliers(model, data);
  return finite();
}

template <typename T>
RhsStatus ProjectOntoJoints(const Model<T>& model, const T& t, VectorX<T>* x, Data<T>* data,
                            bool* changed) {
  const MechanismModel<T>& mech = model.mechanism;
  MechanismData<T>& md = data->mechanism;
  *changed = false;
  if (!mech_detail::AnyJointAttached(md)) return RhsStatus{};
  const int num_bodies = static_cast<int>(model.bodies.size());
  const mech_detail::Stabilisation<T> none{0.0, 0.0, /*acceleration=*/false};
  // Level 0: positions and attitudes (right-hand side −c); level 1, at the corrected
  // positions: velocities and rates (−ċ; for a driven link ċ = n·ḋ − L̇, so the correction
  // restores the prescribed rate).
  for (int level = 0; level < 2; ++level) {
    for (int b = 0; b < num_bodies; ++b)
      mech_detail::BodyKinematicsFromState(*x, model.BodyOffset(b), &md.bodies[b]);
    mech_detail::AllJointRows(mech, t, none, &md);
    const int n = md.num_rows;
    for (int r = 0; r < n; ++r) {
      ConstraintRow<T>& row = md.rows[r];
      for (int s = 0; s < 2; ++s) mech_detail::RowMinvGt(model.bodies[row.body[s]], &row, s);
      md.rhs[r] = level == 0 ? T(-row.c) : T(-row.cdot);
    }
    const RhsStatus factored = mech_detail::FactorSchur(mech, t, &md);
    if (!factored.ok) return factored;
    mech_detail::SolveSchur(model.bodies, &md);
    // δ_b = Σ_rows (M⁻¹ Gᵀ)_b λ: [δp_W or δv_W (3), δθ_B or δω_B (3)] (a Jet: as SolveSchur
    // left it).
    if constexpr (!IsJet<T>::value)
      mech_detail::MinvGtLambdaPerBody(model.bodies, &md, [&](int r) { return md.lambda[r]; });
    for (int b = 0; b < num_bodies; ++b) {
      const Vector6<T>& d = md.minv_gt_lambda[b];
      const int o = model.BodyOffset(b);
      if (level == 0) {
        // A small rotation δθ_B in body axes: q ← q + ½ q ⊗ (0, δθ_B), first order like
        // the Gauss–Newton step itself (|q| changes by O(|δθ|²)).
        const Vector4<T> q = x->template segment<4>(o + 6);
        x->template segment<3>(o) += d.template head<3>();
        x->template segment<4>(o + 6) += QuaternionRate(q, Vector3<T>(d.template tail<3>()));
      } else {
        x->template segment<3>(o + 3) += d.template head<3>();
        x->template segment<3>(o + 10) += d.template tail<3>();
      }
    }
  }
  *changed = true;
  return RhsStatus{};
}

template <typename T>
void JointLoadsFromMultipliers(const Model<T>& model, Data<T>* data) {
  // 6. Per-joint reactions, link loads and drift, from the rows and λ.
  const MechanismModel<T>& mech = model.mechanism;
  MechanismData<T>& md = data->mechanism;
  for (int j = 0; j < static_cast<int>(mech.joints.size()); ++j) {
    const JointModel<T>& jm = mech.joints[j];
    JointState<T>& js = md.joints[j];
    if (js.row_count == 0) {  // free: no reaction (and md.bodies need not be current)
      for (Vector3<T>* v : {&js.F_W, &js.M_W, &js.F_P, &js.M_P, &js.F_C, &js.M_C, &js.F_Jp, &js.M_Jp})
        v->setZero();
      js.t1 = js.t2 = js.drift_position = js.drift_angle = T(0.0);
      continue;
    }
    const mech_detail::Kin<T>& A = md.bodies[jm.parent];
    const mech_detail::Kin<T>& B = md.bodies[jm.child];
    Vector3<T> F_W = Vector3<T>::Zero(), M_B = Vector3<T>::Zero();
    T e_pos(0.0), e_ang(0.0);
    for (int r = js.row_begin; r < js.row_begin + js.row_count; ++r) {
      const ConstraintRow<T>& row = md.rows[r];
      F_W += row.G[1].template head<3>() * md.lambda[r];
      M_B += row.G[1].template tail<3>() * md.lambda[r];
      if (row.kind == ConstraintRow<T>::Kind::kRotation)
        e_ang += row.c * row.c;
      else
        e_pos += row.c * row.c;
    }
    const Vector3<T> r_Jc_W = B.R_WB * jm.p_CoJc_C;
    js.F_W = F_W;
    js.M_W = B.R_WB * M_B - r_Jc_W.cross(F_W);
    js.F_P = A.R_WB.transpose() * js.F_W;
    js.M_P = A.R_WB.transpose() * js.M_W;
    js.F_C = B.R_WB.transpose() * js.F_W;
    js.M_C = B.R_WB.transpose() * js.M_W;
    js.F_Jp = jm.R_PJp.transpose() * js.F_P;
    js.M_Jp = jm.R_PJp.transpose() * js.M_P;
    const bool links = js.type == JointType::kLinkage || js.type == JointType::kDistance;
    const int r1 = js.row_begin + (js.type == JointType::kLinkage ? 3 : 0);
    js.t1 = links ? md.lambda[r1] : T(0.0);
    js.t2 = js.type == JointType::kLinkage ? md.lambda[r1 + 1] : T(0.0);
    js.drift_position = SafeSqrt(e_pos);
    js.drift_angle = SafeSqrt(e_ang);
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
void MechanismEventFunctions(const Model<T>& model, const T& t, const VectorX<T>& x,
                             Data<T>* data) {
  using Kind = typename JointCondition<T>::Kind;
  const MechanismModel<T>& mech = model.mechanism;
  MechanismData<T>& md = data->mechanism;
  if (mech.events.empty()) return;
  // θ or L1 of the joints whose armed conditions read them (that alone, not the whole
  // JointKinematics), from their two bodies' poses, each body once. [perf] Not all
  // joints: event functions are evaluated at every step end, and once the joints have
  // released nothing is armed (for a Jet run that was ≈ 9 % of a cluster run). Only the
  // pose (R_WB, p_W) of md.bodies: θ and L1 read nothing else, and every reader of the
  // rates forms the whole kinematics first (ApplyJointReactions, ProjectOntoJoints,
  // UpdateJointKinematics); the rates' Jet products were ≈ 1 % of a Jet8 cluster run.
  std::fill(md.body_fresh.begin(), md.body_fresh.end(), 0);
  auto body_kinematics = [&](int b) {
    if (md.body_fresh[b]) return;
    mech_detail::Kin<T>& k = md.bodies[b];
    const int o = model.BodyOffset(b);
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
std::string AssembleJointChild(const Model<T>& model, int j, const T& theta0,
                               const T& theta_dot0, VectorX<T>* x) {
  const JointModel<T>& jm = model.mechanism.joints[j];
  const int oa = model.BodyOffset(jm.parent), ob = model.BodyOffset(jm.child);
  mech_detail::Kin<T> A;
  mech_detail::BodyKinematicsFromState(*x, oa, &A);
  const Matrix3<T> R_WJp = A.R_WB * jm.R_PJp;
  const Matrix3<T> R_WJc = R_WJp * RotY(theta0);
  const Matrix3<T> R_WB = R_WJc * jm.R_CJc.transpose();
  const Vector3<T> p_Jp_W = A.p_W + A.R_WB * jm.p_PoJp_P;
  const JointType type = jm.phases[0].type;
  Vector3<T> p_Jc_W = p_Jp_W;
  T l, ld, ldd;
  jm.l1.Evaluate(model.start_time, &l, &ld, &ldd);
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
    mech_detail::JointRows(jm, type, A, B, model.start_time, st, rows);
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

#define SEPSIM_DEFINE_JOINT_REACTIONS(T)                                                      \
  template RhsStatus ApplyJointReactions(const Model<T>&, const T&, const VectorX<T>&,         \
                                         Data<T>*, bool);                                      \
  template void JointLoadsFromMultipliers(const Model<T>&, Data<T>*);                         \
  template RhsStatus ProjectOntoJoints(const Model<T>&, const T&, VectorX<T>*, Data<T>*,       \
                                       bool*);                                                 \
  template void UpdateJointKinematics(const Model<T>&, const T&, const VectorX<T>&, Data<T>*,  \
                                      bool);                                                   \
  template void MechanismEventFunctions(const Model<T>&, const T&, const VectorX<T>&,         \
                                        Data<T>*);                                             \
  template T JointLoadComponent(const JointState<T>&, JointLoad);                              \
  template bool AdvanceJointPhase(const MechanismModel<T>&, int, MechanismData<T>*,           \
                                  std::vector<std::string>*);                                  \
  template std::string AssembleJointChild(const Model<T>&, int, const T&, const T&,           \
                                          VectorX<T>*);                                        \
  template void RelativePlacement(const Vector3<T>&, const Matrix3<T>&, const Vector3<T>&,     \
                                  const Matrix3<T>&, Vector3<T>*, Vector3<T>*);                \
  template struct MechanismModel<T>;                                                           \
  template struct LengthProfile<T>;

}  // namespace sepsim::sim
