#include "sim/mechanics/linkage_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sim/core/default_scalars.h"
#include "sim/core/rotation.h"

namespace sepsim::mechanics {
namespace {

double Sign(LinkageBranch branch) { return branch == LinkageBranch::kMinusRadical ? 1.0 : -1.0; }

bool LengthsValid(double l1, double l2, double la, double lc) {
  return l1 > 0.0 && l2 > 0.0 && la > 0.0 && lc >= 0.0;
}

// Classifies from values only (never changes the numbers that carry derivatives).
LinkageStatus Classify(double rho, double radicand, double scale) {
  if (rho <= kLinkageParallelogramTolerance * scale) return LinkageStatus::kParallelogram;
  const double relative = radicand / (rho * rho);
  if (relative < -kLinkageRadicalTolerance) return LinkageStatus::kNoAssembly;
  if (relative <= kLinkageRadicalTolerance) return LinkageStatus::kDeadPoint;
  return LinkageStatus::kOk;
}

}  // namespace

template <typename T>
LinkageSolution<T> SolveLinkage(const T& theta, const T& l1, const LinkageGeometry<T>& g,
                                LinkageBranch branch) {
  using std::atan2;
  using std::cos;
  using std::sin;
  LinkageSolution<T> s;
  const T ct = cos(theta);
  const T st = sin(theta);
  const double sigma = Sign(branch);
  s.p_P1P2_K = Vector3<T>(g.lc, T(0.0), T(0.0));
  if (!LengthsValid(ValueOf(l1), ValueOf(g.l2), ValueOf(g.la), ValueOf(g.lc))) {
    s.status = LinkageStatus::kInvalidLength;
    s.beta = s.gamma = s.xhi = s.zhi = T(0.0);
    s.p_P1Q1_K = s.p_P1Q2_K = s.p_P1Ao_K = Vector3<T>::Zero();
    return s;
  }

  // A-4 as P cos β + Q sin β = R. With LC = 0 this is A-9 exactly: P = L1 LA cos θ,
  // Q = L1 LA sin θ, atan2(Q, P) = θ, so we write A-9 directly (the paper's run-time
  // saving). Branching on the value means no derivative with respect to LC at LC = 0
  // (a bound of the parameter, where only a one-sided derivative would exist).
  const T r = T(0.5) * (g.l2 * g.l2 - l1 * l1 - g.la * g.la - g.lc * g.lc) + g.la * g.lc * ct;
  T psi, rho_sq;
  if (ValueOf(g.lc) == 0.0) {
    psi = theta;
    rho_sq = (l1 * g.la) * (l1 * g.la);
  } else {
    const T p = l1 * (g.la * ct - g.lc);
    const T q = l1 * g.la * st;
    psi = atan2(q, p);
    rho_sq = p * p + q * q;
  }
  const T radicand = rho_sq - r * r;
  const double rho = std::sqrt(ValueOf(rho_sq));
  s.status = Classify(rho, ValueOf(radicand),
                      ValueOf(l1) * std::max(ValueOf(g.la), ValueOf(g.lc)));
  if (s.status == LinkageStatus::kParallelogram) {
    // β is undetermined: return the flat configuration (finite, derivative-free).
    s.beta = T(0.0);
  } else {
    // SafeSqrt: zero radical (dead point) or a slightly negative one (no assembly) give a
    // finite value and derivative; the status says which.
    const T root = SafeSqrt(radicand);
    s.beta = psi + sigma * atan2(root, r);
    s.assembly_margin = rho > 0.0 ? std::sqrt(std::max(ValueOf(radicand), 0.0)) / rho : 0.0;
  }

  const T cb = cos(s.beta);
  const T sb = sin(s.beta);
  // γ from A-2 (sine) and A-8 (cosine) together.
  const T l2_sin_gamma = l1 * sb + g.la * st;
  const T l2_cos_gamma = l1 * cb + g.la * ct - g.lc;
  s.gamma = atan2(l2_sin_gamma, l2_cos_gamma);

  // Positive angles tilt +x towards −z (outboard): direction (cos, 0, −sin) in K.
  s.p_P1Q1_K = Vector3<T>(l1 * cb, T(0.0), -l1 * sb);
  s.p_P1Q2_K = s.p_P1Q1_K + Vector3<T>(g.la * ct, T(0.0), -g.la * st);
  const Vector3<T> p_AoQ1_A(g.x_q1, T(0.0), g.z_q1);
  const Matrix3<T> R_KA = RotY(theta);
  s.p_P1Ao_K = s.p_P1Q1_K - R_KA * p_AoQ1_A;
  // In auxiliary axes, P1 → Q1 is L1 (cos(β−θ), 0, −sin(β−θ)); P1 → Ao = (XHI, 0, −ZHI).
  const T eta = s.beta - theta;
  s.xhi = l1 * cos(eta) - g.x_q1;
  s.zhi = l1 * sin(eta) + g.z_q1;
  return s;
}

template <typename T>
T BetaByEqA6(const T& theta, const T& l1, const LinkageGeometry<T>& g, LinkageBranch branch) {
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T ct = cos(theta);
  const T st = sin(theta);
  const T a = (g.lc - g.la * ct) / (g.la * st);
  const T b = ((l1 * l1 + g.la * g.la + g.lc * g.lc - g.l2 * g.l2) - T(2.0) * g.la * g.lc * ct) /
              (T(2.0) * l1 * g.la * st);
  const T cos_beta = (a * b - Sign(branch) * sqrt(a * a + T(1.0) - b * b)) / (a * a + T(1.0));
  const T sin_beta = a * cos_beta - b;  // A-5; squaring lost this sign, A-5 restores it
  return atan2(sin_beta, cos_beta);
}

template <typename T>
T BetaByEqA7(const T& l1, const LinkageGeometry<T>& g) {
  using std::acos;
  return acos((l1 * l1 + g.la * g.la + g.lc * g.lc - g.l2 * g.l2 - T(2.0) * g.la * g.lc) /
              (T(2.0) * l1 * (g.lc - g.la)));
}

template <typename T>
T BetaByEqA9(const T& theta, const T& l1, const T& l2, const T& la, LinkageBranch branch) {
  using std::acos;
  return theta + Sign(branch) * acos((l2 * l2 - l1 * l1 - la * la) / (T(2.0) * l1 * la));
}

template <typename T>
T CosGammaByEqA8(const T& theta, const T& l1, const T& beta, const LinkageGeometry<T>& g) {
  using std::cos;
  return (l1 * cos(beta) + g.la * cos(theta) - g.lc) / g.l2;
}

template <typename T>
Vector3<T> LoopClosureResiduals(const T& theta, const T& l1, const T& beta, const T& gamma,
                                const LinkageGeometry<T>& g) {
  using std::cos;
  using std::sin;
  const T a2 = g.l2 * sin(gamma) - (l1 * sin(beta) + g.la * sin(theta));
  const T a3 = (g.lc + g.l2 * cos(gamma)) - (l1 * cos(beta) + g.la * cos(theta));
  const T a4 = g.l2 * g.l2 - (l1 * l1 + g.la * g.la + g.lc * g.lc +
                              T(2.0) * l1 * g.la * cos(beta - theta) -
                              T(2.0) * g.lc * (l1 * cos(beta) + g.la * cos(theta)));
  return Vector3<T>(a2, a3, a4);
}

std::string DescribeLinkageStatus(LinkageStatus status, double theta, double l1,
                                  const LinkageGeometry<double>& g) {
  char lengths[200];
  std::snprintf(lengths, sizeof(lengths), "L1 = %g m, L2 = %g m, LA = %g m, LC = %g m", l1, g.l2,
                g.la, g.lc);
  char at[64];
  std::snprintf(at, sizeof(at), "THETA = %g deg", theta * (180.0 / 3.14159265358979323846));
  const std::string where = std::string(" (") + lengths + ", " + at + ")";
  switch (status) {
    case LinkageStatus::kOk:
      return "";
    case LinkageStatus::kInvalidLength:
      return "linkage lengths must satisfy L1 > 0, L2 > 0, LA > 0, LC >= 0" + where;
    case LinkageStatus::kParallelogram:
      return "linkage is a parallelogram at THETA = 0: LA = LC, so Appendix A Eq. A-7 has a "
             "zero denominator and β is " +
             std::string(std::abs(l1 - g.l2) <= kLinkageParallelogramTolerance * g.l2
                             ? "undetermined (L1 = L2: every β closes the loop)"
                             : "impossible (L1 != L2: no β closes the loop)") +
             "; the auxiliary could only translate, never rotate" + where;
    case LinkageStatus::kNoAssembly:
      return "linkage has no assembly: the radical of Appendix A Eq. A-6 is negative, the "
             "links cannot close the loop" +
             where;
    case LinkageStatus::kDeadPoint:
      return "linkage is at a dead point: links L1 and L2 are parallel (zero radical in "
             "Appendix A Eq. A-6), the two assembly branches meet and the motion is not "
             "determined" +
             where;
  }
  return "unknown linkage status" + where;
}

LinkageCheck CheckLinkageAssembly(const LinkageGeometry<double>& g, double l1, double theta_lo,
                                  double theta_hi) {
  LinkageCheck check;
  auto fail = [&](LinkageStatus s, double theta) {
    check.status = s;
    check.message = DescribeLinkageStatus(s, theta, l1, g);
    return check;
  };
  if (!LengthsValid(l1, g.l2, g.la, g.lc)) return fail(LinkageStatus::kInvalidLength, theta_lo);
  // Ends of the interval suffice (see the header); θ = 0 is always one of them if inside.
  for (double theta : {theta_lo, theta_hi}) {
    const LinkageSolution<double> s = SolveLinkage(theta, l1, g);
    if (s.status != LinkageStatus::kOk) return fail(s.status, theta);
  }
  return check;
}

#define SEPSIM_INSTANTIATE_LINKAGE(T)                                                         \
  template LinkageSolution<T> SolveLinkage<T>(const T&, const T&, const LinkageGeometry<T>&,  \
                                              LinkageBranch);                                 \
  template T BetaByEqA6<T>(const T&, const T&, const LinkageGeometry<T>&, LinkageBranch);     \
  template T BetaByEqA7<T>(const T&, const LinkageGeometry<T>&);                              \
  template T BetaByEqA9<T>(const T&, const T&, const T&, const T&, LinkageBranch);            \
  template T CosGammaByEqA8<T>(const T&, const T&, const T&, const LinkageGeometry<T>&);      \
  template Vector3<T> LoopClosureResiduals<T>(const T&, const T&, const T&, const T&,         \
                                              const LinkageGeometry<T>&);

SEPSIM_FOR_EACH_SCALAR(SEPSIM_INSTANTIATE_LINKAGE)
#undef SEPSIM_INSTANTIATE_LINKAGE

}  // namespace sepsim::mechanics
