"""Body outlines in the core's axes for the core-relative time-lapse, the stills and the
animated GIF (run and design reports), drawn from the replay's scene data
(report_replay.scene_data): the same outline primitives and poses as replay.html, so a still
and the replay at the same instant show the same scene. Outline primitives become point
clouds whose convex hulls in the core's x–z plane are drawn.
"""
import json
import math
import os

import numpy as np

from report_common import nice_interval, plt, sample_indices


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


def primitive_points(prim):
    """Surface sample points (body axes, SI) of one outline primitive of the scene data
    (report_replay.primitive_data: already in body axes from the CG)."""
    s = sphere_points()
    kind = prim.get("type")
    if kind == "capsule":
        a, b, r = np.asarray(prim["from"], float), np.asarray(prim["to"], float), float(prim["radius"])
        return np.vstack([a + r * s, b + r * s])
    if kind == "frustum":
        a, b = np.asarray(prim["from"], float), np.asarray(prim["to"], float)
        r0, r1 = float(prim.get("radius_from", 0)), float(prim.get("radius_to", 0))
        pts = [a[None, :], b[None, :]]
        if r0 > 0:
            pts.append(circle_points(a, b - a, r0))
        if r1 > 0:
            pts.append(circle_points(b, b - a, r1))
        return np.vstack(pts)
    if kind == "ellipsoid":
        R = rot321(*prim.get("euler", [0, 0, 0]))
        return np.asarray(prim["center"], float) + (s * np.asarray(prim["semi_axes"], float)) @ R.T
    if kind == "box":
        R = rot321(*prim.get("euler", [0, 0, 0]))
        h = np.asarray(prim["half_extents"], float)
        r = float(prim.get("rounding", 0))
        corners = np.array([[i, j, k] for i in (-1, 1) for j in (-1, 1) for k in (-1, 1)]) * (h - r)
        if r > 0:
            corners = np.vstack([cc + r * s for cc in corners])
        return np.asarray(prim["center"], float) + corners @ R.T
    return None


def rotation_of(q):
    """Rotation matrix of a unit quaternion [w, x, y, z]."""
    w, x, y, z = (float(v) for v in q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


class SceneView:
    """The replay's scene data (report_replay.scene_data) as the stills and the GIF draw
    it: the same outline primitives and the same per-sample poses as replay.html, seen in
    the core's axes. Lengths inside in m; `lf` converts to the run's display unit `lu`."""

    def __init__(self, scene):
        self.scene = scene
        self.t = np.asarray(scene["t"], float)
        self.core = scene["core"]
        self.lf = float(scene.get("length_factor", 1.0))
        self.lu = scene.get("length_unit", "m")
        self.names = [b["name"] for b in scene["bodies"]]
        self._by = {b["name"]: b for b in scene["bodies"]}
        self.bodies, self.points = {}, {}
        for b in scene["bodies"]:
            prims = [primitive_points(p) for p in b.get("outline") or []]
            if any(p is not None for p in prims):
                self.bodies[b["name"]] = [p for p in prims if p is not None]
            self.points[b["name"]] = [(p["name"], np.asarray(p["p"], float)) for p in b.get("points") or []]
        core = self._by[self.core]
        self._R_core = [rotation_of(self._unit(core["quaternion"][4 * k:4 * k + 4])) for k in range(len(self.t))]

    def pose(self, body, k):
        """(d [m], R) of body in the core's axes at scene sample k, from the world poses the
        page draws: d = R_W,core^T (p_body − p_core), R = R_W,core^T R_W,body."""
        if body == self.core:
            return np.zeros(3), np.eye(3)
        b, c = self._by[body], self._by[self.core]
        dp = np.asarray(b["position"][3 * k:3 * k + 3], float) - np.asarray(c["position"][3 * k:3 * k + 3], float)
        return self._R_core[k].T @ dp, self._R_core[k].T @ rotation_of(self._unit(b["quaternion"][4 * k:4 * k + 4]))

    @staticmethod
    def _unit(q):
        """The stored quaternion (6 decimals) normalised, as the page's slerp uses it."""
        q = np.asarray(q, float)
        return q / np.linalg.norm(q)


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


def draw_body(ax, view, body, k, color, alpha=1.0, fill=0.15, lw=1.2, label=None, points=True):
    d, R = view.pose(body, k)
    lf = view.lf
    if body in view.bodies:
        for i, p in enumerate(view.bodies[body]):
            q = (p @ R.T + d) * lf
            h = convex_hull(np.stack([q[:, 0], -q[:, 2]], axis=1))
            ax.fill(h[:, 0], h[:, 1], color=color, alpha=fill * alpha, lw=0)
            ax.plot(h[:, 0], h[:, 1], color=color, alpha=alpha, lw=lw,
                    label=(label if i == 0 else None))
        if points:
            for n, pt in view.points.get(body, []):
                q = (R @ pt + d) * lf
                ax.plot(q[0], -q[2], "x", color=color, alpha=alpha, ms=4)
    else:
        ax.plot(d[0] * lf, -d[2] * lf, "o", color=color, alpha=alpha, label=label)
        ax.plot(d[0] * lf, -d[2] * lf, "+", color=color, alpha=alpha, ms=10)
        axis = R @ np.array([1.0, 0, 0])
        L = 3.0 / lf if lf != 1.0 else 3.0
        ax.plot([d[0] * lf, (d[0] + L * axis[0]) * lf], [-d[2] * lf, -(d[2] + L * axis[2]) * lf],
                color=color, alpha=alpha)


def ax_limits(view, bodies, ks, margin=0.08):
    """Common x/(−z) limits of all bodies over the samples ks, with a margin."""
    xs, ys = [], []
    lf = view.lf
    for k in ks:
        for b in bodies:
            d, R = view.pose(b, k)
            pts = [p @ R.T + d for p in view.bodies.get(b, [])] or [d[None, :]]
            for q in pts:
                xs += [q[:, 0].min() * lf, q[:, 0].max() * lf]
                ys += [-q[:, 2].max() * lf, -q[:, 2].min() * lf]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    span = max(x1 - x0, y1 - y0, 1e-6)
    return (x0 - margin * span, x1 + margin * span), (y0 - margin * span, y1 + margin * span)


def write_stills_poses(page, view, idx, name):
    """name (JSON beside the figure): the instants of the stills and each body's pose in the
    core's axes as drawn (CG position [m], quaternion [w, x, y, z] of R_core,body)."""
    out = {"figure": name.replace(".json", ".png"), "core": view.core, "frame": f"{view.core} body axes",
           "t_s": [float(view.t[k]) for k in idx], "bodies": {}}
    for b in view.names:
        poses = [view.pose(b, k) for k in idx]
        out["bodies"][b] = {"d_m": [[round(float(x), 6) for x in d] for d, _ in poses],
                            "quaternion": [[round(float(x), 7) for x in quat(R)] for _, R in poses]}
    with open(os.path.join(page.outdir, name), "w") as f:
        json.dump(out, f)


def quat(R):
    """Unit quaternion [w, x, y, z] (w ≥ 0) of a rotation matrix (Shepperd's method)."""
    t = R[0, 0] + R[1, 1] + R[2, 2]
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2])
        q = [(R[2, 1] - R[1, 2]) / s, 0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s]
    elif R[1, 1] > R[2, 2]:
        s = 2.0 * math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2])
        q = [(R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s]
    else:
        s = 2.0 * math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1])
        q = [(R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s]
    q = np.array(q) / np.linalg.norm(q)
    return -q if q[0] < 0 else q


def stills_figures(page, view, events):
    """The core-relative time-lapse and the stills, drawn from the replay's scene data; the
    stills' instants and poses go to stills.json."""
    core = view.core
    others = [b for b in view.names if b != core]
    lu = view.lu
    t = view.t
    interval = nice_interval(t[-1] - t[0], 8)
    idx = sample_indices(t, interval)
    missing_outline = [b for b in view.names if b not in view.bodies]
    if missing_outline:
        page.note("No outline geometry in resolved.json for " + ", ".join(missing_outline) +
                  ": those bodies are drawn as their CG (o) and body x axis.")
    cmap = plt.get_cmap("viridis")
    colors = plt.get_cmap("tab10")
    fig, ax = plt.subplots(figsize=(9, 6))
    draw_body(ax, view, core, 0, "k", label=f"{core} (reference)")
    for j, b in enumerate(others):
        for n, k in enumerate(idx):
            c = cmap(n / max(1, len(idx) - 1))
            draw_body(ax, view, b, k, c, fill=0.08,
                      label=(f"{b} at t = {t[k]:.3g} s" if j == 0 else None), points=False)
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.set_xlabel(f"x in {core} axes [{lu}] (forward)")
    ax.set_ylabel(f"−z in {core} axes [{lu}] (up)")
    ax.legend(fontsize=7, loc="best", ncol=2)
    ax.set_title(f"Time-lapse, {core}-relative side view, every {interval:g} s — {page.scenario}", fontsize=10)
    fig.tight_layout(rect=(0, 0.02, 1, 1))
    page.save(fig, "timelapse.png",
              f"Outlines of {', '.join(others)} relative to {core} (x–z plane of {core}'s body "
              f"axes) every {interval:g} s, colour = time (like the first paper's Figures 15 and 17).")
    # Small multiples: one panel per still.
    n = len(idx)
    cols = min(4, n)
    rows = int(math.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.3 * rows + 0.6), squeeze=False)
    xl, yl = ax_limits(view, view.names, idx)
    for a in axes.flat[n:]:
        a.axis("off")
    for a, k in zip(axes.flat, idx):
        draw_body(a, view, core, k, "k", lw=0.8, label=core)
        for j, b in enumerate(others):
            draw_body(a, view, b, k, colors(j + 1), lw=0.8, label=b)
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
    page.save(fig, "stills.png", f"One panel per still, every {interval:g} s (the replay's scene data at "
                                 "these instants; their poses are in stills.json).")
    write_stills_poses(page, view, idx, "stills.json")
    return idx


def make_gif(page, view, frames=25):
    try:
        from PIL import Image
    except ImportError:
        page.miss("separation.gif: PIL (python3-pil) is not installed")
        return
    core = view.core
    others = [b for b in view.names if b != core]
    lu = view.lu
    t = view.t
    ks = sorted(set(np.linspace(0, len(t) - 1, min(frames, len(t))).round().astype(int)))
    xl, yl = ax_limits(view, view.names, ks)
    colors = plt.get_cmap("tab10")
    images = []
    for k in ks:
        fig, ax = plt.subplots(figsize=(5.5, 3.7), dpi=64)
        draw_body(ax, view, core, k, "k", label=core)
        for j, b in enumerate(others):
            draw_body(ax, view, b, k, colors(j + 1), label=b)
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
             f"separation ({core}-relative side view, the replay's scene data), {len(ks)} frames."
             "</figcaption></figure>")
