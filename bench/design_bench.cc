// Cost of one gradient of a design study's objective and constraints as a multiple of one
// simulation (the speed goal: ≤ 6 for 10 variables; central differences 2P + 1).
// Case: the hinge cluster of optimize/design_test.cc (core + auxiliary, hinge released at
// 10°, 2 s), objective core.aux.dz at 1.5 s, constraints min α (KS) and max θ (KS); 8 and
// 10 design variables (release angle, hinge rate, masses, pitch inertias, pivot stations
// and waterlines). Prints a table; run build/…/bench/design_bench.
// With a study file as argument (e.g. problems/design/shuttle_three_element_design.yaml) it
// also measures that study's initial design. Times are CPU time of this process (the machines
// are shared), medians of 9 simulations and 5 gradients. Figures: BENCHMARKS.md.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>
#include <vector>

#include "optimize/design.h"
#include "optimize/design_study.h"
#include "testing/cluster_system.h"

using namespace sepsim;
using namespace sepsim::optimize;

namespace {

constexpr double kDeg = M_PI / 180.0;

DesignStudy Study(int variables) {
  sim::Problem p = testing::VacuumProblem();
  p.integrator.rtol = 1e-10;
  p.integrator.atol = 1e-10;
  p.stop_time = 2.0;
  p.output.interval = 0.05;
  p.bodies.push_back(testing::PlainBody("core", 2.2e5, 1e6, 1.36e7, 1.36e7));
  p.bodies.push_back(testing::PlainBody("aux", 4.3e4, 1e6, 6.7e6, 6.7e6));
  for (sim::BodyProblem& b : p.bodies) b.initial.velocity_ned = {300.0, 0.0, 0.0};
  sim::JointProblem j = testing::Hinge("hinge", "core", "aux", 0.0, testing::RefFromBody(-18.0, 0.0, -4.0),
                                       testing::RefFromBody(-12.0, 0.0, 3.5), 10.0 * kDeg);
  j.theta_rate = 20.0 * kDeg;
  p.joints.push_back(j);
  DesignStudy s;
  s.problem = p;
  const std::vector<DesignVariable> all = {
      {"joints.hinge.phases[0].until[0].threshold", 5 * kDeg, 30 * kDeg, std::nullopt, "deg", "", {}},
      {"joints.hinge.theta_rate", 5 * kDeg, 40 * kDeg, std::nullopt, "deg/s", "", {}},
      {"bodies.aux.mass", 3e4, 6e4, std::nullopt, "kg", "", {}},
      {"bodies.core.mass", 1.5e5, 3e5, std::nullopt, "kg", "", {}},
      {"bodies.aux.inertia.yy", 5e6, 8e6, std::nullopt, "", "", {}},
      {"bodies.core.inertia.yy", 1e7, 2e7, std::nullopt, "", "", {}},
      {"joints.hinge.parent_point[0]", 16, 20, std::nullopt, "m", "", {}},
      {"joints.hinge.child_point[0]", 10, 14, std::nullopt, "m", "", {}},
      {"joints.hinge.parent_point[2]", 3, 5, std::nullopt, "m", "", {}},
      {"joints.hinge.child_point[2]", -4.5, -2.5, std::nullopt, "m", "", {}}};
  s.variables.assign(all.begin(), all.begin() + variables);
  s.objective.figure.channel = "core.aux.dz";
  s.objective.figure.measure = FigureSpec::Measure::kValueAt;
  s.objective.figure.time = 1.5;
  ConstraintSpec a;
  a.figure.channel = "aux.alpha";
  a.figure.measure = FigureSpec::Measure::kMin;
  a.figure.rho = 200;
  a.upper = false;
  a.bound = -25 * kDeg;
  ConstraintSpec t;
  t.figure.channel = "hinge.theta";
  t.figure.measure = FigureSpec::Measure::kMax;
  t.figure.rho = 200;
  t.bound = 60 * kDeg;
  s.constraints = {a, t};
  return s;
}

double CpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

template <typename F>
double Median(int n, F f) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i) {
    const double start = CpuSeconds();
    f();
    t.push_back(CpuSeconds() - start);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

// One table row: CPU medians of a value-only evaluation and a Jet gradient of study e.
void Row(const char* label, const DesignEvaluator& e) {
  const int P = e.NumVariables();
  const Eigen::VectorXd x = e.Initial();
  e.Evaluate(x, true);  // the one-time Jet/double consistency check, outside the timing
  const double sim = Median(9, [&] { e.Evaluate(x, false); });
  int passes = 0;
  const double jet = Median(5, [&] { passes = e.Evaluate(x, true).jet_passes; });
  std::printf("| %s | %d | %.2f | %.2f (%d) | %.2f | %d |\n", label, P, sim * 1e3, jet * 1e3, passes,
              jet / sim, 2 * P + 1);
}

int main(int argc, char** argv) {
  std::printf("| case | variables | one simulation [ms CPU] | Jet gradient [ms CPU] (passes) | x simulation | central differences x |\n");
  std::printf("|---|---|---|---|---|---|\n");
  for (int P : {2, 8, 10}) {
    const DesignEvaluator e(Study(P));
    const Eigen::VectorXd x = e.Initial();
    const DesignEvaluation check = e.Evaluate(x, false);
    if (!check.ok) {
      std::printf("simulation failed: %s\n", check.message.c_str());
      return 1;
    }
    const sim::SimulationResult<double> run = e.Run(x);
    sim::Parameters<Jet8> pj;
    for (int i = 0; i < P; ++i) pj.Set(e.study().variables[i].path, Jet8(x[i], std::min(i, 7)));
    const auto t0 = std::chrono::steady_clock::now();
    const sim::SimulationResult<Jet8> jr = sim::Simulate(sim::BuildModel(e.study().problem, pj));
    const double tj = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("(double: %ld steps, %ld evaluations, %zu samples; Jet8: %ld steps, %ld evaluations, %.2f ms, integration %.2f ms)\n",
                run.integration.stats.steps, run.integration.stats.evaluations, run.trajectory.samples.size(),
                jr.integration.stats.steps, jr.integration.stats.evaluations, tj * 1e3, jr.wall_time * 1e3);
    Row("hinge", e);
  }
  if (argc > 1) {
    const DesignEvaluator e(LoadDesignStudy(argv[1]));
    Row(argv[1], e);
  }
  return 0;
}
