#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Seed statistics of a meso-structure case under a few parameter variants.

    tools/meso_explore.py CASE.json [--seeds 10] [--variant "name:key=value,key=value" ...]
                          [--bp2d build/bp2d] [--out /tmp/meso_explore]

Runs CASE once per seed (--set seed=N) and variant, one run at a time (the machine is shared),
and prints per variant the median and range over the seeds of the failure peak [MPa], the
fractal dimension at it, the wall time, and how many runs formed one dominant shear band (the
band measure of tools/validate.py: the straight band three paper diameters wide, 7.5 mm, holding
the most broken-beam midpoints in each inclined family; one dominant band when the larger
holds over 1.3 x the smaller). A variant is a name and --set assignments; "base" is the case.
"""
import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def bands(cracks, left, right, bottom, top, half_width=3.75e-3):
    x = [float(c["x_m"]) for c in cracks]
    y = [float(c["y_m"]) for c in cracks]
    n = max(len(x), 1)
    ymid = 0.5 * (bottom + top)
    out = {}
    for fam, angles in (("+", range(15, 76, 2)), ("-", range(105, 166, 2))):
        best = 0
        for a in angles:
            th = math.radians(a)
            nx, ny = -math.sin(th), math.cos(th)
            d = sorted(xi * nx + yi * ny for xi, yi in zip(x, y))
            xc = left
            while xc < right:
                c = xc * nx + ymid * ny
                lo = bisect_left(d, c - half_width)
                hi = bisect_right(d, c + half_width)
                best = max(best, hi - lo)
                xc += 0.25 * half_width
        out[fam] = best / n
    return out


from bisect import bisect_left, bisect_right  # noqa: E402


def run(bp2d, case, out, sets):
    args = [bp2d, case, "--out", out, "--overwrite", "--quiet", "--set", "output.frames=0", "--set", "output.snapshots=0"]
    for s in sets:
        args += ["--set", s]
    if subprocess.run(args, check=False).returncode == 2:
        return None  # refused (bad input): said on stderr
    s = json.load(open(os.path.join(out, "summary.json")))
    c = json.load(open(os.path.join(out, "case.json")))
    with open(os.path.join(out, "cracks.csv")) as f:
        cracks = list(csv.DictReader(f))
    W, H = c["specimen"]["width"], c["specimen"]["height"]
    ox, oy = c["specimen"]["origin_x"], c["specimen"]["origin_y"]
    b = bands(cracks, ox, ox + W, oy, oy + H)
    hi, lo = max(b.values()), min(b.values())
    peak = s["failure_peak_stress_Pa"] if s.get("failure_peak_load_N", 0) > 0 else s["peak_stress_Pa"]
    return dict(peak=peak * 1e-6, D=s["fractal_dimension_at_peak"], wall=s["wall_s"], status=s["status"],
                one_band=hi > 1.3 * max(lo, 1e-9), dominance=hi / max(lo, 1e-9), broken=s["broken_by_type"],
                agg=s["aggregate_area_fraction"])


def stat(v):
    return "%.3g [%.3g, %.3g]" % (statistics.median(v), min(v), max(v))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("case")
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--first-seed", type=int, default=1)
    ap.add_argument("--variant", action="append", default=[])
    ap.add_argument("--bp2d", default=os.path.join(ROOT, "build", "bp2d"))
    ap.add_argument("--out", default="/tmp/meso_explore")
    a = ap.parse_args()
    variants = [("base", [])]
    for v in a.variant:
        name, _, sets = v.partition(":")
        variants.append((name, [s for s in sets.split(",") if s]))
    print("| variant | failure peak MPa | D at peak | one band | wall s | aggregate area |")
    print("|---|---|---|---|---|---|")
    for name, sets in variants:
        rs = []
        for seed in range(a.first_seed, a.first_seed + a.seeds):
            out = os.path.join(a.out, name, "seed%d" % seed)
            r = run(a.bp2d, a.case, out, sets + ["seed=%d" % seed])
            if r:
                rs.append(r)
        if not rs:
            print("| %s | refused |" % name)
            continue
        bad = [r["status"] for r in rs if r["status"] != "completed"]
        print("| %s | %s | %s | %d of %d | %s | %s |%s" % (
            name + ("" if not sets else " (" + ", ".join(sets) + ")"), stat([r["peak"] for r in rs]),
            stat([r["D"] for r in rs]), sum(r["one_band"] for r in rs), len(rs), stat([r["wall"] for r in rs]),
            stat([r["agg"] for r in rs]), (" not completed: %s" % bad) if bad else ""))
        sys.stdout.flush()


if __name__ == "__main__":
    main()
