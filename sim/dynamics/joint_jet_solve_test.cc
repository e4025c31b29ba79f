// The Jet multipliers of the joint solver (joint_schur_impl.h step 4): λ is solved with
// an LDLᵀ of the value part of G M⁻¹ Gᵀ only, and its derivatives by substitution,
// S₀ λₖ = bₖ − Sₖ λ₀. Checked against central differences of the double solve in each
// seeded parameter (masses, inertias, joint points, hinge rate ...) of a core with two
// hinged auxiliaries, and the state derivative with them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "sim/dynamics/multibody_system.h"
#include "testing/cluster_system.h"

namespace sepsim {
namespace {

constexpr double kDeg = M_PI / 180.0;

sim::Problem SpinningTwoAuxCluster() {
  sim::Problem p = testing::VacuumProblem();
  p.bodies.push_back(testing::PlainBody("core", 2.2e5, 5.8e5, 1.36e7, 1.36e7));
  p.bodies[0].Ixz = 3.4e4;
  p.bodies[0].initial.rate_B = {0.05, 0.02, -0.03};
  for (int k = 0; k < 2; ++k) {
    const std::string name = "aux" + std::to_string(k + 1);
    const double roll = 2.0 * M_PI / 3.0 * k;  // not symmetric: no cancelling reactions
    p.bodies.push_back(testing::PlainBody(name, 4.3e4 * (1.0 + 0.2 * k), 2.6e5, 6.7e6, 6.6e6));
    p.bodies.back().Ixz = 2.0e5;
    sim::JointProblem j = testing::Hinge(name + "_hinge", "core", name, roll,
                                         testing::RolledCorePoint(roll, -18.0, -4.0),
                                         testing::RefFromBody(-12.0, 0.0, 3.5),
                                         (15.0 + 2.5 * k) * kDeg);
    j.theta_rate = (20.0 + 5.0 * k) * kDeg;
    p.joints.push_back(j);
  }
  p.stop_time = 1.0;
  return p;
}

struct Solve {
  VectorX<double> lambda, xdot;
};

Solve DoubleSolve(const sim::Problem& p, const sim::Parameters<double>& params) {
  const sim::Model<double> m = sim::BuildModel(p, params);
  sim::MultibodySystem<double> system(m);
  Solve s;
  s.xdot.resize(m.StateSize());
  EXPECT_TRUE(system.Derivative(m.start_time, m.x0, &s.xdot).ok);
  const int n = system.data().mechanism.num_rows;
  s.lambda = system.data().mechanism.lambda.head(n);
  return s;
}

TEST(JointJetSolve, MultiplierDerivativesMatchCentralDifferences) {
  const sim::Problem p = SpinningTwoAuxCluster();
  sim::Parameters<double> known;
  sim::BuildModel(p, known);
  // Eight parameters with a non-zero nominal (a zero product of inertia or position would
  // leave some directions trivially zero).
  std::vector<std::pair<std::string, double>> seeds;
  for (const auto& [path, value] : known.Known())
    if (value != 0.0 && seeds.size() < static_cast<std::size_t>(kJetSize)) seeds.push_back({path, value});
  ASSERT_EQ(seeds.size(), static_cast<std::size_t>(kJetSize));
  sim::Parameters<Jet8> jp;
  for (int k = 0; k < kJetSize; ++k) {
    Jet8 j(seeds[k].second);
    j.v[k] = 1.0;
    jp.Set(seeds[k].first, j);
  }
  const sim::Model<Jet8> jm = sim::BuildModel(p, jp);
  sim::MultibodySystem<Jet8> jsys(jm);
  VectorX<Jet8> jxdot(jm.StateSize());
  ASSERT_TRUE(jsys.Derivative(jm.start_time, jm.x0, &jxdot).ok);
  const sim::MechanismData<Jet8>& md = jsys.data().mechanism;
  ASSERT_EQ(md.num_rows, 10);

  const Solve nominal = DoubleSolve(p, sim::Parameters<double>());
  const double lambda_scale = nominal.lambda.lpNorm<Eigen::Infinity>();
  ASSERT_GT(lambda_scale, 0.0);
  for (int i = 0; i < md.num_rows; ++i)  // values: the Jet solve is the double solve
    EXPECT_NEAR(md.lambda[i].a, nominal.lambda[i], 1e-12 * lambda_scale) << "row " << i;

  int nonzero_directions = 0;
  for (int k = 0; k < kJetSize; ++k) {
    // Central differences: truncation O(h²) ~ 1e-10 relative, rounding ~ 1e-16/1e-5 =
    // 1e-11 of |λ|/|p|; the 1e-6 tolerance below is far above both, far below an O(1)
    // error such as a dropped Sₖ λ₀ term.
    const double pk = seeds[k].second, h = 1e-5 * std::max(std::abs(pk), 1.0);
    sim::Parameters<double> plus, minus;
    plus.Set(seeds[k].first, pk + h);
    minus.Set(seeds[k].first, pk - h);
    const Solve sp = DoubleSolve(p, plus), sm = DoubleSolve(p, minus);
    const VectorX<double> fd = (sp.lambda - sm.lambda) / (2.0 * h);
    const VectorX<double> fd_xdot = (sp.xdot - sm.xdot) / (2.0 * h);
    const double tol = 1e-6 * (fd.lpNorm<Eigen::Infinity>() + lambda_scale / std::max(std::abs(pk), 1.0));
    if (fd.lpNorm<Eigen::Infinity>() > 1e-6 * lambda_scale / std::max(std::abs(pk), 1.0))
      ++nonzero_directions;
    for (int i = 0; i < md.num_rows; ++i)
      EXPECT_NEAR(md.lambda[i].v[k], fd[i], tol) << seeds[k].first << ", row " << i;
    const double tol_x = 1e-6 * (fd_xdot.lpNorm<Eigen::Infinity>() + 1e-3);
    for (int i = 0; i < jm.StateSize(); ++i)
      EXPECT_NEAR(jxdot[i].v[k], fd_xdot[i], tol_x) << seeds[k].first << ", xdot " << i;
  }
  // The check has teeth: most seeded parameters move the reactions.
  EXPECT_GE(nonzero_directions, 4);
}

// The row code takes a joint's points and axes as doubles when they carry no derivatives
// (JointModel::geometry_is_value, Jet × double products). Both paths are the same
// arithmetic up to the exact zeros the Jet path multiplies: the state derivative, values
// and all eight derivative directions, agrees to rounding (1e-13 of each entry's scale).
TEST(JointJetSolve, ValueGeometryPathEqualsJetGeometryPath) {
  const sim::Problem p = SpinningTwoAuxCluster();
  sim::Parameters<double> known;
  sim::BuildModel(p, known);
  const std::map<std::string, double>& nominal = known.Known();
  sim::Parameters<Jet8> jp;
  const char* seeds[] = {"bodies.core.mass", "bodies.aux1.mass", "bodies.aux2.inertia.yy",
                         "bodies.core.inertia.xz"};
  for (int k = 0; k < 4; ++k) {
    Jet8 j(nominal.at(seeds[k]));
    j.v[k] = 1.0;
    jp.Set(seeds[k], j);
  }
  const sim::Model<Jet8> as_values = sim::BuildModel(p, jp);
  for (const auto& j : as_values.mechanism.joints) ASSERT_TRUE(j.geometry_is_value) << j.name;
  sim::Model<Jet8> as_jets = as_values;
  for (auto& j : as_jets.mechanism.joints) j.geometry_is_value = false;
  sim::MultibodySystem<Jet8> sv(as_values), sj(as_jets);
  VectorX<Jet8> xv(as_values.StateSize()), xj(as_jets.StateSize());
  ASSERT_TRUE(sv.Derivative(as_values.start_time, as_values.x0, &xv).ok);
  ASSERT_TRUE(sj.Derivative(as_jets.start_time, as_jets.x0, &xj).ok);
  ASSERT_EQ(sv.data().mechanism.num_rows, 10);
  for (int i = 0; i < xv.size(); ++i) {
    const double scale = std::abs(xj[i].a) + xj[i].v.lpNorm<Eigen::Infinity>() + 1e-12;
    EXPECT_NEAR(xv[i].a, xj[i].a, 1e-13 * scale) << "xdot " << i;
    for (int k = 0; k < kJetSize; ++k) EXPECT_NEAR(xv[i].v[k], xj[i].v[k], 1e-13 * scale) << "xdot " << i << ", direction " << k;
  }
  // A seeded joint point is geometry with derivatives: the Jet path.
  sim::Parameters<Jet8> jq = jp;
  {
    std::string point;
    for (const auto& [path, value] : nominal)
      if (path.rfind("joints.aux1_hinge.", 0) == 0 && path.find("point") != std::string::npos && point.empty())
        point = path;
    ASSERT_FALSE(point.empty()) << "no joint point among the parameters";
    Jet8 j(nominal.at(point));
    j.v[5] = 1.0;
    jq.Set(point, j);
  }
  const sim::Model<Jet8> seeded = sim::BuildModel(p, jq);
  EXPECT_FALSE(seeded.mechanism.joints[0].geometry_is_value);
  EXPECT_TRUE(seeded.mechanism.joints[1].geometry_is_value);
}

}  // namespace
}  // namespace sepsim
