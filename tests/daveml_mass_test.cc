// DAVE-ML mass models (sim/dynamics/daveml_mass.h) on the NESC two-stage rocket's
// twostage_inertia.dml: mass, CG and inertia against the file's interpolation written out by
// hand, the staging flag switching the model and its moment reference centre, Jet
// derivatives against the exact slopes and central differences, and the errors a wrong
// binding gives.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/daveml_reader.h"
#include "sim/core/scalar.h"
#include "sim/dynamics/daveml_mass.h"
#include "sim/problem/problem.h"
#include "testing/scenario_support.h"

namespace sepsim {
namespace {

std::string InertiaFile() {
  return (testing::SharedDataDir() / "nesc-checkcases" / "All_models" / "two-stage_package" /
          "twostage_inertia.dml").string();
}

sim::MassModelProblem Problem() {
  sim::MassModelProblem p;
  p.enabled = true;
  p.file = InertiaFile();
  p.daveml = std::make_shared<const sim::DavemlModel>(io::ReadDavemlFile(p.file));
  p.input_map = {{"stage1fuelConsumed", "stage1.consumed"},
                 {"stage2fuelConsumed", "stage2.consumed"},
                 {"rocketHasStaged", "staging.happened"}};
  return p;
}

// The hand model: twostage_inertia.dml's constants, linear in the fuel fraction remaining.
struct Hand {
  double mass, xcg, ixx, iyy, mrc;
};
Hand HandValues(double c1, double c2, bool staged) {
  if (!staged) {
    const double f = (180000.0 - c1) / 180000.0;
    return {134000.0 + 180000.0 * f, 9.421642 + (16.91879 - 9.421642) * f,
            150750.0 + (353250.0 - 150750.0) * f,
            10886636.572139 + (33501637.473461 - 10886636.572139) * f, 16.918790};
  }
  const double f = (80000.0 - c2) / 80000.0;
  return {19000.0 + 80000.0 * f, 3.947368 + (4.79798 - 3.947368) * f,
          21375.0 + (111375.0 - 21375.0) * f, 212384.868421 + (941063.762626 - 212384.868421) * f,
          4.797980};
}

// Inputs in the model's order (std::map: rocketHasStaged, stage1fuelConsumed, stage2…).
template <typename T>
std::vector<T> Inputs(const sim::DavemlMassModel& m, const T& c1, const T& c2, double staged) {
  std::vector<T> in(m.inputs.size(), T(0.0));
  for (size_t i = 0; i < m.inputs.size(); ++i) {
    if (m.inputs[i].name == "stage1") in[i] = c1;
    if (m.inputs[i].name == "stage2") in[i] = c2;
    if (m.inputs[i].name == "staging") in[i] = T(staged);
  }
  return in;
}

TEST(DavemlMass, TwoStageRocketMatchesTheFilesInterpolationByHand) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const sim::DavemlMassModel m = sim::BuildDavemlMass(Problem(), "rocket", {"stage1", "stage2"});
  sim::DavemlWorkspace<double> ws(*m.daveml);
  struct Point { double c1, c2; bool staged; };
  const Point points[] = {{0, 0, false},      {45000, 0, false}, {123456.7, 0, false},
                          {180000, 0, false}, {180000, 0, true}, {180000, 31000, true},
                          {180000, 80000, true}};
  for (const Point& p : points) {
    sim::DavemlMassValues<double> v;
    const sim::DavemlStatus s =
        sim::EvaluateDavemlMass(m, Inputs<double>(m, p.c1, p.c2, p.staged ? 1.0 : 0.0), &ws, &v);
    ASSERT_TRUE(s.ok) << s.message;
    const Hand h = HandValues(p.c1, p.c2, p.staged);
    // The file's arithmetic and ours are the same operations in another order: 1e-12
    // relative is rounding.
    EXPECT_NEAR(v.mass, h.mass, 1e-12 * h.mass) << p.c1 << " " << p.c2;
    EXPECT_NEAR(v.I_B(0, 0), h.ixx, 1e-12 * h.ixx);
    EXPECT_NEAR(v.I_B(1, 1), h.iyy, 1e-12 * h.iyy);
    EXPECT_NEAR(v.I_B(2, 2), h.iyy, 1e-12 * h.iyy);  // XIZZ = 1.0 * XIYY
    EXPECT_TRUE(v.inertia_diagonal);
    // CG station (aft of the nose) and the CG from the moment reference centre (+forward).
    EXPECT_NEAR(v.p_RefCg_Ref[0], h.xcg, 1e-12 * h.xcg);
    EXPECT_NEAR(v.p_MrcCg_B[0], h.mrc - h.xcg, 1e-12 * h.mrc);
    EXPECT_EQ(v.p_RefCg_Ref[1], 0.0);
    EXPECT_EQ(v.p_RefCg_Ref[2], 0.0);
  }
}

// d/dc of mass, Iyy and CG station: exact slopes of the linear model (−1, −ΔIyy/180000,
// −ΔXCG/180000) and central differences (exact for a linear function up to rounding:
// step 1 kg on values ~1e7 gives ~1e-9 relative; 1e-7 relative is a clear margin).
TEST(DavemlMass, JetDerivativesMatchExactSlopesAndCentralDifferences) {
  SEPSIM_REQUIRE_SHARED_DATA();
  const sim::DavemlMassModel m = sim::BuildDavemlMass(Problem(), "rocket", {"stage1", "stage2"});
  sim::DavemlWorkspace<Jet8> wj(*m.daveml);
  sim::DavemlWorkspace<double> wd(*m.daveml);
  for (const bool staged : {false, true}) {
    const double c = staged ? 20000.0 : 70000.0;
    Jet8 c1(staged ? 180000.0 : c), c2(staged ? c : 0.0);
    (staged ? c2 : c1).v[3] = 1.0;
    sim::DavemlMassValues<Jet8> vj;
    ASSERT_TRUE(sim::EvaluateDavemlMass(m, Inputs<Jet8>(m, c1, c2, staged ? 1.0 : 0.0), &wj, &vj).ok);
    auto eval = [&](double cc) {
      sim::DavemlMassValues<double> v;
      EXPECT_TRUE(sim::EvaluateDavemlMass(
          m, Inputs<double>(m, staged ? 180000.0 : cc, staged ? cc : 0.0, staged ? 1.0 : 0.0), &wd, &v).ok);
      return v;
    };
    const sim::DavemlMassValues<double> vp = eval(c + 1.0), vm = eval(c - 1.0);
    const double cap = staged ? 80000.0 : 180000.0;
    const Hand full = HandValues(staged ? 180000 : 0, 0, staged), empty = HandValues(180000, 80000, staged);
    const double slope[3] = {-1.0, -(full.iyy - empty.iyy) / cap, -(full.xcg - empty.xcg) / cap};
    const double jet[3] = {vj.mass.v[3], vj.I_B(1, 1).v[3], vj.p_RefCg_Ref[0].v[3]};
    const double cd[3] = {(vp.mass - vm.mass) / 2.0, (vp.I_B(1, 1) - vm.I_B(1, 1)) / 2.0,
                          (vp.p_RefCg_Ref[0] - vm.p_RefCg_Ref[0]) / 2.0};
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(jet[k], slope[k], 1e-12 * std::abs(slope[k])) << staged << " " << k;
      EXPECT_NEAR(jet[k], cd[k], 1e-7 * std::abs(slope[k])) << staged << " " << k;
    }
    // The moment reference centre is a constant of the configuration: no derivative.
    EXPECT_NEAR(vj.p_MrcCg_B[0].v[3], -slope[2], 1e-12 * std::abs(slope[2]));
  }
}

TEST(DavemlMass, WrongBindingsAreNamed) {
  SEPSIM_REQUIRE_SHARED_DATA();
  auto error = [](sim::MassModelProblem p, std::vector<std::string> tanks = {"stage1", "stage2"}) {
    try {
      sim::BuildDavemlMass(p, "rocket", tanks);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  sim::MassModelProblem p = Problem();
  p.input_map["stageOneFuel"] = "stage1.consumed";
  EXPECT_NE(error(p).find("input 'stageOneFuel': no such variable"), std::string::npos) << error(p);
  p = Problem();
  p.input_map["totalMass"] = "stage1.consumed";
  EXPECT_NE(error(p).find("the model computes this variable"), std::string::npos) << error(p);
  p = Problem();
  p.input_map["stage1fuelConsumed"] = "stage3.consumed";
  EXPECT_NE(error(p).find("'stage3' is not a tank"), std::string::npos) << error(p);
  p = Problem();
  p.input_map["stage1fuelConsumed"] = "stage1.burnt";
  EXPECT_NE(error(p).find("expected <tank>.consumed"), std::string::npos) << error(p);
  p = Problem();
  p.output_map["mass"] = "noSuchMass";
  EXPECT_NE(error(p).find("output 'noSuchMass' (mass)"), std::string::npos) << error(p);
  p = Problem();
  p.output_map["cg_x"] = "totalMass";  // kg is not a length
  EXPECT_NE(error(p).find("units 'kg', which do not fit cg_x"), std::string::npos) << error(p);
}

}  // namespace
}  // namespace sepsim
