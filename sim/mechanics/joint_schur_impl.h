// The Schur part of the joint solver (joint_solver.h): M⁻¹ Gᵀ of the rows, the Schur
// complement S = G M⁻¹ Gᵀ, its LDLᵀ and the solve for λ (with the Jet derivatives of λ by
// substitution, step 4 below), a += M⁻¹ Gᵀ λ, the joints' loads from λ, and the projection
// onto the constraints. Included by one .cc per scalar type (joint_schur_double.cc,
// joint_schur_jet.cc).
//
// The steps (AllJointRows of the rows part, then FactorSchur, SolveSchur) are shared by
// ApplyJointReactions and ProjectOntoJoints and forced inline into both: out of line they
// would cost a call per row.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "sim/core/rotation.h"
#include "sim/core/scalar.h"
#include "sim/mechanics/joint_kinematics.h"
#include "sim/mechanics/joint_solver.h"

namespace sepsim::sim {

namespace mech_detail {

/// M⁻¹ Gᵀ of side s of a row, on body b (M_b = diag(m I₃, I_B)), value only
/// (ConstraintRow). For a Jet the derivatives of M⁻¹ Gᵀ per row and side would be ≈ 1/5 of
/// a Jet8 right-hand side while attached; M⁻¹ is applied per body instead
/// (MinvGtLambdaPerBody).
template <typename T>
SEPSIM_ALWAYS_INLINE void RowMinvGt(const JointBodies<T>& bodies, int b, ConstraintRow<T>* row,
                                    int s) {
  if constexpr (IsJet<T>::value) {
    const double mass = bodies.mass(b).a;
    const Matrix3<T>& I_inv_B = bodies.I_inv_B(b);
    for (int i = 0; i < 3; ++i) row->MinvGt[s][i] = row->G[s][i].a / mass;
    for (int i = 0; i < 3; ++i)
      row->MinvGt[s][3 + i] = I_inv_B(i, 0).a * row->G[s][3].a +
                              I_inv_B(i, 1).a * row->G[s][4].a +
                              I_inv_B(i, 2).a * row->G[s][5].a;
  } else {
    row->MinvGt[s].template head<3>() = row->G[s].template head<3>() / bodies.mass(b);
    row->MinvGt[s].template tail<3>() =
        InverseInertiaTimes(bodies, b, Vector3<T>(row->G[s].template tail<3>()));
  }
}

/// G_s · y (side s of a row, y a body's six-vector), and *w += G_sᵀ l (l a T or a double),
/// for a Jet: the zero translational parts of O rows take no Jet products (the same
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
SEPSIM_ALWAYS_INLINE void MinvGtLambdaPerBody(const JointBodies<T>& bodies,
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
    for (int b = 0; b < bodies.count(); ++b) {
      if (!md->body_in_rows[b]) continue;  // released from every joint: zero
      Vector6<T>& w = md->minv_gt_lambda[b];
      w.template head<3>() /= bodies.mass(b);
      w.template tail<3>() = InverseInertiaTimes(bodies, b, Vector3<T>(w.template tail<3>()));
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
/// With `free` (a Jet only: bodies.a_W, alpha_B are the unconstrained accelerations), the
/// derivative parts of md->rhs are those of γ alone: the −G a_free part is formed here, in
/// the same pass as Sₖ λ₀ (G (a_free + M⁻¹ Gᵀ λ₀), one six-vector product per row and side).
template <typename T>
SEPSIM_ALWAYS_INLINE void SolveSchur(const JointBodies<T>& bodies, MechanismData<T>* mdp,
                                     bool free = false) {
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
      for (int b = 0; b < bodies.count(); ++b) {
        Vector6<T>& yb = md.y_lambda0[b];
        yb.template head<3>() = md.minv_gt_lambda[b].template head<3>() + bodies.a_W(b);
        yb.template tail<3>() = md.minv_gt_lambda[b].template tail<3>() + bodies.alpha_B(b);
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
RhsStatus ApplyJointReactions(const MechanismModel<T>& mech, const JointBodies<T>& bodies,
                              const T& t, const VectorX<T>& x, MechanismData<T>* mdp,
                              bool loads) {
  MechanismData<T>& md = *mdp;
  const bool attached = mech_detail::AnyJointAttached(md);
  // The bodies' kinematics only (and none once every joint has released): θ, θ̇, L1, L̇1
  // (an atan2 and a point pair per joint) are outputs and event values, not needed here
  // (UpdateJointKinematics). R_WB as the bodies' evaluation computed it from x (the same
  // expression).
  if (attached)
    for (int b = 0; b < bodies.count(); ++b)
      mech_detail::BodyKinematicsFromState(x, JointBodyOffset(b), bodies.R_WB(b), &md.bodies[b]);
  const mech_detail::Stabilisation<T> st{mech.baumgarte_alpha, mech.baumgarte_beta};

  // 1. Rows of the joints in their current phases.
  mech_detail::AllJointRows(mech, t, st, &md);
  const int n = md.num_rows;
  // Accelerations finite, derivatives included (the integrators check values only). First
  // one sum of every component: it is finite when they all are (it can only overflow to ±∞
  // when some are near 1e308, and then the loop below finds them finite), so the per-body
  // search, which names the body, runs only when something is wrong.
  auto finite = [&]() -> RhsStatus {
    double sum = 0.0;
    for (int b = 0; b < bodies.count(); ++b)
      for (int i = 0; i < 3; ++i) {
        if constexpr (IsJet<T>::value)
          sum += bodies.a_W(b)[i].a + bodies.a_W(b)[i].v.sum() + bodies.alpha_B(b)[i].a +
                 bodies.alpha_B(b)[i].v.sum();
        else
          sum += bodies.a_W(b)[i] + bodies.alpha_B(b)[i];
      }
    if (std::isfinite(sum)) return RhsStatus{};
    for (int b = 0; b < bodies.count(); ++b) {
      const Vector3<T>& a_W = bodies.a_W(b);
      const Vector3<T>& alpha_B = bodies.alpha_B(b);
      for (int i = 0; i < 3; ++i)
        if (!IsFiniteScalar(a_W[i]) || !IsFiniteScalar(alpha_B[i]))
          return RhsStatus{false, "non-finite acceleration of body '" + bodies.name(b) +
                                      "' after the joint reactions at t = " +
                                      std::to_string(ValueOf(t)) + " s"};
    }
    return RhsStatus{};
  };
  if (n == 0) {  // every joint released: no reactions
    if (loads) JointLoadsFromMultipliers(mech, &md);
    return finite();
  }

  // 2. M⁻¹ Gᵀ per row and side; right-hand side γ − G a_free (a Jet: its value here, the
  //    derivatives of G a_free in SolveSchur's pass over the rows).
  for (int r = 0; r < n; ++r) {
    ConstraintRow<T>& row = md.rows[r];
    for (int s = 0; s < 2; ++s) mech_detail::RowMinvGt(bodies, row.body[s], &row, s);
    if constexpr (IsJet<T>::value) {
      double ga = 0.0;
      for (int s = 0; s < 2; ++s) {
        const Vector3<T>& a_W = bodies.a_W(row.body[s]);
        const Vector3<T>& alpha_B = bodies.alpha_B(row.body[s]);
        for (int i = 0; i < 3; ++i) ga += row.G[s][i].a * a_W[i].a + row.G[s][3 + i].a * alpha_B[i].a;
      }
      md.rhs[r] = row.gamma;
      md.rhs[r].a -= ga;
    } else {
      T ga(0.0);
      for (int s = 0; s < 2; ++s)
        ga += row.G[s].template head<3>().dot(bodies.a_W(row.body[s])) +
              row.G[s].template tail<3>().dot(bodies.alpha_B(row.body[s]));
      md.rhs[r] = row.gamma - ga;
    }
  }

  // 3.–4. S λ = rhs (mech_detail::FactorSchur, SolveSchur).
  const RhsStatus factored = mech_detail::FactorSchur(mech, t, &md);
  if (!factored.ok) return factored;
  mech_detail::SolveSchur(bodies, &md, /*free=*/true);

  // 5. a += M⁻¹ Gᵀ λ (a Jet: per body, as SolveSchur left it).
  if constexpr (IsJet<T>::value) {
    for (int b = 0; b < bodies.count(); ++b) {
      bodies.a_W(b) += md.minv_gt_lambda[b].template head<3>();
      bodies.alpha_B(b) += md.minv_gt_lambda[b].template tail<3>();
    }
  } else {
    for (int r = 0; r < n; ++r) {
      const ConstraintRow<T>& row = md.rows[r];
      for (int s = 0; s < 2; ++s) {
        bodies.a_W(row.body[s]) += row.MinvGt[s].template head<3>() * md.lambda[r];
        bodies.alpha_B(row.body[s]) += row.MinvGt[s].template tail<3>() * md.lambda[r];
      }
    }
  }

  if (loads) JointLoadsFromMultipliers(mech, &md);
  return finite();
}

template <typename T>
RhsStatus ProjectOntoJoints(const MechanismModel<T>& mech, const JointBodies<T>& bodies,
                            const T& t, VectorX<T>* x, MechanismData<T>* mdp, bool* changed) {
  MechanismData<T>& md = *mdp;
  *changed = false;
  if (!mech_detail::AnyJointAttached(md)) return RhsStatus{};
  const int num_bodies = bodies.count();
  const mech_detail::Stabilisation<T> none{0.0, 0.0, /*acceleration=*/false};
  // Level 0: positions and attitudes (right-hand side −c); level 1, at the corrected
  // positions: velocities and rates (−ċ; for a driven link ċ = n·ḋ − L̇, so the correction
  // restores the prescribed rate).
  for (int level = 0; level < 2; ++level) {
    for (int b = 0; b < num_bodies; ++b)
      mech_detail::BodyKinematicsFromState(*x, JointBodyOffset(b), &md.bodies[b]);
    mech_detail::AllJointRows(mech, t, none, &md);
    const int n = md.num_rows;
    for (int r = 0; r < n; ++r) {
      ConstraintRow<T>& row = md.rows[r];
      for (int s = 0; s < 2; ++s) mech_detail::RowMinvGt(bodies, row.body[s], &row, s);
      md.rhs[r] = level == 0 ? T(-row.c) : T(-row.cdot);
    }
    const RhsStatus factored = mech_detail::FactorSchur(mech, t, &md);
    if (!factored.ok) return factored;
    mech_detail::SolveSchur(bodies, &md);
    // δ_b = Σ_rows (M⁻¹ Gᵀ)_b λ: [δp_W or δv_W (3), δθ_B or δω_B (3)] (a Jet: as SolveSchur
    // left it).
    if constexpr (!IsJet<T>::value)
      mech_detail::MinvGtLambdaPerBody(bodies, &md, [&](int r) { return md.lambda[r]; });
    for (int b = 0; b < num_bodies; ++b) {
      const Vector6<T>& d = md.minv_gt_lambda[b];
      const int o = JointBodyOffset(b);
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
void JointLoadsFromMultipliers(const MechanismModel<T>& mech, MechanismData<T>* mdp) {
  // 6. Per-joint reactions, link loads and drift, from the rows and λ.
  MechanismData<T>& md = *mdp;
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

#define SEPSIM_DEFINE_JOINT_SCHUR(T)                                                          \
  template RhsStatus ApplyJointReactions(const MechanismModel<T>&, const JointBodies<T>&,     \
                                         const T&, const VectorX<T>&, MechanismData<T>*,      \
                                         bool);                                               \
  template void JointLoadsFromMultipliers(const MechanismModel<T>&, MechanismData<T>*);       \
  template RhsStatus ProjectOntoJoints(const MechanismModel<T>&, const JointBodies<T>&,       \
                                       const T&, VectorX<T>*, MechanismData<T>*, bool*);

}  // namespace sepsim::sim
