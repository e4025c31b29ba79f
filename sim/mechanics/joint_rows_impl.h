// The rows part of the joint solver (joint_solver.h): the rows G, c, ċ, γ of every joint
// type in its current phase, and the prescribed link lengths L(t) the D rows follow.
// Included by one .cc per scalar type (joint_rows_double.cc, joint_rows_jet.cc).
//
// ROWS (A = parent, B = child; vectors in W; r_P = R_A p_AoP_A, r_Q = R_B p_BoQ_B;
// d = p_B + r_Q − p_A − r_P, ḋ = v_B + ω_B × r_Q − v_A − ω_A × r_P,
// κ = ω_B × (ω_B × r_Q) − ω_A × (ω_A × r_P), r_AQ = d + r_P; u fixed in A, w fixed in B):
//   P(u)   c = u·d          ċ = u·ḋ + (ω_A×u)·d
//          G_A = [−uᵀ, −(r_AQ × u)ᵀ R_A],  G_B = [uᵀ, (r_Q × u)ᵀ R_B]
//          c̈ − G a = u·κ + 2 (ω_A×u)·ḋ + (ω_A×(ω_A×u))·d
//   P_A    the three P rows of coincident points (fixed, revolute, spherical): P(u_i) for
//          the parent's body axes u_i = R_A e_i (the same constraint d = 0 as along the
//          joint axes, and the same Baumgarte dynamics), formed together in A's axes:
//          c = R_Aᵀ d,  ċ = R_Aᵀ ḋ + c × ω_A,  G_A tail_i = −(c + p_AoP_A) × e_i,
//          G_B tail_i = p_BoQ_B × (R_Bᵀ u_i),  c̈ − G a = R_Aᵀ κ + 2 (R_Aᵀ ḋ) × ω_A
//          − |ω_A|² c + ω_A (ω_A·c)   (ω_A in A's axes; R_Aᵀ(a × b) = R_Aᵀa × R_Aᵀb)
//   O(u,w) c = u·w          ċ = (u×w)·(ω_A − ω_B)
//          G_A = [0, (u×w)ᵀ R_A],  G_B = [0, −(u×w)ᵀ R_B]
//          c̈ − G a = ((ω_A×u)×w + u×(ω_B×w))·δω,  δω = ω_A − ω_B
//                  = (u×w)·(δω×ω_A) − |δω|² c + (u·δω)(w·δω)   (what is computed: the
//                    Jacobi identity and (a×b)×c = b(a·c) − a(b·c); δω shared per joint)
//          formed in A's axes: u_A = R_PJp e_k (constant), w_A = R_BAᵀ R_CJc e_m with
//          R_BA = R_Bᵀ R_A (one per joint, shared with P_A in fixed and revolute joints),
//          G_A tail = u_A × w_A, G_B tail = −R_BA (u_A × w_A),
//          δω_A = ω_A − R_BAᵀ ω_B (body rates); the dot products are the same in any axes
//   D      n = d/|d|, c = |d| − L(t)     ċ = n·ḋ − L̇
//          G_A = [−nᵀ, −(r_P × n)ᵀ R_A],  G_B = [nᵀ, (r_Q × n)ᵀ R_B]
//          c̈ − G a = n·κ + (|ḋ|² − (n·ḋ)²)/|d| − L̈     (rheonomic: the L̈ = L1DD term)
// and γ = −(c̈ − G a) − 2α ċ − β² c (Baumgarte; joint_solver.h for α, β).
//
// The row helpers are pure Jet arithmetic and flattened (SEPSIM_FLATTEN, sim/core/scalar.h):
// out of line, every Jet operation in them would be a call.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

#include "sim/core/scalar.h"
#include "sim/mechanics/joint_kinematics.h"
#include "sim/mechanics/joint_solver.h"

namespace sepsim::sim {

// ---------------------------------------------------------------------------------------
// Prescribed link lengths.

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

// ---------------------------------------------------------------------------------------
// Rows.

namespace mech_detail {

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
/// joint geometry, a T or its double value), w_A = R_BAᵀ w_B. In A's axes the parent's
/// side is u_A × w_A itself and every dot product is basis-free, so only the child's side
/// takes a rotation (R_BA (u_A × w_A)); along W's axes each row would take R_Aᵀ(u×w),
/// R_Bᵀ(u×w) and W-axis products of Jets (≈ 40 % more of its Jet work).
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
  // c̈ − G a = d(u×w)/dt · δω = (u×w)·(δω×ω_A) − |δω|² c + (u·δω)(w·δω) (ROWS at
  // the top of this file): the same value as ((ω_A×u)×w + u×(ω_B×w))·δω, fewer products.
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
/// spherical), along the parent's body axes u_i = R_A e_i (ROWS at the top of this file,
/// P_A rows). Any basis fixed in the parent spans the same constraint d = 0 with the same
/// Baumgarte dynamics as the parent joint axes, and the reaction pair acts at Q on both
/// bodies (collinear: momentum conserved exactly). Formed together, in the parent's axes:
/// R_Aᵀ r_AQ, R_Aᵀ d, R_Aᵀ (ḋ + d × ω_A) and one bias vector instead of three rows' cross
/// products and dot products (≈ 60 % of three P(u) rows' Jet work). R_BA = R_Bᵀ R_A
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

/// (Declared in joint_kinematics.h.)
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

}  // namespace mech_detail

// The rows with the joint geometry's double values (every scalar type), and with a Jet
// geometry (the Jet types only).
#define SEPSIM_DEFINE_JOINT_ROWS_WITH(T, P)                                                   \
  template void mech_detail::JointRowsWith(                                                   \
      const JointModel<T>&, JointType, const mech_detail::Kin<T>&, const mech_detail::Kin<T>&, \
      const T&, const mech_detail::Stabilisation<T>&, const Vector3<P>&, const Vector3<P>&,   \
      const Matrix3<P>&, const Matrix3<P>&, ConstraintRow<T>*);
#define SEPSIM_DEFINE_JOINT_ROWS(T)   \
  template struct LengthProfile<T>;   \
  SEPSIM_DEFINE_JOINT_ROWS_WITH(T, double)
#define SEPSIM_DEFINE_JOINT_ROWS_JET_GEOMETRY(T) SEPSIM_DEFINE_JOINT_ROWS_WITH(T, T)

}  // namespace sepsim::sim
