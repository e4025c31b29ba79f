#include "tests/reference/planar_pinned_pair.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "tests/reference/planar_rk4.h"

namespace sepsim::reference {
namespace {

using Matrix2 = Eigen::Matrix2d;
using Matrix4 = Eigen::Matrix4d;
using Vector4 = Eigen::Vector4d;

// Attached: q (4), q̇ (4), then the five integrals (see PairSample).
constexpr int kAttached = 13;
// Released: r_c, φc, r_a, φa (6), their rates (6), the five integrals.
constexpr int kReleased = 17;

Matrix2 Rot(double phi) {
  const double c = std::cos(phi), s = std::sin(phi);
  Matrix2 r;
  r << c, s, -s, c;
  return r;
}
const Matrix2 kS = (Matrix2() << 0.0, 1.0, -1.0, 0.0).finished();

// Moment about +y of b applied at lever a; vectors hold (x, z).
double Cross(const Vector2& a, const Vector2& b) { return a[1] * b[0] - a[0] * b[1]; }

Vector2 ThrustForce(const PinnedPairModel& m, double phi_c) {
  return m.thrust * Rot(phi_c).col(0);
}

void FillIntegrals(const double* z, PairSample* s) {
  s->thrust_work = z[0];
  s->actuator_work = z[1];
  s->thrust_impulse = Vector2(z[2], z[3]);
  s->external_angular_impulse = z[4];
}

void FillTotals(const PinnedPairModel& m, PairSample* s) {
  s->kinetic_energy = 0.5 * (m.core.mass * s->v_c.squaredNorm() + m.core.inertia * s->w_c * s->w_c +
                             m.aux.mass * s->v_a.squaredNorm() + m.aux.inertia * s->w_a * s->w_a);
  s->momentum = m.core.mass * s->v_c + m.aux.mass * s->v_a;
  s->angular_momentum = m.core.mass * Cross(s->r_c, s->v_c) + m.core.inertia * s->w_c +
                        m.aux.mass * Cross(s->r_a, s->v_a) + m.aux.inertia * s->w_a;
}

// Derivation steps 1–9 of the header at (t, x). Returns the sample with accelerations.
PairSample EvaluateAttached(const PinnedPairModel& m, double t, const StateVector<kAttached>& x) {
  const Vector4 q = x.segment<4>(0);
  Vector4 qd = x.segment<4>(4);
  const bool held = m.core_attitude == CoreAttitude::kHeld;
  if (held) qd[2] = 0.0;
  const double phi_c = q[2], theta = q[3], phi_a = phi_c + theta;
  const double wc = qd[2], wa = qd[2] + qd[3];
  const Matrix2 Rc = Rot(phi_c), Ra = Rot(phi_a);
  const AuxAttachment att = AttachmentAt(m, t);
  const Vector2& c = m.p_CoP_C;
  const Vector2& a = att.a;

  const Vector2 u = Rc * kS * c;
  const Vector2 w = Ra * kS * a;
  Eigen::Matrix<double, 2, 4> Ja;
  Ja << Matrix2::Identity(), u - w, -w;
  const Vector2 b_a =
      -Rc * c * (wc * wc) + Ra * (a * (wa * wa) - 2.0 * kS * att.a_dot * wa - att.a_ddot);
  Matrix4 M = Matrix4::Zero();
  M(0, 0) = M(1, 1) = m.core.mass;
  M(2, 2) = m.core.inertia;
  M += m.aux.mass * Ja.transpose() * Ja;
  const Vector4 e34(0.0, 0.0, 1.0, 1.0);
  M += m.aux.inertia * e34 * e34.transpose();
  const Vector2 f_thrust = ThrustForce(m, phi_c);
  const Vector4 rhs = Vector4(f_thrust[0], f_thrust[1], 0.0, 0.0) -
                      m.aux.mass * Ja.transpose() * b_a;

  Vector4 qdd;
  double tau = 0.0;
  if (held) {
    // φ̈c = 0: solve rows/columns (0, 1, 3); row 2 then yields the holding torque.
    const int idx[3] = {0, 1, 3};
    Eigen::Matrix3d Mr;
    Eigen::Vector3d rr;
    for (int i = 0; i < 3; ++i) {
      rr[i] = rhs[idx[i]];
      for (int j = 0; j < 3; ++j) Mr(i, j) = M(idx[i], idx[j]);
    }
    const Eigen::Vector3d sol = Mr.ldlt().solve(rr);
    qdd << sol[0], sol[1], 0.0, sol[2];
    tau = M.row(2).dot(qdd) - rhs[2];
  } else {
    qdd = M.ldlt().solve(rhs);
  }

  PairSample s;
  s.t = t;
  s.attached = true;
  s.r_c = q.segment<2>(0);
  s.v_c = qd.segment<2>(0);
  s.a_c = qdd.segment<2>(0);
  s.phi_c = phi_c;
  s.w_c = wc;
  s.alpha_c = qdd[2];
  s.theta = theta;
  s.theta_dot = qd[3];
  s.theta_ddot = qdd[3];
  s.phi_a = phi_a;
  s.w_a = wa;
  s.alpha_a = qdd[2] + qdd[3];
  s.r_p = s.r_c + Rc * c;
  s.r_a = s.r_p - Ra * a;
  s.v_a = Ja * qd - Ra * att.a_dot;
  s.a_a = Ja * qdd + b_a;
  s.f_joint = m.aux.mass * s.a_a;
  s.f_joint_C = Rc.transpose() * s.f_joint;
  s.core_torque = tau;
  s.l1 = att.l1;
  s.l1_dot = att.l1_dot;
  if (m.linkage) {
    // F_P = T1 u1 + T2 u2, u_i from P to Q_i: in aux axes Q1 − P = q1 − a.
    const Vector2 q1 = m.linkage->p_AoQ1_A;
    const Vector2 u1 = Ra * (q1 - a) / att.l1;
    const Vector2 u2 = Ra * (q1 + Vector2(m.linkage->la, 0.0) - a) / m.linkage->l2;
    Matrix2 U;
    U << u1, u2;
    const Vector2 tt = U.partialPivLu().solve(s.f_joint);
    s.t1 = tt[0];
    s.t2 = tt[1];
  }
  FillTotals(m, &s);
  FillIntegrals(x.data() + 8, &s);
  return s;
}

StateVector<kAttached> AttachedDerivative(const PinnedPairModel& m, double t,
                                          const StateVector<kAttached>& x) {
  const PairSample s = EvaluateAttached(m, t, x);
  const Vector2 f = ThrustForce(m, s.phi_c);
  StateVector<kAttached> xd;
  xd << s.v_c, s.w_c, s.theta_dot, s.a_c, s.alpha_c, s.theta_ddot, f.dot(s.v_c),
      s.t1 * s.l1_dot, f, Cross(s.r_c, f) + s.core_torque;
  return xd;
}

PairSample EvaluateReleased(const PinnedPairModel& m, double t, const StateVector<kReleased>& x) {
  PairSample s;
  s.t = t;
  s.attached = false;
  s.r_c = x.segment<2>(0);
  s.phi_c = x[2];
  s.r_a = x.segment<2>(3);
  s.phi_a = x[5];
  s.v_c = x.segment<2>(6);
  s.w_c = x[8];
  s.v_a = x.segment<2>(9);
  s.w_a = x[11];
  s.a_c = ThrustForce(m, s.phi_c) / m.core.mass;
  s.a_a = Vector2::Zero();
  s.theta = s.phi_a - s.phi_c;
  s.theta_dot = s.w_a - s.w_c;
  s.r_p = s.r_c + Rot(s.phi_c) * m.p_CoP_C;
  FillTotals(m, &s);
  FillIntegrals(x.data() + 12, &s);
  return s;
}

StateVector<kReleased> ReleasedDerivative(const PinnedPairModel& m, double t,
                                          const StateVector<kReleased>& x) {
  const PairSample s = EvaluateReleased(m, t, x);
  const Vector2 f = ThrustForce(m, s.phi_c);
  StateVector<kReleased> xd;
  xd << s.v_c, s.w_c, s.v_a, s.w_a, s.a_c, 0.0, Vector2::Zero(), 0.0, f.dot(s.v_c), 0.0, f,
      Cross(s.r_c, f);
  return xd;
}

StateVector<kReleased> ReleasedState(const PairSample& s, const StateVector<kAttached>& x) {
  StateVector<kReleased> r;
  r << s.r_c, s.phi_c, s.r_a, s.phi_a, s.v_c, s.w_c, s.v_a, s.w_a, x.segment<5>(8);
  return r;
}

}  // namespace

AuxAttachment AttachmentAt(const PinnedPairModel& m, double t) {
  AuxAttachment att;
  if (!m.linkage) {
    att.a = m.p_AoH_A;
    att.a_dot = att.a_ddot = Vector2::Zero();
    return att;
  }
  const ActuatedLinkage& k = *m.linkage;
  const double l1 = k.l1_0 + k.l1d_0 * t + 0.5 * k.l1dd * t * t;
  const double l1d = k.l1d_0 + k.l1dd * t;
  // Triangle P, Q1, Q2 in auxiliary axes: Q1 − P = (X, −Z) (derivation, case b).
  const double X = (k.l2 * k.l2 - l1 * l1 - k.la * k.la) / (2.0 * k.la);
  const double Xp = -l1 / k.la, Xpp = -1.0 / k.la;
  const double Z = std::sqrt(std::max(l1 * l1 - X * X, 0.0));
  const double Zp = (l1 - X * Xp) / Z;
  const double Zpp = (1.0 - Xp * Xp - X * Xpp - Zp * Zp) / Z;
  const double Xd = Xp * l1d, Xdd = Xpp * l1d * l1d + Xp * k.l1dd;
  const double Zd = Zp * l1d, Zdd = Zpp * l1d * l1d + Zp * k.l1dd;
  att.a = Vector2(k.p_AoQ1_A[0] - X, k.p_AoQ1_A[1] + Z);
  att.a_dot = Vector2(-Xd, Zd);
  att.a_ddot = Vector2(-Xdd, Zdd);
  att.l1 = l1;
  att.l1_dot = l1d;
  return att;
}

PairRun SimulatePinnedPair(const PinnedPairModel& m, const PairInitialState& x0, double t_end,
                           double h) {
  PairRun run;
  StateVector<kAttached> xa;
  xa << x0.r_c, x0.phi_c, x0.theta, x0.v_c,
      (m.core_attitude == CoreAttitude::kHeld ? 0.0 : x0.w_c), x0.theta_dot,
      StateVector<5>::Zero();
  StateVector<kReleased> xr;
  auto f_att = [&m](double t, const StateVector<kAttached>& x) {
    return AttachedDerivative(m, t, x);
  };
  auto f_rel = [&m](double t, const StateVector<kReleased>& x) {
    return ReleasedDerivative(m, t, x);
  };
  auto g = [&m](const StateVector<kAttached>& x) { return x[3] - m.release_angle; };

  double t = 0.0;
  bool attached = true;
  run.samples.push_back(EvaluateAttached(m, t, xa));
  if (g(xa) >= 0.0) {
    run.release_time = 0.0;
    xr = ReleasedState(run.samples.back(), xa);
    attached = false;
  }
  while (t < t_end - 1e-12 * h) {
    const double step = std::min(h, t_end - t);
    if (attached) {
      const StateVector<kAttached> next = Rk4Step<kAttached>(f_att, t, xa, step);
      if (g(next) < 0.0) {
        xa = next;
        t += step;
        run.samples.push_back(EvaluateAttached(m, t, xa));
        continue;
      }
      const double hs = LocateEventInStep<kAttached>(f_att, g, t, xa, step);
      const StateVector<kAttached> xe = Rk4Step<kAttached>(f_att, t, xa, hs);
      run.release_time = t + hs;
      run.samples.push_back(EvaluateAttached(m, run.release_time, xe));
      xr = ReleasedState(run.samples.back(), xe);
      attached = false;
      if (step - hs > 0.0) xr = Rk4Step<kReleased>(f_rel, run.release_time, xr, step - hs);
    } else {
      xr = Rk4Step<kReleased>(f_rel, t, xr, step);
    }
    t += step;
    run.samples.push_back(EvaluateReleased(m, t, xr));
  }
  return run;
}

double HeldHingeOmegaSquared(const PinnedPairModel& m) {
  const double M = m.core.mass + m.aux.mass;
  const double mu = m.core.mass * m.aux.mass / M;
  const double l = m.p_AoH_A.norm();
  return m.aux.mass * m.thrust * l / (M * (m.aux.inertia + mu * l * l));
}

double HeldHingeDelta(const PinnedPairModel& m) {
  return std::atan2(m.p_AoH_A[1], -m.p_AoH_A[0]);
}

double HeldHingeThetaDdot(const PinnedPairModel& m, double theta) {
  const double M = m.core.mass + m.aux.mass;
  const double mu = m.core.mass * m.aux.mass / M;
  const Vector2& a = m.p_AoH_A;
  return m.aux.mass * m.thrust / M * (a[1] * std::cos(theta) - a[0] * std::sin(theta)) /
         (m.aux.inertia + mu * a.squaredNorm());
}

double HeldHingeRateFromRest(const PinnedPairModel& m, double theta) {
  const double d = HeldHingeDelta(m);
  return std::sqrt(2.0 * HeldHingeOmegaSquared(m) * (std::cos(d) - std::cos(theta + d)));
}

}  // namespace sepsim::reference
