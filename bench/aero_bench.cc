// DAVE-ML evaluation cost: the HL-20 model (../shared/data/hl20/HL20_aero.dml, 241 gridded
// functions) as read, and the copy a body evaluates (DavemlModel::Specialized with a
// booster's bindings: α, β, Mach, rates, airspeed, height and the wing flaps vary, the
// other surfaces keep their initial values; the six coefficients needed).
//   BM_Hl20<double|Jet8>/specialized:0|1  — one evaluation at inputs that change every call.
// Run: build/release/bench/aero_bench
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "io/daveml_reader.h"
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

}  // namespace

BENCHMARK_MAIN();
