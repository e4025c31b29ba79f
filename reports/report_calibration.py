"""Report of a calibration (`sepsim calibrate --out DIR`): fit.json, estimates.csv,
covariance.csv and fit_<data set>.csv."""
import csv
import html
import math
import os
import re

import numpy as np

from report_common import Page, load_json, mark_events, plt, read_csv_table_commented, tool_version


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
