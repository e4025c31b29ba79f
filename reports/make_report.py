#!/usr/bin/python3
"""Report of a sepsim output folder: OUTDIR/report.html with PNG figures and a GIF.

Run with Debian's Python (matplotlib, numpy; PIL for the GIF):

    /usr/bin/python3 reports/make_report.py OUTDIR [--out REPORTDIR] [--version "sepsim X"]

OUTDIR is one of
  * a run        (`sepsim run SCENARIO -o DIR`):   history.csv, summary.json, resolved.json
  * a sweep      (`sepsim sweep ... --out DIR`):   sweep.csv, run_<k>/...
  * a Monte Carlo study (`sepsim montecarlo`):     samples.csv, statistics.json
  * a calibration (`sepsim calibrate --out DIR`):  fit.json, estimates.csv, fit_<data set>.csv
  * a design study (`sepsim optimize ... --out DIR`): result.json, history.csv, nominal/, optimum/
Normally called by `sepsim report OUTDIR` (cli/report_command.cc). Exit status: 0 done,
1 the report could not be made (unreadable files), 2 bad arguments or not a sepsim folder.

Every figure carries a title, axes with units, legends, the scenario name and the tool
version. Plots include only channels that exist; what is missing is listed in the HTML.
"""
import argparse
import csv
import html
import json
import math
import os
import re
import sys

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


# --------------------------------------------------------------------------------------
# Outlines


def rot321(roll, pitch, yaw):
    """R_AB of 3-2-1 angles (yaw about z, pitch about y, roll about x), [rad]."""
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


def sphere_points(n=150):
    """Quasi-uniform points on the unit sphere (Fibonacci)."""
    k = np.arange(n) + 0.5
    phi = np.arccos(1 - 2 * k / n)
    th = math.pi * (1 + 5 ** 0.5) * k
    return np.stack([np.cos(th) * np.sin(phi), np.sin(th) * np.sin(phi), np.cos(phi)], axis=1)


def circle_points(center, axis, radius, n=48):
    axis = np.asarray(axis, float)
    axis = axis / (np.linalg.norm(axis) or 1.0)
    helper = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(axis, helper)
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    a = np.linspace(0, 2 * math.pi, n, endpoint=False)
    return np.asarray(center) + radius * (np.outer(np.cos(a), u) + np.outer(np.sin(a), v))


def euler_of(d):
    d = d or {}
    return rot321(float(d.get("roll", 0)), float(d.get("pitch", 0)), float(d.get("yaw", 0)))


def to_body(p, ref, cg):
    """Reference coordinates [STA, BL, WL] to body axes from the CG (io/SCENARIO.md)."""
    p = np.asarray(p, float)
    if not ref:
        return p
    return np.array([-(p[0] - cg[0]), p[1] - cg[1], -(p[2] - cg[2])])


def to_body_dir(d, ref):
    d = np.asarray(d, float)
    return np.array([-d[0], d[1], -d[2]]) if ref else d


def primitive_points(prim, ref, cg):
    """Surface sample points (body axes, SI) of one outline primitive."""
    s = sphere_points()
    if "capsule" in prim or "sphere" in prim:
        c = prim.get("capsule") or prim.get("sphere")
        a = to_body(c.get("from", c.get("center")), ref, cg)
        b = to_body(c.get("to", c.get("center")), ref, cg)
        r = float(c["radius"])
        return np.vstack([a + r * s, b + r * s])
    if "frustum" in prim or "cone" in prim:
        c = prim.get("frustum") or prim.get("cone")
        a, b = to_body(c["from"], ref, cg), to_body(c["to"], ref, cg)
        r0, r1 = float(c.get("radius_from", 0)), float(c.get("radius_to", 0))
        pts = [a[None, :], b[None, :]]
        if r0 > 0:
            pts.append(circle_points(a, b - a, r0))
        if r1 > 0:
            pts.append(circle_points(b, b - a, r1))
        return np.vstack(pts)
    if "ellipsoid" in prim:
        c = prim["ellipsoid"]
        R = euler_of(c.get("euler"))
        return to_body(c["center"], ref, cg) + (s * np.asarray(c["semi_axes"], float)) @ R.T
    if "box" in prim:
        c = prim["box"]
        R = euler_of(c.get("euler"))
        h = np.asarray(c["half_extents"], float)
        r = float(c.get("rounding", 0))
        corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) * (h - r)
        if r > 0:
            corners = np.vstack([cc + r * s for cc in corners])
        return to_body(c["center"], ref, cg) + corners @ R.T
    return None


def convex_hull(pts):
    """Monotone chain convex hull of 2-D points; returns the closed polygon."""
    pts = sorted(set(map(tuple, np.round(pts, 9))))
    if len(pts) < 3:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    hull = lower[:-1] + upper[:-1]
    return np.array(hull + [hull[0]])


class Outlines:
    """Per body, the outline primitives as surface samples in body axes [SI]."""

    def __init__(self, resolved):
        self.bodies = {}
        self.points = {}
        for name, b in ((resolved or {}).get("bodies") or {}).items():
            g = b.get("geometry") if isinstance(b, dict) else None
            if not g or not g.get("outline"):
                continue
            ref = g.get("coordinates") == "reference"
            cg = np.asarray(b.get("cg", [0, 0, 0]), float)
            prims = [primitive_points(p, ref, cg) for p in g["outline"]]
            self.bodies[name] = [p for p in prims if p is not None]
            self.points[name] = [(p["name"], to_body(p["position"], ref, cg))
                                 for p in g.get("clearance_points", []) + g.get("pilot_stations", [])]


def pose_at(hist, core, body, k):
    """(d_A [SI], R_AB) of body relative to core at sample k from the pair channels."""
    if body == core:
        return np.zeros(3), np.eye(3)
    pre = f"{core}.{body}."
    lf = LENGTH_FACTORS.get(hist.unit(pre + "dx"), 1.0)
    d = np.array([hist.data[pre + c][k] / lf if hist.has(pre + c) else 0.0 for c in ("dx", "dy", "dz")])
    ang = []
    for c in ("dphi", "dtheta", "dpsi"):
        v = hist.data[pre + c][k] if hist.has(pre + c) else 0.0
        ang.append(math.radians(v) if hist.unit(pre + c) in ("deg", "") else v)
    return d, rot321(*ang)


def draw_body(ax, outlines, hist, core, body, k, lf, color, alpha=1.0, fill=0.15, lw=1.2,
              label=None, points=True):
    d, R = pose_at(hist, core, body, k)
    if body in outlines.bodies:
        for i, p in enumerate(outlines.bodies[body]):
            q = (p @ R.T + d) * lf
            h = convex_hull(np.stack([q[:, 0], -q[:, 2]], axis=1))
            ax.fill(h[:, 0], h[:, 1], color=color, alpha=fill * alpha, lw=0)
            ax.plot(h[:, 0], h[:, 1], color=color, alpha=alpha, lw=lw,
                    label=(label if i == 0 else None))
        if points:
            for n, pt in outlines.points.get(body, []):
                q = (R @ pt + d) * lf
                ax.plot(q[0], -q[2], "x", color=color, alpha=alpha, ms=4)
    else:
        ax.plot(d[0] * lf, -d[2] * lf, "o", color=color, alpha=alpha, label=label)
        ax.plot(d[0] * lf, -d[2] * lf, "+", color=color, alpha=alpha, ms=10)
        axis = R @ np.array([1.0, 0, 0])
        L = 3.0 / lf if lf != 1.0 else 3.0
        ax.plot([d[0] * lf, (d[0] + L * axis[0]) * lf], [-d[2] * lf, -(d[2] + L * axis[2]) * lf],
                color=color, alpha=alpha)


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


def ax_limits(outlines, hist, core, bodies, ks, lf, margin=0.08):
    """Common x/(−z) limits of all bodies over the samples ks, with a margin."""
    xs, ys = [], []
    for k in ks:
        for b in bodies:
            d, R = pose_at(hist, core, b, k)
            pts = [p @ R.T + d for p in outlines.bodies.get(b, [])] or [d[None, :]]
            for q in pts:
                xs += [q[:, 0].min() * lf, q[:, 0].max() * lf]
                ys += [-q[:, 2].max() * lf, -q[:, 2].min() * lf]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    span = max(x1 - x0, y1 - y0, 1e-6)
    return (x0 - margin * span, x1 + margin * span), (y0 - margin * span, y1 + margin * span)


def stills_figures(page, hist, resolved, outlines, core, others, events):
    lu = hist.unit(f"{core}.{others[0]}.dx") if others else "m"
    lf = LENGTH_FACTORS.get(lu, 1.0)
    t = hist.t
    interval = nice_interval(t[-1] - t[0], 8)
    idx = sample_indices(t, interval)
    missing_outline = [b for b in [core] + others if b not in outlines.bodies]
    if missing_outline:
        page.note("No outline geometry in resolved.json for " + ", ".join(missing_outline) +
                  ": those bodies are drawn as their CG (o) and body x axis.")
    cmap = plt.get_cmap("viridis")
    colors = plt.get_cmap("tab10")
    fig, ax = plt.subplots(figsize=(9, 6))
    draw_body(ax, outlines, hist, core, core, 0, lf, "k", label=f"{core} (reference)")
    for j, b in enumerate(others):
        for n, k in enumerate(idx):
            c = cmap(n / max(1, len(idx) - 1))
            draw_body(ax, outlines, hist, core, b, k, lf, c, fill=0.08,
                      label=(f"{b} at t = {t[k]:.3g} {hist.unit('time') or 's'}"
                             if j == 0 else None), points=False)
            d, _ = pose_at(hist, core, b, k)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.set_xlabel(f"x in {core} axes [{lu}] (forward)")
    ax.set_ylabel(f"−z in {core} axes [{lu}] (up)")
    ax.legend(fontsize=7, loc="best", ncol=2)
    ax.set_title(f"Time-lapse, {core}-relative side view, every {interval:g} "
                 f"{hist.unit('time') or 's'} — {page.scenario}", fontsize=10)
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    page.save(fig, "timelapse.png",
              f"Outlines of {', '.join(others)} relative to {core} (x–z plane of {core}'s body "
              f"axes) every {interval:g} s, colour = time (like the first paper's Figures 15 and 17).")
    # Small multiples: one panel per still.
    n = len(idx)
    cols = min(4, n)
    rows = int(math.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.3 * rows + 0.6), squeeze=False)
    xl, yl = ax_limits(outlines, hist, core, [core] + others, idx, lf)
    for a in axes.flat[n:]:
        a.axis("off")
    for a, k in zip(axes.flat, idx):
        draw_body(a, outlines, hist, core, core, k, lf, "k", lw=0.8, label=core)
        for j, b in enumerate(others):
            draw_body(a, outlines, hist, core, b, k, lf, colors(j + 1), lw=0.8, label=b)
        a.set_title(f"t = {t[k]:.3g} s", fontsize=8)
        a.set_xlim(xl)
        a.set_ylim(yl)
        a.set_aspect("equal", adjustable="box")
        a.tick_params(labelsize=6)
        a.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=6, loc="best")
    for a in axes[-1, :]:
        a.set_xlabel(f"x_{core} [{lu}]", fontsize=7)
    for a in axes[:, 0]:
        a.set_ylabel(f"−z_{core} [{lu}]", fontsize=7)
    fig.suptitle(f"Separation stills ({core}-relative side view) — {page.scenario}", fontsize=10)
    fig.tight_layout(rect=(0, 0.03, 1, 0.96))
    page.save(fig, "stills.png", f"One panel per still, every {interval:g} s.")
    return idx


def make_gif(page, hist, outlines, core, others, frames=25):
    try:
        from PIL import Image
    except ImportError:
        page.miss("separation.gif: PIL (python3-pil) is not installed")
        return
    lu = hist.unit(f"{core}.{others[0]}.dx") if others else "m"
    lf = LENGTH_FACTORS.get(lu, 1.0)
    t = hist.t
    ks = sorted(set(np.linspace(0, len(t) - 1, min(frames, len(t))).round().astype(int)))
    xl, yl = ax_limits(outlines, hist, core, [core] + others, ks, lf)
    colors = plt.get_cmap("tab10")
    images = []
    for k in ks:
        fig, ax = plt.subplots(figsize=(5.5, 3.7), dpi=64)
        draw_body(ax, outlines, hist, core, core, k, lf, "k", label=core)
        for j, b in enumerate(others):
            draw_body(ax, outlines, hist, core, b, k, lf, colors(j + 1), label=b)
        ax.set_xlim(xl)
        ax.set_ylim(yl)
        ax.set_aspect("equal", adjustable="box")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
        ax.set_xlabel(f"x_{core} [{lu}]")
        ax.set_ylabel(f"−z_{core} [{lu}]")
        ax.set_title(f"{page.scenario}: t = {t[k]:.2f} s ({core}-relative)", fontsize=9)
        fig.text(0.995, 0.005, page.version, ha="right", va="bottom", fontsize=6, color="0.35")
        fig.tight_layout()
        fig.canvas.draw()
        buf = np.asarray(fig.canvas.buffer_rgba())
        images.append(Image.fromarray(buf[:, :, :3]).convert("P", palette=Image.ADAPTIVE, colors=32))
        plt.close(fig)
    duration = int(max(60, min(200, 1000.0 * (t[-1] - t[0]) / max(1, len(ks)))))
    images[0].save(os.path.join(page.outdir, "separation.gif"), save_all=True,
                   append_images=images[1:], duration=duration, loop=0, optimize=True)
    page.raw("<figure><img src='separation.gif' alt='animation'><figcaption>Animation of the "
             f"separation ({core}-relative side view), {len(ks)} frames.</figcaption></figure>")


# --------------------------------------------------------------------------------------
# Run report


def summary_table(summary):
    e = html.escape
    rows = []
    for key in ("status", "message", "final_time_s"):
        if key in summary:
            rows.append((key, summary[key]))
    for r in summary.get("release_times", []) or []:
        rows.append((f"release {r.get('joint')} → {r.get('to_type')}", f"{r.get('time_s', 0):.4g} s"))
    for ch, m in (summary.get("min_clearance") or {}).items():
        if m:
            rows.append((f"min {ch}", f"{m.get('min_m', float('nan')):.4g} m at {m.get('time_s', 0):.4g} s"))
    for j, v in (summary.get("peak_loads") or {}).items():
        for k2, p in v.items():
            if isinstance(p, dict):
                val = next((p[x] for x in p if x != "time_s"), None)
                unit = next((x for x in p if x != "time_s"), "")
                rows.append((f"{j} {k2}", f"{val:.4g} {unit} at {p.get('time_s', 0):.4g} s"
                             if isinstance(val, (int, float)) else str(p)))
    for b, v in (summary.get("peak_alpha_beta") or {}).items():
        for k2, p in v.items():
            rows.append((f"{b} {k2}", f"{p.get('deg', 0):.4g} deg at {p.get('time_s', 0):.4g} s"))
    for s, p in (summary.get("peak_pilot_acceleration") or {}).items():
        rows.append((f"pilot {s} peak |n|", f"{p.get('g', 0):.4g} g at {p.get('time_s', 0):.4g} s"))
    if "recontact" in summary:
        rc = summary["recontact"]
        rows.append(("recontact", "none" if rc is None else f"{rc.get('pair')} at {rc.get('time_s'):.4g} s"))
    for ev in summary.get("events", []) or []:
        rows.append((f"event {ev.get('name')}", f"{ev.get('time_s', 0):.6g} s"))
    out = ["<table><tr><th>figure</th><th>value (SI)</th></tr>"]
    out += [f"<tr><td style='text-align:left'>{e(str(a))}</td><td>{e(str(b))}</td></tr>" for a, b in rows]
    out.append("</table>")
    return "\n".join(out)


def run_report(src, outdir, version):
    summary = load_json(os.path.join(src, "summary.json")) if os.path.exists(
        os.path.join(src, "summary.json")) else {}
    resolved = load_json(os.path.join(src, "resolved.json")) if os.path.exists(
        os.path.join(src, "resolved.json")) else {}
    hist = History(os.path.join(src, "history.csv"))
    page = Page(outdir, scenario_name(resolved, summary, os.path.basename(os.path.abspath(src))),
                tool_version(summary, resolved, version), "run", src)
    if not summary:
        page.miss("summary.json")
    if not resolved:
        page.miss("resolved.json (no outlines, no body list)")
    bodies = body_names(resolved, hist)
    core = bodies[0] if bodies else None
    others = pair_bodies(hist, core) if core else []
    events = run_events(summary)
    joints = sorted({n.rsplit(".", 1)[0] for n in hist.names if n.endswith(".theta") and n.count(".") == 1})
    page.section("Summary")
    page.raw(summary_table(summary) if summary else "<p>No summary.json.</p>")
    page.section("Time histories")
    if others:
        who = ", ".join(others)
        time_figure(page, hist, [(f"x of the CG of {who} in {core} axes (+ forward)", [f"{core}.{b}.dx" for b in others]),
                                 (f"z of the CG of {who} in {core} axes (+ down)", [f"{core}.{b}.dz" for b in others]),
                                 (f"pitch of {who} relative to {core}", [f"{core}.{b}.dtheta" for b in others])],
                    "Relative position and pitch", "relative_position.png",
                    f"Position of each auxiliary's CG in {core}'s body axes (dx, dz) and relative pitch "
                    "(like the first paper's Figures 10, 11 and 16). Dotted: events.", events)
    else:
        page.miss("pair channels A.B.dx|dz|dtheta (a single body, or an older tool)")
    if not time_figure(page, hist, [("angle of attack", [f"{b}.alpha" for b in bodies]),
                                    ("sideslip", [f"{b}.beta" for b in bodies])],
                       "Angle of attack and sideslip", "alpha.png", "α and β per body.", events):
        page.miss("BODY.alpha channels")
    if not time_figure(page, hist, [("pitch rate q", [f"{b}.q" for b in bodies])],
                       "Pitch rate", "pitch_rate.png", "Body pitch rate q per body.", events):
        page.miss("BODY.q channels")
    if joints:
        groups = [("link loads", [f"{j}.{c}" for j in joints for c in ("t1", "t2")]),
                  ("hinge reaction, parent (core) axes",
                   [f"{j}.force_parent_{c}" for j in joints for c in ("x", "y", "z")]),
                  ("relative joint angle", [f"{j}.theta" for j in joints])]
        if not time_figure(page, hist, groups, "Link loads and hinge forces", "loads.png",
                           "Link loads t1/t2 and hinge reaction components (like Figure 16); zero "
                           "after release.", events):
            page.miss("joint load channels")
    else:
        page.miss("joint channels (no joints in this scenario)")
    clear = [n for n in hist.names if n.endswith(".clearance") or n.endswith(".plume_clearance")]
    if clear:
        time_figure(page, hist, [("clearance", [c for c in clear if c.endswith(".clearance")]),
                                 ("plume clearance", [c for c in clear if c.endswith("plume_clearance")])],
                    "Clearances", "clearance.png",
                    "Signed distances between outlines, points and plume cones (≤ 0: contact).", events)
    else:
        page.miss("clearance channels (no outlines in the scenario)")
    pilots = [n for n in hist.names if ".pilot_n" in n]
    if pilots:
        time_figure(page, hist, [("pilot specific force", pilots)], "Pilot-station acceleration",
                    "pilot.png", "Specific force at each pilot station, body axes [g].", events)
    if core and others:
        page.section("Core-relative time-lapse")
        stills_figures(page, hist, resolved, Outlines(resolved), core, others, events)
        page.section("Animation")
        make_gif(page, hist, Outlines(resolved), core, others)
    page.write()
    return page


# --------------------------------------------------------------------------------------
# Sweep report


def sweep_report(src, outdir, version):
    names, units, cols = read_csv_table(os.path.join(src, "sweep.csv"))
    resolved = load_json(os.path.join(src, "resolved.json")) if os.path.exists(
        os.path.join(src, "resolved.json")) else {}
    runs = [int(r) for r in cols.get("run", []) if isinstance(r, float) and not math.isnan(r)]
    summ0 = {}
    for k in runs:
        p = os.path.join(src, f"run_{k}", "summary.json")
        if os.path.exists(p):
            summ0 = load_json(p)
            break
    page = Page(outdir, scenario_name(resolved, summ0, os.path.basename(os.path.abspath(src))),
                tool_version(summ0, resolved, version), "sweep", src)
    varied = []
    for k in runs:
        p = os.path.join(src, f"run_{k}", "parameters.json")
        if os.path.exists(p):
            varied = list(load_json(p).get("varied", {}).keys())
            break
    vary_cols = [n for n in names if any(v.startswith(n) for v in varied)] or \
        [n for n in names[2:] if not n.startswith(("final", "events", "min_", "peak", "release"))][:2]
    page.section("Summary table")
    e = html.escape
    shown = ["run", "status"] + vary_cols + [n for n in names if n not in vary_cols and n not in (
        "run", "status") and not n.startswith("final.")][:20]
    tab = ["<table><tr>" + "".join(f"<th>{e(label(n, units.get(n, '')))}</th>" for n in shown) + "</tr>"]
    for i in range(len(cols["run"])):
        cells = []
        for n in shown:
            v = cols[n][i]
            cells.append(f"{v:.5g}" if isinstance(v, float) else str(v))
        tab.append("<tr>" + "".join(f"<td>{e(c)}</td>" for c in cells) + "</tr>")
    tab.append("</table>")
    page.raw("\n".join(tab))
    page.note(f"{len(runs)} runs; the full table (all final values) is sweep.csv. Varied: "
              + ", ".join(vary_cols))
    # Overlaid time histories.
    hists = {}
    for k in runs:
        p = os.path.join(src, f"run_{k}", "history.csv")
        if os.path.exists(p):
            hists[k] = History(p)
        else:
            page.miss(f"run_{k}/history.csv")
    if not hists:
        page.write()
        return page

    def run_label(i, k):
        return ", ".join(f"{n} = {cols[n][i]:.4g}" + (f" {units[n]}" if units.get(n) else "")
                         for n in vary_cols if isinstance(cols[n][i], float)) or f"run {k}"

    first = next(iter(hists.values()))
    bodies = body_names(resolved, first)
    core = bodies[0] if bodies else None
    others = pair_bodies(first, core) if core else []
    page.section("Overlaid trajectories per varied value")
    cmap = plt.get_cmap("viridis")
    if others:
        b = others[0]
        fig, ax = plt.subplots(figsize=(8, 5.5))
        lu = first.unit(f"{core}.{b}.dx")
        for n, (i, k) in enumerate((i, k) for i, k in enumerate(runs) if k in hists):
            h = hists[k]
            if h.has(f"{core}.{b}.dx") and h.has(f"{core}.{b}.dz"):
                c = cmap(n / max(1, len(hists) - 1))
                ax.plot(h.data[f"{core}.{b}.dx"], -h.data[f"{core}.{b}.dz"], color=c, label=run_label(i, k))
                ticks = sample_indices(h.t, nice_interval(h.t[-1] - h.t[0], 6))
                ax.plot(h.data[f"{core}.{b}.dx"][ticks], -h.data[f"{core}.{b}.dz"][ticks], "o", color=c, ms=3)
        ax.set_xlabel(f"x of {b}'s CG in {core} axes [{lu}]")
        ax.set_ylabel(f"−z of {b}'s CG in {core} axes [{lu}] (up)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax.set_title(f"{b} trajectory relative to {core}, per run — {page.scenario}", fontsize=10)
        fig.tight_layout(rect=(0, 0.02, 1, 1))
        page.save(fig, "sweep_trajectories.png",
                  f"Path of {b}'s CG in {core}'s axes for each value (like the first paper's Figure 14); "
                  "dots at equal time intervals.")
    else:
        page.miss("pair channels A.B.dx|dz for the trajectory overlay")
    # Overlaid channels against time.
    candidates = []
    if others:
        candidates += [(f"{core}→{others[0]} relative pitch", f"{core}.{others[0]}.dtheta")]
    candidates += [(f"{b} angle of attack", f"{b}.alpha") for b in bodies[:2]]
    candidates += [("clearance " + n, n) for n in first.names if n.endswith(".clearance")][:2]
    candidates = [c for c in candidates if c[1] in first.data]
    if candidates:
        fig, axes = plt.subplots(len(candidates), 1, figsize=(8, 2.3 * len(candidates) + 0.8),
                                 sharex=True, squeeze=False)
        for ax, (title, ch) in zip(axes[:, 0], candidates):
            for n, (i, k) in enumerate((i, k) for i, k in enumerate(runs) if k in hists):
                h = hists[k]
                if h.has(ch):
                    ax.plot(h.t, h.data[ch], color=cmap(n / max(1, len(hists) - 1)), label=run_label(i, k))
            ax.set_ylabel(label(ch, first.unit(ch)), fontsize=8)
            ax.set_title(title, fontsize=9)
            ax.grid(alpha=0.3)
        axes[0, 0].legend(fontsize=6)
        axes[-1, 0].set_xlabel(f"time [{first.unit('time') or 's'}]")
        fig.suptitle(f"Time histories per run — {page.scenario}", fontsize=11)
        fig.tight_layout(rect=(0, 0.02, 1, 0.97))
        page.save(fig, "sweep_histories.png", "Selected channels of every run, colour = run.")
    # Summary figures against the varied value.
    def spread(n):
        v = [x for x in cols[n] if isinstance(x, float) and math.isfinite(x)]
        return len(v) > 1 and max(v) > min(v)

    figs = [n for n in names if n.startswith(("min_clearance", "peak", "events.", "recontact"))
            and (n.startswith("events.") or not n.endswith(".time_s")) and spread(n)][:6]
    if vary_cols and figs:
        x = np.array([v if isinstance(v, float) else np.nan for v in cols[vary_cols[0]]])
        fig, axes = plt.subplots(len(figs), 1, figsize=(7, 2.0 * len(figs) + 0.8), sharex=True, squeeze=False)
        for ax, f in zip(axes[:, 0], figs):
            y = np.array([v if isinstance(v, float) else np.nan for v in cols[f]])
            ax.plot(x, y, "o-", label=f)
            ax.set_ylabel(label(f, units.get(f, "")), fontsize=7)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=6)
        axes[-1, 0].set_xlabel(label(vary_cols[0], units.get(vary_cols[0], "")))
        fig.suptitle(f"Summary figures against {vary_cols[0]} — {page.scenario}", fontsize=10)
        fig.tight_layout(rect=(0, 0.02, 1, 0.97))
        page.save(fig, "sweep_figures.png", "Summary figures of each run against the first varied input.")
    page.write()
    return page


# --------------------------------------------------------------------------------------
# Monte Carlo report


def montecarlo_report(src, outdir, version):
    stats = load_json(os.path.join(src, "statistics.json"))
    names, units, cols = read_csv_table(os.path.join(src, "samples.csv"))
    page = Page(outdir, stats.get("scenario") or os.path.basename(os.path.abspath(src)),
                tool_version(stats, {}, version), "Monte Carlo", src)
    figs = stats.get("figures", {})
    inputs = list(stats.get("inputs", {}).keys())

    def prio(f):
        s = figs[f]
        return (0 if "clearance" in f else 1 if f.startswith(("events.", "peak", "recontact")) else 2,
                -(s.get("sigma") or 0) / (abs(s.get("mean") or 0) + 1e-30))

    chosen = [f for f in sorted(figs, key=prio) if (figs[f].get("sigma") or 0) > 0][:6]
    page.section("Statistics")
    e = html.escape
    rows = ["<table><tr><th>figure</th><th>count</th><th>mean</th><th>σ</th><th>min</th><th>p50</th>"
            "<th>max</th></tr>"]
    for f in sorted(figs, key=prio)[:20]:
        s = figs[f]
        vals = [s.get("count"), s.get("mean"), s.get("sigma"), s.get("min"),
                (s.get("percentiles") or {}).get("p50"), s.get("max")]
        rows.append(f"<tr><td style='text-align:left'>{e(f)}</td>" +
                    "".join(f"<td>{v:.5g}</td>" if isinstance(v, (int, float)) else "<td>–</td>" for v in vals)
                    + "</tr>")
    rows.append("</table>")
    page.raw("\n".join(rows))
    for name, p in (stats.get("probabilities") or {}).items():
        page.note(f"P({name}) = {p.get('estimate')} ({p.get('events')}/{p.get('trials')}), "
                  f"95 % Wilson {p.get('wilson_95')}: {p.get('condition', '')}")
    page.note(f"{stats.get('samples')} samples, {stats.get('ok')} ok, {stats.get('failed')} failed; "
              f"seed {stats.get('seed')}; study {stats.get('study')}.")

    def column(n):
        key = n if n in cols else re.sub(r"\s*\{.*\}$", "", n)
        return np.array([v if isinstance(v, float) else np.nan for v in cols.get(key, [])])

    page.section("Histograms")
    if chosen:
        ncol = 2
        nrow = int(math.ceil(len(chosen) / ncol))
        fig, axes = plt.subplots(nrow, ncol, figsize=(9, 2.8 * nrow + 0.6), squeeze=False)
        for a in axes.flat[len(chosen):]:
            a.axis("off")
        for a, f in zip(axes.flat, chosen):
            x = column(f)
            x = x[np.isfinite(x)]
            a.hist(x, bins=min(40, max(5, int(len(x) ** 0.5))), color="C0", alpha=0.8, label=f"{len(x)} samples")
            a.axvline(figs[f]["mean"], color="k", ls="--", label="mean")
            u = re.search(r"\{(.*)\}", f)
            a.set_xlabel(f if u else (f + " [SI]"), fontsize=7)
            a.set_ylabel("samples", fontsize=7)
            a.legend(fontsize=6)
            a.tick_params(labelsize=6)
        fig.suptitle(f"Distributions of the figures — {page.scenario}", fontsize=10)
        fig.tight_layout(rect=(0, 0.02, 1, 0.96))
        page.save(fig, "mc_histograms.png", "Histogram of each varying figure over the samples.")
    else:
        page.miss("figures with a spread (statistics.json figures)")
    page.section("Sensitivity")
    target = next((f for f in chosen if "clearance" in f), chosen[0] if chosen else None)
    if target and figs[target].get("spearman"):
        if "clearance" not in target:
            page.note("No clearance figure in this study: the scatter uses " + target + ".")
        sp = figs[target]["spearman"]
        top = sorted((k for k in sp if isinstance(sp[k], (int, float))), key=lambda k: -abs(sp[k]))[:3]
        fig, axes = plt.subplots(1, len(top), figsize=(3.3 * len(top), 3.4), squeeze=False)
        y = column(target)
        for a, inp in zip(axes[0], top):
            a.plot(column(inp), y, ".", ms=3, label=f"Spearman ρ = {sp[inp]:.3f}")
            a.set_xlabel(inp + " [SI]", fontsize=7)
            a.set_ylabel(target if "{" in target else target + " [SI]", fontsize=7)
            a.legend(fontsize=6)
            a.tick_params(labelsize=6)
            a.grid(alpha=0.3)
        fig.suptitle(f"{target} against the most influential inputs — {page.scenario}", fontsize=9)
        fig.tight_layout(rect=(0, 0.02, 1, 0.93))
        page.save(fig, "mc_scatter.png", "Scatter of the figure against the three inputs of largest |Spearman ρ|.")
    else:
        page.miss("Spearman coefficients in statistics.json")
    page.section("Convergence")
    conv = (stats.get("convergence") or {}).get("figures") or {}
    cf = [f for f in chosen if f in conv][:4]
    if cf:
        fig, axes = plt.subplots(len(cf), 1, figsize=(7, 2.2 * len(cf) + 0.8), sharex=True, squeeze=False)
        for a, f in zip(axes[:, 0], cf):
            c = conv[f]
            n, m, s = (np.array(c[k], float) for k in ("count", "mean", "sigma"))
            a.plot(n, m, "o-", ms=3, label="running mean")
            a.fill_between(n, m - 1.96 * s / np.sqrt(n), m + 1.96 * s / np.sqrt(n), alpha=0.3,
                           label="± 1.96 σ/√N")
            a.set_xscale("log")
            a.set_ylabel(f if "{" in f else f + " [SI]", fontsize=7)
            a.legend(fontsize=6)
            a.grid(alpha=0.3)
        axes[-1, 0].set_xlabel("samples N")
        fig.suptitle(f"Running estimates — {page.scenario}", fontsize=10)
        fig.tight_layout(rect=(0, 0.02, 1, 0.96))
        page.save(fig, "mc_convergence.png", "Running mean of each figure with its 95 % band of the mean.")
    probs = (stats.get("convergence") or {}).get("probabilities") or {}
    if probs:
        fig, ax = plt.subplots(figsize=(7, 3.5))
        for name, c in probs.items():
            ax.plot(c["count"], c["estimate"], "o-", ms=3, label=name)
        ax.set_xscale("log")
        ax.set_xlabel("samples N")
        ax.set_ylabel("probability estimate [–]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax.set_title(f"Running probability estimates — {page.scenario}", fontsize=10)
        fig.tight_layout(rect=(0, 0.02, 1, 1))
        page.save(fig, "mc_probabilities.png", "Running estimate of each probability.")
    page.write()
    return page


def calibrate_report(src, outdir, version):
    """`sepsim calibrate --out DIR`: fit.json, estimates.csv, covariance.csv (when the
    problem is identifiable) and fit_<data set>.csv (optimize/STUDY.md)."""
    fit = load_json(os.path.join(src, "fit.json"))
    _, _, est = read_csv_table_commented(os.path.join(src, "estimates.csv"))
    page = Page(outdir, fit.get("name") or os.path.basename(os.path.abspath(src)),
                tool_version(fit, {}, version), "calibration", src)
    e = html.escape
    page.section("Estimates")
    paths = [str(p) for p in est.get("path", [])]
    rows = ["<table><tr><th>unknown</th><th>initial</th><th>estimate</th><th>σ</th>"
            "<th>(estimate − initial)/σ</th><th>at bound</th></tr>"]
    for k, p in enumerate(paths):
        ini, val, sig = (est[c][k] for c in ("initial", "estimate", "sigma"))
        z = (val - ini) / sig if isinstance(sig, float) and sig > 0 else float("nan")
        rows.append(f"<tr><td style='text-align:left'>{e(p)}</td><td>{ini:.6g}</td><td>{val:.8g}</td>"
                    f"<td>{sig:.3g}</td><td>{z:.2f}</td><td>{'yes' if est['at_bound'][k] else ''}</td></tr>")
    rows.append("</table>")
    page.raw("\n".join(rows))
    page.note(f"χ² {fit.get('chi2_initial', float('nan')):.6g} → {fit.get('chi2', float('nan')):.6g}, "
              f"dof {fit.get('dof')}, χ²/dof {fit.get('chi2_per_dof')}; {fit.get('iterations')} iterations "
              f"({'converged' if fit.get('converged') else 'NOT converged'}: {fit.get('termination', '')}); "
              f"{fit.get('simulations')} double simulations + {fit.get('jet_passes')} Jet passes, "
              f"{fit.get('total_time_s', float('nan')):.3g} s. Values in SI units (angles rad).")
    for m in fit.get("unidentifiable") or []:
        page.note("NOT IDENTIFIABLE: " + m)
    if fit.get("covariance_message"):
        page.note(fit["covariance_message"])
    sigma = {(c["data_set"], c["channel"]): c for c in fit.get("channels", [])}
    page.section("Data vs model")
    datasets = []
    for name in fit.get("fit_files") or sorted(f for f in os.listdir(src) if f.startswith("fit_") and f.endswith(".csv")):
        path = os.path.join(src, name)
        if not os.path.exists(path):
            page.miss(f"{name} (named in fit.json)")
            continue
        names, units, cols = read_csv_table_commented(path)
        ds = name[len("fit_"):-len(".csv")]
        channels = [n[:-len(" measured")] for n in names if n.endswith(" measured")]
        captive = "time" in cols
        x = np.array(cols["time"] if captive else range(len(cols[names[0]])), float)
        datasets.append((ds, channels, captive, x, cols, units))
    if not datasets:
        page.miss("fit_<data set>.csv (model values before and after; written by sepsim calibrate)")

    def scaled(ch, unit, v):
        v = np.array(v, float)
        if unit == "rad":
            return v * 180.0 / math.pi, "deg"
        return v, unit or "-"

    events = {k: [(ev.get("name", "event"), float(ev["time_s"])) for ev in v
                  if isinstance(ev, dict) and isinstance(ev.get("time_s"), (int, float))]
              for k, v in (fit.get("events_at_estimate") or {}).items()}
    for ds, channels, captive, x, cols, units in datasets:
        n = len(channels)
        ncol = 2 if n > 1 else 1
        nrow = int(math.ceil(n / ncol))
        fig, axes = plt.subplots(nrow, ncol, figsize=(9, 2.4 * nrow + 0.8), squeeze=False, sharex=True)
        for a in axes.flat[n:]:
            a.axis("off")
        for a, ch in zip(axes.flat, channels):
            u = units.get(ch + " measured", "")
            m, du = scaled(ch, u, cols[ch + " measured"])
            i0, _ = scaled(ch, u, cols[ch + " initial"])
            i1, _ = scaled(ch, u, cols[ch + " fitted"])
            a.plot(x, m, ".", ms=3, color="k", label="measured")
            a.plot(x, i0, "--", color="C3", lw=1, label="model, initial")
            a.plot(x, i1, "-", color="C0", lw=1.2, label="model, estimate")
            if captive:
                mark_events(a, events.get(ds, []))
            a.set_ylabel(f"{ch} [{du}]", fontsize=7)
            a.tick_params(labelsize=6)
            a.grid(alpha=0.3)
            a.legend(fontsize=6)
        for a in axes[-1]:
            a.set_xlabel("time [s]" if captive else "traverse point", fontsize=7)
        fig.suptitle(f"{ds}: data vs model before and after — {page.scenario}", fontsize=10)
        fig.tight_layout(rect=(0, 0.02, 1, 0.96))
        page.save(fig, f"calibrate_{ds}_fit.png",
                  f"Data set {ds}: measured values (dots), the model at the initial unknowns (dashed) and "
                  "at the estimate (solid); dotted verticals: the events of the run at the estimate "
                  "(releases).")
    page.section("Residuals")
    for ds, channels, captive, x, cols, units in datasets:
        n = len(channels)
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), squeeze=False)
        for k, (what, title) in enumerate((("initial", "at the initial unknowns"), ("fitted", "at the estimate"))):
            a = axes[0, k]
            for c, ch in enumerate(channels):
                sg = sigma.get((ds, ch), {}).get("sigma") or 1.0
                r = (np.array(cols[ch + " measured"], float) - np.array(cols[ch + " " + what], float)) / sg
                rms = float(np.sqrt(np.mean(r ** 2))) if len(r) else float("nan")
                a.plot(x, r, ".-" if captive else ".", ms=2.5, lw=0.6, color=f"C{c % 10}",
                       label=f"{ch} (RMS {rms:.3g} σ)")
            if what == "fitted":
                a.axhspan(-2, 2, color="0.85", zorder=0, label="±2 σ")
            if captive:
                mark_events(a, events.get(ds, []))
            a.set_title(title, fontsize=8)
            a.set_xlabel("time [s]" if captive else "traverse point", fontsize=7)
            a.set_ylabel("(measured − model)/σ [–]", fontsize=7)
            a.tick_params(labelsize=6)
            a.grid(alpha=0.3)
            a.legend(fontsize=5.5, ncol=2)
        fig.suptitle(f"{ds}: normalized residuals — {page.scenario}", fontsize=10)
        fig.tight_layout(rect=(0, 0.02, 1, 0.94))
        page.save(fig, f"calibrate_{ds}_residuals.png",
                  f"Data set {ds}: residuals in units of the declared measurement σ, before and after; "
                  "after the fit they should look like noise of RMS ≈ 1.")
    page.section("Correlation")
    cov_path = os.path.join(src, "covariance.csv")
    if os.path.exists(cov_path):
        with open(cov_path, newline="") as f:
            lines = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
        labels = lines[0]
        C = np.array([[float(v) for v in r] for r in lines[1:]], float)
        d = np.sqrt(np.diag(C))
        R = C / np.outer(d, d)
        P = len(labels)
        short = [re.sub(r"(^|:)(bodies|joints)\.", r"\1", re.sub(r"aero\.interference\.[^.]+\.", "", p))
                 for p in labels]
        big = P > 16  # many unknowns (a whole table): no numbers, no per-row labels
        fig, ax = plt.subplots(figsize=(10, 8.5) if big else (0.55 * P + 6.0, 0.55 * P + 2.2))
        im = ax.imshow(R, vmin=-1, vmax=1, cmap="RdBu_r")
        if big:
            ax.set_xlabel("unknown index (estimates.csv order)", fontsize=7)
            ax.set_ylabel("unknown index", fontsize=7)
            ax.tick_params(labelsize=6)
        else:
            for i in range(P):
                for j in range(P):
                    ax.text(j, i, f"{R[i, j]:.2f}", ha="center", va="center", fontsize=6,
                            color="w" if abs(R[i, j]) > 0.6 else "k")
            ax.set_xticks(range(P))
            ax.set_yticks(range(P))
            ax.set_xticklabels([str(k) for k in range(P)], fontsize=7)
            ax.set_yticklabels([f"{k}: {s}" for k, s in enumerate(short)], fontsize=6)
        fig.colorbar(im, ax=ax, label="correlation [–]")
        ax.set_title(f"Correlation of the estimates — {page.scenario}", fontsize=9)
        fig.tight_layout(rect=(0, 0.02, 1, 1))
        page.save(fig, "calibrate_correlation.png",
                  "Correlation matrix of the estimates (from covariance.csv): |ρ| near 1 means the data "
                  "trade those unknowns off against each other.")
    else:
        page.miss("covariance.csv (no covariance: see the identifiability notes under Estimates)")
    page.write()
    return page


# --------------------------------------------------------------------------------------
# Design optimization report (`sepsim optimize STUDY --out DIR`)


def optimize_report(src, outdir, version):
    """result.json + history.csv (every evaluation) of `sepsim optimize`, and the runs of the
    initial and the optimized design in nominal/ and optimum/ (history, summary, resolved)."""
    res = load_json(os.path.join(src, "result.json"))
    names, units, cols = read_csv_table(os.path.join(src, "history.csv"))
    runs = {}
    for k in ("nominal", "optimum"):
        d = os.path.join(src, k)
        if os.path.exists(os.path.join(d, "history.csv")):
            runs[k] = (History(os.path.join(d, "history.csv")),
                       load_json(os.path.join(d, "summary.json")) if os.path.exists(os.path.join(d, "summary.json")) else {},
                       load_json(os.path.join(d, "resolved.json")) if os.path.exists(os.path.join(d, "resolved.json")) else {})
    summ, resolved = (runs["optimum"][1], runs["optimum"][2]) if "optimum" in runs else ({}, {})
    page = Page(outdir, scenario_name(resolved, summ, os.path.basename(os.path.abspath(src))),
                tool_version(summ, resolved, version), "design optimization", src)
    e = html.escape
    obj = res.get("objective", {})
    ou = obj.get("display_unit", "")

    def disp(v, unit):
        f = {"deg": 180 / math.pi, "deg/s": 180 / math.pi, "ft": 1 / FT, "ft/s": 1 / FT, "ft/s^2": 1 / FT,
             "lbf": 1 / 4.4482216152605, "lbm": 1 / 0.45359237}.get(unit, 1.0)
        return f"{v * f:.6g} {unit if unit not in ('', 'SI') else ''}".strip() if isinstance(v, (int, float)) else str(v)

    page.section("Result")
    rows = [("status", res.get("message", "")), ("algorithm", res.get("algorithm", "")),
            ("objective", obj.get("figure", "")),
            ("initial (smooth)", disp(obj.get("initial_smooth"), ou)),
            ("optimum (smooth, as the optimizer saw it)", disp(obj.get("optimum_smooth"), ou)),
            ("optimum re-simulated (non-smoothed)", disp(obj.get("optimum_resimulated"), ou)),
            ("KS bound ln(N)/ρ", disp(obj.get("ks_bound_ln_n_over_rho"), ou)),
            ("evaluations (with gradients)", f"{res.get('evaluations')} ({res.get('gradient_evaluations')})"),
            ("double / Jet8 simulations", f"{res.get('simulations')} / {res.get('jet_passes')}"),
            ("wall time", f"{res.get('wall_time_s', 0):.3g} s")]
    out = ["<table>"] + [f"<tr><td style='text-align:left'>{e(str(a))}</td><td style='text-align:left'>{e(str(b))}</td></tr>"
                         for a, b in rows] + ["</table>"]
    out.append("<h3>Variables</h3><table><tr><th>path</th><th>initial</th><th>optimum</th><th>lower</th>"
               "<th>upper</th><th>at bound</th></tr>")
    for v in res.get("variables", []):
        u = v.get("display_unit", "")
        out.append("<tr>" + "".join(f"<td>{e(str(x))}</td>" for x in (
            v.get("path"), disp(v.get("initial"), u), disp(v.get("optimum"), u), disp(v.get("lower"), u),
            disp(v.get("upper"), u), "yes" if v.get("at_bound") else "")) + "</tr>")
    out.append("</table><h3>Constraints</h3><table><tr><th>name</th><th>figure</th><th>bound</th>"
               "<th>smooth</th><th>re-simulated</th><th>active</th><th>holds</th></tr>")
    for c in res.get("constraints", []):
        u = c.get("display_unit", "")
        out.append("<tr>" + "".join(f"<td>{e(str(x))}</td>" for x in (
            c.get("name"), c.get("figure"), c.get("sense", "") + " " + disp(c.get("bound"), u),
            disp(c.get("smooth"), u), disp(c.get("resimulated"), u), "yes" if c.get("active") else "",
            "yes" if c.get("satisfied") else "NO")) + "</tr>")
    out.append("</table>")
    page.raw("\n".join(out))

    # Convergence history.
    page.section("Convergence")
    ev = np.array(cols.get("evaluation", []), dtype=float)
    if len(ev):
        o = np.array(cols["objective"], dtype=float)
        vio = np.array(cols["max_violation"], dtype=float)
        best = np.array(cols.get("best_feasible", [math.nan] * len(ev)), dtype=float)
        grad = np.array(cols.get("gradient", [0] * len(ev)), dtype=float) > 0
        ohu = units.get("objective", ou)
        fig, axes = plt.subplots(2, 1, figsize=(8, 5.6), sharex=True)
        axes[0].plot(ev, o, ".-", color="C0", lw=0.8, label="objective (smooth)")
        axes[0].plot(ev[grad], o[grad], "o", mfc="none", color="C0", ms=6, label="with gradient")
        axes[0].plot(ev, best, "-", color="C2", lw=1.5, label="best feasible so far")
        axes[0].set_ylabel(label("objective", ohu))
        axes[0].set_title(obj.get("figure", "objective"), fontsize=9)
        axes[1].semilogy(ev, np.maximum(vio, 1e-16), ".-", color="C3", lw=0.8)
        axes[1].set_ylabel("max scaled violation [-]")
        axes[1].set_title("constraint violation (≤ 1e-16 drawn at 1e-16: feasible)", fontsize=9)
        axes[1].set_xlabel("evaluation")
        phases = cols.get("phase", [])
        for k in range(1, len(ev)):
            if phases[k] != phases[k - 1]:
                for ax in axes:
                    ax.axvline(ev[k] - 0.5, color="0.5", ls=":", lw=1)
        for ax in axes:
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=7)
        fig.suptitle(f"Convergence — {page.scenario}", fontsize=11)
        fig.tight_layout(rect=(0, 0.02, 1, 0.97))
        page.save(fig, "design_convergence.png",
                  "Objective and largest scaled constraint violation at every evaluation; dotted: a "
                  "new optimizer run (multistart start, phase 1).")
        vars_ = [v for v in res.get("variables", []) if any(n == v.get("path") for n in names)]
        if vars_:
            fig, ax = plt.subplots(figsize=(8, 3.6))
            for v in vars_:
                x = np.array(cols[v["path"]], dtype=float)
                f = {"deg": 180 / math.pi, "deg/s": 180 / math.pi, "ft": 1 / FT, "ft/s": 1 / FT,
                     "ft/s^2": 1 / FT, "lbf": 1 / 4.4482216152605}.get(v.get("display_unit", ""), 1.0)
                lo, hi = v["lower"] * f, v["upper"] * f
                ax.plot(ev, (x - lo) / (hi - lo), ".-", lw=0.8, label=v["path"])
            ax.set_ylim(-0.05, 1.05)
            ax.set_xlabel("evaluation")
            ax.set_ylabel("(x − lower) / (upper − lower)")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=6, loc="center left", bbox_to_anchor=(1.0, 0.5))
            ax.set_title(f"Design variables, scaled to their bounds — {page.scenario}", fontsize=10)
            fig.tight_layout(rect=(0, 0.02, 1, 1))
            page.save(fig, "design_variables.png", "Each design variable at every evaluation, 0 = lower bound, 1 = upper.")
    else:
        page.miss("history.csv rows (no evaluation)")

    # Nominal vs optimized.
    if len(runs) == 2:
        page.section("Initial vs optimized design")
        hn, ho = runs["nominal"][0], runs["optimum"][0]
        bodies = body_names(runs["optimum"][2], ho)
        clear = [n for n in ho.names if n.endswith(".clearance") or n.endswith(".plume_clearance")]
        alphas = [f"{b}.alpha" for b in bodies if ho.has(f"{b}.alpha")]
        joints = sorted({n.rsplit(".", 1)[0] for n in ho.names if n.endswith(".t1") and n.count(".") == 1})
        groups = []
        if [c for c in clear if c.endswith(".clearance")]:
            groups.append(("clearance", [c for c in clear if c.endswith(".clearance")]))
        if [c for c in clear if c.endswith(".plume_clearance")]:
            groups.append(("plume clearance", [c for c in clear if c.endswith(".plume_clearance")]))
        if alphas:
            groups.append(("angle of attack", alphas))
        if joints:
            groups.append(("link loads", [f"{j}.{c}" for j in joints for c in ("t1", "t2") if ho.has(f"{j}.{c}")]))
        bounds = {}
        for c in res.get("constraints", []):
            ch = str(c.get("figure", "")).split(" ")[-1]
            bounds.setdefault(ch, []).append((c.get("bound"), c.get("display_unit", "")))
        if groups:
            fig, axes = plt.subplots(len(groups), 1, figsize=(8, 2.8 * len(groups) + 0.8), sharex=True, squeeze=False)
            for ax, (g, chans) in zip(axes[:, 0], groups):
                for i, c in enumerate(chans):
                    col = f"C{i % 10}"
                    if hn.has(c):
                        ax.plot(hn.t, hn.data[c], ls="--", lw=1, color=col)
                    ax.plot(ho.t, ho.data[c], lw=1.4, color=col, label=label(c, ho.unit(c)))
                    for b, u in bounds.get(c, []):
                        if isinstance(b, (int, float)) and u == "deg" and ho.unit(c) == "deg":
                            ax.axhline(b * 180 / math.pi, color=col, ls=":", lw=1)
                ax.set_title(f"{g} — dashed: initial design, solid: optimized; dotted: constraint bounds", fontsize=9)
                ax.grid(alpha=0.3)
                ax.legend(fontsize=6, loc="best")
            axes[-1, 0].set_xlabel(f"time [{ho.unit('time') or 's'}]")
            fig.suptitle(f"Initial vs optimized — {page.scenario}", fontsize=11)
            fig.tight_layout(rect=(0, 0.02, 1, 0.97))
            page.save(fig, "design_comparison.png",
                      "Time histories of the initial (dashed) and the optimized (solid) design: clearances, "
                      "angle of attack with the α bounds of the constraints, link loads.")
        core = bodies[0] if bodies else None
        others = pair_bodies(ho, core) if core else []
        if core and others:
            page.section("Optimized design: core-relative time-lapse")
            stills_figures(page, ho, runs["optimum"][2], Outlines(runs["optimum"][2]), core, others,
                           run_events(runs["optimum"][1]))
    else:
        page.miss("nominal/ and optimum/ run folders (outputs of an older sepsim optimize): no comparison")
    page.write()
    return page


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


def detect(src):
    if os.path.exists(os.path.join(src, "fit.json")) and os.path.exists(os.path.join(src, "estimates.csv")):
        return "calibrate"
    if os.path.exists(os.path.join(src, "result.json")) and os.path.exists(os.path.join(src, "history.csv")):
        return "optimize"
    if os.path.exists(os.path.join(src, "sweep.csv")):
        return "sweep"
    if os.path.exists(os.path.join(src, "statistics.json")) and os.path.exists(os.path.join(src, "samples.csv")):
        return "montecarlo"
    if os.path.exists(os.path.join(src, "history.csv")):
        return "run"
    return None


def main(argv):
    ap = argparse.ArgumentParser(description="HTML report of a sepsim run, sweep or Monte Carlo folder")
    ap.add_argument("outdir", help="folder written by sepsim run / sweep / montecarlo")
    ap.add_argument("--out", help="report folder (default: OUTDIR/report)")
    ap.add_argument("--version", default="", help="tool version when the outputs do not say it")
    ap.add_argument("--kind", choices=["run", "sweep", "montecarlo", "optimize", "calibrate"], help="override detection")
    args = ap.parse_args(argv)
    src = args.outdir
    if not os.path.isdir(src):
        print(f"sepsim report: '{src}' is not a folder", file=sys.stderr)
        return 2
    kind = args.kind or detect(src)
    if kind is None:
        print(f"sepsim report: '{src}' has none of history.csv (run), sweep.csv (sweep), "
              "samples.csv + statistics.json (Monte Carlo), fit.json + estimates.csv (calibration)",
              file=sys.stderr)
        return 2
    out = args.out or os.path.join(src, "report")
    os.makedirs(out, exist_ok=True)
    for f in os.listdir(out):  # a stale figure must not survive into a new report
        if f.endswith((".png", ".gif")) or f == "report.html":
            os.remove(os.path.join(out, f))
    try:
        page = {"run": run_report, "sweep": sweep_report, "montecarlo": montecarlo_report,
                "optimize": optimize_report, "calibrate": calibrate_report}[kind](
            src, out, args.version)
    except (ReportError, OSError, ValueError, KeyError) as e:
        print(f"sepsim report: {src}: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    n = len([f for f in os.listdir(out) if f.endswith(".png")])
    print(f"{kind} report: {os.path.join(out, 'report.html')} ({n} figures)")
    for m in page.missing:
        print(f"  not shown: {m}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
