// Cost of a captive-trajectory calibration (the speed goal: one Jacobian of 8 unknowns
// ≤ 5 simulations; central differences 2P + 1 = 17, plain forward-mode Jets ≈ 9).
// Cases: data/calibration/captive_study.yaml (aux_separation, 8 unknowns, no hinge) and,
// when the HL-20 model is there, hinge_release_study.yaml restricted to its first 8 unknowns
// and as shipped (9) (the abort and staging scenarios, release events in both windows; each
// data set sees ≤ 8 unknowns, so one Jet8 pass each). Prints, per case, medians of
//   sim  — one double simulation of every data set (the residual values),
//   jet  — one Jet8 simulation of every data set, its unknowns seeded: the Jacobian as the
//          solver pays for it (Ceres asks for it where the values are cached, so no extra
//          double run; the residual interpolation on top is negligible),
//   jac  — EvaluateStudy with Jets (value check off): the same plus the study set-up
//          (model builds to find the paths), which dominates for a 0.1 ms simulation,
//   cd   — EvaluateStudy with central differences (2P + 1 runs per data set, + set-up),
// the ratios jac/sim and cd/sim, and one whole calibration from the study's start
// (iterations, wall time, double runs, Jet passes). Run from anywhere:
//   build/release/bench/calibrate_bench [repetitions]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <ctime>
#include <map>
#include <string>
#include <vector>

#include "optimize/calibrate.h"
#include "optimize/calibration_study.h"

using namespace sepsim;
using namespace sepsim::optimize;

namespace {

namespace fs = std::filesystem;

double CpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double MedianOf(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// Runs the functions in turn, n rounds (interleaved, so that a change of the machine's load
// hits all of them alike); returns the median CPU time of each.
std::vector<double> Interleaved(int n, const std::vector<std::function<void()>>& fs) {
  std::vector<std::vector<double>> t(fs.size());
  for (int i = 0; i < n; ++i)
    for (size_t k = 0; k < fs.size(); ++k) {
      const double start = CpuSeconds();
      fs[k]();
      t[k].push_back(CpuSeconds() - start);
    }
  std::vector<double> m;
  for (auto& v : t) m.push_back(MedianOf(v));
  return m;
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

// One Jet8 simulation of every data set with its unknowns seeded (slot = the unknown's
// position among the data set's unknowns, ≤ 8 here): what one Jacobian costs the solver.
void JetAll(const CalibrationStudy& study, const Eigen::VectorXd& x, const std::vector<Unknown>& unknowns) {
  for (const CaptiveTrajectoryData& d : study.captive) {
    sim::Problem p = d.problem;
    p.output.interval = d.times.size() > 1 ? d.times[1] - d.times[0] : p.output.interval;
    const std::map<std::string, double> known = KnownParameters(p);
    sim::Parameters<Jet8> params;
    int slot = 0;
    for (size_t j = 0; j < unknowns.size(); ++j) {
      const Unknown& u = unknowns[j];
      if ((u.scenario.empty() || u.scenario == d.scenario) && known.count(u.path))
        params.Set(u.path, Jet8(x[j], std::min(slot++, kJetSize - 1)));
    }
    const sim::SimulationResult<Jet8> r = sim::Simulate(sim::BuildModel(p, params));
    if (!r.ok()) {
      std::fprintf(stderr, "Jet simulation of %s failed\n", d.name.c_str());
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
  std::printf("\n%s, %d unknowns, %zu captive data set(s), %d residuals\n", fs::path(file).filename().c_str(), P,
              study.captive.size(), residuals);
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  // Warm-up (page in the DAVE-ML model, the allocator).
  SimulateAll(study, x, s.unknowns);
  EvaluateStudy(study, x, DerivativeMethod::kJet, &r, &J);
  const std::vector<double> m = Interleaved(reps, {[&] { SimulateAll(study, x, s.unknowns); },
                                                   [&] { JetAll(study, x, s.unknowns); },
                                                   [&] { EvaluateStudy(study, x, DerivativeMethod::kJet, &r, &J); }});
  const double sim = m[0], jet = m[1], jac = m[2];
  const double cd = Interleaved(std::max(1, reps / 3), {[&] {
                      EvaluateStudy(study, x, DerivativeMethod::kCentralDifference, &r, &J);
                    }})[0];
  std::printf("| sim [ms] | Jet8 pass [ms] | x sim | EvaluateStudy Jet [ms] | x sim | EvaluateStudy central differences [ms] | x sim |\n"
              "|---|---|---|---|---|---|---|\n");
  std::printf("| %.2f | %.2f | **%.1f** | %.2f | %.1f | %.2f | %.1f |\n", sim * 1e3, jet * 1e3, jet / sim, jac * 1e3,
              jac / sim, cd * 1e3, cd / sim);
  study.solver.check_values = true;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = CpuSeconds();
  const CalibrationResult res = Calibrate(study);
  const double cpu = CpuSeconds() - c0;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("calibration: %d iterations (%s), wall %.2f s, CPU %.2f s (solver %.2f s wall), %ld double runs + %ld "
              "Jet8 passes, chi2/dof %.3f; CPU / sim = %.0f (runs + passes x Jet8 ratio = %.0f)\n",
              res.iterations, res.converged ? "converged" : "NOT converged", wall, cpu, res.solve_time, res.simulations,
              res.jet_passes, res.chi2_per_dof, cpu / sim,
              static_cast<double>(res.simulations) / std::max<size_t>(1, study.captive.size()) +
                  static_cast<double>(res.jet_passes) / std::max<size_t>(1, study.captive.size()) * jet / sim);
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 9;
  const std::string dir = std::string(SEPSIM_SOURCE_DIR) + "/data/calibration/";
  Case(dir + "captive_study.yaml", 8, reps);
  if (fs::exists(std::string(SEPSIM_SOURCE_DIR) + "/../shared/data/hl20/HL20_aero.dml"))
  {
    Case(dir + "hinge_release_study.yaml", 8, reps);
    Case(dir + "hinge_release_study.yaml", 9, reps);  // as shipped
  }
  else
    std::printf("\n(hinge_release_study.yaml skipped: ../shared/data/hl20/HL20_aero.dml is absent)\n");
  return 0;
}
