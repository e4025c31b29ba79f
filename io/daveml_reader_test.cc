// DAVE-ML import: the HL-20 check cases, the NESC models, Jet vs central differences,
// and error messages for malformed files.
#include "io/daveml_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include <gtest/gtest.h>

namespace sepsim::io {
namespace {

std::filesystem::path Shared(const std::string& rel) {
  return std::filesystem::path(SEPSIM_SHARED_DATA_DIR) / rel;
}

#define REQUIRE_FILE(p)                                                                   \
  if (!std::filesystem::exists(p))                                                        \
  GTEST_SKIP() << "reference data absent: " << (p) << " (../shared/data beside the "     \
               << "project, SEPSIM_SHARED_DATA_DIR) is needed for this check"

double Eval(const sim::DavemlModel& m, const std::vector<std::pair<std::string, double>>& in,
            const std::string& out) {
  sim::DavemlWorkspace<double> ws(m);
  for (const auto& [name, value] : in) {
    const int v = m.FindVariable(name);
    EXPECT_GE(v, 0) << name;
    if (v >= 0) ws.slots[v] = value;
  }
  const sim::DavemlStatus st = m.Evaluate(&ws);
  EXPECT_TRUE(st.ok) << st.message;
  const int o = m.FindVariable(out);
  EXPECT_GE(o, 0) << out;
  return o >= 0 ? ws.slots[o] : NAN;
}

TEST(DavemlReader, Hl20AllCheckCasesPassAtTheFileTolerance) {
  const auto path = Shared("hl20/HL20_aero.dml");
  REQUIRE_FILE(path);
  const sim::DavemlModel m = ReadDavemlFile(path.string());
  ASSERT_EQ(m.check_cases.size(), 25u);
  const auto results = sim::RunDavemlCheckCases(m);
  int passed = 0;
  for (const auto& r : results) {
    // The file's <tol> (1e-6 absolute on every output) is the criterion.
    EXPECT_TRUE(r.pass) << r.name << ": " << r.error;
    EXPECT_GE(r.lines.size(), 10u) << r.name;  // CL, CD, CY, Cl, Cm, Cn and the references
    for (const auto& l : r.lines) {
      if (!l.internal) {
        EXPECT_TRUE(l.pass) << r.name << " " << l.signal << " expected " << l.expected << " got "
                            << l.actual << " tol " << l.tolerance;
      }
    }
    passed += r.pass;
  }
  EXPECT_EQ(passed, 25);
}

TEST(DavemlReader, Hl20JetDerivativeMatchesCentralDifferences) {
  const auto path = Shared("hl20/HL20_aero.dml");
  REQUIRE_FILE(path);
  const sim::DavemlModel m = ReadDavemlFile(path.string());
  const int alpha = m.FindVariable("ALP_UNLIM"), mach = m.FindVariable("XMACH");
  const int vt = m.FindVariable("VRW"), q = m.FindVariable("QB");
  const int cl = m.FindVariable("totalCoefficientOfLift"), cm = m.FindVariable("aeroBodyMomentCoefficient_Pitch");
  ASSERT_TRUE(alpha >= 0 && mach >= 0 && vt >= 0 && q >= 0 && cl >= 0 && cm >= 0);
  // α = 12.34°, M = 0.77 (inside a Mach cell, away from breakpoints), q = 0.1 rad/s.
  const double a0 = 12.34, m0 = 0.77;
  sim::DavemlWorkspace<Jet8> wj(m);
  wj.slots[alpha] = Jet8(a0, 0);
  wj.slots[mach] = Jet8(m0, 1);
  wj.slots[vt] = Jet8(300.0);
  wj.slots[q] = Jet8(0.1, 2);
  ASSERT_TRUE(m.Evaluate(&wj).ok);
  const auto f = [&](double a, double mm, double qq, int out) {
    return Eval(m, {{"ALP_UNLIM", a}, {"XMACH", mm}, {"VRW", 300.0}, {"QB", qq}}, m.variables[out].var_id);
  };
  const double h = 1e-5;
  const double dcl_da = (f(a0 + h, m0, 0.1, cl) - f(a0 - h, m0, 0.1, cl)) / (2 * h);
  const double dcl_dm = (f(a0, m0 + h, 0.1, cl) - f(a0, m0 - h, 0.1, cl)) / (2 * h);
  const double dcm_dq = (f(a0, m0, 0.1 + h, cm) - f(a0, m0, 0.1 - h, cm)) / (2 * h);
  // CL is a cubic in α and piecewise linear in Mach: the central difference is exact up
  // to O(h²) ~ 1e-10 and rounding 1e-16/1e-5 ~ 1e-11: tolerance 1e-8.
  EXPECT_NEAR(wj.slots[cl].v[0], dcl_da, 1e-8);
  EXPECT_NEAR(wj.slots[cl].v[1], dcl_dm, 1e-8);
  EXPECT_NEAR(wj.slots[cm].v[2], dcm_dq, 1e-8);
  EXPECT_GT(std::abs(wj.slots[cl].v[0]), 1e-3);  // dCL/dα is not trivially zero
}

// The shared axis lookups (DavemlModel::AssignAxisKeys: the HL-20's 241 tables take
// their 409 inputs from far fewer distinct lookups, 193 tables of Mach alone) are an
// optimisation only: a workspace reused across evaluations at different inputs must give
// bit for bit what a fresh workspace gives (no lookup of a previous evaluation leaks),
// and what the tables give when evaluated one by one without sharing.
TEST(DavemlReader, Hl20SharedAxisLookupsChangeNothing) {
  const auto path = Shared("hl20/HL20_aero.dml");
  REQUIRE_FILE(path);
  const sim::DavemlModel m = ReadDavemlFile(path.string());
  size_t inputs = 0;
  for (const auto& f : m.functions) inputs += f.inputs.size();
  EXPECT_EQ(m.functions.size(), 241u);
  EXPECT_EQ(inputs, 409u);
  EXPECT_LT(m.num_axis_keys, 30);  // few distinct (variable, breakpoints) pairs
  EXPECT_GT(m.num_axis_keys, 5);
  const int alpha = m.FindVariable("ALP_UNLIM"), mach = m.FindVariable("XMACH");
  const int vt = m.FindVariable("VRW"), dwfl = m.FindVariable("DWFL");
  ASSERT_TRUE(alpha >= 0 && mach >= 0 && vt >= 0 && dwfl >= 0);
  const double points[3][3] = {{12.34, 0.77, -10.0}, {3.0, 2.45, 7.5}, {-4.0, 0.31, 0.0}};
  sim::DavemlWorkspace<double> reused(m);
  for (const auto& p : points) {
    sim::DavemlWorkspace<double> fresh(m);
    for (auto* ws : {&reused, &fresh}) {
      ws->slots[alpha] = p[0];
      ws->slots[mach] = p[1];
      ws->slots[vt] = 300.0;
      ws->slots[dwfl] = p[2];
      ASSERT_TRUE(m.Evaluate(ws).ok);
    }
    for (size_t v = 0; v < m.variables.size(); ++v)
      EXPECT_EQ(reused.slots[v], fresh.slots[v]) << m.variables[v].var_id;
    // Each function's output equals its table evaluated alone at its (clamped) inputs.
    for (const auto& f : m.functions) {
      if (!f.gridded) continue;
      double x[sim::kMaxTableAxes];
      for (size_t k = 0; k < f.inputs.size(); ++k)
        x[k] = std::clamp(fresh.slots[f.inputs[k].variable], f.inputs[k].lo, f.inputs[k].hi);
      double y = NAN;
      ASSERT_TRUE(f.table.Evaluate(x, &y).ok);
      EXPECT_EQ(fresh.slots[f.output], y) << f.name;
    }
  }
}

// A body's specialised copy (DavemlModel::Specialized: constants folded, tables sliced
// along constant inputs, dead code dropped, banks) computes what the full model computes.
// Bindings as a booster's: α, β, Mach, rates, airspeed, height and the wing flaps vary;
// the body flaps are given as constants off their breakpoints (−7.3°, −12.9°: slicing
// interpolates there) and rudder and gear keep their initial values.
TEST(DavemlReader, Hl20SpecializedEqualsTheFullModel) {
  const auto path = Shared("hl20/HL20_aero.dml");
  REQUIRE_FILE(path);
  const sim::DavemlModel m = ReadDavemlFile(path.string());
  std::vector<int> varying;
  for (const char* id : {"ALP_UNLIM", "BETA", "XMACH", "PB", "QB", "RB", "VRW", "H_rwy", "DWFL", "DWFR"})
    varying.push_back(m.FindVariable(id));
  const std::vector<std::pair<int, double>> constants = {
      {m.FindVariable("DBFUL"), -7.3}, {m.FindVariable("DBFUR"), -7.3},
      {m.FindVariable("DBFLL"), -12.9}, {m.FindVariable("DBFLR"), -12.9}};
  std::vector<int> needed;
  for (const char* name : {"totalCoefficientOfLift", "totalCoefficientOfDrag", "aeroBodyForceCoefficient_Y",
                           "aeroBodyMomentCoefficient_Roll", "aeroBodyMomentCoefficient_Pitch",
                           "aeroBodyMomentCoefficient_Yaw"})
    needed.push_back(m.FindVariableByName(name));
  for (int v : varying) ASSERT_GE(v, 0);
  for (int v : needed) ASSERT_GE(v, 0);
  const sim::DavemlModel s = m.Specialized(varying, constants, needed);
  const sim::DavemlSpecialization& st = s.specialization;
  std::printf("HL-20 specialised: %d -> %d instructions; %d -> %d function evaluations + %d banks "
              "of %d functions (%d folded, %d sliced)\n", st.instructions_before, st.instructions_after,
              st.functions_before, st.functions_after, st.banks, st.banked_functions,
              st.folded_functions, st.sliced_functions);
  std::printf("  %d copies read through, %d products fused into sums, %d batches, %d "
              "instructions collapsed into polynomials of bank outputs\n",
              st.copies_removed, st.products_fused, st.batches, st.collapsed);
  EXPECT_EQ(st.functions_before, 241);
  EXPECT_GT(st.sliced_functions, 0);  // the flap tables of (deflection, Mach)
  EXPECT_GT(st.banked_functions, 100);
  EXPECT_LT(st.functions_after + st.banks, 60);
  EXPECT_LT(st.instructions_after, st.instructions_before);

  // Random points over (and beyond, to exercise the clamps) the model's ranges.
  std::mt19937_64 rng(42);
  const auto u = [&](double lo, double hi) {
    return lo + (hi - lo) * std::uniform_real_distribution<double>(0.0, 1.0)(rng);
  };
  sim::DavemlWorkspace<double> wf(m), wspec(s);
  sim::DavemlWorkspace<Jet8> jf(m), jspec(s);
  for (const auto& [slot, value] : constants) {
    wf.slots[slot] = value;
    jf.slots[slot] = Jet8(value);
  }
  double worst = 0.0, worst_d = 0.0, worst_jet = 0.0, worst_jet_full = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const double x[10] = {u(-15, 45), u(-8, 8), u(0.2, 4.2), u(-0.3, 0.3), u(-0.3, 0.3),
                          u(-0.3, 0.3), u(50, 1500), u(2, 60), u(-25, 5), u(-25, 5)};
    for (int i = 0; i < 10; ++i) {
      wf.slots[varying[i]] = wspec.slots[varying[i]] = x[i];
      jf.slots[varying[i]] = jspec.slots[varying[i]] = Jet8(x[i], i % 8);
    }
    ASSERT_TRUE(m.Evaluate(&wf).ok);
    ASSERT_TRUE(s.Evaluate(&wspec).ok);
    ASSERT_TRUE(m.Evaluate(&jf).ok);
    ASSERT_TRUE(s.Evaluate(&jspec).ok);
    for (int v : needed) {
      worst = std::max(worst, std::abs(wf.slots[v] - wspec.slots[v]));
      // The Jet evaluation's values are those of the double one (to rounding: the full
      // model's Jet and double values differ by as much, e.g. Jet division).
      worst_jet = std::max(worst_jet, std::abs(jspec.slots[v].a - wspec.slots[v]));
      worst_jet_full = std::max(worst_jet_full, std::abs(jf.slots[v].a - wf.slots[v]));
      for (int k = 0; k < 8; ++k) worst_d = std::max(worst_d, std::abs(jf.slots[v].v[k] - jspec.slots[v].v[k]));
    }
  }
  std::printf("largest difference: value %.2e, derivative %.2e; Jet vs double value %.2e "
              "(full model %.2e)\n", worst, worst_d, worst_jet, worst_jet_full);
  EXPECT_LT(worst_jet, 1e-13);
  // Slicing reassociates the sums over the flap axis, collapsing the sums of polynomials
  // forms each coefficient's node values as one sum of a few dozen O(0.1) table values
  // (Collapse): differences are rounding of O(1) sums, ~1e-16 per term.
  EXPECT_LT(worst, 1e-13);
  EXPECT_LT(worst_d, 1e-12);

  // With every input varying nothing is folded or sliced; the banks alone must reproduce
  // the file's own check cases.
  std::vector<int> all_inputs;
  for (size_t v = 0; v < m.variables.size(); ++v)
    if (m.variables[v].is_input) all_inputs.push_back(static_cast<int>(v));
  std::vector<int> all_slots(m.num_slots);
  for (int v = 0; v < m.num_slots; ++v) all_slots[v] = v;
  const sim::DavemlModel b = m.Specialized(all_inputs, {}, all_slots);
  EXPECT_EQ(b.specialization.sliced_functions, 0);
  EXPECT_GT(b.specialization.banks, 0);
  for (const auto& r : sim::RunDavemlCheckCases(b)) EXPECT_TRUE(r.pass) << r.name << ": " << r.error;
}

TEST(DavemlReader, NescModelsReadAndEvaluate) {
  const auto dir = Shared("nesc-checkcases/All_models");
  REQUIRE_FILE(dir);
  // None of these files carries checkData; the expected values are hand computations
  // from the tables in the files. Tolerances 1e-12: a few roundings of O(1) numbers.
  {
    const sim::DavemlModel m = ReadDavemlFile((dir / "cannonball_aero.dml").string());
    EXPECT_TRUE(m.check_cases.empty());
    EXPECT_NEAR(Eval(m, {}, "totalCoefficientOfDrag"), 0.1, 1e-12);
    EXPECT_NEAR(Eval(m, {}, "referenceWingArea"), 0.1963495, 1e-12);
  }
  {
    const sim::DavemlModel m = ReadDavemlFile((dir / "brick_aero.dml").string());
    // Cl = Clp p b/(2V): p = 0.1 rad/s, b = 0.33333 ft, V = 10 ft/s, Clp = −1.
    EXPECT_NEAR(Eval(m, {{"PB", 0.1}, {"VRW", 10.0}}, "aeroBodyMomentCoefficient_Roll"),
                -0.1 * 0.33333 / 20.0, 1e-12);
    // V below minValue 0.5 f_s is limited: Cm = Cmq q c̄ / (2 · 0.5).
    EXPECT_NEAR(Eval(m, {{"QB", 0.2}, {"VRW", 0.0}}, "aeroBodyMomentCoefficient_Pitch"),
                -0.2 * 0.66667 / 1.0, 1e-12);
  }
  {
    const sim::DavemlModel m = ReadDavemlFile((dir / "two-stage_package/twostage_aero.dml").string());
    EXPECT_NEAR(Eval(m, {{"alpha", 5.0}}, "totalCoefficientOfLift"), 0.5 * (0.49 + 0.73), 1e-12);
    // α_T = sqrt(3² + 4²) = 5°: CD halfway between 0.25 and 0.31.
    EXPECT_NEAR(Eval(m, {{"alpha", 3.0}, {"beta", 4.0}}, "totalCoefficientOfDrag"), 0.28, 1e-12);
    EXPECT_NEAR(Eval(m, {{"alpha", 10.0}}, "aeroBodyMomentCoefficient_Pitch"), -0.3, 1e-12);
    // Beyond max = 10° the input is clamped (extrapolate="neither").
    EXPECT_NEAR(Eval(m, {{"alpha", 14.0}}, "totalCoefficientOfLift"), 1.6, 1e-12);
  }
  {
    const sim::DavemlModel m = ReadDavemlFile((dir / "two-stage_package/twostage_prop.dml").string());
    EXPECT_NEAR(Eval(m, {{"stg1firing", 1.0}}, "thrust"), 17e6, 1e-6);
    EXPECT_NEAR(Eval(m, {{"stg1firing", 1.0}}, "mdot"), 17e6 / (360.0 * 9.8066), 1e-9);
    EXPECT_NEAR(Eval(m, {{"stg2firing", 1.0}}, "mdot"), 5e6 / (390.0 * 9.8066), 1e-9);
    EXPECT_EQ(Eval(m, {}, "mdot"), 0.0);
  }
  for (const char* f : {"cannonball_inertia.dml", "brick_inertia.dml",
                        "two-stage_package/twostage_inertia.dml"}) {
    const sim::DavemlModel m = ReadDavemlFile((dir / f).string());
    sim::DavemlWorkspace<double> ws(m);
    EXPECT_TRUE(m.Evaluate(&ws).ok) << f;
    for (size_t v = 0; v < m.variables.size(); ++v) {
      if (m.variables[v].is_output) {
        EXPECT_TRUE(std::isfinite(ws.slots[v])) << f << " " << m.variables[v].var_id;
      }
    }
  }
}

const char* kSmall = R"(<?xml version="1.0"?>
<DAVEfunc xmlns="http://daveml.org/2010/DAVEML">
  <fileHeader name="t"/>
  <variableDef name="x" varID="x" units="nd"><isInput/></variableDef>
  <variableDef name="y" varID="y" units="nd">
    <calculation><math xmlns="http://www.w3.org/1998/Math/MathML">
      <apply><plus/>
        <apply><power/><ci>x</ci><cn>2</cn></apply>
        <apply><csymbol definitionURL="http://daveml.org/function_spaces.html#atan2">atan2</csymbol><cn>1</cn><ci>x</ci></apply>
        <apply><max/><ci>x</ci><cn>0.5</cn></apply>
        <piecewise><piece><cn>10</cn><apply><and/><apply><geq/><ci>x</ci><cn>1</cn></apply><apply><lt/><ci>x</ci><cn>2</cn></apply></apply></piece><otherwise><cn>0</cn></otherwise></piecewise>
        <apply><log/><cn>100</cn></apply>
        <apply><ln/><exponentiale/></apply>
        <apply><root/><cn>16</cn></apply>
      </apply>
    </math></calculation>
    <isOutput/>
  </variableDef>
  <variableDef name="u" varID="u" units="nd">
    <isOutput/>
  </variableDef>
  <ungriddedTableDef utID="ut">
    <dataPoint> 0, 1 </dataPoint>
    <dataPoint> 1, 5 </dataPoint>
    <dataPoint> 3, 7 </dataPoint>
  </ungriddedTableDef>
  <function name="u_fn">
    <independentVarRef varID="x"/>
    <dependentVarRef varID="u"/>
    <functionDefn><ungriddedTableRef utID="ut"/></functionDefn>
  </function>
</DAVEfunc>
)";

TEST(DavemlReader, MathmlSubsetAndUngriddedNearest) {
  const sim::DavemlModel m = ReadDavemlString(kSmall, "small.dml");
  const double x = 1.5;
  // x² + atan2(1, x) + max(x, 0.5) + 10 (1 ≤ x < 2) + log10(100) + ln(e) + sqrt(16)
  const double expected = x * x + std::atan2(1.0, x) + x + 10.0 + 2.0 + 1.0 + 4.0;
  EXPECT_NEAR(Eval(m, {{"x", x}}, "y"), expected, 1e-12);  // rounding only
  EXPECT_EQ(Eval(m, {{"x", 1.9}}, "u"), 5.0);  // nearest point x = 1
  EXPECT_EQ(Eval(m, {{"x", 2.1}}, "u"), 7.0);  // nearest point x = 3
}

TEST(DavemlReader, MalformedXmlNamesFileAndLine) {
  const std::string bad = "<?xml version=\"1.0\"?>\n<DAVEfunc>\n  <variableDef varID=\"a\">\n</DAVEfunc>\n";
  try {
    ReadDavemlString(bad, "bad.dml");
    FAIL() << "no error";
  } catch (const DavemlError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad.dml:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("malformed XML"), std::string::npos) << msg;
    EXPECT_NE(msg.find(":4:"), std::string::npos) << msg;  // the mismatched end tag
  }
}

TEST(DavemlReader, UnknownMathmlElementNamesElementAndLine) {
  std::string xml = kSmall;
  const size_t at = xml.find("<apply><ln/>");
  xml.replace(at, std::string("<apply><ln/>").size(), "<apply><sinh/>");
  try {
    ReadDavemlString(xml, "sinh.dml");
    FAIL() << "no error";
  } catch (const DavemlError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("sinh.dml:13:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("unknown MathML element <sinh>"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'y'"), std::string::npos) << msg;
  }
}

// A name quoted from the file may hold a line break; the error stays one line (each line
// of an error says where it is), the break written as \n. Found by the fuzzer.
TEST(DavemlReader, QuotedNameWithLineBreakGivesOneLineError) {
  std::string xml = kSmall;
  xml.replace(xml.find("<ci>x</ci><cn>2</cn>"), 10, "<ci>z\n  z</ci>");
  try {
    ReadDavemlString(xml, "nl.dml");
    FAIL() << "no error";
  } catch (const DavemlError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_NE(msg.find("nl.dml:"), std::string::npos) << msg;
    EXPECT_NE(msg.find("unknown variable 'z\\n  z'"), std::string::npos) << msg;
  }
}

TEST(DavemlReader, UnknownVariableAndCycleAreErrors) {
  std::string xml = kSmall;
  xml.replace(xml.find("<ci>x</ci><cn>2</cn>"), 10, "<ci>zz</ci>");
  EXPECT_THROW(ReadDavemlString(xml, "u.dml"), DavemlError);
  const std::string cyc = R"(<DAVEfunc>
  <variableDef varID="a" name="a"><calculation><math><apply><plus/><ci>b</ci><cn>1</cn></apply></math></calculation></variableDef>
  <variableDef varID="b" name="b"><calculation><math><apply><plus/><ci>a</ci><cn>1</cn></apply></math></calculation></variableDef>
</DAVEfunc>)";
  try {
    ReadDavemlString(cyc, "cyc.dml");
    FAIL();
  } catch (const DavemlError& e) {
    EXPECT_NE(std::string(e.what()).find("circular"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace sepsim::io
