"""Report of a design optimization (`sepsim optimize STUDY --out DIR`): result.json,
history.csv and the nominal/ and optimum/ run folders."""
import html
import math
import os

import numpy as np

from report_common import (FT, History, Page, body_names, label, load_json, pair_bodies, plt, read_csv_table,
                           run_events, scenario_name, tool_version)
from report_outlines import SceneView, stills_figures
from report_replay import scene_or_reason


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
            scene, why = scene_or_reason(ho, runs["optimum"][2], runs["optimum"][1], page.scenario, page.version)
            if scene is not None:
                stills_figures(page, SceneView(scene), run_events(runs["optimum"][1]))
            else:
                page.miss("stills of the optimum: " + why)
    else:
        page.miss("nominal/ and optimum/ run folders (outputs of an older sepsim optimize): no comparison")
    page.write()
    return page
