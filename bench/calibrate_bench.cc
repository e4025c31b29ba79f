// Cost of a captive-trajectory calibration (issue 6's speed goal: one Jacobian of 8 unknowns
// ≤ 5 simulations; central differences 2P + 1 = 17, plain forward-mode Jets ≈ 9).
// Cases: data/calibration/captive_study.yaml (aux_separation, 8 unknowns, no hinge) and,
// when the HL-20 model is there, hinge_release_study.yaml restricted to its first 8 unknowns
// (the abort and staging scenarios, release events in both windows; each data set sees
// ≤ 8 unknowns, so one Jet8 pass each). Prints, per case, medians of
//   sim  — one double simulation of every data set (the residual values),
//   jac  — one Jacobian by Jets (EvaluateStudy, value check off: what the solver pays when
//          the values at x are cached, which is how Ceres asks),
//   cd   — one Jacobian by central differences (2P + 1 runs per data set),
// the ratios jac/sim and cd/sim, and one whole calibration from the study's start
// (iterations, wall time, double runs, Jet passes). Run from anywhere:
//   build/release/bench/calibrate_bench [repetitions]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "optimize/calibrate.h"
#include "optimize/study.h"

using namespace sepsim;
using namespace sepsim::optimize;

namespace {

namespace fs = std::filesystem;

template <typename F>
double Median(int n, F f) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) {
    const auto start = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// One double simulation of every data set, as the residuals need it (data-grid sampling).
void SimulateAll(const CalibrationStudy& study, const Eigen::VectorXd& x,
                 const std::vector<Unknown>& unknowns) {
  for (const CaptiveTrajectoryData& d : study.captive) {
    sim::Problem p = d.problem;
    p.output.interval = d.times.size() > 1 ? d.times[1] - d.times[0] : p.output.interval;
    sim::Parameters<double> params;
    for (size_t j = 0; j < unknowns.size(); ++j) {
      const Unknown& u = unknowns[j];
      if (u.scenario.empty() || u.scenario == d.scenario) params.Set(u.path, x[j]);
    }
    const sim::SimulationResult<double> r = sim::Simulate(sim::BuildModel(p, params));
    if (!r.ok()) {
      std::fprintf(stderr, "simulation of %s failed\n", d.name.c_str());
      std::exit(1);
    }
  }
}

void Case(const std::string& file, size_t max_unknowns, int reps) {
  StudyFile s = ReadStudyFile(file);
  // Dropped unknowns keep the scenario's value in the truth too (so the fit stays exact).
  for (size_t j = max_unknowns; j < s.unknowns.size(); ++j) s.synth.truth.erase(UnknownLabel(s.unknowns[j]));
  if (s.unknowns.size() > max_unknowns) s.unknowns.resize(max_unknowns);
  const fs::path dir = fs::temp_directory_path() / "sepsim_calibrate_bench";
  Synthesize(s, dir.string());
  for (DataSetSpec& d : s.data) d.file = (dir / fs::path(d.file).filename()).string();
  CalibrationStudy study = LoadStudy(s);
  study.solver.check_values = false;
  const int P = static_cast<int>(s.unknowns.size());
  Eigen::VectorXd x(P);
  for (int j = 0; j < P; ++j) x[j] = s.unknowns[j].initial;
  int residuals = 0;
  for (const auto& d : study.captive) residuals += static_cast<int>(d.times.size() * d.channels.size());
  std::printf("\n%s: %d unknowns, %zu captive data set(s), %d residuals\n", fs::path(file).filename().c_str(), P,
              study.captive.size(), residuals);
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  // Warm-up (page in the DAVE-ML model, the allocator).
  SimulateAll(study, x, s.unknowns);
  EvaluateStudy(study, x, DerivativeMethod::kJet, &r, &J);
  const double sim = Median(reps, [&] { SimulateAll(study, x, s.unknowns); });
  const double jac = Median(reps, [&] { EvaluateStudy(study, x, DerivativeMethod::kJet, &r, &J); });
  const double cd = Median(std::max(1, reps / 3), [&] {
    EvaluateStudy(study, x, DerivativeMethod::kCentralDifference, &r, &J);
  });
  std::printf("| sim [ms] | Jet Jacobian [ms] | x sim | central differences [ms] | x sim |\n|---|---|---|---|---|\n");
  std::printf("| %.1f | %.1f | **%.1f** | %.1f | %.1f |\n", sim * 1e3, jac * 1e3, jac / sim, cd * 1e3, cd / sim);
  study.solver.check_values = true;
  const auto t0 = std::chrono::steady_clock::now();
  const CalibrationResult res = Calibrate(study);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("calibration: %d iterations (%s), wall %.2f s (solver %.2f s), %ld double runs + %ld Jet8 passes, "
              "chi2/dof %.3f; wall / sim = %.0f\n",
              res.iterations, res.converged ? "converged" : "NOT converged", wall, res.solve_time, res.simulations,
              res.jet_passes, res.chi2_per_dof, wall / sim);
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 9;
  const std::string dir = std::string(SEPSIM_SOURCE_DIR) + "/data/calibration/";
  Case(dir + "captive_study.yaml", 8, reps);
  if (fs::exists(std::string(SEPSIM_SOURCE_DIR) + "/../shared/data/hl20/HL20_aero.dml"))
    Case(dir + "hinge_release_study.yaml", 8, reps);
  else
    std::printf("\n(hinge_release_study.yaml skipped: ../shared/data/hl20/HL20_aero.dml is absent)\n");
  return 0;
}
