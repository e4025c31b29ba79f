// Tables: exactness (multilinear / cubic), Jet derivatives vs central differences inside
// cells and at breakpoints, derivative continuity of the cubic option, out-of-range policy.
#include "sim/aero/table.h"

#include <cmath>
#include <functional>

#include <gtest/gtest.h>

namespace sepsim::sim {
namespace {

// Non-uniform breakpoints so the tests do not rely on a uniform grid.
const std::vector<double> kX = {-2.0, -1.3, 0.0, 0.4, 1.5, 3.0};
const std::vector<double> kY = {0.0, 0.5, 1.7, 2.0, 4.0};
const std::vector<double> kZ = {-1.0, 0.0, 2.0, 2.5};

GriddedTable Sample3(const std::function<double(double, double, double)>& f, TableInterpolation interp,
                     TableOutOfRange oor = TableOutOfRange::kError) {
  std::vector<double> v;
  for (double x : kX)
    for (double y : kY)
      for (double z : kZ) v.push_back(f(x, y, z));
  return GriddedTable::Create("f", {{"x", "-", kX}, {"y", "-", kY}, {"z", "-", kZ}}, v, interp,
                              oor);
}

double Multilinear(double x, double y, double z) {
  return 1.0 + 2.0 * x - 3.0 * y + 0.5 * z - 0.7 * x * y + 0.3 * y * z + 0.2 * x * y * z;
}
double Cubic(double x, double y, double z) {
  return 0.3 * x * x * x - x * x * y + 2.0 * y * y * y * z - 0.5 * z * z * z + x * y * z + 1.0;
}

double Eval(const GriddedTable& t, double x, double y, double z) {
  const double in[3] = {x, y, z};
  double out = 0.0;
  EXPECT_TRUE(t.Evaluate(in, &out).ok);
  return out;
}

// Jet gradient (3 seeds) of the table at p.
Eigen::Vector3d JetGradient(const GriddedTable& t, const Eigen::Vector3d& p) {
  Jet8 in[3];
  for (int k = 0; k < 3; ++k) {
    in[k] = Jet8(p[k]);
    in[k].v[k] = 1.0;
  }
  Jet8 out;
  EXPECT_TRUE(t.Evaluate(in, &out).ok);
  return out.v.head<3>();
}

Eigen::Vector3d CentralDifference(const GriddedTable& t, const Eigen::Vector3d& p, double h) {
  Eigen::Vector3d g;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d a = p, b = p;
    a[k] += h;
    b[k] -= h;
    g[k] = (Eval(t, a[0], a[1], a[2]) - Eval(t, b[0], b[1], b[2])) / (2.0 * h);
  }
  return g;
}

const std::vector<Eigen::Vector3d> kPoints = {
    {-1.9, 0.1, -0.9}, {-0.4, 1.0, 0.7}, {0.2, 1.9, 2.2}, {2.9, 3.9, 2.45}, {1.1, 0.6, 1.3}};

TEST(GriddedTable, MultilinearReproducesMultilinearFunction) {
  const GriddedTable t = Sample3(Multilinear, TableInterpolation::kLinear);
  // 1e-12: a few roundings of O(10) numbers; the interpolant is exact in exact arithmetic.
  for (const Eigen::Vector3d& p : kPoints)
    EXPECT_NEAR(Eval(t, p[0], p[1], p[2]), Multilinear(p[0], p[1], p[2]), 1e-12);
  // Exact at nodes and at the domain corners.
  EXPECT_NEAR(Eval(t, 3.0, 4.0, 2.5), Multilinear(3.0, 4.0, 2.5), 1e-12);
  EXPECT_NEAR(Eval(t, -2.0, 0.0, -1.0), Multilinear(-2.0, 0.0, -1.0), 1e-12);
}

TEST(GriddedTable, CubicReproducesCubicFunction) {
  const GriddedTable t = Sample3(Cubic, TableInterpolation::kCubic);
  // 1e-10: slope stencils are exact for cubics; the error is rounding in the Lagrange
  // weights (ratios of breakpoint differences) times values up to ~1e3.
  for (const Eigen::Vector3d& p : kPoints)
    EXPECT_NEAR(Eval(t, p[0], p[1], p[2]), Cubic(p[0], p[1], p[2]), 1e-10);
}

TEST(GriddedTable, LinearIsNotExactForCubic) {
  // Guards the test above: the multilinear option must NOT reproduce the cubic.
  const GriddedTable t = Sample3(Cubic, TableInterpolation::kLinear);
  EXPECT_GT(std::abs(Eval(t, -0.4, 1.0, 0.7) - Cubic(-0.4, 1.0, 0.7)), 1e-3);
}

TEST(GriddedTable, JetDerivativesMatchCentralDifferencesInsideCells) {
  for (TableInterpolation interp : {TableInterpolation::kLinear, TableInterpolation::kCubic}) {
    const GriddedTable t = Sample3(Cubic, interp);
    for (const Eigen::Vector3d& p : kPoints) {
      // h = 1e-6 stays inside the cell; the central difference of the cell's cubic has
      // truncation O(h²·f''') ~ 1e-11 and rounding ~ 1e-16·1e3/1e-6 = 1e-7: tolerance 1e-6.
      const Eigen::Vector3d g = JetGradient(t, p), fd = CentralDifference(t, p, 1e-6);
      EXPECT_LT((g - fd).cwiseAbs().maxCoeff(), 1e-6) << ToString(interp) << " at " << p.transpose();
    }
  }
}

TEST(GriddedTable, DerivativeAtBreakpointIsOneSidedForLinearAndContinuousForCubic) {
  const auto f1 = [](double x, double, double) { return x * x; };
  // Linear: at the interior breakpoint x = 0.4 the right cell [0.4, 1.5] is used, so the
  // derivative is its slope (0.4 + 1.5) = 1.9 (the left cell would give 0.4 + 0.0 = 0.4).
  const GriddedTable lin = Sample3(f1, TableInterpolation::kLinear);
  const Eigen::Vector3d at(0.4, 1.0, 0.5);
  EXPECT_NEAR(JetGradient(lin, at)[0], 1.9, 1e-12);  // 1e-12: rounding only
  // At the last breakpoint the last cell (left) is used: slope 1.5 + 3.0.
  EXPECT_NEAR(JetGradient(lin, Eigen::Vector3d(3.0, 1.0, 0.5))[0], 4.5, 1e-12);
  // Cubic: C¹, so the Jet derivative at the breakpoint equals the one-sided limits, and
  // both equal the exact 2x (quadratic is reproduced exactly).
  const GriddedTable cub = Sample3(f1, TableInterpolation::kCubic);
  const double left = JetGradient(cub, Eigen::Vector3d(0.4 - 1e-9, 1.0, 0.5))[0];
  const double right = JetGradient(cub, Eigen::Vector3d(0.4 + 1e-9, 1.0, 0.5))[0];
  EXPECT_NEAR(JetGradient(cub, at)[0], 0.8, 1e-10);  // 1e-10: Lagrange-weight rounding
  EXPECT_NEAR(left, right, 1e-8);  // 1e-8: slope change over 2e-9 at f'' = 2, plus rounding
}

TEST(GriddedTable, CubicIsC1ForNonPolynomialData) {
  const auto f = [](double x, double y, double z) { return std::sin(2.0 * x) * std::exp(-y) + z; };
  const GriddedTable t = Sample3(f, TableInterpolation::kCubic);
  for (double bx : {-1.3, 0.0, 0.4, 1.5}) {
    const double l = JetGradient(t, Eigen::Vector3d(bx - 1e-10, 0.7, 0.1))[0];
    const double r = JetGradient(t, Eigen::Vector3d(bx + 1e-10, 0.7, 0.1))[0];
    // 1e-7: the slope varies by |f''|·2e-10 ≲ 1e-9 across; rounding of O(1) weights.
    EXPECT_NEAR(l, r, 1e-7) << "at x = " << bx;
    // The value is continuous too and equals the node value at the breakpoint.
  }
  EXPECT_NEAR(Eval(t, 0.4, 1.7, 2.0), f(0.4, 1.7, 2.0), 1e-14);  // node: exact up to rounding
}

TEST(GriddedTable, OutOfRangeErrorNamesAxisAndValue) {
  const GriddedTable t = Sample3(Multilinear, TableInterpolation::kLinear, TableOutOfRange::kError);
  const double in[3] = {0.0, 4.5, 0.0};
  double out = -123.0;
  const TableStatus s = t.Evaluate(in, &out);
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.axis, 1);
  EXPECT_EQ(out, -123.0);
  EXPECT_NE(s.Message(t.name(), t.axes()).find("axis 'y' value 4.5"), std::string::npos)
      << s.Message(t.name(), t.axes());
}

TEST(GriddedTable, OutOfRangeClampWarnsOnceAndHasZeroDerivativeBeyond) {
  const GriddedTable t = Sample3(Multilinear, TableInterpolation::kLinear, TableOutOfRange::kClamp);
  EXPECT_FALSE(t.warned());
  EXPECT_NEAR(Eval(t, 5.0, 1.0, 0.0), Multilinear(3.0, 1.0, 0.0), 1e-12);
  EXPECT_TRUE(t.warned());
  EXPECT_NEAR(Eval(t, -7.0, 1.0, 0.0), Multilinear(-2.0, 1.0, 0.0), 1e-12);  // no second log
  EXPECT_EQ(JetGradient(t, Eigen::Vector3d(5.0, 1.0, 0.0))[0], 0.0);
  // A copy shares the warned-once flag.
  const GriddedTable copy = t;
  EXPECT_TRUE(copy.warned());
}

TEST(GriddedTable, ExtrapolatedAxisContinuesTheEndCell) {
  std::vector<TableAxis> axes = {{"x", "-", {0.0, 1.0, 2.0}}};
  axes[0].extrapolate_above = true;
  const GriddedTable t = GriddedTable::Create("e", axes, {0.0, 1.0, 4.0}, TableInterpolation::kLinear,
                                              TableOutOfRange::kError);
  const double in = 3.0;
  double out;
  ASSERT_TRUE(t.Evaluate(&in, &out).ok);
  EXPECT_DOUBLE_EQ(out, 7.0);
  const double below = -1.0;
  EXPECT_FALSE(t.Evaluate(&below, &out).ok);
}

TEST(GriddedTable, RejectsBadDefinitions) {
  EXPECT_THROW(GriddedTable::Create("bad", {{"x", "-", {0.0, 0.0, 1.0}}}, {1, 2, 3},
                                    TableInterpolation::kLinear, TableOutOfRange::kError),
               std::invalid_argument);
  EXPECT_THROW(GriddedTable::Create("bad", {{"x", "-", {0.0, 1.0}}}, {1, 2, 3},
                                    TableInterpolation::kLinear, TableOutOfRange::kError),
               std::invalid_argument);
}

TEST(GriddedTable, FourAxesAndSingleBreakpointAxis) {
  std::vector<double> v;
  const std::vector<double> a = {0, 1, 2, 3}, b = {5.0};
  for (double x : a)
    for (double y : b)
      for (double z : a)
        for (double w : a) v.push_back(x - 2 * z + 3 * w + x * w);
  const GriddedTable t = GriddedTable::Create(
      "t4", {{"a", "", a}, {"b", "", b}, {"c", "", a}, {"d", "", a}}, v, TableInterpolation::kCubic,
      TableOutOfRange::kError);
  const double in[4] = {1.3, 7.0, 2.2, 0.4};
  double out;
  ASSERT_TRUE(t.Evaluate(in, &out).ok);
  EXPECT_NEAR(out, 1.3 - 4.4 + 1.2 + 1.3 * 0.4, 1e-12);  // exact (bilinear ⊂ cubic); rounding
}

}  // namespace
}  // namespace sepsim::sim
