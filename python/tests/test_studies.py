"""sepsim.montecarlo, calibrate and optimize against the commands: the same files; a Monte
Carlo study stopped by Ctrl-C (SIGINT) keeps its log and resumes."""
import filecmp
import json
import os
import signal
import subprocess
import sys
import unittest

import sepsim
from support import SOURCE, cli, temp_dir

MC = os.path.join(SOURCE, "problems", "examples", "montecarlo_nesc.yaml")
MC_FILES = ["samples.csv", "statistics.json", "statistics.csv", "probabilities.csv",
            "sensitivity.csv", "convergence.csv", "study.yaml"]


class MonteCarloTest(unittest.TestCase):
    def test_tables_byte_for_byte_the_commands(self):
        a, b = temp_dir(self), temp_dir(self)
        status, _, err = cli("montecarlo", MC, "--out", os.path.join(a, "mc"), "--samples", "40", "--threads", "2")
        self.assertEqual(status, 0, err)
        mc = sepsim.montecarlo(MC, samples=40, threads=2, out=os.path.join(b, "mc"), progress=False)
        for f in MC_FILES:
            self.assertTrue(filecmp.cmp(os.path.join(a, "mc", f), os.path.join(b, "mc", f), shallow=False), f)
        self.assertEqual(len(mc.samples), 40)
        self.assertEqual(list(mc.samples["index"]), list(range(40)))
        self.assertIn("events.ground.time_s", set(mc.statistics["name"]))
        self.assertEqual(mc.statistics_json["samples"], 40)

    def test_progress_callback_and_invalid_study(self):
        seen = []
        sepsim.montecarlo(MC, samples=8, threads=1, out=os.path.join(temp_dir(self), "mc"),
                          progress=seen.append)
        self.assertEqual(seen[-1]["done"], 8)
        self.assertEqual(seen[-1]["total"], 8)
        d = temp_dir(self)
        bad = os.path.join(d, "bad.yaml")
        with open(MC) as f:
            text = f.read()
        with open(bad, "w") as f:
            f.write(text.replace("scenario: ../nesc/", "scenario: " + os.path.join(SOURCE, "problems", "nesc", "")) +
                    "\nsampels: 3\n")
        status, _, err = cli("montecarlo", bad, "--out", os.path.join(d, "out"))
        self.assertEqual(status, 2)
        with self.assertRaises(sepsim.InputError) as c:
            sepsim.montecarlo(bad, out=os.path.join(d, "out2"))
        self.assertEqual(str(c.exception), err.strip())
        self.assertEqual(c.exception.errors[0]["file"], bad)

    def test_ctrl_c_stops_cleanly_and_the_study_resumes(self):
        # A child process runs a study far too long to finish; after its first progress
        # report it gets SIGINT, as from Ctrl-C on a terminal. It must raise
        # KeyboardInterrupt within a moment, with the finished samples in the log and no
        # table written; resume then completes the study.
        out = os.path.join(temp_dir(self), "mc")
        child = (
            "import sys, sepsim\n"
            "def tick(p):\n"
            "    print('progress', p['done'], flush=True)\n"
            "try:\n"
            f"    sepsim.montecarlo({MC!r}, samples=10**6, threads=2, out={out!r}, progress=tick)\n"
            "    print('finished', flush=True)\n"
            "except KeyboardInterrupt:\n"
            "    print('interrupted', flush=True)\n")
        p = subprocess.Popen([sys.executable, "-c", child], stdout=subprocess.PIPE, text=True,
                             env=dict(os.environ))
        line = p.stdout.readline()
        self.assertTrue(line.startswith("progress"), line)
        p.send_signal(signal.SIGINT)
        try:
            rest, _ = p.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            self.fail("the study did not stop after SIGINT")
        self.assertIn("interrupted", rest)
        self.assertEqual(p.returncode, 0)
        self.assertFalse(os.path.exists(os.path.join(out, "samples.csv")))
        with open(os.path.join(out, "samples.log")) as f:
            logged = [int(line.split(",")[0]) for line in f if not line.startswith("#")]
        self.assertGreater(len(logged), 0)
        n = max(logged) + 11  # the samples run, ten more, and any the threads skipped
        mc = sepsim.montecarlo(MC, samples=n, threads=2, out=out, resume=True, progress=False)
        self.assertEqual(len(mc.samples), n)
        self.assertEqual(mc.info["resumed"], len(set(logged)))


class CalibrateAndOptimizeTest(unittest.TestCase):
    def test_calibration_writes_the_commands_files(self):
        study = os.path.join(SOURCE, "data", "calibration", "captive_study.yaml")
        a, b = os.path.join(temp_dir(self), "fit"), os.path.join(temp_dir(self), "fit")
        status, _, err = cli("calibrate", study, "--out", a)
        self.assertEqual(status, 0, err)
        fit = sepsim.calibrate(study, out=b)
        self.assertTrue(fit.converged)
        for f in ["estimates.csv", "overrides.txt"] + [n for n in os.listdir(a) if n.startswith("fit_")]:
            self.assertTrue(filecmp.cmp(os.path.join(a, f), os.path.join(b, f), shallow=False), f)
        with open(os.path.join(a, "fit.json")) as f:
            cli_fit = json.load(f)
        for k in ("solve_time_s", "total_time_s"):
            cli_fit.pop(k)
            fit.fit.pop(k)
        self.assertEqual(cli_fit, fit.fit)
        self.assertEqual(list(fit.estimates.columns)[0], "path")
        self.assertEqual(list(fit.covariance.index), list(fit.estimates["path"]))
        self.assertEqual(fit.covariance.shape, (len(fit.estimates), len(fit.estimates)))

    def test_design_writes_the_commands_files(self):
        study = os.path.join(SOURCE, "problems", "examples", "design_hinge.yaml")
        a, b = os.path.join(temp_dir(self), "d"), os.path.join(temp_dir(self), "d")
        status, _, err = cli("optimize", study, "--out", a)
        self.assertEqual(status, 0, err)
        d = sepsim.optimize(study, out=b)
        self.assertTrue(d.feasible)
        for f in ["history.csv", "optimum_overrides.txt", "optimum/history.csv", "nominal/history.csv"]:
            self.assertTrue(filecmp.cmp(os.path.join(a, f), os.path.join(b, f), shallow=False), f)
        self.assertEqual(len(d.history), d.result["evaluations"])


if __name__ == "__main__":
    unittest.main()
