"""sepsim.gradient (Jet8 passes of the gradient driver) against central differences of
sepsim.run, and against the analytic release time of a hinge in vacuum."""
import math
import os
import unittest

import sepsim
from support import ABORT, HINGE, SOURCE

RELEASE = "events.aux_hinge.phase0.angle.time_s"
ABORT_RELEASE = "events.aux_hinge.phase0.channel.time_s"  # released on aux.alpha
THRESHOLD = "joints.aux_hinge.phases[0].until[0].threshold"
DAVEML = {"aero_source": "daveml"}


def central(scenario_file, figure, key, value, unit, h, extra=None):
    """d figure / d input by central differences of two sepsim.run calls that set the
    input through the scenario key (value and step in `unit`)."""
    def at(v):
        s = dict(extra or {})
        s[key] = f"{v!r} {unit}"
        summary = sepsim.run(sepsim.load(scenario_file, set=s)).summary
        if figure.startswith("events."):
            name = figure[len("events."):-len(".time_s")]
            return next(e["time_s"] for e in summary["events"] if e["name"] == name)
        if figure.startswith("final."):
            return summary["final"][figure[len("final."):]]
        return summary[figure]
    return (at(value + h) - at(value - h)) / (2 * h)


class GradientTest(unittest.TestCase):
    def test_drop_in_vacuum_analytic(self):
        # A ball dropped from h0 in a vacuum under constant gravity g hits the ground (a stop
        # event) at t = sqrt(2 h0 / g) with v_down = g t: dt/dh0 = 1/(g t), dv/dh0 = 1/t, and
        # at a fixed time before the impact the altitude moves one for one with h0. A
        # scenario as a dict, as a notebook would write it.
        ball = {"mass": "1 kg", "inertia": {"xx": "1 kg*m^2", "yy": "1 kg*m^2", "zz": "1 kg*m^2"},
                "initial": {"altitude": "1000 m"}}
        drop = {"name": "drop", "stop_time": "30 s", "earth": {"shape": "flat"},
                "gravity": {"model": "constant"}, "atmosphere": {"model": "none"},
                "bodies": {"ball": ball},
                "events": [{"name": "ground", "channel": "ball.altitude", "threshold": "0 m",
                            "direction": "falling", "stop": True}],
                "integrator": {"rtol": 1e-10, "atol": 1e-10}}
        g0, h0 = 9.80665, 1000.0
        t = math.sqrt(2 * h0 / g0)
        wrt = ["bodies.ball.initial.altitude"]
        g = sepsim.gradient(sepsim.load(drop), figure=["events.ground.time_s", "final.ball.v_down {m/s}",
                                                      "final_time_s"], wrt=wrt)
        # Event located to 1e-10 s (the default tolerance); the derivatives are exact to rounding.
        self.assertAlmostEqual(g.values[0], t, places=8)
        self.assertAlmostEqual(g.frame.iloc[0, 0], 1 / (g0 * t), places=12)
        self.assertAlmostEqual(g.frame.iloc[1, 0], 1 / t, places=10)
        self.assertAlmostEqual(g.frame.iloc[2, 0], 1 / (g0 * t), places=12)  # stopped by the event
        early = sepsim.load(drop, set={"stop_time": "5 s"})
        g = sepsim.gradient(early, figure=["final.ball.altitude {m}", "final_time_s"], wrt=wrt)
        self.assertAlmostEqual(g.values[0], h0 - g0 * 25 / 2, places=8)
        self.assertAlmostEqual(g.frame.iloc[0, 0], 1.0, places=12)
        self.assertEqual(g.frame.iloc[1, 0], 0.0)  # the stop time does not move

    def test_release_time_value_is_the_summarys_to_rounding(self):
        g = sepsim.gradient(HINGE, figure=RELEASE, wrt=[THRESHOLD])
        summary = sepsim.run(HINGE).summary
        release = next(e for e in summary["events"] if e["name"] == "aux_hinge.phase0.angle")
        # The Jet run locates the event on its own dense output, whose value arithmetic takes
        # a few paths of its own: equal to ~1e-12 relative (4e-13 s measured), not to the bit.
        self.assertAlmostEqual(g.value, release["time_s"], delta=1e-11)
        self.assertEqual(g.jet_passes, 1)

    def test_against_central_differences_of_run(self):
        # Release time and final hinge angle (after the release, at the fixed stop time) with
        # respect to the initial hinge rate. The differences are of two adaptive runs (rtol
        # 1e-10): noise ~1e-10·|f|/h on top of O(h^2); 1e-6 relative is far above both.
        figures = [RELEASE, "final.aux_hinge.theta {deg}", "final.aux.pitch {deg}"]
        g = sepsim.gradient(HINGE, figure=figures, wrt=["joints.aux_hinge.theta_rate", "bodies.aux.mass"])
        rate = math.radians(20.0)
        for f in figures:
            d = central(HINGE, f, "joints.aux_hinge.theta_rate", rate, "rad/s", 1e-5)
            self.assertAlmostEqual(g.frame.loc[f, "joints.aux_hinge.theta_rate"] / d, 1.0, places=6, msg=f)
        self.assertEqual(g.frame.shape, (3, 2))

    def test_abort_case_release_time(self):
        # The README's example: release time of the abort case with respect to the release
        # angle and the auxiliary's mass, against central differences of sepsim.run.
        # The case releases when the booster's angle of attack reaches 20 deg. Flown on the
        # DAVE-ML model (needs ../shared/data); on the tables below.
        if not os.path.exists(os.path.join(SOURCE, "..", "shared", "data", "hl20", "HL20_aero.dml")):
            raise unittest.SkipTest("the HL-20 DAVE-ML model is not in ../shared/data")
        sc = sepsim.load(ABORT, set=DAVEML)
        g = sepsim.gradient(sc, figure=ABORT_RELEASE, wrt=[THRESHOLD, "bodies.aux.mass"])
        d_angle = central(ABORT, ABORT_RELEASE, THRESHOLD, 20.0, "deg", 1e-3, DAVEML)
        self.assertAlmostEqual(g.gradient[THRESHOLD] * math.pi / 180.0 / d_angle, 1.0, places=4)
        mass = sepsim.load(ABORT, set=DAVEML).parameters()["bodies.aux.mass"]
        # Step 1e-3 of the mass: at the case's rtol 1e-9 a smaller one is noise (1e-5: 0.3 %
        # off); the Jet gives the derivative of the discrete solution, which moves by 1e-4
        # relative between rtol 1e-9 and 1e-12 (measured): 1e-3 is that with margin.
        d_mass = central(ABORT, ABORT_RELEASE, "bodies.aux.mass", mass, "kg", mass * 1e-3, DAVEML)
        self.assertAlmostEqual(g.gradient["bodies.aux.mass"] / d_mass, 1.0, places=3)

    def test_abort_case_release_time_on_the_tables(self):
        # The same on the exported tables the case flies by default. Their piecewise-linear
        # cells make the run sensitive at its integration error (a 1e-15 change of a mass
        # moves the final alpha by 1.7e-7 relative), so the Jet run may take other
        # accept/reject decisions than the double run: the driver's value check allows 1e3
        # rtol. Central differences: the angle step 0.01 deg agrees to 1e-7 (measured), the
        # mass step 1e-3 to 4e-4 (measured; the cells' kinks inside the step): 1e-5 and 2e-3.
        g = sepsim.gradient(ABORT, figure=ABORT_RELEASE, wrt=[THRESHOLD, "bodies.aux.mass"])
        d_angle = central(ABORT, ABORT_RELEASE, THRESHOLD, 20.0, "deg", 1e-2)
        self.assertAlmostEqual(g.gradient[THRESHOLD] * math.pi / 180.0 / d_angle, 1.0, delta=1e-5)
        mass = sepsim.load(ABORT).parameters()["bodies.aux.mass"]
        d_mass = central(ABORT, ABORT_RELEASE, "bodies.aux.mass", mass, "kg", mass * 1e-3)
        self.assertAlmostEqual(g.gradient["bodies.aux.mass"] / d_mass, 1.0, delta=2e-3)

    def test_scenario_key_release_angle(self):
        # wrt takes the joint shorthand's key as --set does: the simple hinge is written
        # `type: revolute, release_angle: 20 deg`, whose parameter is the first phase's
        # threshold; the gradient is reported under the key as given.
        by_key = sepsim.gradient(HINGE, figure=RELEASE, wrt=["joints.aux_hinge.release_angle", "bodies.aux.mass"])
        by_path = sepsim.gradient(HINGE, figure=RELEASE, wrt=[THRESHOLD, "bodies.aux.mass"])
        self.assertEqual(list(by_key.gradient.index), ["joints.aux_hinge.release_angle", "bodies.aux.mass"])
        self.assertEqual(by_key.gradient.iloc[0], by_path.gradient.iloc[0])
        self.assertEqual(by_key.gradient.iloc[1], by_path.gradient.iloc[1])
        self.assertNotEqual(by_key.gradient.iloc[0], 0.0)
        with self.assertRaises(ValueError):  # both names for one input
            sepsim.gradient(HINGE, figure=RELEASE, wrt=["joints.aux_hinge.release_angle", THRESHOLD])

    def test_unknown_figure_and_path_raise(self):
        with self.assertRaises(sepsim.InputError) as c:
            sepsim.gradient(HINGE, figure="final.aux_hinge.thet {deg}", wrt=[THRESHOLD])
        self.assertIn("did you mean 'final.aux_hinge.theta {deg}'", str(c.exception))
        with self.assertRaises(sepsim.InputError) as c:
            sepsim.gradient(HINGE, figure=RELEASE, wrt=["bodies.aux.mas"])
        self.assertIn("bodies.aux.mass", str(c.exception))


if __name__ == "__main__":
    unittest.main()
