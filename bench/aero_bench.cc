// DAVE-ML evaluation cost: the HL-20 model (../shared/data/hl20/HL20_aero.dml, 241 gridded
// functions) as read, and the copy a body evaluates (DavemlModel::Specialized with a
// booster's bindings: α, β, Mach, rates, airspeed, height and the wing flaps vary, the
// other surfaces keep their initial values; the six coefficients needed).
//   BM_Hl20<double|Jet8>/specialized:0|1  — one evaluation at inputs that change every call.
//   BM_BodyAero<double|Jet8>/adjust:0|1|2 — a body's EvaluateDatabaseAero without, with an
//     empty and with a given aerodynamic uncertainty (scale and bias).
// Run: build/release/bench/aero_bench
#include <cmath>
#include <cstdio>
#include <memory>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "io/daveml_reader.h"
#include "sim/aero/database_aero.h"
#include "sim/aero/daveml_model.h"

namespace {

using namespace sepsim;

struct Hl20 {
  sim::DavemlModel full, specialized;
  std::vector<int> varying, needed;
};

const Hl20* GetHl20() {
  static const Hl20* model = [] {
    const std::string path = std::string(SEPSIM_SOURCE_DIR) + "/../shared/data/hl20/HL20_aero.dml";
    if (!std::filesystem::exists(path)) return static_cast<Hl20*>(nullptr);
    auto* m = new Hl20;
    m->full = io::ReadDavemlFile(path);
    for (const char* id : {"ALP_UNLIM", "BETA", "XMACH", "PB", "QB", "RB", "VRW", "H_rwy", "DWFL", "DWFR"})
      m->varying.push_back(m->full.FindVariable(id));
    for (const char* name : {"totalCoefficientOfLift", "totalCoefficientOfDrag", "aeroBodyForceCoefficient_Y",
                             "aeroBodyMomentCoefficient_Roll", "aeroBodyMomentCoefficient_Pitch",
                             "aeroBodyMomentCoefficient_Yaw"})
      m->needed.push_back(m->full.FindVariableByName(name));
    m->specialized = m->full.Specialized(m->varying, {}, m->needed);
    return m;
  }();
  return model;
}

template <typename T>
void BM_Hl20(benchmark::State& state) {
  const Hl20* m = GetHl20();
  if (!m) {
    state.SkipWithError("../shared/data/hl20/HL20_aero.dml is absent");
    return;
  }
  const sim::DavemlModel& model = state.range(0) ? m->specialized : m->full;
  sim::DavemlWorkspace<T> ws(model);
  const int alpha = m->varying[0], mach = m->varying[2];
  long i = 0;
  double sink = 0.0;
  for (auto _ : state) {
    // α over 5…15 deg and Mach over 1.5…3.3: every call another cell mix.
    ws.slots[alpha] = T(5.0 + 0.1 * static_cast<double>(i % 100));
    ws.slots[mach] = T(1.5 + 0.05 * static_cast<double>(i % 37));
    ++i;
    const sim::DavemlStatus st = model.Evaluate(&ws);
    if (!st.ok) state.SkipWithError(st.message.c_str());
    sink += ValueOf(ws.slots[m->needed[0]]);
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK(BM_Hl20<double>)->ArgName("specialized")->Arg(0)->Arg(1);
BENCHMARK(BM_Hl20<Jet8>)->ArgName("specialized")->Arg(0)->Arg(1);

// A body's whole database evaluation (EvaluateDatabaseAero: bindings, the specialised HL-20,
// the stability-axis resolution) without aerodynamic uncertainty (adjust:0, as before it
// existed: no adjustment), with the adjustment of a body that has none given (adjust:1:
// what every database body evaluates now) and with a scale and a bias given (adjust:2).
template <typename T>
void BM_BodyAero(benchmark::State& state) {
  const std::string path = std::string(SEPSIM_SOURCE_DIR) + "/../shared/data/hl20/HL20_aero.dml";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("../shared/data/hl20/HL20_aero.dml is absent");
    return;
  }
  static const std::shared_ptr<const sim::DavemlModel> dml =
      std::make_shared<const sim::DavemlModel>(io::ReadDavemlFile(path));
  sim::AeroProblem a;
  a.model = sim::AeroProblem::Model::kDaveml;
  a.database_file = path;
  a.daveml = dml;
  const sim::DatabaseAeroModel m = sim::BuildDatabaseAero(a, "bench");
  sim::DatabaseAeroAdjustment<T> adjust;
  adjust.scaled = state.range(0) == 2;
  for (int o = 0; o < sim::kNumAeroOutputs; ++o) {
    adjust.scale[o] = T(adjust.scaled ? 1.05 : 1.0);
    adjust.bias[o] = T(adjust.scaled ? 0.001 : 0.0);
  }
  sim::AeroWorkspace<T> ws;
  ws.Init(m);
  sim::AeroReference<T> ref;
  ref.area = T(400.0);
  ref.span = T(16.0);
  ref.chord = T(33.0);
  sim::AeroInputs<T> in{};
  in.beta = T(0.0);
  in.airspeed = T(600.0);
  in.qbar = T(20000.0);
  in.v_air_B.setZero();
  in.w_air_B = Eigen::Matrix<T, 3, 1>(T(0.01), T(0.02), T(0.0));
  in.altitude = T(40000.0);
  long i = 0;
  double sink = 0.0;
  for (auto _ : state) {
    in.alpha = T((5.0 + 0.1 * static_cast<double>(i % 100)) * M_PI / 180.0);
    in.mach = T(1.5 + 0.05 * static_cast<double>(i % 37));
    ++i;
    sim::AeroCoefficients<T> c;
    const sim::AeroStatus st =
        sim::EvaluateDatabaseAero(m, ref, in, &ws, &c, state.range(0) == 0 ? nullptr : &adjust);
    if (!st.ok) state.SkipWithError(st.message.c_str());
    sink += ValueOf(c.CN);
  }
  benchmark::DoNotOptimize(sink);
}
BENCHMARK(BM_BodyAero<double>)->ArgName("adjust")->Arg(0)->Arg(1)->Arg(2);
BENCHMARK(BM_BodyAero<Jet8>)->ArgName("adjust")->Arg(0)->Arg(1)->Arg(2);

}  // namespace

BENCHMARK_MAIN();
