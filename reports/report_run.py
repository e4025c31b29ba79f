"""Report of a run (`sepsim run SCENARIO -o DIR`): history.csv, summary.json, resolved.json."""
import html
import os

from report_common import (History, Page, body_names, load_json, pair_bodies, run_events, scenario_name,
                           time_figure, tool_version)
from report_outlines import Outlines, make_gif, stills_figures
from report_replay import replay_section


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
    replay_section(page, hist, resolved, summary)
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
