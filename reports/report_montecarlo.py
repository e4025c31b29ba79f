"""Report of a Monte Carlo study (`sepsim montecarlo`): samples.csv, statistics.json and the
convergence, probability and sensitivity tables."""
import html
import math
import os
import re

import numpy as np

from report_common import (History, Page, body_names, figure_label, figure_words, input_label, load_json, plt,
                           read_csv_table, tool_version)
from report_replay import replay_section, trails_of


def flatten_figures(node, prefix="", out=None):
    """The scalar figures of a run summary by name, flattened as the Monte Carlo table names
    them (optimize::SummaryFigures): objects join keys with '.', an array element with a
    string "name" is keyed by it (a repeat gets #2, #3, …), others by [i]; booleans are 0/1."""
    out = {} if out is None else out
    if isinstance(node, dict):
        for k, v in node.items():
            if prefix or k != "integrator":
                flatten_figures(v, f"{prefix}.{k}" if prefix else k, out)
    elif isinstance(node, list):
        seen = {}
        for i, e in enumerate(node):
            if isinstance(e, dict) and isinstance(e.get("name"), str):
                key = e["name"]
                seen[key] = seen.get(key, 0) + 1
                if seen[key] > 1:
                    key += f"#{seen[key]}"
                flatten_figures(e, f"{prefix}.{key}" if prefix else key, out)
            else:
                flatten_figures(e, f"{prefix}[{i}]", out)
    elif isinstance(node, bool):
        out[prefix] = 1.0 if node else 0.0
    elif isinstance(node, (int, float)):
        out[prefix] = float(node)
    return out


def sample_runs(outdir):
    """{index: folder} of the samples `sepsim report` re-simulated into REPORTDIR/samples/."""
    root = os.path.join(outdir, "samples")
    found = {}
    if os.path.isdir(root):
        for d in os.listdir(root):
            if d.startswith("sample_") and d[7:].isdigit() and os.path.exists(os.path.join(root, d, "history.csv")):
                found[int(d[7:])] = os.path.join(root, d)
    return dict(sorted(found.items()))


def replay_samples(page, src, outdir, figs, cols, selected):
    """The replay of one re-simulated sample with the core-relative trails of all of them
    overlaid; each re-run checked against its row of samples.csv."""
    runs = sample_runs(outdir)
    if not runs:
        page.section("3-D replay")
        page.note("A Monte Carlo folder keeps no time histories of its samples, and none were re-simulated "
                  "(the folder has no study.yaml, or `sepsim report` was not given one): no 3-D replay. Replay a "
                  f"sample with `sepsim run {os.path.join(src, 'study.yaml')} --sample I --out RUN` and "
                  "`sepsim report RUN`.")
        page.miss("re-simulated samples (REPORTDIR/samples/) for the 3-D replay")
        return
    index_col = cols.get("index") or cols.get("sample") or []
    row_of = {int(v): i for i, v in enumerate(index_col) if isinstance(v, float) and math.isfinite(v)}
    status_col = cols.get("status") or []
    summaries, agree, differ = {}, [], []
    for k, d in runs.items():
        p = os.path.join(d, "summary.json")
        summaries[k] = load_json(p) if os.path.exists(p) else {}
        i = row_of.get(k)
        if i is None or (i < len(status_col) and status_col[i] != "ok"):
            continue
        mine = flatten_figures(summaries[k])
        bad = []
        for f in figs:
            key = f if f in cols else re.sub(r"\s*\{.*\}$", "", f)
            want = cols.get(key, [None] * (i + 1))[i]
            got = mine.get(re.sub(r"\s*\{.*\}$", "", f), mine.get(f))
            if isinstance(want, float) and math.isfinite(want):
                # samples.csv prints 12 significant digits
                if got is None or abs(got - want) > 1e-10 * max(abs(want), 1e-300) + 1e-300:
                    bad.append(f)
        (differ if bad else agree).append((k, bad))
    ok = [k for k in runs if summaries[k].get("status") == "ok"] or list(runs)
    if selected is not None and selected not in runs:
        raise ValueError(f"--sample {selected}: it was not re-simulated (re-simulated: "
                         f"{', '.join(str(k) for k in runs)})")
    sel = selected if selected is not None else ok[0]
    hists = {k: History(os.path.join(d, "history.csv")) for k, d in runs.items()}
    rp = os.path.join(runs[sel], "resolved.json")
    resolved = load_json(rp) if os.path.exists(rp) else {}
    bodies = body_names(resolved, hists[sel])
    if not bodies:
        page.section("3-D replay")
        page.miss("bodies of the re-simulated sample")
        return
    order = list(runs)
    trails = [trails_of(hists[k], bodies[0], f"sample {k}") for k in order]
    check = (f"{len(agree)} of {len(agree) + len(differ)} re-simulated samples reproduce their samples.csv row "
             "(every figure to the table's 12 digits)")
    if differ:
        check += "; differing: " + "; ".join(f"sample {k} ({', '.join(b[:3])})" for k, b in differ[:5])
    replay_section(page, hists[sel], resolved, summaries[sel], runs=trails, selected=order.index(sel),
                   note=f"It replays sample {sel} (another with <code>sepsim report DIR --sample I</code>) and "
                        f"draws the core-relative trails of samples {order[0]} to {order[-1]} "
                        f"({len(order)} re-simulated from the study's seed and each index into "
                        f"samples/; more or fewer with <code>--trails N</code>), the replayed one highlighted.")
    page.note(check + ".")


def montecarlo_report(src, outdir, version, sample=None):
    stats = load_json(os.path.join(src, "statistics.json"))
    names, units, cols = read_csv_table(os.path.join(src, "samples.csv"))
    page = Page(outdir, stats.get("scenario") or os.path.basename(os.path.abspath(src)),
                tool_version(stats, {}, version), "Monte Carlo", src)
    figs = stats.get("figures", {})
    inputs = list(stats.get("inputs", {}).keys())

    def prio(f):
        s = figs[f]
        # Clearances after release first: a joined pair's whole-run minimum is its mated gap.
        return (0 if f.startswith("min_clearance_after_release") and not f.endswith(("time_s", "from_s"))
                else 1 if "clearance" in f else 2 if f.startswith(("events.", "peak", "recontact")) else 3,
                -(s.get("sigma") or 0) / (abs(s.get("mean") or 0) + 1e-30))

    def constant(f):
        # The same in every sample (to 1e-9 of its size): a number, not a distribution.
        s = figs[f]
        lo, hi = s.get("min"), s.get("max")
        return isinstance(lo, (int, float)) and isinstance(hi, (int, float)) and \
            hi - lo <= 1e-9 * max(abs(lo), abs(hi), 1e-300)

    chosen = [f for f in sorted(figs, key=prio) if (figs[f].get("sigma") or 0) > 0 and not constant(f)][:6]
    same = [f for f in sorted(figs, key=prio) if constant(f)]
    page.section("Statistics")
    e = html.escape
    rows = ["<table><tr><th>figure</th><th>in words [unit]</th><th>count</th><th>mean</th><th>σ</th><th>min</th><th>p50</th>"
            "<th>max</th></tr>"]
    for f in sorted(figs, key=prio)[:20]:
        s = figs[f]
        vals = [s.get("count"), s.get("mean"), s.get("sigma"), s.get("min"),
                (s.get("percentiles") or {}).get("p50"), s.get("max")]
        rows.append(f"<tr><td style='text-align:left'>{e(f)}</td><td style='text-align:left'>{e(figure_label(f))}</td>" +
                    "".join(f"<td>{v:.5g}</td>" if isinstance(v, (int, float)) else "<td>–</td>" for v in vals)
                    + "</tr>")
    rows.append("</table>")
    page.raw("\n".join(rows))
    for name, p in (stats.get("probabilities") or {}).items():
        page.note(f"P({name}) = {p.get('estimate')} ({p.get('events')}/{p.get('trials')}), "
                  f"95 % Wilson {p.get('wilson_95')}: {p.get('condition', '')}")
    page.note(f"{stats.get('samples')} samples, {stats.get('ok')} ok, {stats.get('failed')} failed; "
              f"seed {stats.get('seed')}; study {stats.get('study')}.")
    replay_samples(page, src, outdir, list(figs), cols, sample)

    def column(n):
        key = n if n in cols else re.sub(r"\s*\{.*\}$", "", n)
        return np.array([v if isinstance(v, float) else np.nan for v in cols.get(key, [])])

    page.section("Histograms")
    if same:
        page.note("The same in every sample (no histogram): " + "; ".join(
            f"{figure_words(f)[0]} = {figs[f]['min']:.6g} {figure_words(f)[1]}" for f in same) + ".")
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
            a.set_xlabel(figure_label(f), fontsize=7)
            a.set_title(figure_words(f)[0], fontsize=8)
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
            page.note("No varying clearance figure in this study: the scatter uses " + figure_label(target) + ".")
        sp = figs[target]["spearman"]
        top = sorted((k for k in sp if isinstance(sp[k], (int, float))), key=lambda k: -abs(sp[k]))[:3]
        fig, axes = plt.subplots(1, len(top), figsize=(3.3 * len(top), 3.4), squeeze=False)
        y = column(target)
        for a, inp in zip(axes[0], top):
            a.plot(column(inp), y, ".", ms=3, label=f"Spearman ρ = {sp[inp]:.3f}")
            a.set_xlabel(input_label(inp), fontsize=7)
            a.set_ylabel(figure_label(target), fontsize=7)
            a.legend(fontsize=6)
            a.tick_params(labelsize=6)
            a.grid(alpha=0.3)
        fig.suptitle(f"{figure_words(target)[0]} against the most influential inputs — {page.scenario}", fontsize=9)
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
            a.set_ylabel(figure_label(f), fontsize=7)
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
