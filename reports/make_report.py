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

This file detects the kind and hands over to one module per kind: report_run.py,
report_sweep.py, report_montecarlo.py, report_calibration.py, report_design.py; the shared
reading, units, HTML page and time-history figures are in report_common.py, the body
outlines, stills and GIF in report_outlines.py.

Every figure carries a title, axes with units, legends, the scenario name and the tool
version. Plots include only channels that exist; what is missing is listed in the HTML.
"""
import argparse
import os
import sys

from report_calibration import calibrate_report
from report_common import ReportError
from report_design import optimize_report
from report_montecarlo import montecarlo_report
from report_run import run_report
from report_sweep import sweep_report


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
    ap.add_argument("--run", type=int, default=None, help="a sweep's run, or a Monte Carlo study's re-simulated "
                    "sample, shown in the 3-D replay (default: the first that completed)")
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
    if args.run is not None and kind not in ("sweep", "montecarlo"):
        print(f"sepsim report: --run chooses a sweep's run or a Monte Carlo sample; '{src}' is a {kind} folder",
              file=sys.stderr)
        return 2
    out = args.out or os.path.join(src, "report")
    os.makedirs(out, exist_ok=True)
    for f in os.listdir(out):  # a stale figure must not survive into a new report
        if f.endswith((".png", ".gif")) or f in ("report.html", "replay.html", "replay.js", "replay_data.js", "stills.json"):
            os.remove(os.path.join(out, f))
    try:
        if kind == "sweep":
            page = sweep_report(src, out, args.version, args.run)
        elif kind == "montecarlo":
            page = montecarlo_report(src, out, args.version, args.run)
        else:
            page = {"run": run_report, "montecarlo": montecarlo_report,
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
