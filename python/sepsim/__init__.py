"""sepsim from Python: scenarios, runs, gradients and studies.

    import sepsim
    sc = sepsim.load("problems/abort_mach1p63.yaml",
                     set={"joints.aux_hinge.phases[0].until[0].threshold": "18 deg"})
    r = sepsim.run(sc)            # releases the GIL: runs in threads side by side
    r.history                     # pandas DataFrame (SI; units in r.history.attrs["units"])
    r.summary["min_clearance"]    # the dict summary.json holds

The functions call the same library code as the `sepsim` command: the values, the
summary and the study tables are those the command writes. Every input error the command
reports as ``file:line:column: message`` raises InputError with the same text.
"""

import json
import os
import re
import sys
import tempfile

from . import _core

__version__ = _core.__version__

__all__ = ["InputError", "Scenario", "Result", "Gradient", "MonteCarlo", "Calibration",
           "Design", "load", "run", "gradient", "montecarlo", "calibrate", "optimize"]

_LOCATION = re.compile(r"^(.*?):(\d+):(\d+): (.*)$")


class InputError(ValueError):
    """Invalid input (the command line's exit status 2). ``str(e)`` is the command line's
    text; ``e.errors`` lists each error as a dict with ``file``, ``line``, ``column``
    (1-based; None when the error has no place in a file, e.g. an override) and ``message``."""

    def __init__(self, text):
        super().__init__(text)
        self.errors = []
        for line in str(text).splitlines():
            m = _LOCATION.match(line)
            if m:
                self.errors.append({"file": m.group(1), "line": int(m.group(2)),
                                    "column": int(m.group(3)), "message": m.group(4)})
            elif line.strip():
                self.errors.append({"file": None, "line": None, "column": None, "message": line})


Scenario = _core.Scenario


def _assignments(set):
    """{"PATH": VALUE} or ["PATH=VALUE", ...] → ["PATH=VALUE", ...] (VALUE as --set takes it)."""
    if set is None:
        return []
    if isinstance(set, dict):
        out = []
        for path, value in set.items():
            if isinstance(value, bool):
                value = "true" if value else "false"
            elif isinstance(value, (list, tuple, dict)):
                value = json.dumps(value)
            out.append(f"{path}={value}")
        return out
    return [str(a) for a in set]


def load(source, set=None, base=None):
    """A scenario from a YAML file (path) or from a dict in the file's schema
    (io/SCENARIO.md). ``set`` overrides inputs by dotted path before validation, as
    ``--set``: ``{"bodies.aux.mass": "40000 kg"}``. Files a dict names are relative to
    ``base`` (default: the current folder); its errors are located in ``json.dumps(d,
    indent=2)``. Raises InputError."""
    overrides = _assignments(set)
    if isinstance(source, dict):
        name = os.path.join(os.path.abspath(base or os.getcwd()), "<scenario dict>")
        return _core.load_text(json.dumps(source, indent=2), name, overrides)
    return _core.load_file(os.fspath(source), overrides)


class Result:
    """One run. ``history``: a DataFrame over the run's recorded samples (no copy), values
    in SI with angles in radians, ``history.attrs["units"]`` per column; ``summary``: the
    dict of summary.json; ``status`` (reached_end, stopped_by_event, failed), ``message``."""

    def __init__(self, core):
        self._core = core
        self._history = None
        self._summary = None

    status = property(lambda self: self._core.status)
    message = property(lambda self: self._core.message)
    ok = property(lambda self: self._core.status != "failed")

    @property
    def values(self):
        """The samples as a read-only (rows × channels) numpy array, a view of the run's buffer."""
        return self._core.values

    @property
    def units(self):
        return dict(zip(self._core.columns, self._core.units))

    @property
    def history(self):
        if self._history is None:
            import pandas as pd
            df = pd.DataFrame(self._core.values, columns=self._core.columns, copy=False)
            df.attrs["units"] = self.units
            self._history = df
        return self._history

    @property
    def summary(self):
        if self._summary is None:
            self._summary = json.loads(self._core.summary_json)
        return self._summary

    def resolved(self):
        """resolved.json: the scenario as it ran, SI."""
        return json.loads(self._core.resolved_json)

    def history_csv(self, units=""):
        """The text of history.csv as `sepsim run` writes it (display units: "si", "us" or
        the scenario's)."""
        return self._core.history_csv(units)

    def write(self, out_dir):
        """Writes history.csv, summary.json and resolved.json into out_dir, as `sepsim run`."""
        os.makedirs(out_dir, exist_ok=True)
        with open(os.path.join(out_dir, "history.csv"), "w") as f:
            f.write(self.history_csv())
        with open(os.path.join(out_dir, "summary.json"), "w") as f:
            f.write(self._core.summary_json + "\n")
        with open(os.path.join(out_dir, "resolved.json"), "w") as f:
            f.write(self._core.resolved_json)

    def __repr__(self):
        return f"<sepsim.Result {self.status}: {len(self._core.columns)} channels>"


def run(scenario, units=""):
    """Runs a scenario (from load, or a path). The GIL is released while it runs."""
    if not isinstance(scenario, Scenario):
        scenario = load(scenario)
    return Result(_core.run(scenario, units))


class Gradient:
    """Values and derivatives of summary figures with respect to inputs (SI units).
    ``values`` (per figure), ``jacobian`` (figures × wrt), ``frame``: a DataFrame (rows:
    figures, columns: wrt); for one figure, ``value`` and ``gradient`` (a Series by path)."""

    def __init__(self, d):
        import pandas as pd
        self.figures = list(d["figures"])
        self.wrt = list(d["wrt"])
        self.values = d["values"]
        self.jacobian = d["jacobian"]
        self.jet_passes = d["jet_passes"]
        self.double_runs = d["double_runs"]
        self.frame = pd.DataFrame(self.jacobian, index=self.figures, columns=self.wrt)
        self.value = float(self.values[0]) if len(self.figures) == 1 else None
        self.gradient = self.frame.iloc[0] if len(self.figures) == 1 else None

    def __repr__(self):
        return f"<sepsim.Gradient of {self.figures} wrt {self.wrt}>\n{self.frame}"


def gradient(scenario, figure, wrt, method="jet"):
    """Derivatives of summary figures (``figure``: a name or a list, named as Monte Carlo
    studies name them: "final_time_s", "final.CHANNEL {UNIT}", "events.NAME.time_s") with
    respect to the inputs ``wrt`` (dotted paths, `sepsim params`), by Jet8 passes of the
    simulation (ceil(P/8) of them) or, with method="central", by central differences."""
    if not isinstance(scenario, Scenario):
        scenario = load(scenario)
    figures = [figure] if isinstance(figure, str) else list(figure)
    return Gradient(_core.gradient(scenario, figures, list(wrt), method))


def _progress_printer():
    """A one-line progress display: a rewritten line on a terminal, or in a notebook."""
    in_notebook = "ipykernel" in sys.modules
    stream = sys.stderr
    if not in_notebook and not (hasattr(stream, "isatty") and stream.isatty()):
        return None
    state = {"printed": False}

    def show(p):
        eta = p["eta_s"]
        eta_text = "--:--:--" if eta == float("inf") else \
            f"{int(eta) // 3600}:{int(eta) // 60 % 60:02d}:{int(eta) % 60:02d}"
        line = (f"{p['done']}/{p['total']}  {100.0 * p['done'] / max(p['total'], 1):.1f} %  "
                f"{p['rate']:.1f} samples/s  ETA {eta_text}"
                + (f"  {p['failed']} failed" if p["failed"] else ""))
        stream.write("\r" + line + ("" if in_notebook else "\x1b[K"))
        stream.flush()
        state["printed"] = True
    show.state = state
    return show


def _out_dir(out, prefix):
    return os.fspath(out) if out is not None else tempfile.mkdtemp(prefix=prefix)


class MonteCarlo:
    """A Monte Carlo study's outputs: ``samples`` (samples.csv), ``statistics``
    (statistics.csv), ``probabilities``, ``sensitivity``, ``convergence`` (their CSV views)
    as DataFrames read from the files `sepsim montecarlo` writes, ``statistics_json``, and
    ``out_dir``."""

    def __init__(self, info):
        self.info = info
        self.out_dir = info["out_dir"]
        self._frames = {}

    def _csv(self, name):
        if name not in self._frames:
            import pandas as pd
            self._frames[name] = pd.read_csv(os.path.join(self.out_dir, name + ".csv"))
        return self._frames[name]

    samples = property(lambda self: self._csv("samples"))
    statistics = property(lambda self: self._csv("statistics"))
    probabilities = property(lambda self: self._csv("probabilities"))
    sensitivity = property(lambda self: self._csv("sensitivity"))
    convergence = property(lambda self: self._csv("convergence"))

    @property
    def statistics_json(self):
        with open(os.path.join(self.out_dir, "statistics.json")) as f:
            return json.load(f)

    def __repr__(self):
        return f"<sepsim.MonteCarlo {self.info['name']}: {self.info['samples']} samples in {self.out_dir}>"


def montecarlo(study, samples=None, seed=None, threads=0, out=None, resume=False, set=None,
               progress=None):
    """Runs a Monte Carlo study file (README "Monte Carlo") as `sepsim montecarlo STUDY
    --out OUT`: the same files, byte for byte, in ``out`` (default: a new temporary folder).
    ``threads=0`` uses every core. Ctrl-C stops the study cleanly (KeyboardInterrupt): the
    finished samples stay in OUT/samples.log, and ``resume=True`` continues it.
    ``progress``: None (a progress line on a terminal or in a notebook), False, or a
    callable taking a dict (done, total, failed, elapsed_s, rate, eta_s)."""
    out_dir = _out_dir(out, "sepsim_mc_")
    show = _progress_printer() if progress is None else (progress or None)
    try:
        info = _core.montecarlo(os.fspath(study), out_dir, samples, seed, threads, resume,
                                _assignments(set), show)
    finally:
        if show is not None and getattr(show, "state", {}).get("printed"):
            sys.stderr.write("\n")
    return MonteCarlo(info)


class Calibration:
    """A calibration's outputs (`sepsim calibrate`): ``estimates`` (DataFrame of
    estimates.csv), ``covariance`` (DataFrame or None), ``fit`` (fit.json), ``report``
    (text), ``out_dir``."""

    def __init__(self, info):
        import pandas as pd
        self.out_dir = info["out_dir"]
        self.report = info["report"]
        self.tables = list(info["tables"])
        self.converged = info["converged"]
        with open(os.path.join(self.out_dir, "fit.json")) as f:
            self.fit = json.load(f)
        self.estimates = pd.read_csv(os.path.join(self.out_dir, "estimates.csv"), comment="#")
        cov = os.path.join(self.out_dir, "covariance.csv")
        self.covariance = None
        if os.path.exists(cov):  # a square table with a header of the paths
            self.covariance = pd.read_csv(cov, comment="#")
            self.covariance.index = self.covariance.columns

    def __repr__(self):
        return f"<sepsim.Calibration in {self.out_dir}>\n{self.report}"


def calibrate(study, out=None):
    """Runs a calibration study (optimize/STUDY.md) as `sepsim calibrate STUDY --out OUT`."""
    return Calibration(_core.calibrate(os.fspath(study), _out_dir(out, "sepsim_fit_")))


class Design:
    """A design optimization's outputs (`sepsim optimize`): ``result`` (result.json),
    ``history`` (DataFrame of history.csv), ``feasible``, ``message``, ``out_dir``."""

    def __init__(self, info):
        import pandas as pd
        self.out_dir = info["out_dir"]
        self.feasible = info["feasible"]
        self.message = info["message"]
        with open(os.path.join(self.out_dir, "result.json")) as f:
            self.result = json.load(f)
        self.history = pd.read_csv(os.path.join(self.out_dir, "history.csv"))

    def __repr__(self):
        return f"<sepsim.Design {'feasible' if self.feasible else 'infeasible'} in {self.out_dir}>"


def optimize(study, out=None, set=None, algorithm="", max_evaluations=0):
    """Runs a design study as `sepsim optimize STUDY --out OUT`."""
    return Design(_core.optimize(os.fspath(study), _out_dir(out, "sepsim_design_"),
                                 _assignments(set), algorithm, max_evaluations))
