#!/usr/bin/env python3
"""Writes data/aero/interference_illustrative.yaml: ILLUSTRATIVE proximity increments.

No published interference tables exist in machine-readable form for these vehicles, so
this is a documented simple model whose sizes match the first paper's Figures 8-9
(traverse data, Mach 1.63 and 4: dCm of about +-0.02, dCN of a few hundredths, drag
increments minor). It is NOT wind-tunnel data. Model (placement of the auxiliary B in the
core's body axes, x forward, z down; lengths in core lengths L; alpha of B):

  E(dx, dz)  = exp(-|dz| / 1.2) / (1 + (dx / 1.5)^2)          envelope (bow-shock region)
  dCm        = -A_m E cos(pi dx)           A_m = 0.02 / E(0, 0.1)
               (-0.02 at stagger 0, gap ~0.02 L; about +0.009 one length aft: the shock
               moves from the forebody to the aft body and the sign of dCm changes)
  dCN        = -0.04 E tanh(dz / 0.1) cos(alpha)
               (pushes B away from the core: below the core, dz > 0, dCN < 0)
  dCA        =  0.004 E                    (minor, as the paper says of drag)

Grid: dx_over_l, dz_over_l from -2.1 to 2.1 step 0.3 (the second paper's 2.1-length
proximity domain); alpha -10..40 deg step 10. Run from the repository root:
  python3 scripts/make_interference_illustrative.py
"""
import math

DX = [round(-2.1 + 0.3 * i, 10) for i in range(15)]
DZ = list(DX)
ALPHA = [-10.0, 0.0, 10.0, 20.0, 30.0, 40.0]


def envelope(dx, dz):
    return math.exp(-abs(dz) / 1.2) / (1.0 + (dx / 1.5) ** 2)


A_M = 0.02 / envelope(0.0, 0.1)


def dcm(dx, dz, a):
    return -A_M * envelope(dx, dz) * math.cos(math.pi * dx)


def dcn(dx, dz, a):
    return -0.04 * envelope(dx, dz) * math.tanh(dz / 0.1) * math.cos(math.radians(a))


def dca(dx, dz, a):
    return 0.004 * envelope(dx, dz)


def fmt(v):
    return "%.6g" % (0.0 if abs(v) < 5e-13 else v)


def main():
    out = []
    out.append("# ILLUSTRATIVE proximity (interference) increments -- NOT measured data.")
    out.append("# Made by scripts/make_interference_illustrative.py (model in that file and in")
    out.append("# io/SCENARIO.md 'Proximity (interference) increments').")
    out.append("format: sepsim-table 1")
    out.append('name: "interference_illustrative"')
    out.append('description: "ILLUSTRATIVE increments of an auxiliary near a core (sizes of the first paper, Figures 8-9); not wind-tunnel data"')
    out.append("provenance:")
    out.append('  source: "ILLUSTRATIVE: a simple documented model, sized to the first paper Figures 8-9 (dCm +-0.02, dCN a few hundredths)"')
    out.append('  method: "E = exp(-|dz|/1.2)/(1+(dx/1.5)^2); dCm = -0.02 E/E(0,0.1) cos(pi dx); dCN = -0.04 E tanh(dz/0.1) cos(alpha); dCA = 0.004 E (scripts/make_interference_illustrative.py)"')
    out.append('  label: "ILLUSTRATIVE"')
    out.append("interpolation: linear")
    out.append("out_of_range: clamp")
    out.append("axes:  # values below are row-major: the last axis varies fastest")
    for name, units, bp in (("dx_over_l", "nd", DX), ("dz_over_l", "nd", DZ), ("alpha", "deg", ALPHA)):
        out.append('  - name: "%s"' % name)
        out.append('    units: "%s"' % units)
        out.append("    breakpoints: [" + ", ".join(fmt(v) for v in bp) + "]")
    out.append("outputs:")
    for name, f in (("dCA", dca), ("dCN", dcn), ("dCm", dcm)):
        out.append('  - name: "%s"' % name)
        out.append('    units: "nd"')
        rows = []
        for dx in DX:
            for dz in DZ:
                rows.append("      " + ", ".join(fmt(f(dx, dz, a)) for a in ALPHA))
        out.append("    values: [\n" + ",\n".join(rows) + "]")
    with open("data/aero/interference_illustrative.yaml", "w") as fh:
        fh.write("\n".join(out) + "\n")


def coarse():
    """data/calibration/interference_coarse.yaml: the same ILLUSTRATIVE model on a coarse
    grid at alpha = 0 (35 values per output), small enough to calibrate every value."""
    dxs = [-2.1, -1.0, 0.0, 1.0, 2.1]
    dzs = [-2.1, -1.0, -0.4, 0.0, 0.4, 1.0, 2.1]
    out = ["# ILLUSTRATIVE proximity increments on a coarse grid -- NOT measured data.",
           "# Made by scripts/make_interference_illustrative.py (coarse()).",
           "format: sepsim-table 1",
           'name: "interference_coarse"',
           'description: "ILLUSTRATIVE increments (first paper Figures 8-9 sizes) on a coarse grid, alpha = 0; truth of the calibration examples"',
           "provenance:",
           '  source: "ILLUSTRATIVE: the model of data/aero/interference_illustrative.yaml at alpha = 0"',
           '  method: "scripts/make_interference_illustrative.py coarse(): dCN, dCm at the nodes"',
           '  label: "ILLUSTRATIVE"',
           "interpolation: linear",
           "out_of_range: clamp",
           "axes:  # values below are row-major: the last axis varies fastest"]
    for name, bp in (("dx_over_l", dxs), ("dz_over_l", dzs)):
        out += ['  - name: "%s"' % name, '    units: "nd"', "    breakpoints: [" + ", ".join(fmt(v) for v in bp) + "]"]
    out.append("outputs:")
    for name, f in (("dCN", dcn), ("dCm", dcm)):
        out += ['  - name: "%s"' % name, '    units: "nd"']
        rows = ["      " + ", ".join(fmt(f(dx, dz, 0.0)) for dz in dzs) for dx in dxs]
        out.append("    values: [\n" + ",\n".join(rows) + "]")
    with open("data/calibration/interference_coarse.yaml", "w") as fh:
        fh.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
    coarse()
