"""The interactive 3-D replay of a run: REPORTDIR/replay.html, its scene data replay_data.js
and the page's script replay.js (three.js and reports/replay/src/replay.js bundled into one
file at set-up by scripts/setup.sh; copied here). The page opens from disk: no server, no
network (the data are a script, not a fetched file).

The scene data are the run's own channels, in SI:
  * bodies: outline primitives, named points, pilot stations and plumes in body axes (the
    geometry of resolved.json, converted from reference coordinates as the clearance code
    does, io/SCENARIO.md "bodies.NAME.geometry");
  * per sample, each body's pose in the world frame: the core's from its own position
    channels and Euler angles, every other body's as the core's composed with the pair
    channels core.B.dx|dy|dz (core axes) and core.B.dphi|dtheta|dpsi (3-2-1 of R_core,B), so
    that the relative geometry, which the clearances are computed from, is the recorded one;
  * the core-relative positions (for the core-relative trails), each body's thrust (plumes
    are shown while it is > 0), each joint's phase type (glyphs while not free), the pair
    clearance channels and the events.
The world frame is the simulation's north-east-down frame for a flat Earth, and the local
north-east-down frame at the core's start for a round one (positions from latitude,
longitude and altitude in the tangent plane: a view, not a navigation solution).
Samples are thinned to at most MAX_SAMPLES (keeping both samples of every event); the page
interpolates between them (positions linearly, attitudes by slerp).
"""
import json
import math
import os
import shutil

import numpy as np

from report_common import LENGTH_FACTORS, load_json, run_events
from report_outlines import quat as quat_of, rot321, to_body, to_body_dir

MAX_SAMPLES = 1500

HERE = os.path.dirname(os.path.abspath(__file__))

COLORS = ["#4a4a4a", "#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#e377c2",
          "#8c564b", "#bcbd22"]


def bundle_path():
    """The built page script, or None: SEPSIM_REPLAY_BUNDLE, else reports/replay/dist/replay.js."""
    p = os.environ.get("SEPSIM_REPLAY_BUNDLE") or os.path.join(HERE, "replay", "dist", "replay.js")
    return p if os.path.isfile(p) else None


def _angle(hist, name, k):
    v = hist.data[name][k] if hist.has(name) else 0.0
    return math.radians(v) if hist.unit(name) in ("deg", "") else v


def _length(hist, name):
    """Channel in m (None if absent)."""
    if not hist.has(name):
        return None
    return hist.data[name] / LENGTH_FACTORS.get(hist.unit(name), 1.0)


def thin_indices(t, max_samples=MAX_SAMPLES):
    """Sample indices to keep: all if few; else evenly spaced plus both samples of every event
    (the pairs of equal times that the run writes around an event)."""
    n = len(t)
    if n <= max_samples:
        return list(range(n))
    keep = set(np.linspace(0, n - 1, max_samples).round().astype(int).tolist())
    for k in range(1, n):
        if t[k] - t[k - 1] <= 1e-12 * max(1.0, abs(t[k])):
            keep.update((k - 1, k))
    return sorted(keep)


def world_core(hist, core, resolved):
    """(positions [N,3] m, rotation matrices [N,3,3]) of the core in the world frame."""
    n = len(hist.t)
    flat = ((resolved or {}).get("earth") or {}).get("shape", "flat") == "flat"
    pos = np.zeros((n, 3))
    if flat and all(hist.has(f"{core}.{c}") for c in "xyz"):
        for i, c in enumerate("xyz"):
            pos[:, i] = _length(hist, f"{core}.{c}")
        pos -= pos[0]
    elif all(hist.has(f"{core}.{c}") for c in ("latitude", "longitude", "altitude")):
        R_e = float(((resolved or {}).get("earth") or {}).get("equatorial_radius", 6378137.0))
        lat = np.radians(hist.data[f"{core}.latitude"]) if hist.unit(f"{core}.latitude") in ("deg", "") \
            else hist.data[f"{core}.latitude"]
        lon = np.radians(hist.data[f"{core}.longitude"]) if hist.unit(f"{core}.longitude") in ("deg", "") \
            else hist.data[f"{core}.longitude"]
        alt = _length(hist, f"{core}.altitude")
        pos[:, 0] = (lat - lat[0]) * R_e
        pos[:, 1] = (lon - lon[0]) * R_e * math.cos(lat[0])
        pos[:, 2] = -(alt - alt[0])
    rot = np.array([rot321(_angle(hist, f"{core}.roll", k), _angle(hist, f"{core}.pitch", k),
                           _angle(hist, f"{core}.yaw", k)) for k in range(n)])
    return pos, rot


def relative(hist, core, body):
    """(d [N,3] m in core axes, R_core,body [N,3,3]) from the pair channels, or None."""
    pre = f"{core}.{body}."
    if not all(hist.has(pre + c) for c in ("dx", "dy", "dz")):
        return None
    d = np.stack([_length(hist, pre + c) for c in ("dx", "dy", "dz")], axis=1)
    R = np.array([rot321(_angle(hist, pre + "dphi", k), _angle(hist, pre + "dtheta", k),
                         _angle(hist, pre + "dpsi", k)) for k in range(len(hist.t))])
    return d, R


def _vec(v, ref, cg):
    return [round(float(x), 5) for x in to_body(v, ref, cg)]


def primitive_data(prim, ref, cg):
    """One outline primitive in body axes [m], as the page draws it."""
    name = prim.get("name")
    out = None
    if "capsule" in prim or "sphere" in prim:
        c = prim.get("capsule") or prim.get("sphere")
        a = c.get("from", c.get("center"))
        b = c.get("to", c.get("center"))
        out = {"type": "capsule", "from": _vec(a, ref, cg), "to": _vec(b, ref, cg), "radius": float(c["radius"])}
    elif "frustum" in prim or "cone" in prim:
        c = prim.get("frustum") or prim.get("cone")
        out = {"type": "frustum", "from": _vec(c["from"], ref, cg), "to": _vec(c["to"], ref, cg),
               "radius_from": float(c.get("radius_from", 0)), "radius_to": float(c.get("radius_to", 0))}
    elif "ellipsoid" in prim:
        c = prim["ellipsoid"]
        e = c.get("euler") or {}
        out = {"type": "ellipsoid", "center": _vec(c["center"], ref, cg),
               "semi_axes": [float(x) for x in c["semi_axes"]],
               "euler": [float(e.get(k, 0)) for k in ("roll", "pitch", "yaw")]}
    elif "box" in prim:
        c = prim["box"]
        e = c.get("euler") or {}
        out = {"type": "box", "center": _vec(c["center"], ref, cg),
               "half_extents": [float(x) for x in c["half_extents"]], "rounding": float(c.get("rounding", 0)),
               "euler": [float(e.get(k, 0)) for k in ("roll", "pitch", "yaw")]}
    if out is not None and name:
        out["name"] = name
    return out


def body_geometry(b):
    g = b.get("geometry") if isinstance(b, dict) else None
    cg = np.asarray((b or {}).get("cg", [0, 0, 0]), float)
    if not g:
        return [], [], []
    ref = g.get("coordinates") == "reference"
    outline = [p for p in (primitive_data(p, ref, cg) for p in g.get("outline") or []) if p]
    points = [{"name": p["name"], "kind": "point", "p": _vec(p["position"], ref, cg)}
              for p in g.get("clearance_points") or []]
    points += [{"name": p["name"], "kind": "pilot", "p": _vec(p["position"], ref, cg)}
               for p in g.get("pilot_stations") or []]
    plumes = []
    for p in g.get("plumes") or []:
        d = to_body_dir(p.get("direction", [-1, 0, 0]), ref)
        d = d / (np.linalg.norm(d) or 1.0)
        plumes.append({"name": p["name"], "exit": _vec(p["exit"], ref, cg),
                       "direction": [round(float(x), 6) for x in d],
                       "exit_radius": float(p.get("exit_radius", 0)), "half_angle": float(p["half_angle"]),
                       "length": float(p["length"])})
    return outline, points, plumes


def joint_data(j, bodies_resolved, hist, ks):
    """A joint's glyph: pivots in the parent's and child's body axes, hinge axis in the
    parent's, and per kept sample whether it holds (its phase is not free)."""
    parent, child = j.get("parent"), j.get("child")
    pb, cb = bodies_resolved.get(parent) or {}, bodies_resolved.get(child) or {}
    p_cg = np.asarray(pb.get("cg", [0, 0, 0]), float)
    c_cg = np.asarray(cb.get("cg", [0, 0, 0]), float)
    roll = float(j.get("roll", 0.0))
    phases = j.get("phases") or [{"type": j.get("type", "fixed")}]
    types = [p.get("type", "fixed") for p in phases]
    name = j["name"]
    if hist.has(f"{name}.phase"):
        ph = hist.data[f"{name}.phase"]
        held = [int(types[min(int(round(ph[k])), len(types) - 1)] != "free") for k in ks]
    else:
        held = [int(types[0] != "free")] * len(ks)
    return {"name": name, "parent": parent, "child": child, "types": types,
            "parent_point": _vec(j.get("parent_point", [0, 0, 0]), True, p_cg),
            "child_point": _vec(j.get("child_point", [0, 0, 0]), True, c_cg),
            "axis": [0.0, round(math.cos(roll), 6), round(math.sin(roll), 6)],
            "roll_deg": round(math.degrees(roll), 6),
            "phase": [int(round(hist.data[f"{name}.phase"][k])) if hist.has(f"{name}.phase") else 0 for k in ks],
            "held": held}


def event_list(summary):
    """Named instants: the summary's events, each release (JOINT.released) or other phase
    change (JOINT.phaseN), recontacts (recontact.A.B) and database exits."""
    out, seen = [], set()

    def add(name, t, repeat=False):
        """repeat: a second instant of the same kind gets .2, .3, ... (database exits)."""
        if not (isinstance(t, (int, float)) and math.isfinite(t)):
            return
        if name in seen and repeat:
            n = 2
            while f"{name}.{n}" in seen:
                n += 1
            name = f"{name}.{n}"
        if name not in seen:
            seen.add(name)
            out.append({"name": name, "t": float(t)})

    for r in (summary or {}).get("release_times", []) or []:
        if r.get("released"):
            add(f"{r.get('joint')}.released", r.get("time_s"))
        else:
            add(f"{r.get('joint')}.phase{r.get('to_phase')}", r.get("time_s"))
    for r in (summary or {}).get("recontacts", []) or []:
        add(f"recontact.{r.get('pair')}", r.get("time_s"), repeat=True)
    for r in (summary or {}).get("proximity_database_exits", []) or []:
        if isinstance(r, dict):
            add(f"database_exit.{r.get('body', '')}", r.get("time_s"), repeat=True)
    for name, t in run_events(summary):
        add(name, t)
    out.sort(key=lambda e: e["t"])
    return out


def _r(a, digits):
    return [round(float(x), digits) for x in np.ravel(a)]


def scene_data(hist, resolved, summary, scenario, version):
    """The scene of one run (dict, JSON-ready)."""
    bodies_resolved = (resolved or {}).get("bodies") or {}
    names = list(bodies_resolved.keys()) or sorted({n.split(".")[0] for n in hist.names if n.endswith(".x")})
    if not names:
        raise ValueError("no bodies in resolved.json or history.csv")
    core = names[0]
    pos_c, rot_c = world_core(hist, core, resolved)
    rels = {b: relative(hist, core, b) for b in names if b != core}
    # Samples where every pose is finite (a failed run may end in NaN).
    finite = np.isfinite(pos_c).all(axis=1) & np.isfinite(rot_c).all(axis=(1, 2))
    for rel in rels.values():
        if rel is not None:
            finite &= np.isfinite(rel[0]).all(axis=1) & np.isfinite(rel[1]).all(axis=(1, 2))
    ks = [k for k in thin_indices(hist.t) if finite[k]]
    if not ks:
        raise ValueError("no sample with finite poses")
    events = event_list(summary)
    # The samples written at an event carry its time to the output's precision: they take
    # the summary's (full-precision) time, so that the page changes state exactly there.
    times = np.array(hist.t[ks], float)
    for e in events:
        near = np.abs(times - e["t"]) <= 1e-6 * max(1.0, abs(e["t"]))
        times[near] = e["t"]
    bodies = []
    for i, b in enumerate(names):
        if b == core:
            d, R = np.zeros((len(hist.t), 3)), np.repeat(np.eye(3)[None], len(hist.t), axis=0)
        else:
            rel = rels[b]
            if rel is None:
                continue  # no pair channels: the body cannot be placed
            d, R = rel
        pos = pos_c + np.einsum("nij,nj->ni", rot_c, d)
        q = [quat_of(rot_c[k] @ R[k]) for k in ks]
        for k in range(1, len(q)):  # one hemisphere, so that the page's slerp takes the short way
            if np.dot(q[k], q[k - 1]) < 0:
                q[k] = -q[k]
        outline, points, plumes = body_geometry(bodies_resolved.get(b))
        thrust = np.nan_to_num(hist.data[f"{b}.thrust"][ks], nan=0.0) if hist.has(f"{b}.thrust") \
            else np.zeros(len(ks))
        bodies.append({"name": b, "color": COLORS[i % len(COLORS)], "outline": outline, "points": points,
                       "plumes": plumes, "position": _r(pos[ks], 4), "quaternion": _r(np.array(q), 6),
                       "relative": _r(d[ks], 4), "thrust": _r(thrust, 1),
                       "thrust_unit": hist.unit(f"{b}.thrust") if hist.has(f"{b}.thrust") else ""})
    joints = [joint_data(j, bodies_resolved, hist, ks) for j in (resolved or {}).get("joints") or []
              if isinstance(j, dict) and j.get("name")]
    placed = {b["name"] for b in bodies}
    joints = [j for j in joints if j["parent"] in placed and j["child"] in placed]
    clearances = []
    for n in hist.names:
        parts = n.split(".")
        if n.endswith(".clearance") and len(parts) == 3 and parts[0] in placed and parts[1] in placed:
            v = _length(hist, n)[ks]
            clearances.append({"a": parts[0], "b": parts[1], "channel": n,
                               "values": [round(float(x), 4) if math.isfinite(x) else None for x in v]})
    lu = hist.unit(f"{core}.x") or "m"
    return {"scenario": scenario, "version": version, "core": core,
            "length_unit": lu if lu in LENGTH_FACTORS else "m",
            "length_factor": LENGTH_FACTORS.get(lu, 1.0),
            "frame": "north-east-down" if ((resolved or {}).get("earth") or {}).get("shape", "flat") == "flat"
            else "local north-east-down at the start (tangent plane)",
            "t": [float(x) for x in times], "bodies": bodies, "joints": joints, "clearances": clearances,
            "events": events}


def trails_of(hist, core, label):
    """Core-relative CG trails of every other body of one run of a sweep [m, core axes]."""
    out = {}
    ks = thin_indices(hist.t, 400)
    for n in hist.names:
        if n.startswith(core + ".") and n.endswith(".dx") and n.count(".") == 2:
            b = n[len(core) + 1:-3]
            rel = [_length(hist, f"{core}.{b}.{c}") for c in ("dx", "dy", "dz")]
            if all(r is not None for r in rel):
                out[b] = _r(np.stack(rel, axis=1)[ks], 4)
    return {"label": label, "trails": out}


PAGE = """<!DOCTYPE html>
<html><head><meta charset="utf-8">
<title>{title} — sepsim 3-D replay</title>
<style>
html,body{{margin:0;height:100%;overflow:hidden;font-family:sans-serif;background:#f4f4f4}}
#view{{position:absolute;left:0;top:0;right:0;bottom:84px;background:#fff}}
#view canvas{{display:block}}
#bar{{position:absolute;left:0;right:0;bottom:0;height:84px;padding:2px 8px;box-sizing:border-box;
  font-size:12px;background:#e8e8e8;border-top:1px solid #bbb}}
#bar div{{white-space:nowrap;overflow-x:auto}}
#bar button,#bar select{{font-size:12px;margin-right:3px}}
#slider{{width:100%}}
#events span{{margin-right:10px;color:#777}} #events span.past{{color:#000}}
#info{{position:absolute;left:8px;top:6px;font-size:12px;color:#333;background:rgba(255,255,255,.75);padding:3px 6px}}
#nojs{{padding:2em}}
</style></head><body>
<div id="view"><div id="nojs">Loading the replay… (it needs JavaScript and WebGL; the script
replay.js and the data replay_data.js must be beside this page)</div></div>
<div id="info"></div>
<div id="bar">
 <input id="slider" type="range" min="0" max="10000" step="1" value="0" aria-label="time">
 <div>
  <button id="play">▶ play</button><button id="prev">« previous event</button><button id="next">next event »</button>
  speed <select id="speed"><option>0.1</option><option>0.25</option><option>0.5</option><option selected>1</option>
  <option>2</option><option>5</option><option>10</option></select>×
  <b id="time">t = 0 s</b> ·
  <label><input type="checkbox" id="trails" checked> CG trails</label>
  <label><input type="checkbox" id="labels" checked> names</label>
  <label><input type="checkbox" id="plumes" checked> plumes (while thrusting)</label>
  <span id="runs"></span>
 </div>
 <div>view <button data-preset="side">side (core-relative)</button><button data-preset="end">end (along the core axis, from aft)</button><button data-preset="top">top</button><button data-preset="inertial">inertial, following</button>
 · events (click to go): <span id="events"></span></div>
</div>
<script src="replay_data.js"></script>
<script src="replay.js"></script>
</body></html>
"""


def write_replay(outdir, scene, runs=None, selected=0):
    """Writes replay.html, replay_data.js and copies replay.js into outdir. Returns None when
    written, else the reason it was not (the page's script is not built)."""
    bundle = bundle_path()
    if bundle is None:
        return ("3-D replay (replay.html): its script reports/replay/dist/replay.js is not built — "
                "it needs node and npm; scripts/setup.sh builds it when they are installed")
    if runs:
        scene = dict(scene, runs=runs, selected_run=selected)
    with open(os.path.join(outdir, "replay_data.js"), "w") as f:
        f.write("window.SEPSIM_REPLAY_DATA = ")
        json.dump(scene, f, separators=(",", ":"), allow_nan=False)
        f.write(";\n")
    import html as _html
    with open(os.path.join(outdir, "replay.html"), "w") as f:
        f.write(PAGE.format(title=_html.escape(scene.get("scenario") or "run")))
    shutil.copyfile(bundle, os.path.join(outdir, "replay.js"))
    return None


def scene_or_reason(hist, resolved, summary, scenario, version):
    """(scene, None) or (None, why the run's outputs make no scene)."""
    try:
        return scene_data(hist, resolved, summary, scenario, version), None
    except (ValueError, KeyError, TypeError, IndexError) as e:
        return None, f"its scene could not be made from this run's outputs ({e})"


def replay_section(page, hist, resolved, summary, runs=None, selected=0, note="", scene=None):
    """The report's link to the replay (or why there is none). Returns the scene data (also
    what the stills and the GIF draw), or None if the run's outputs make no scene."""
    page.section("3-D replay")
    why = None
    if scene is None:
        scene, why = scene_or_reason(hist, resolved, summary, page.scenario, page.version)
        why = why and "3-D replay (replay.html): " + why
    if scene is not None:
        why = write_replay(page.outdir, scene, runs, selected)
    if why:
        page.note(why + ".")
        page.miss(why)
        return scene
    n = len(scene["t"])
    page.raw("<p id='replay-link'><a href='replay.html'><b>Open the interactive 3-D replay</b></a> (replay.html, opens from "
             f"disk): every body from its outline, joints while they hold, plumes while thrusting, CG trails, "
             f"the closest approach; time slider, events, camera presets. {n} samples, interpolated. "
             "An address such as <code>replay.html#t=2.5</code>, <code>#t=end</code> or "
             "<code>#event=NAME</code> opens it at that instant." + (" " + note if note else "") + "</p>")
    return scene


def load_run(src):
    summary = load_json(os.path.join(src, "summary.json")) if os.path.exists(os.path.join(src, "summary.json")) else {}
    resolved = load_json(os.path.join(src, "resolved.json")) if os.path.exists(
        os.path.join(src, "resolved.json")) else {}
    return summary, resolved
