"""Python front end against the same work in C++ (BENCHMARKS.md, "Python").

    PYTHONPATH=build/release/python /usr/bin/python3 bench/python_bench.py [REPEATS]

1. sepsim.run of the three-element case (problems/shuttle_three_element.yaml): the median
   wall time of the Python call against the median time of the C++ work inside it (model
   build, simulation, summary: RunResult.core_time_s, steady clock), and, for reference,
   the integration alone (summary's integrator.wall_time_s). Needs ../shared/data (HL-20).
2. A Monte Carlo study from Python against `sepsim montecarlo` on the same study, samples
   and threads: samples per second of each (the command's own printed rate; Python: the
   batch's elapsed time).
"""
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import sepsim

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
CLI = os.path.join(ROOT, "build", "release", "cli", "sepsim")


def run_overhead(repeats):
    sc = sepsim.load(os.path.join(ROOT, "problems", "shuttle_three_element.yaml"))
    sepsim.run(sc)  # warm: the DAVE-ML file is read once per process
    py, core, integ = [], [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = sepsim.run(sc)
        py.append(time.perf_counter() - t0)
        core.append(r._core.core_time_s)
        integ.append(r._core.wall_time_s)
    mp, mc = statistics.median(py), statistics.median(core)
    print(f"run shuttle_three_element x{repeats}: Python call {mp * 1e3:.2f} ms, C++ work {mc * 1e3:.2f} ms "
          f"(integration {statistics.median(integ) * 1e3:.2f} ms): Python/C++ = {mp / mc:.4f}")


def montecarlo_rate(study, samples, threads):
    with tempfile.TemporaryDirectory() as d:
        out = subprocess.run([CLI, "montecarlo", study, "--out", os.path.join(d, "cli"), "--samples", str(samples),
                              "--threads", str(threads)], capture_output=True, text=True, check=True).stdout
        cli_rate = float(re.search(r"([0-9.]+) samples/s", out).group(1))
        mc = sepsim.montecarlo(study, samples=samples, threads=threads, out=os.path.join(d, "py"), progress=False)
        py_rate = mc.info["ran"] / mc.info["elapsed_s"]
    print(f"montecarlo {os.path.basename(study)} {samples} samples on {threads} threads: "
          f"CLI {cli_rate:.1f} samples/s, Python {py_rate:.1f} samples/s ({py_rate / cli_rate:.3f})")


if __name__ == "__main__":
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 30
    run_overhead(repeats)
    montecarlo_rate(os.path.join(ROOT, "problems", "examples", "montecarlo_nesc.yaml"), 2000, 2)
    montecarlo_rate(os.path.join(ROOT, "problems", "examples", "montecarlo_shuttle.yaml"), 200, 2)
