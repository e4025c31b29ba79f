"""Report of a run (`sepsim run SCENARIO -o DIR`): history.csv, summary.json, resolved.json."""
import html
import math
import os

from report_common import (LENGTH_FACTORS, History, Page, body_names, load_json, pair_bodies, run_events, scenario_name,
                           time_figure, tool_version)
from report_outlines import SceneView, make_gif, stills_figures
from report_replay import replay_section


def pair_release_times(resolved, summary, a, b):
    """The time from which the pair (a, b) is released: all joints between them free; for a
    pair not joined to each other, all joints of either body free (both have left the
    cluster). None if such a joint is never released; -inf if neither has a joint."""
    last = {}
    for r in (summary or {}).get("release_times", []) or []:
        if r.get("released") and isinstance(r.get("time_s"), (int, float)):
            last[r.get("joint")] = max(last.get(r.get("joint"), -math.inf), float(r["time_s"]))
    joints = [j for j in (resolved or {}).get("joints", []) or [] if isinstance(j, dict)]
    between = [j for j in joints if {j.get("parent"), j.get("child")} == {a, b}]
    chosen = between or [j for j in joints if {j.get("parent"), j.get("child")} & {a, b}]
    if not chosen:
        return -math.inf
    times = [last.get(j.get("name")) for j in chosen]
    return None if any(t is None for t in times) else max(times)


def min_after(t, v, t_from):
    """(minimum, time) of samples v at t >= t_from, an interior sampled minimum refined by
    the parabola through it and its neighbours (kept only if lower), as the run summary does."""
    idx = [k for k in range(len(t)) if t[k] >= t_from and math.isfinite(v[k])]
    if not idx:
        return None
    k = min(idx, key=lambda i: v[i])
    best, when = float(v[k]), float(t[k])
    if k - 1 in idx and k + 1 < len(t) and k + 1 in idx and t[k - 1] < t[k] < t[k + 1]:
        x0, x1, x2, y0, y1, y2 = t[k - 1], t[k], t[k + 1], v[k - 1], v[k], v[k + 1]
        den = (x0 - x1) * (x0 - x2) * (x1 - x2)
        a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
        b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / den
        if a > 0:
            xm = -b / (2 * a)
            if x0 < xm < x2:
                ym = y1 + (xm - x1) * (b + a * (xm + x1))
                if ym < best:
                    best, when = float(ym), float(xm)
    return best, when


def clearance_after_release_rows(hist, resolved, summary):
    """Rows: each clearance's minimum after the pair's release, from the summary's
    min_clearance_after_release; for an older summary without it, computed here from the
    history of each pair clearance the same way."""
    rows = []
    after = (summary or {}).get("min_clearance_after_release")
    if isinstance(after, dict):
        for ch, m in after.items():
            if not isinstance(m, dict):
                rows.append((f"min {ch} after release", "not released"))
            else:
                rows.append((f"min {ch} after release (t ≥ {m.get('from_s', float('nan')):.4g} s)",
                             f"{m.get('min_m', float('nan')):.4g} m at {m.get('time_s', 0):.4g} s"))
        return rows
    if hist is None:
        return rows
    for n in hist.names:
        parts = n.split(".")
        if len(parts) != 3 or parts[2] != "clearance":
            continue
        t_rel = pair_release_times(resolved, summary, parts[0], parts[1])
        if t_rel == -math.inf:
            continue  # never joined: the whole-run minimum is the figure
        if t_rel is None:
            rows.append((f"min {n} after release", "not released"))
            continue
        m = min_after(hist.t, hist.data[n] / LENGTH_FACTORS.get(hist.unit(n) or "m", 1.0), t_rel)
        rows.append((f"min {n} after release (t ≥ {t_rel:.4g} s)",
                     "—" if m is None else f"{m[0]:.4g} m at {m[1]:.4g} s"))
    return rows


def summary_table(summary, hist=None, resolved=None):
    e = html.escape
    rows = []
    for key in ("status", "message", "final_time_s"):
        if key in summary:
            rows.append((key, summary[key]))
    for r in summary.get("release_times", []) or []:
        rows.append((f"release {r.get('joint')} → {r.get('to_type')}", f"{r.get('time_s', 0):.4g} s"))
    for ch, m in (summary.get("min_clearance") or {}).items():
        if m:
            rows.append((f"min {ch} (whole run)", f"{m.get('min_m', float('nan')):.4g} m at {m.get('time_s', 0):.4g} s"))
    rows += clearance_after_release_rows(hist, resolved, summary)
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
    out = ["<table><tr><th>figure</th><th>value (SI unless it says)</th></tr>"]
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
    page.raw(summary_table(summary, hist, resolved) if summary else "<p>No summary.json.</p>")
    scene = replay_section(page, hist, resolved, summary)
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
    pair = sorted(n.rsplit(".", 1)[0] for n in hist.names if n.endswith(".dx_over_l") and n.count(".") == 2)
    if pair:
        time_figure(page, hist, [("Δx/L (B's CG ahead of the other's, along its axis)", [f"{p}.dx_over_l" for p in pair]),
                                 ("Δz/L (−distance from the other's axis)", [f"{p}.dz_over_l" for p in pair]),
                                 ("Δα in the pair's plane", [f"{p}.dalpha" for p in pair])],
                    "Separation in the pair's frame", "pair_frame.png",
                    "Placement of each body with interference entries (BODY.ENTRY) in the pair's frame over "
                    "the entry's reference length, as the second paper's Figures 14 and 16 plot it, and the "
                    "relative angle of attack in the pair's plane. Dotted: events.", events)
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
    if scene is not None and len(scene["bodies"]) > 1:
        view = SceneView(scene)
        page.section("Core-relative time-lapse")
        stills_figures(page, view, events)
        page.section("Animation")
        make_gif(page, view)
    elif core and others:
        page.miss("core-relative stills and animation: the run's outputs make no scene (see the 3-D replay)")
    page.write()
    return page
