"""Report of a sweep (`sepsim sweep ... --out DIR`): sweep.csv and the run_<k>/ folders."""
import html
import math
import os

import numpy as np

from report_replay import replay_section, trails_of
from report_common import (History, Page, body_names, label, load_json, nice_interval, pair_bodies, plt,
                           read_csv_table, sample_indices, scenario_name, tool_version)


def sweep_report(src, outdir, version, replay_run=None):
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
    if core:
        statuses = dict(zip(runs, cols.get("status", [])))
        ok = [k for k in hists if statuses.get(k) != "failed"] or list(hists)
        if replay_run is not None and replay_run not in hists:
            raise ValueError(f"--run {replay_run}: the sweep has no run_{replay_run}/history.csv "
                             f"(runs: {', '.join(str(k) for k in hists)})")
        sel = replay_run if replay_run is not None else ok[0]
        order = [k for k in runs if k in hists]
        trails = [trails_of(hists[k], core, run_label(runs.index(k), k)) for k in order]
        p = os.path.join(src, f"run_{sel}", "summary.json")
        summ = load_json(p) if os.path.exists(p) else {}
        replay_section(page, hists[sel], resolved, summ, runs=trails, selected=order.index(sel),
                       note=f"It replays run {sel} ({run_label(runs.index(sel), sel)}; another with "
                            "<code>sepsim report DIR --run K</code>) and draws the core-relative "
                            "trails of every run, the selected one highlighted.")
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

    # Minimum clearances after release first: they are the figures of a separation (the
    # whole-run minimum of a joined pair is often its mated gap).
    figs = [n for n in names if n.startswith(("min_clearance", "peak", "events.", "recontact"))
            and (n.startswith("events.") or not n.endswith((".time_s", ".from_s"))) and spread(n)]
    figs = sorted(figs, key=lambda n: 0 if n.startswith("min_clearance_after_release") else 1)[:6]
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
