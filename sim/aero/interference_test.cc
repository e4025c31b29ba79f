// Proximity increments: table values at grid points and hand interpolation between them,
// the pair's frame (the same increments at any clock position, outputs rotated with B's
// roll in the plane, the mirror, the fade on O's axis), scale and bias, the C¹ blend
// (continuity of the increment across the domain edge, zero beyond), and Jet derivatives
// vs central differences with respect to the placement, attitudes, velocities and the
// table values.
#include "sim/aero/interference.h"
#include "sim/core/rotation.h"

#include <cmath>

#include <gtest/gtest.h>

namespace sepsim::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;
const std::vector<double> kDx = {-1.0, 0.0, 1.0};
const std::vector<double> kDz = {-2.2, -0.5, -0.1};  // pair frame: B above O (dz ≤ 0)
const std::vector<double> kAlpha = {0.0, 10.0};  // deg

// Arbitrary (non-multilinear) node values: the test compares against hand interpolation.
double NodeCN(int i, int j, int k) { return 0.01 * (1 + i) - 0.02 * j * j + 0.003 * k + 0.001 * i * j * k; }
double NodeCm(int i, int j, int k) { return -0.02 + 0.01 * i * j - 0.004 * k; }

InterferenceProblem MakeProblem() {
  auto set = std::make_shared<TableSet>();
  set->name = "test";
  set->axes = {{"dx_over_l", "nd", kDx}, {"dz_over_l", "nd", kDz}, {"alpha", "deg", kAlpha}};
  std::vector<double> cn, cm;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 2; ++k) {
        cn.push_back(NodeCN(i, j, k));
        cm.push_back(NodeCm(i, j, k));
      }
  set->outputs.push_back({"dCN", "nd", GriddedTable::Create("test.dCN", set->axes, cn, TableInterpolation::kLinear, TableOutOfRange::kClamp)});
  set->outputs.push_back({"dCm", "nd", GriddedTable::Create("test.dCm", set->axes, cm, TableInterpolation::kLinear, TableOutOfRange::kClamp)});
  InterferenceProblem p;
  p.name = "near";
  p.relative_to = "core";
  p.table = set;
  p.reference_length = 10.0;
  p.blend_inner = 1.9;
  p.blend_outer = 2.1;
  return p;
}

// B's CG at r_O, B's axes = O's axes, B's air velocity at angle of attack alpha, O's along x.
template <typename T>
InterferenceResult<T> Eval(const InterferenceModel<T>& m, const Vector3<T>& r_O, const T& alpha) {
  using std::cos;
  using std::sin;
  InterferencePlacement<T> pl;
  pl.r_O = r_O;
  pl.v_air_B = Vector3<T>(T(300.0) * cos(alpha), T(0.0), T(300.0) * sin(alpha));
  pl.v_air_O = Vector3<T>(T(300.0), T(0.0), T(0.0));
  InterferenceResult<T> out;
  EXPECT_TRUE(EvaluateInterference(m, pl, &out).ok);
  return out;
}

TEST(Interference, EqualsTheTableAtGridPoints) {
  const InterferenceModel<double> m = BuildInterference(MakeProblem(), "aux", 0, Parameters<double>());
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 2; ++k) {
        // Inside the full-weight region only: distance ≤ 1.9 L.
        if (std::hypot(kDx[i], kDz[j]) > 1.9) continue;
        const auto r = Eval(m, Vector3<double>(10.0 * kDx[i], 0.0, 10.0 * kDz[j]), kAlpha[k] * kDeg);
        EXPECT_EQ(r.weight, 1.0);
        // Exact up to the rounding of the weights (t = 0 or 1 exactly; α·(180/π)/10 rounds).
        EXPECT_NEAR(r.delta.CN, NodeCN(i, j, k), 1e-15);
        EXPECT_NEAR(r.delta.Cm, NodeCm(i, j, k), 1e-15);
        EXPECT_EQ(r.delta.CA, 0.0);
        EXPECT_EQ(r.delta.CY, 0.0);
      }
}

TEST(Interference, HandInterpolationBetweenNodes) {
  const InterferenceModel<double> m = BuildInterference(MakeProblem(), "aux", 0, Parameters<double>());
  // dx = 0.25 (t = 0.25 in cell [0, 1]), dz = −0.8 (t = 1.4/1.7 in [−2.2, −0.5]), α = 4° (t = 0.4).
  const double tx = 0.25, tz = 1.4 / 1.7, ta = 0.4;
  double hand = 0.0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c)
        hand += (a ? tx : 1 - tx) * (b ? tz : 1 - tz) * (c ? ta : 1 - ta) * NodeCN(1 + a, b, c);
  const auto r = Eval(m, Vector3<double>(2.5, 0.0, -8.0), 4.0 * kDeg);
  EXPECT_NEAR(r.delta.CN, hand, 1e-15);
  EXPECT_NEAR(r.distance, std::sqrt(0.25 * 0.25 + 0.64), 1e-15);
  // The same placement at any clock position φ (B's CG rolled about O's axis, B rolled
  // with it, the flow along O's axis as in a rolled cluster): the same coordinates, and
  // the same increments in B's axes. 1e-15: only the rounding of the rotations differs.
  for (double phi_deg : {90.0, 180.0, -135.0, 33.0}) {
    const double phi = phi_deg * kDeg;
    InterferencePlacement<double> pl;
    pl.r_O = RotX(phi) * Vector3<double>(2.5, 0.0, -8.0);
    pl.R_OB = RotX(phi);
    pl.v_air_B = Vector3<double>(300.0 * std::cos(4.0 * kDeg), 0.0, 300.0 * std::sin(4.0 * kDeg));
    pl.v_air_O = Vector3<double>(300.0, 0.0, 0.0);
    InterferenceResult<double> rr;
    ASSERT_TRUE(EvaluateInterference(m, pl, &rr).ok);
    EXPECT_NEAR(rr.delta.CN, hand, 1e-15) << phi_deg;
    EXPECT_NEAR(rr.delta.Cm, r.delta.Cm, 1e-15) << phi_deg;
    EXPECT_NEAR(rr.delta.CY, 0.0, 1e-15) << phi_deg;
    EXPECT_NEAR(rr.pair.clock, phi, 1e-14) << phi_deg;
    EXPECT_NEAR(rr.pair.dz_over_l, -0.8, 1e-15);
    EXPECT_NEAR(rr.pair.alpha, 4.0 * kDeg, 1e-15);
    EXPECT_NEAR(rr.pair.alpha_other, 0.0, 1e-15);
  }
  // A body below O (clock 180°) NOT rolled with its clock (belly away from O): in the
  // plane it is rolled by 180°, so the normal force and pitching moment measured in the
  // plane act with the opposite sign in its own axes, and its α in the plane is −α_B.
  InterferencePlacement<double> below;
  below.r_O = Vector3<double>(2.5, 0.0, 8.0);
  below.v_air_B = Vector3<double>(300.0 * std::cos(-4.0 * kDeg), 0.0, 300.0 * std::sin(-4.0 * kDeg));
  below.v_air_O = Vector3<double>(300.0, 0.0, 0.0);
  InterferenceResult<double> rb;
  ASSERT_TRUE(EvaluateInterference(m, below, &rb).ok);
  EXPECT_NEAR(std::abs(rb.pair.droll), M_PI, 1e-15);
  EXPECT_NEAR(rb.pair.alpha, 4.0 * kDeg, 1e-15);
  EXPECT_NEAR(rb.delta.CN, -hand, 1e-15);
  EXPECT_NEAR(rb.delta.Cm, -r.delta.Cm, 1e-15);
}

// One output per channel of Q so the rotation Q → B can be checked: dCY = 0.01, dCN = 0.02,
// dCl = 0.003, dCm = −0.004, dCn = 0.005 at droll ≥ 0 (constant over dx, droll).
InterferenceProblem MakeRollProblem(bool mirror) {
  auto set = std::make_shared<TableSet>();
  set->name = "roll";
  set->axes = {{"dx_over_l", "nd", {-1.0, 1.0}}, {"droll", "deg", {0.0, 180.0}}};
  const double val[5] = {0.01, 0.02, 0.003, -0.004, 0.005};
  const char* names[5] = {"dCY", "dCN", "dCl", "dCm", "dCn"};
  for (int k = 0; k < 5; ++k)
    set->outputs.push_back({names[k], "nd", GriddedTable::Create(std::string("roll.") + names[k], set->axes,
                                                                  std::vector<double>(4, val[k]), TableInterpolation::kLinear,
                                                                  TableOutOfRange::kError)});
  InterferenceProblem p;
  p.name = "roll";
  p.relative_to = "core";
  p.table = set;
  p.reference_length = 10.0;
  p.mirror_roll = mirror;
  return p;
}

TEST(Interference, OutputsRotateWithTheRollOfBInThePlaneAndMirror) {
  const InterferenceModel<double> m = BuildInterference(MakeRollProblem(true), "aux", 0, Parameters<double>());
  // B above O, rolled by ψ about its own axis (right wing down for ψ > 0).
  for (double psi_deg : {90.0, 30.0, -30.0, -90.0}) {
    const double psi = psi_deg * kDeg;
    InterferencePlacement<double> pl;
    pl.r_O = Vector3<double>(0.0, 0.0, -3.0);
    pl.R_OB = RotX(psi);
    InterferenceResult<double> r;
    ASSERT_TRUE(EvaluateInterference(m, pl, &r).ok);
    EXPECT_NEAR(r.pair.droll, psi, 1e-15);
    // In Q the table values, the lateral ones negated for ψ < 0 (mirror image), then
    // rolled into B: force (·, CY, −CN) and moment (Cl, Cm, Cn) by Rx(ψ)ᵀ.
    const double sg = psi < 0.0 ? -1.0 : 1.0;
    const Vector3<double> F_Q(0.0, sg * 0.01, -0.02), M_Q(sg * 0.003, -0.004, sg * 0.005);
    const Vector3<double> F_B = RotX(psi).transpose() * F_Q, M_B = RotX(psi).transpose() * M_Q;
    EXPECT_NEAR(r.delta.CY, F_B[1], 1e-15) << psi_deg;
    EXPECT_NEAR(r.delta.CN, -F_B[2], 1e-15) << psi_deg;
    EXPECT_NEAR(r.delta.Cl, M_B[0], 1e-15) << psi_deg;
    EXPECT_NEAR(r.delta.Cm, M_B[1], 1e-15) << psi_deg;
    EXPECT_NEAR(r.delta.Cn, M_B[2], 1e-15) << psi_deg;
  }
  // ψ = 90°: B's right side faces O, the normal force away from O is a side force to the left.
  InterferencePlacement<double> pl;
  pl.r_O = Vector3<double>(0.0, 0.0, -3.0);
  pl.R_OB = RotX(M_PI / 2);
  InterferenceResult<double> r;
  ASSERT_TRUE(EvaluateInterference(m, pl, &r).ok);
  EXPECT_NEAR(r.delta.CY, -0.02, 1e-15);
  // Mirror image of the whole pair (B at −ψ): CY, Cl, Cn change sign, CN, Cm do not.
  pl.R_OB = RotX(-M_PI / 2);
  InterferenceResult<double> rm;
  ASSERT_TRUE(EvaluateInterference(m, pl, &rm).ok);
  EXPECT_NEAR(rm.delta.CY, -r.delta.CY, 1e-15);
  EXPECT_NEAR(rm.delta.CN, r.delta.CN, 1e-15);
  EXPECT_NEAR(rm.delta.Cl, -r.delta.Cl, 1e-15);
  EXPECT_NEAR(rm.delta.Cm, r.delta.Cm, 1e-15);
  EXPECT_NEAR(rm.delta.Cn, -r.delta.Cn, 1e-15);
  // Without the mirror the table (droll ≥ 0 only, out_of_range: error) is left at ψ < 0.
  const InterferenceModel<double> m1 = BuildInterference(MakeRollProblem(false), "aux", 0, Parameters<double>());
  EXPECT_FALSE(EvaluateInterference(m1, pl, &rm).ok);
}

TEST(Interference, ScaleAndBiasPerOutput) {
  InterferenceProblem p = MakeProblem();
  p.scale[2] = 1.5;    // dCN
  p.bias[4] = 0.003;   // dCm
  p.bias[1] = -0.002;  // dCY: not a table output, a bias alone
  Parameters<double> P;
  P.Set("bodies.aux.aero.interference.near.scale.dCm", 0.5);
  const InterferenceModel<double> m0 = BuildInterference(MakeProblem(), "aux", 0, Parameters<double>());
  const InterferenceModel<double> m = BuildInterference(p, "aux", 0, P);
  // In the blend band (w ≈ 0.5), so the bias is weighted too.
  const Vector3<double> r(4.0, 0.0, -19.6);
  const auto a = Eval(m0, r, 3.0 * kDeg), b = Eval(m, r, 3.0 * kDeg);
  ASSERT_GT(b.weight, 0.1);
  ASSERT_LT(b.weight, 0.9);
  EXPECT_NEAR(b.delta.CN, 1.5 * a.delta.CN, 1e-15);
  EXPECT_NEAR(b.delta.Cm, 0.5 * a.delta.Cm + b.weight * 0.003, 1e-15);
  EXPECT_NEAR(b.delta.CY, b.weight * -0.002, 1e-15);
  EXPECT_EQ(b.delta.CA, 0.0);
}

TEST(Interference, FadesToZeroOnTheAxisOfO) {
  const InterferenceModel<double> m = BuildInterference(MakeProblem(), "aux", 0, Parameters<double>());
  // ρ = 0.025 L (0.25 m, L = 10 m), half the default axis radius 0.05 L: t = 0.5,
  // a = t²(3 − 2t) = 0.5; at ρ = 0 nothing; beyond 0.05 L the full increment.
  const auto half = Eval(m, Vector3<double>(5.0, 0.0, -0.25), 2.0 * kDeg);
  EXPECT_NEAR(half.weight, 0.5, 1e-15);
  const auto zero = Eval(m, Vector3<double>(5.0, 0.0, 0.0), 2.0 * kDeg);
  EXPECT_EQ(zero.weight, 0.0);
  EXPECT_EQ(zero.delta.CN, 0.0);
  const auto full = Eval(m, Vector3<double>(5.0, 0.0, -0.5), 2.0 * kDeg);
  EXPECT_EQ(full.weight, 1.0);
  // NaN-free derivatives on the axis itself (ρ's derivative is infinite there).
  const InterferenceModel<Jet8> mj = BuildInterference(MakeProblem(), "aux", 0, Parameters<Jet8>());
  Vector3<Jet8> rj(Jet8(5.0), Jet8(0.0), Jet8(0.0));
  for (int i = 0; i < 3; ++i) rj[i].v[i] = 1.0;
  const auto zj = Eval(mj, rj, Jet8(2.0 * kDeg));
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(std::isfinite(zj.delta.CN.v[i]));
    EXPECT_TRUE(std::isfinite(zj.pair.dz_over_l.v[i]));
  }
}

TEST(Interference, BlendIsC1AndZeroBeyondTheDomain) {
  // Weight: values and slopes at the band ends (smoothstep s²(3 − 2s)).
  EXPECT_EQ(InterferenceWeight(1.9, 1.9, 2.1), 1.0);
  EXPECT_EQ(InterferenceWeight(2.1, 1.9, 2.1), 0.0);
  EXPECT_NEAR(InterferenceWeight(2.0, 1.9, 2.1), 0.5, 1e-15);
  for (double d : {1.9, 2.1}) {
    Jet8 dj(d);
    dj.v[0] = 1.0;
    // Slopes 1e-9 either side of each end → 0 (C¹): inside the band |w'| = 6 s(1 − s)/0.2
    // ≈ 1.5e-7 at s = 5e-9 (linear in the distance from the end), outside exactly 0.
    for (double e : {-1e-9, 1e-9}) {
      Jet8 x = dj;
      x.a += e;
      EXPECT_NEAR(InterferenceWeight(x, Jet8(1.9), Jet8(2.1)).v[0], 0.0, 2e-7);
    }
  }
  // The increment along a radial line through each band end, a step h = 1e-9 L either
  // side: no jump (the change is the table's own slope × 2h, |slope| < 0.2 per L here, so
  // < 1e-9), and no kink: the Jet derivative d(ΔC)/d(distance) is the same on both sides
  // (to 1e-6: the table slope itself changes by O(h) between the two points).
  const InterferenceModel<double> m = BuildInterference(MakeProblem(), "aux", 0, Parameters<double>());
  const InterferenceModel<Jet8> mj = BuildInterference(MakeProblem(), "aux", 0, Parameters<Jet8>());
  const Vector3<double> u = Vector3<double>(-0.3, 0.0, -1.0).normalized();
  for (double edge : {1.9, 2.1}) {
    const double h = 1e-9;
    const auto in = Eval(m, Vector3<double>(10.0 * (edge - h) * u), 5.0 * kDeg);
    const auto out = Eval(m, Vector3<double>(10.0 * (edge + h) * u), 5.0 * kDeg);
    EXPECT_NEAR(in.delta.CN, out.delta.CN, 1e-9);
    EXPECT_NEAR(in.delta.Cm, out.delta.Cm, 1e-9);
    EXPECT_NEAR(in.weight, out.weight, 1e-15);
    Jet8 slope[2][2];
    for (int side = 0; side < 2; ++side) {
      Jet8 d(10.0 * (edge + (side ? h : -h)));
      d.v[0] = 1.0;
      const Vector3<Jet8> r(d * u[0], Jet8(0.0), d * u[2]);
      const auto o = Eval(mj, r, Jet8(5.0 * kDeg));
      slope[side][0] = o.delta.CN;
      slope[side][1] = o.delta.Cm;
    }
    EXPECT_NEAR(slope[0][0].v[0], slope[1][0].v[0], 1e-6) << edge;
    EXPECT_NEAR(slope[0][1].v[0], slope[1][1].v[0], 1e-6) << edge;
    if (edge == 2.1) {  // the weight's slope is 0 there
      EXPECT_NEAR(slope[0][0].v[0], 0.0, 1e-6);
    }
  }
  for (double d : {2.1, 2.1 + 1e-12, 2.5, 10.0}) {
    const auto r = Eval(m, Vector3<double>(10.0 * d * u), 5.0 * kDeg);
    EXPECT_EQ(r.weight, 0.0);
    EXPECT_EQ(r.delta.CN, 0.0);
    EXPECT_EQ(r.delta.Cm, 0.0);
  }
  // Inside the band the increment is the table value times the weight.
  const auto mid = Eval(m, Vector3<double>(20.0 * u), 5.0 * kDeg);
  EXPECT_NEAR(mid.weight, 0.5, 1e-12);
  const double x[3] = {2.0 * u[0], 2.0 * u[2], 5.0};
  double tab = 0.0;
  ASSERT_TRUE(m.set->outputs[0].table.Evaluate(x, &tab).ok);
  EXPECT_NEAR(mid.delta.CN, mid.weight * tab, 1e-15);
}

TEST(Interference, JetMatchesCentralDifferencesInPositionAndValues) {
  // Seeds: r_O (3), α, values[7] and values[12] of dCN, blend.outer, reference_length.
  const InterferenceProblem p = MakeProblem();
  const Eigen::Vector3d r0(4.0, 1.0, -19.6);  // d = 1.99 L: inside the blend band, cell interior
  const double a0 = 3.0 * kDeg;
  const std::vector<std::string> paths = {"bodies.aux.aero.interference.near.dCN.values[15]",
                                          "bodies.aux.aero.interference.near.dCN.values[16]",
                                          "bodies.aux.aero.interference.near.blend.outer",
                                          "bodies.aux.aero.interference.near.reference_length"};
  const std::vector<double> nominal = {p.table->outputs[0].table.values()[15],
                                       p.table->outputs[0].table.values()[16], 2.1, 10.0};
  Parameters<Jet8> PJ;
  for (int k = 0; k < 4; ++k) {
    Jet8 v(nominal[k]);
    v.v[4 + k] = 1.0;
    PJ.Set(paths[k], v);
  }
  const InterferenceModel<Jet8> mj = BuildInterference(p, "aux", 0, PJ);
  Vector3<Jet8> rj;
  for (int i = 0; i < 3; ++i) {
    rj[i] = Jet8(r0[i]);
    rj[i].v[i] = 1.0;
  }
  Jet8 aj(a0);
  aj.v[3] = 1.0;
  const auto rj_out = Eval(mj, rj, aj);
  ASSERT_GT(rj_out.weight.a, 0.0);
  ASSERT_LT(rj_out.weight.a, 1.0);
  auto value = [&](int seed, double h) {
    Eigen::Vector3d r = r0;
    double a = a0;
    Parameters<double> P;
    for (int k = 0; k < 4; ++k) P.Set(paths[k], nominal[k] + (seed == 4 + k ? h : 0.0));
    if (seed < 3) r[seed] += h;
    if (seed == 3) a += h;
    const InterferenceModel<double> m = BuildInterference(p, "aux", 0, P);
    const auto o = Eval(m, Vector3<double>(r), a);
    return Eigen::Vector2d(o.delta.CN, o.delta.Cm);
  };
  for (int s = 0; s < 8; ++s) {
    // Steps small against the cell sizes (1 L = 10 m, 10°) and the band (0.2 L); the
    // increment is smooth there, so central differences err by O(h²) ~ 1e-10 relative.
    const double h = s < 3 ? 1e-4 : s == 3 ? 1e-6 : 1e-6;
    const Eigen::Vector2d cd = (value(s, h) - value(s, -h)) / (2.0 * h);
    EXPECT_NEAR(rj_out.delta.CN.v[s], cd[0], 1e-8 * (1.0 + std::abs(cd[0]))) << "seed " << s;
    EXPECT_NEAR(rj_out.delta.Cm.v[s], cd[1], 1e-8 * (1.0 + std::abs(cd[1]))) << "seed " << s;
  }
  // The value derivatives are exactly the interpolation weights times w (linear in values).
  EXPECT_NE(rj_out.delta.CN.v[4], 0.0);
}

TEST(Interference, JetMatchesCentralDifferencesInThePairFrame) {
  // Seeds: r_O (3), B's roll ψ and pitch θ relative to O, O's vertical air velocity,
  // scale.dCN, bias.dCY. B sits at clock 40° (rolled 25° further, pitched 3°), once in the
  // distance blend band and once inside the fade around O's axis.
  const InterferenceProblem p = MakeProblem();
  const std::string kScale = "bodies.aux.aero.interference.near.scale.dCN";
  const std::string kBias = "bodies.aux.aero.interference.near.bias.dCY";
  const double phi = 40.0 * kDeg, psi0 = 65.0 * kDeg, th0 = 3.0 * kDeg, wo0 = 12.0;
  const Eigen::Vector3d v_B(290.0, 4.0, 20.0);
  for (const Eigen::Vector3d base : {Eigen::Vector3d(4.0, 0.0, -19.45), Eigen::Vector3d(4.0, 0.0, -0.3)}) {
    const Eigen::Vector3d r0 = RotX(phi) * base;
    auto eval = [&](auto zero, int seed, double h) {
      using T = decltype(zero);
      Parameters<T> P;
      T sc(1.2), bi(0.001);
      if constexpr (std::is_same_v<T, Jet8>) {
        sc.v[6] = 1.0;
        bi.v[7] = 1.0;
      } else {
        if (seed == 6) sc += h;
        if (seed == 7) bi += h;
      }
      P.Set(kScale, sc);
      P.Set(kBias, bi);
      Vector3<T> r;
      for (int i = 0; i < 3; ++i) r[i] = T(r0[i]);
      T psi(psi0), th(th0), wo(wo0);
      if constexpr (std::is_same_v<T, Jet8>) {
        for (int i = 0; i < 3; ++i) r[i].v[i] = 1.0;
        psi.v[3] = 1.0;
        th.v[4] = 1.0;
        wo.v[5] = 1.0;
      } else {
        if (seed < 3) r[seed] += h;
        if (seed == 3) psi += h;
        if (seed == 4) th += h;
        if (seed == 5) wo += h;
      }
      const InterferenceModel<T> m = BuildInterference(p, "aux", 0, P);
      InterferencePlacement<T> pl;
      pl.r_O = r;
      pl.R_OB = RotX(psi) * RotY(th);
      pl.v_air_B = Vector3<T>(T(v_B[0]), T(v_B[1]), T(v_B[2]));
      pl.v_air_O = Vector3<T>(T(300.0), T(1.0), wo);
      InterferenceResult<T> out;
      EXPECT_TRUE(EvaluateInterference(m, pl, &out).ok);
      return out;
    };
    const auto j = eval(Jet8(0.0), -1, 0.0);
    ASSERT_GT(j.weight.a, 0.05);
    ASSERT_LT(j.weight.a, 0.95);
    const Jet8 cj[6] = {j.delta.CA, j.delta.CY, j.delta.CN, j.delta.Cl, j.delta.Cm, j.delta.Cn};
    for (int s = 0; s < 8; ++s) {
      // Steps small against the cells (1 L = 10 m, 10°), the bands (0.2 L, 0.05 L) and the
      // angles; smooth there, so central differences err by O(h²): h = 1e-5 m on 0.5 m of
      // axis band → ~1e-10, rounding ~1e-16/h ~ 1e-11; tolerance 1e-8.
      const double h = s < 3 ? 1e-5 : s == 5 ? 1e-4 : 1e-6;
      const auto a = eval(0.0, s, h), b = eval(0.0, s, -h);
      const double ca[6] = {a.delta.CA, a.delta.CY, a.delta.CN, a.delta.Cl, a.delta.Cm, a.delta.Cn};
      const double cb[6] = {b.delta.CA, b.delta.CY, b.delta.CN, b.delta.Cl, b.delta.Cm, b.delta.Cn};
      for (int c = 0; c < 6; ++c) {
        const double cd = (ca[c] - cb[c]) / (2.0 * h);
        EXPECT_NEAR(cj[c].v[s], cd, 1e-8 * (1.0 + std::abs(cd))) << "seed " << s << " output " << c << " z " << base[2];
      }
    }
    // B's roll in the plane moves the normal force into the side force: a non-zero slope.
    EXPECT_NE(j.delta.CY.v[3], 0.0);
  }
}

TEST(Interference, PlacementCoordinatesStaggerGapAndDeltaAlpha) {
  auto set = std::make_shared<TableSet>();
  set->axes = {{"stagger", "nd", {-1.0, 1.0}}, {"gap", "nd", {0.0, 1.0}}, {"dalpha", "rad", {-1.0, 1.0}}};
  // Linear in each coordinate: dCm = 0.1 stagger + 0.01 gap + 0.001 dalpha.
  std::vector<double> v;
  for (double s : {-1.0, 1.0})
    for (double g : {0.0, 1.0})
      for (double d : {-1.0, 1.0}) v.push_back(0.1 * s + 0.01 * g + 0.001 * d);
  set->outputs.push_back({"dCm", "nd", GriddedTable::Create("sg.dCm", set->axes, v, TableInterpolation::kLinear, TableOutOfRange::kError)});
  InterferenceProblem p;
  p.name = "sg";
  p.table = set;
  p.reference_length = 2.0;
  p.mate_dx_over_l = 0.1;
  p.mate_dz_over_l = -0.2;  // B above O at the mate position: the gap opens upward (−z)
  p.mate_gap_over_l = 0.05;
  const auto m = BuildInterference(p, "aux", 1, Parameters<double>());
  InterferencePlacement<double> pl;
  pl.r_O = Vector3<double>(2.0 * (-0.3), 0.0, 2.0 * (-0.6));  // dx = −0.3, dz = −0.6
  pl.v_air_B = Vector3<double>(std::cos(0.3), 0.0, std::sin(0.3));  // α_B = 0.3
  pl.v_air_O = Vector3<double>(std::cos(0.1), 0.0, std::sin(0.1));  // α_O = 0.1
  InterferenceResult<double> r;
  ASSERT_TRUE(EvaluateInterference(m, pl, &r).ok);
  const double stagger = 0.4, gap = 0.05 + 0.4, dalpha = 0.2;
  EXPECT_NEAR(r.delta.Cm, 0.1 * stagger + 0.01 * gap + 0.001 * dalpha, 1e-15);
  // An out_of_range: error table left: a status naming the entry.
  pl.r_O = Vector3<double>(-2.0 * 1.0, 0.0, -0.4);  // stagger 1.1 > 1
  const AeroStatus s = EvaluateInterference(m, pl, &r);
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.message.find("bodies.aux.aero.interference.sg"), std::string::npos) << s.message;
}

TEST(Interference, BuildRejectsUnknownAxesAndOutputs) {
  InterferenceProblem p = MakeProblem();
  auto set = std::make_shared<TableSet>(*p.table);
  set->axes[0].name = "dx";
  p.table = set;
  EXPECT_THROW(BuildInterference(p, "aux", 0, Parameters<double>()), std::invalid_argument);
  p = MakeProblem();
  set = std::make_shared<TableSet>(*p.table);
  set->outputs[0].name = "CN";
  p.table = set;
  EXPECT_THROW(BuildInterference(p, "aux", 0, Parameters<double>()), std::invalid_argument);
}

}  // namespace
}  // namespace sepsim::sim
