"""Body outlines in the core's axes: the outline primitives of resolved.json as point clouds,
the pose of each body relative to the core from history.csv, the core-relative time-lapse
stills and the animated GIF (run and design reports).
"""
import math
import os

import numpy as np

from report_common import LENGTH_FACTORS, nice_interval, plt, sample_indices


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
