// A model built in code (no scenario file), run in double and in Jets: a ball falls for
// 2 s in a vacuum under constant gravity, so its altitude is h0 + v_up·t − g t²/2 and the
// derivative of the final altitude with respect to the initial downward speed is −t.
#include <cmath>
#include <cstdio>

#include "sim/dynamics/simulate.h"

int main() {
  using namespace sepsim;
  sim::Problem p;
  p.earth.shape = sim::EarthProblem::Shape::kFlat;
  p.gravity.model = sim::GravityProblem::Model::kConstant;
  p.atmosphere.model = sim::AtmosphereProblem::Model::kNone;
  sim::BodyProblem ball;
  ball.name = "ball";
  ball.initial.altitude = 1000.0;        // [m]
  ball.initial.velocity_ned = {0, 0, 5};  // [m/s] 5 m/s down
  p.bodies.push_back(ball);
  p.stop_time = 2.0;

  const sim::SimulationResult<double> r = sim::Simulate(sim::BuildModel(p, sim::Parameters<double>()));
  sim::Parameters<Jet8> seeded;  // slot 0: d/d(initial downward speed)
  seeded.Set("bodies.ball.initial.velocity_ned[2]", Jet8(5.0, 0));
  const sim::SimulationResult<Jet8> j = sim::Simulate(sim::BuildModel(p, seeded));

  int c = 0;
  while (r.trajectory.channels[c].name != "ball.altitude") ++c;
  const double h = r.trajectory.samples.back()[c];
  const Jet8 hj = j.trajectory.samples.back()[c];
  const double expected = 1000.0 - 5.0 * 2.0 - 0.5 * p.gravity.g0 * 4.0;
  std::printf("final altitude %.9f m (expected %.9f), Jet %.9f m, d/dv_down %.9f s (expected -2)\n",
              h, expected, hj.a, hj.v[0]);
  // Tolerances: the integrator is exact for a quadratic to rounding (1e-9 m of 980 m); the
  // Jet run takes the double run's steps, its value agrees to rounding.
  return std::abs(h - expected) < 1e-9 && std::abs(hj.a - h) < 1e-9 && std::abs(hj.v[0] + 2.0) < 1e-9 ? 0 : 1;
}
