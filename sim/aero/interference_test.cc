// Proximity increments: table values at grid points and hand interpolation between them,
// the C¹ blend (continuity of the increment across the domain edge, zero beyond), and Jet
// derivatives vs central differences with respect to the relative position and the table
// values.
#include "sim/aero/interference.h"

#include <cmath>

#include <gtest/gtest.h>

namespace sepsim::sim {
namespace {

constexpr double kDeg = M_PI / 180.0;
const std::vector<double> kDx = {-1.0, 0.0, 1.0};
const std::vector<double> kDz = {0.0, 0.5, 2.2};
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

template <typename T>
InterferenceResult<T> Eval(const InterferenceModel<T>& m, const Vector3<T>& r_O, const T& alpha) {
  InterferencePlacement<T> pl;
  pl.r_O = r_O;
  pl.alpha = alpha;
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
  // dx = 0.25 (t = 0.25 in cell [0, 1]), dz = 0.8 (t = 0.3/1.7 in [0.5, 2.2]), α = 4° (t = 0.4).
  const double tx = 0.25, tz = 0.3 / 1.7, ta = 0.4;
  double hand = 0.0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c)
        hand += (a ? tx : 1 - tx) * (b ? tz : 1 - tz) * (c ? ta : 1 - ta) * NodeCN(1 + a, 1 + b, c);
  const auto r = Eval(m, Vector3<double>(2.5, 3.0, 8.0), 4.0 * kDeg);  // dy does not enter
  EXPECT_NEAR(r.delta.CN, hand, 1e-15);
  EXPECT_NEAR(r.distance, std::sqrt(0.25 * 0.25 + 0.09 + 0.64), 1e-15);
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
  const Vector3<double> u = Vector3<double>(-0.3, 0.0, 1.0).normalized();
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
  const Eigen::Vector3d r0(4.0, 1.0, 19.6);  // d = 1.99 L: inside the blend band, cell interior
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
  pl.alpha = 0.3;
  pl.alpha_other = 0.1;
  InterferenceResult<double> r;
  ASSERT_TRUE(EvaluateInterference(m, pl, &r).ok);
  const double stagger = 0.4, gap = 0.05 + 0.4, dalpha = 0.2;
  EXPECT_NEAR(r.delta.Cm, 0.1 * stagger + 0.01 * gap + 0.001 * dalpha, 1e-15);
  // An out_of_range: error table left: a status naming the entry.
  pl.r_O = Vector3<double>(-2.0 * 1.0, 0.0, 0.0);  // stagger 1.1 > 1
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
