"""sepsim.load and sepsim.run against `sepsim run`: the same summary, the same history, the
same errors; runs in two threads at once equal runs one after the other."""
import json
import os
import threading
import unittest

import numpy as np

import sepsim
from support import ABORT, HINGE, cli, temp_dir, without_wall_time


class RunTest(unittest.TestCase):
    def test_summary_and_history_are_the_commands(self):
        # Both come from the same code (io::RunSummary, io::WriteTimeHistoryCsv) on the same
        # simulation: equal to the last bit, only the integrator's wall time differs.
        out = temp_dir(self)
        status, _, err = cli("run", HINGE, "-o", out, "--set", "bodies.aux.mass=90000 lbm")
        self.assertEqual(status, 0, err)
        r = sepsim.run(sepsim.load(HINGE, set={"bodies.aux.mass": "90000 lbm"}))
        self.assertEqual(r.status, "reached_end")
        with open(os.path.join(out, "summary.json")) as f:
            self.assertEqual(without_wall_time(r.summary), without_wall_time(json.load(f)))
        with open(os.path.join(out, "history.csv")) as f:
            self.assertEqual(r.history_csv(), f.read())
        with open(os.path.join(out, "resolved.json")) as f:
            self.assertEqual(r.resolved(), json.load(f))

    def test_history_is_a_view_with_units(self):
        r = sepsim.run(HINGE)
        h = r.history
        self.assertEqual(h.shape, r.values.shape)
        # No copy: the DataFrame's block is the run's one buffer (a transposed view).
        self.assertTrue(np.shares_memory(h.to_numpy(), r.values))
        self.assertFalse(r.values.flags.writeable)
        units = h.attrs["units"]
        self.assertEqual(units["time"], "s")
        self.assertEqual(units["aux_hinge.theta"], "rad")
        self.assertEqual(units["aux_hinge.theta_rate"], "rad/s")
        self.assertEqual(units["aux.x"], "m")
        # Stored SI values against the summary's final values in display units (deg).
        final = r.summary["final"]
        self.assertEqual(np.degrees(h["aux_hinge.theta"].iloc[-1]), final["aux_hinge.theta {deg}"])
        self.assertEqual(h["aux.x"].iloc[-1], final["aux.x {m}"])
        # The hinge releases at its 20 deg: the angle at the release sample (event located to
        # 1e-12 s, the angle moves 20 deg/s: 1e-9 deg is far above that).
        t = r.summary["release_times"][0]["time_s"]
        at = h.index[h["time"] == t][0]
        self.assertAlmostEqual(np.degrees(h["aux_hinge.theta"][at]), 20.0, places=9)

    def test_a_dict_scenario_runs_as_its_file(self):
        # resolved.json is a scenario in the file's schema (SI, radians): loading it as a
        # dict gives the same problem, hence the same run.
        r = sepsim.run(HINGE)
        again = sepsim.run(sepsim.load(r.resolved()))
        self.assertEqual(without_wall_time(again.summary)["final"], without_wall_time(r.summary)["final"])
        self.assertTrue(np.array_equal(again.values, r.values))

    def test_invalid_scenario_raises_with_file_line_column(self):
        d = temp_dir(self)
        path = os.path.join(d, "bad.yaml")
        with open(HINGE) as f:
            text = f.read()
        with open(path, "w") as f:
            f.write(text.replace("    mass: 94860 lbm", "    mas: 94860 lbm"))
        line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("    mass: 94860 lbm"))
        status, _, err = cli("run", path, "-o", os.path.join(d, "out"))
        self.assertEqual(status, 2)
        with self.assertRaises(sepsim.InputError) as c:
            sepsim.load(path)
        self.assertEqual(str(c.exception), err.strip())
        located = [e for e in c.exception.errors if "mas" in e["message"]]
        self.assertTrue(located, c.exception.errors)
        self.assertEqual((located[0]["file"], located[0]["line"], located[0]["column"]), (path, line, 5))
        self.assertIsInstance(c.exception, ValueError)

    def test_invalid_override_raises_as_the_command(self):
        d = temp_dir(self)
        status, _, err = cli("run", HINGE, "-o", os.path.join(d, "out"), "--set", "bodies.aux.mass=3 ft")
        self.assertEqual(status, 2)
        with self.assertRaises(sepsim.InputError) as c:
            sepsim.load(HINGE, set={"bodies.aux.mass": "3 ft"})
        self.assertEqual(str(c.exception), err.strip())

    def test_two_threads_at_once_equal_one_after_the_other(self):
        a = sepsim.load(HINGE, set={"stop_time": "20 s"})
        b = sepsim.load(HINGE, set={"stop_time": "20 s", "joints.aux_hinge.release_angle": "15 deg"})
        sequential = [sepsim.run(a), sepsim.run(b)]
        results = [None, None]
        start = threading.Barrier(2)

        def work(i, sc):
            start.wait()
            results[i] = sepsim.run(sc)
        threads = [threading.Thread(target=work, args=(i, sc)) for i, sc in enumerate([a, b])]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        for seq, par in zip(sequential, results):
            self.assertTrue(np.array_equal(seq.values, par.values))
            self.assertEqual(without_wall_time(seq.summary), without_wall_time(par.summary))
        self.assertFalse(np.array_equal(results[0].values[-1], results[1].values[-1]))

    def test_readme_example_abort_case(self):
        sc = sepsim.load(ABORT, set={"joints.aux_hinge.phases[0].until[0].threshold": "18 deg"})
        r = sepsim.run(sc)
        self.assertEqual(r.status, "reached_end")
        release = r.summary["release_times"][0]
        self.assertEqual(release["joint"], "aux_hinge")
        # The booster's angle of attack at the release sample is the 18 deg asked for (event
        # located to the event tolerance).
        h = r.history
        at = h.index[h["time"] == release["time_s"]][-1]
        self.assertAlmostEqual(np.degrees(h["aux.alpha"][at]), 18.0, places=6)
        self.assertIn("core.aux.clearance", r.summary["min_clearance"])


if __name__ == "__main__":
    unittest.main()
