#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""How each damping kind keeps a mirror-symmetric specimen symmetric (issue 25, damping): the
shipped cube with no strength scatter and no failure (mirror-symmetric about its vertical axis:
lattice, platens, loading), run with local, viscous and no damping; at every snapshot the
asymmetry max over particle pairs (p, its mirror) of |ux_p + ux_mirror|, |uy_p - uy_mirror|,
|theta_p + theta_mirror| r, over the largest |u| then.

  tools/studies/symmetry.py [--bp2d build/bp2d] [--out out/symmetry] [--snapshots 40]

Prints a Markdown table: the asymmetry at steps spread over the run, per damping kind."""

import argparse
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))  # tools/python
from bp2d import read_model, read_snapshot, read_snapshot_index, read_summary  # noqa: E402
from bp2d import run as bp2d_run  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tools/studies/ -> the source tree
KINDS = [("local 0.7 (shipped)", ["solver.damping_kind=\"local\"", "solver.damping=0.7"]),
         ("viscous 2000/s", ["solver.damping_kind=\"viscous\"", "solver.damping=2000"]),
         ("none", ["solver.damping=0"])]


def mirror_pairs(m):
    x, y = m["x0"], m["y0"]
    mid = m["left"] + m["right"]
    key = {(round(xi * 1e9), round(yi * 1e9)): k for k, (xi, yi) in enumerate(zip(x, y))}
    pair = np.array([key[(round((mid - xi) * 1e9), round(yi * 1e9))] for xi, yi in zip(x, y)])
    return pair


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bp2d", default=os.path.join(ROOT, "build", "bp2d"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "symmetry"))
    ap.add_argument("--snapshots", type=int, default=40)
    ap.add_argument("--max-displacement", type=float, default=0.2e-3)
    a = ap.parse_args()
    rows = {}
    for name, sets in KINDS:
        d = os.path.join(a.out, name.split()[0])
        bp2d_run(os.path.join(ROOT, "cases", "cube.json"), d, exe=a.bp2d,
                 sets=["output.frames=0", "output.snapshots=%d" % a.snapshots,
                       "materials.matrix.strength_scatter=0", "failure.enabled=false",
                       "loading.max_displacement=%g" % a.max_displacement] + list(sets))
        m = read_model(os.path.join(d, "model.bin"))
        pair = mirror_pairs(m)
        idx = read_snapshot_index(os.path.join(d, "snapshots", "index.csv"))
        out = []
        for f in idx["file"]:
            s = read_snapshot(os.path.join(d, f))
            scale = max(np.abs(s["ux"]).max(), np.abs(s["uy"]).max(), 1e-300)
            asym = max(np.abs(s["ux"] + s["ux"][pair]).max(), np.abs(s["uy"] - s["uy"][pair]).max(),
                       np.abs((s["theta"] + s["theta"][pair]) * m["radius"]).max())
            out.append((s["step"], asym / scale if scale > 1e-300 else 0.0))
        rows[name] = (out, read_summary(os.path.join(d, "summary.json"))["wall_s"])
    steps = [st for st, _ in rows[KINDS[0][0]][0]]
    want = [25, 100, 150, 200, 250, 300, 350, 375, 400, 500, 600, 800, 1200, 1600, 2000]
    pick = sorted({min(range(len(steps)), key=lambda k: abs(steps[k] - w)) for w in want})
    print("| damping | " + " | ".join("step %d" % steps[k] for k in pick) + " | wall s |")
    print("|---|" + "---|" * (len(pick) + 1))
    for name, _ in KINDS:
        out, wall = rows[name]
        print("| %s | " % name + " | ".join("%.1e" % out[k][1] for k in pick) + " | %.2f |" % wall)


if __name__ == "__main__":
    main()
