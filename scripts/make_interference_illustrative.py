#!/usr/bin/env python3
"""Writes the ILLUSTRATIVE proximity increments of data/aero/:

  interference_illustrative.yaml        the first paper's 110 ft cluster (core: capsule of
                                        radius 8 ft; auxiliary: capsule of 6.5 ft; both 110 ft;
                                        S = 4346 ft^2, c = 110 ft)
  interference_lgbb_illustrative.yaml   the second paper's LGBB pair (capsules of 12 ft radius
                                        over 260.1 ft; S = 24,300 ft^2, c = 260.1 ft)

and data/calibration/interference_coarse.yaml (the calibration examples' synthetic truth,
coarse() below: NOT a physical estimate).

No interference data exist in machine-readable form for these vehicles. The tables are a
SLENDER-BODY ESTIMATE for the outlines the cases fly (lengths in units of L, the vehicle
length; the pair's frame of sim/aero/interference.h: B above O at distance rho = -dz_over_l
from O's axis, B's nose `stagger` L aft of O's nose):

  * O's near field (slender-body theory, the crossflow plane of a body of revolution): a
    source line of strength V S_O'(xi) induces at distance rho the radial velocity
    v_r = V S_O'(xi) / (2 pi rho), i.e. a local flow angle of B away from O
        da(x) = S_O'(stagger + x) / (2 pi rho)          (x: station on B from its nose).
  * B's loads in a flow angle varying along it (slender-body theory):
        dN/dx = rho_air V d/dx (S_B da) ,
    so for a closed body (S_B = 0 at both ends) dCN = 0, and the loads are a pure couple
    (Munk) about any point:
        dCm = 2/(S c) Int_0^l_B S_B(x) da(x) dx
            = 1/(pi rho S c) Int S_B(x) S_O'(stagger + x) dx        (nose away from O +).
  * Capsules: S(x) = pi (R^2 - (R - x)^2) on the nose cap, pi R^2 on the cylinder,
    pi (R^2 - (x - l + R)^2) on the tail cap.
  Hand values: B's cylinder over O's whole nose cap (and O's tail beyond B):
    dCm = + pi R_B^2 R_O^2 / (S c rho); over O's whole tail cap: - pi R_B^2 R_O^2 / (S c rho);
    equal aligned capsules (stagger 0): 0.
  Limits: the near field of slender-body theory is exact for beta rho small against the
  length over which O's area changes; at the cases' Mach numbers it places O's disturbance
  at the station that makes it instead of a Mach-line distance aft (its integral along B,
  and so the size, is the same); incidence between the bodies (dalpha), shocks and their
  reflections (which the first paper's measured increments of about 0.02 include) and drag
  are not estimated: the estimate is an order of magnitude below those measurements.

Run from the repository root:
  python3 scripts/make_interference_illustrative.py
"""
import math


def area(x, R, l):
    """Cross-section area of a capsule (radius R, length l) at station x [L]."""
    if x <= 0.0 or x >= l:
        return 0.0
    if x < R:
        return math.pi * (R * R - (R - x) ** 2)
    if x > l - R:
        return math.pi * (R * R - (x - l + R) ** 2)
    return math.pi * R * R


def darea(x, R, l):
    """dS/dx of the capsule."""
    if x <= 0.0 or x >= l:
        return 0.0
    if x < R:
        return 2.0 * math.pi * (R - x)
    if x > l - R:
        return -2.0 * math.pi * (x - l + R)
    return 0.0


GAUSS3 = [(-math.sqrt(0.6), 5.0 / 9.0), (0.0, 8.0 / 9.0), (math.sqrt(0.6), 5.0 / 9.0)]


def dcm(stagger, rho, g):
    """The slender-body couple on B (header). Exact: the integrand is a polynomial of degree
    <= 3 between the kinks of S_B and S_O', integrated there by 3-point Gauss."""
    kinks = {0.0, g["RB"], g["lB"] - g["RB"], g["lB"]}
    for xi in (0.0, g["RO"], g["lO"] - g["RO"], g["lO"]):
        kinks.add(xi - stagger)
    pts = sorted(k for k in kinks if 0.0 <= k <= g["lB"])
    total = 0.0
    for a, b in zip(pts[:-1], pts[1:]):
        h = 0.5 * (b - a)
        m = 0.5 * (a + b)
        for t, w in GAUSS3:
            x = m + h * t
            total += w * h * area(x, g["RB"], g["lB"]) * darea(stagger + x, g["RO"], g["lO"])
    return total / (math.pi * rho * g["S"] * g["c"])


FT = 1.0
CLUSTER = dict(name="interference_illustrative", L=110.0, RO=8.0 / 110.0, RB=6.5 / 110.0, lO=1.0, lB=1.0,
               S=4346.0 / 110.0 ** 2, c=1.0,
               what="an auxiliary beside a core (the first paper's 110 ft cluster: core capsule R = 8 ft, "
                    "auxiliary capsule R = 6.5 ft, both 110 ft; S = 4346 ft^2, c = 110 ft)")
LGBB = dict(name="interference_lgbb_illustrative", L=260.1, RO=12.0 / 260.1, RB=12.0 / 260.1, lO=1.0, lB=1.0,
            S=24300.0 / 260.1 ** 2, c=1.0,
            what="the LGBB booster beside the orbiter (the second paper's pair: capsules of R = 12 ft over "
                 "260.1 ft; S = 24,300 ft^2, c = 260.1 ft)")

STAGGER = [round(-1.1 + 0.01 * i, 10) for i in range(221)]
DZ = [-2.1, -1.5, -1.0, -0.7, -0.5, -0.4, -0.3, -0.25, -0.2, -0.17, -0.14, -0.12, -0.1, -0.08, -0.06, -0.04]


def fmt(v):
    return "%.6g" % (0.0 if abs(v) < 5e-13 else v)


def write(g):
    method = ("slender-body near field: dCm = 1/(pi rho S c) Int S_B(x) S_O'(stagger + x) dx over B's length, "
              "capsules R_O = %.6g L, R_B = %.6g L, l_O = l_B = 1 L, S = %.6g L^2, c = %.6g L; "
              "dCN = 0 (closed body); scripts/make_interference_illustrative.py"
              % (g["RO"], g["RB"], g["S"], g["c"]))
    out = ["# ILLUSTRATIVE proximity (interference) increments -- NOT measured data.",
           "# A slender-body estimate for %s." % g["what"],
           "# Made by scripts/make_interference_illustrative.py (the estimate, its hand values and",
           "# its limits are in that file's header and in sim/aero/TABLES.md). Axes in the pair's",
           "# frame (sim/aero/interference.h): stagger = B's nose aft of O's nose [L] (set",
           "# mate.dx_over_l to dx_over_l with the noses level), dz_over_l = -rho/L.",
           "format: sepsim-table 1",
           'name: "%s"' % g["name"],
           'description: "ILLUSTRATIVE slender-body increments of %s; not wind-tunnel data"' % g["what"],
           "provenance:",
           '  source: "ILLUSTRATIVE: slender-body theory (near field of O as a source line, Munk couple on B)"',
           '  method: "%s"' % method,
           '  label: "ILLUSTRATIVE"',
           "interpolation: linear",
           "out_of_range: clamp",
           "axes:  # values below are row-major: the last axis varies fastest",
           '  - name: "stagger"', '    units: "nd"',
           "    breakpoints: [" + ", ".join(fmt(v) for v in STAGGER) + "]",
           '  - name: "dz_over_l"', '    units: "nd"',
           "    breakpoints: [" + ", ".join(fmt(v) for v in DZ) + "]",
           "outputs:", '  - name: "dCm"', '    units: "nd"']
    rows = ["      " + ", ".join(fmt(dcm(s, -z, g)) for z in DZ) for s in STAGGER]
    out.append("    values: [\n" + ",\n".join(rows) + "]")
    with open("data/aero/%s.yaml" % g["name"], "w") as fh:
        fh.write("\n".join(out) + "\n")


def main():
    write(CLUSTER)
    write(LGBB)


# The calibration examples' synthetic truth (data/calibration/interference_coarse.yaml):
# a smooth made-up model, kept as it is because the calibration examples fit it.
def envelope(dx, dz):
    return math.exp(-abs(dz) / 1.2) / (1.0 + (dx / 1.5) ** 2)


A_M = 0.02 / envelope(0.0, 0.1)


def coarse_dcm(dx, dz, a):
    return -A_M * envelope(dx, dz) * math.cos(math.pi * dx)


def coarse_dcn(dx, dz, a):
    return -0.04 * envelope(dx, dz) * math.tanh(dz / 0.1) * math.cos(math.radians(a))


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
    for name, f in (("dCN", coarse_dcn), ("dCm", coarse_dcm)):
        out += ['  - name: "%s"' % name, '    units: "nd"']
        rows = ["      " + ", ".join(fmt(f(dx, dz, 0.0)) for dz in dzs) for dx in dxs]
        out.append("    values: [\n" + ",\n".join(rows) + "]")
    with open("data/calibration/interference_coarse.yaml", "w") as fh:
        fh.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
    coarse()
