"""Ctrl-C (SIGINT) stops a long run, a gradient, a calibration and a design study cleanly:
from Python as KeyboardInterrupt within a moment, with nothing written; from the command
line with exit status 130 and no results written. The work is made long on purpose (RK4 at
a tiny fixed step), so it cannot finish before the signal."""
import os
import signal
import subprocess
import sys
import time
import unittest

from support import CLI, HINGE, SOURCE, temp_dir

# The simple hinge for 10,000 s at a 10 us fixed step: 1e9 steps (the step budget raised to
# match), far more than a minute of work.
SLOW = {"stop_time": "1e4 s", "integrator.method": "rk4", "integrator.fixed_step": "1e-5 s",
        "integrator.max_steps": "1000000000", "output.interval": "100 s"}
SLOW_SET = [f"{k}={v}" for k, v in SLOW.items()]
DESIGN = os.path.join(SOURCE, "problems", "examples", "design_hinge.yaml")
STOP_WITHIN_S = 10.0  # a step takes microseconds; the rest is process and thread teardown


def slow_calibration(d):
    """The captive calibration study with its scenario slowed as above (files in `d`)."""
    scenario = os.path.join(SOURCE, "problems", "calibration", "aux_separation.yaml")
    with open(scenario) as f:
        text = f.read()
    text = text.replace("integrator: {method: dopri5, rtol: 1e-10, atol: 1e-10}",
                        "integrator: {method: rk4, fixed_step: 1e-7 s, max_steps: 1000000000}")
    text = text.replace("../../data/calibration/interference_coarse.yaml",
                        os.path.join(SOURCE, "data", "calibration", "interference_coarse.yaml"))
    assert "rk4" in text
    slow = os.path.join(d, "slow_scenario.yaml")
    with open(slow, "w") as f:
        f.write(text)
    with open(os.path.join(SOURCE, "data", "calibration", "captive_study.yaml")) as f:
        study = f.read()
    study = study.replace("../../problems/calibration/aux_separation.yaml", slow)
    study = study.replace("file: captive_aux_separation.csv",
                          "file: " + os.path.join(SOURCE, "data", "calibration", "captive_aux_separation.csv"))
    path = os.path.join(d, "slow_study.yaml")
    with open(path, "w") as f:
        f.write(study)
    return path


class PythonInterruptTest(unittest.TestCase):
    def interrupt(self, call):
        """Runs `call` (Python text using sepsim) in a child; SIGINT 1.5 s after it starts.
        Returns the seconds from the signal to the child's exit."""
        child = ("import sys, time, sepsim\n"
                 "print('start', flush=True)\n"
                 "try:\n"
                 + "".join(f"    {line}\n" for line in call.split("\n")) +
                 "    print('finished', flush=True)\n"
                 "except KeyboardInterrupt:\n"
                 "    print('interrupted', flush=True)\n")
        p = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True, env=dict(os.environ))
        self.assertEqual(p.stdout.readline().strip(), "start")
        time.sleep(1.5)
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        try:
            out, err = p.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            self.fail(f"{call}: did not stop after SIGINT")
        took = time.monotonic() - sent
        self.assertIn("interrupted", out, err)
        self.assertEqual(p.returncode, 0, err)
        self.assertLess(took, STOP_WITHIN_S)
        return took

    def test_run(self):
        self.interrupt(f"sepsim.run(sepsim.load({HINGE!r}, set={SLOW!r}))")

    def test_gradient(self):
        self.interrupt(f"sepsim.gradient(sepsim.load({HINGE!r}, set={SLOW!r}), "
                       "figure='final_time_s', wrt=['bodies.aux.mass'])")

    def test_calibration_writes_nothing(self):
        d = temp_dir(self)
        out = os.path.join(d, "fit")
        self.interrupt(f"sepsim.calibrate({slow_calibration(d)!r}, out={out!r})")
        self.assertFalse(os.path.exists(os.path.join(out, "estimates.csv")))
        self.assertFalse(os.path.exists(os.path.join(out, "fit.json")))

    def test_design_study_writes_nothing(self):
        out = os.path.join(temp_dir(self), "design")
        self.interrupt(f"sepsim.optimize({DESIGN!r}, out={out!r}, set={SLOW!r})")
        self.assertFalse(os.path.exists(os.path.join(out, "result.json")))
        self.assertFalse(os.path.exists(os.path.join(out, "history.csv")))

    def test_the_next_run_is_not_cancelled(self):
        # The request is cleared before new work: a run after an interrupted one completes.
        self.interrupt("try:\n"
                       f"    sepsim.run(sepsim.load({HINGE!r}, set={SLOW!r}))\n"
                       "except KeyboardInterrupt:\n"
                       f"    r = sepsim.run({HINGE!r})\n"
                       "    assert r.status == 'reached_end', r.status\n"
                       f"    g = sepsim.gradient({HINGE!r}, figure='final_time_s', wrt=['bodies.aux.mass'])\n"
                       "    raise")


class CommandInterruptTest(unittest.TestCase):
    def interrupt(self, *args):
        p = subprocess.Popen([CLI, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(1.5)
        self.assertIsNone(p.poll(), "finished before the signal")
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        try:
            _, err = p.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            p.kill()
            self.fail(f"{args}: did not stop after SIGINT")
        self.assertLess(time.monotonic() - sent, STOP_WITHIN_S)
        self.assertEqual(p.returncode, 130, err)
        self.assertIn("interrupted", err)

    def test_run_writes_no_results(self):
        out = os.path.join(temp_dir(self), "run")
        sets = [a for s in SLOW_SET for a in ("--set", s)]
        self.interrupt("run", HINGE, "--out", out, *sets)
        self.assertFalse(os.path.exists(os.path.join(out, "history.csv")))
        self.assertFalse(os.path.exists(os.path.join(out, "summary.json")))

    def test_calibrate_writes_nothing(self):
        d = temp_dir(self)
        out = os.path.join(d, "fit")
        self.interrupt("calibrate", slow_calibration(d), "--out", out)
        self.assertFalse(os.path.exists(os.path.join(out, "estimates.csv")))

    def test_optimize_writes_nothing(self):
        out = os.path.join(temp_dir(self), "design")
        sets = [a for s in SLOW_SET for a in ("--set", s)]
        self.interrupt("optimize", DESIGN, "--out", out, *sets)
        self.assertFalse(os.path.exists(os.path.join(out, "result.json")))


if __name__ == "__main__":
    unittest.main()
