"""Shared parts of the sepsim reports: reading the output files (CSV tables with `name {unit}`
headers, JSON), units, the HTML page that collects the figures, and time-history figures.

Every report kind (report_run.py, report_sweep.py, report_montecarlo.py,
report_calibration.py, report_design.py) builds a Page, adds sections, figures and notes,
and writes OUTDIR/report.html; make_report.py picks the kind.
"""
import csv
import html
import json
import math
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


FT = 0.3048


LENGTH_FACTORS = {"m": 1.0, "ft": 1.0 / FT, "km": 1e-3, "in": 1.0 / 0.0254}


DPI = 80


class ReportError(Exception):
    pass


# --------------------------------------------------------------------------------------
# Reading outputs


def read_csv_table(path):
    """Returns (names, units, columns) of a CSV whose header cells are `name {unit}`."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows:
        raise ReportError(f"{path}: empty file")
    names, units = [], []
    for cell in rows[0]:
        m = re.match(r"^(.*?)\s*\{(.*)\}\s*$", cell)
        names.append(m.group(1) if m else cell.strip())
        units.append(m.group(2) if m else "")
    columns = {}
    for i, name in enumerate(names):
        values = []
        for r in rows[1:]:
            if i >= len(r):
                values.append(math.nan)
                continue
            try:
                values.append(float(r[i]))
            except ValueError:
                values.append(r[i])
        columns[name] = values
    return names, dict(zip(names, units)), columns


def read_csv_table_commented(path):
    """(names, units, columns) like read_csv_table, for a CSV whose first lines may be '#'
    comments (the calibration outputs: provenance lines)."""
    with open(path, newline="") as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#")) if r]
    if not rows:
        raise ReportError(f"{path}: no header")
    names, units = [], []
    for cell in rows[0]:
        m = re.match(r"^(.*?)\s*\{(.*)\}\s*$", cell)
        names.append(m.group(1) if m else cell.strip())
        units.append(m.group(2) if m else "")
    columns = {n: [] for n in names}
    for r in rows[1:]:
        for i, n in enumerate(names):
            v = r[i] if i < len(r) else "nan"
            try:
                columns[n].append(float(v))
            except ValueError:
                columns[n].append(v)
    return names, dict(zip(names, units)), columns


class History:
    """history.csv of a run: numeric channels by name with their units."""

    def __init__(self, path):
        names, self.units, cols = read_csv_table(path)
        self.names = names
        self.data = {}
        for n in names:
            try:
                self.data[n] = np.array(cols[n], dtype=float)
            except (TypeError, ValueError):
                pass
        if "time" not in self.data:
            raise ReportError(f"{path}: no 'time' column")
        self.t = self.data["time"]

    def has(self, name):
        return name in self.data

    def unit(self, name):
        return self.units.get(name, "")


def load_json(path):
    with open(path) as f:
        return json.load(f)


def scenario_name(resolved, summary, fallback):
    for d in (summary, resolved):
        if isinstance(d, dict):
            for key in ("scenario", "name"):
                if isinstance(d.get(key), str) and d[key]:
                    return d[key]
    return fallback


def tool_version(summary, resolved, given):
    for d in (summary, resolved):
        if isinstance(d, dict):
            for key in ("tool", "version", "tool_version"):
                if isinstance(d.get(key), str) and d[key]:
                    return d[key]
    return given or "sepsim (version unknown)"


# --------------------------------------------------------------------------------------
# Figures: common frame


class Page:
    """Collects figures and notes for report.html."""

    def __init__(self, outdir, scenario, version, kind, source):
        self.outdir = outdir
        self.scenario = scenario
        self.version = version
        self.kind = kind
        self.source = source
        self.sections = []  # (title, [items]); item = ("fig", file, caption) | ("html", text)
        self.missing = []

    def section(self, title):
        self.sections.append((title, []))

    def note(self, text):
        self.sections[-1][1].append(("html", "<p>" + html.escape(text) + "</p>"))

    def raw(self, text):
        self.sections[-1][1].append(("html", text))

    def miss(self, text):
        self.missing.append(text)

    def save(self, fig, name, caption):
        fig.text(0.995, 0.005, f"{self.scenario} — {self.version}", ha="right", va="bottom",
                 fontsize=7, color="0.35")
        path = os.path.join(self.outdir, name)
        fig.savefig(path, dpi=DPI)
        plt.close(fig)
        self.sections[-1][1].append(("fig", name, caption))

    def write(self):
        e = html.escape
        out = ["<!DOCTYPE html>", "<html><head><meta charset='utf-8'>",
               f"<title>{e(self.scenario)} — sepsim report</title>",
               "<style>body{font-family:sans-serif;max-width:1100px;margin:auto;padding:1em}"
               "img{max-width:100%;border:1px solid #ccc}figure{margin:1em 0}"
               "table{border-collapse:collapse;font-size:85%}td,th{border:1px solid #bbb;"
               "padding:2px 6px;text-align:right}th{background:#eee}"
               ".foot{color:#666;font-size:85%}</style></head><body>",
               f"<h1>{e(self.scenario)}: {e(self.kind)} report</h1>",
               f"<p class='foot'>Scenario <b>{e(self.scenario)}</b> · tool <b>{e(self.version)}</b>"
               f" · source folder <code>{e(self.source)}</code></p>"]
        if self.missing:
            out.append("<h2>Not shown (missing in the outputs)</h2><ul>")
            out += [f"<li>{e(m)}</li>" for m in self.missing]
            out.append("</ul>")
        for title, items in self.sections:
            out.append(f"<h2>{e(title)}</h2>")
            for item in items:
                if item[0] == "fig":
                    out.append(f"<figure><img src='{e(item[1])}' alt='{e(item[2])}'>"
                               f"<figcaption>{e(item[2])}</figcaption></figure>")
                else:
                    out.append(item[1])
        out.append(f"<p class='foot'>{e(self.scenario)} — {e(self.version)} — made by "
                   "reports/make_report.py (sepsim report)</p></body></html>")
        with open(os.path.join(self.outdir, "report.html"), "w") as f:
            f.write("\n".join(out) + "\n")


def label(name, unit):
    return f"{name} [{unit}]" if unit else name


def mark_events(ax, events):
    for i, (name, t) in enumerate(events):
        ax.axvline(t, color="0.5", ls=":", lw=1, label=("events" if i == 0 else None))


def run_events(summary):
    out = []
    for ev in (summary or {}).get("events", []) or []:
        if isinstance(ev, dict) and isinstance(ev.get("time_s"), (int, float)):
            out.append((ev.get("name", "event"), float(ev["time_s"])))
    return out


def time_figure(page, hist, groups, title, name, caption, events, ylabel=None):
    """groups: list of (panel title, [channel, ...]); one panel each; channels that exist."""
    groups = [(g, [c for c in chans if hist.has(c)]) for g, chans in groups]
    groups = [(g, c) for g, c in groups if c]
    if not groups:
        return False
    fig, axes = plt.subplots(len(groups), 1, figsize=(8, 2.4 * len(groups) + 0.8), sharex=True,
                             squeeze=False)
    tu = hist.unit("time") or "s"
    for ax, (g, chans) in zip(axes[:, 0], groups):
        units = sorted({hist.unit(c) for c in chans})
        for c in chans:
            ax.plot(hist.t, hist.data[c], label=label(c, hist.unit(c)))
        mark_events(ax, events)
        short = chans[0].rsplit(".", 1)[-1] if len({c.rsplit(".", 1)[-1] for c in chans}) == 1 else "value"
        ax.set_ylabel(ylabel or (short + (f" [{', '.join(units)}]" if units and units != [''] else "")))
        ax.set_title(g, fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    axes[-1, 0].set_xlabel(f"time [{tu}]")
    fig.suptitle(f"{title} — {page.scenario}", fontsize=11)
    fig.tight_layout(rect=(0, 0.02, 1, 0.97))
    page.save(fig, name, caption)
    return True


def nice_interval(span, count=8):
    if span <= 0:
        return 1.0
    raw = span / count
    mag = 10 ** math.floor(math.log10(raw))
    for m in (1, 2, 2.5, 5, 10):
        if m * mag >= raw:
            return m * mag
    return 10 * mag


def sample_indices(t, interval):
    idx, next_t = [], t[0]
    for k, tk in enumerate(t):
        if tk >= next_t - 1e-9:
            idx.append(k)
            next_t = tk + interval
            next_t = math.ceil(round(next_t / interval, 6)) * interval
    if idx[-1] != len(t) - 1:
        idx.append(len(t) - 1)
    return idx


def body_names(resolved, hist):
    names = list(((resolved or {}).get("bodies") or {}).keys())
    if not names:
        names = sorted({n.split(".")[0] for n in hist.names if n.endswith(".alpha")})
    return names


def pair_bodies(hist, core):
    return [n[len(core) + 1:-3] for n in hist.names
            if n.startswith(core + ".") and n.endswith(".dx") and n.count(".") == 2]


# --------------------------------------------------------------------------------------
# Names of summary figures and study inputs in words, with their units

_UNIT_SUFFIX = {"m": "m", "s": "s", "deg": "deg", "N": "N", "N_m": "N·m", "g": "g"}
_QUANTITY = {"peak_abs_t1": "peak |link load t1|", "peak_abs_t2": "peak |link load t2|",
             "peak_hinge_force": "peak hinge force", "peak_hinge_moment": "peak hinge moment",
             "peak_abs_alpha": "peak |angle of attack|", "peak_abs_beta": "peak |sideslip|"}
_INPUT_UNITS = [(r"\.mass$", "kg"), (r"\.cg\[\d\]$|_point\[\d\]$|\.position\[\d\]$|\.exit\[\d\]$|\.l[12ac]$", "m"),
                (r"thrust$", "N"), (r"\.rates\.[pqr]$|theta_rate$", "rad/s"), (r"\.inertia\.", "kg·m²"),
                (r"\.velocity_ned\[\d\]$|_rate$", "m/s"), (r"\.altitude$", "m"), (r"\.roll$|\.theta$", "rad"),
                (r"\.l1dd\.values\[\d+\]$", "m/s²")]


def figure_words(name):
    """(words, unit) of a summary figure named by its path in summary.json, e.g.
    `min_clearance.upper.lower.clearance.min_m` → ("minimum clearance upper–lower", "m");
    unknown shapes keep the path, with the unit its name says (`{deg}`, `_s`) or SI."""
    m = re.match(r"^(.*?)\s*\{(.*)\}$", name)
    if m:
        base, unit = m.group(1), m.group(2)
        if base.startswith("final."):
            return f"final {base[6:]}", unit
        return base, unit
    p = name.split(".")
    last = p[-1]
    unit = None
    for suf, u in _UNIT_SUFFIX.items():
        if last == suf or last.endswith("_" + suf):
            unit = u
    time_of = last == "time_s"
    if p[0] in ("min_clearance", "min_clearance_after_release") and len(p) >= 5:
        ch, kind = p[1:-2], p[-2]
        if kind == "plume_clearance" and len(ch) == 3:
            what = f"minimum clearance of {ch[0]}'s plume {ch[1]} to {ch[2]}"
        elif len(ch) == 3:
            what = f"minimum clearance of {ch[0]}'s point {ch[1]} to {ch[2]}"
        else:
            what = "minimum clearance " + "–".join(ch)
        if p[0] == "min_clearance_after_release":
            if last == "from_s":
                return "release time for the " + what + " after release", "s"
            what += " after release"
        return (("time of the " + what) if time_of else what), ("s" if time_of else "m")
    if p[0] == "events" and len(p) >= 3 and time_of:
        return f"time of event {'.'.join(p[1:-1])}", "s"
    if name == "final_time_s":
        return "final time", "s"
    mr = re.match(r"^release_times\[(\d+)\]\.time_s$", name)
    if mr:
        return f"time of joint phase change {int(mr.group(1)) + 1} (in time order)", "s"
    if p[0] in ("peak_loads", "peak_alpha_beta") and len(p) == 4:
        q = _QUANTITY.get(p[2], p[2].replace("_", " "))
        return (f"time of {q} of {p[1]}" if time_of else f"{q} of {p[1]}"), unit or "SI"
    if p[0] == "peak_pilot_acceleration" and len(p) >= 4:
        st = ".".join(p[1:-1])
        return (f"time of peak pilot acceleration |n| at {st}" if time_of
                else f"peak pilot acceleration |n| at {st}"), unit or "SI"
    if p[0] == "recontact":
        return "recontact (1 = yes)", "–"
    return name, unit or "SI"


def figure_label(name):
    words, unit = figure_words(name)
    return f"{words} [{unit}]"


def input_label(path):
    """A study input (dotted path, SI in samples.csv) with its SI unit where the path says it."""
    for pattern, unit in _INPUT_UNITS:
        if re.search(pattern, path):
            return f"{path} [{unit}]"
    return f"{path} [SI]"
