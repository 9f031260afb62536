#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The voided prism's two void modes against the intact prism of the same seed (issue 25 §2):
`prism_voids` with defects.voids.mode "remove" and "break", and `prism`, seeds 1..N, measured with
tools/validate.py's own functions (the failure peak, the band test, coincide), plus the Pearson
correlation of the crack-density maps (cells of two diameters) with the intact prism's.

  tools/studies/voids_mode.py [--seeds 10] [--out out/voids_mode] [--jobs 2] [--bp2d build/bp2d] [--doc FILE]

Writes a Markdown table to --doc (default docs/validation/prism_voids_mode.md) and prints it."""

import argparse
import concurrent.futures
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tools/ (validate.py)
import validate  # noqa: E402
import bp2d  # noqa: E402  (tools/python, on the path validate puts it)

# (label, case, --set overrides). The voided case keeps dt 0.9 us in both modes: removed voids
# lower the lattice's bound to 0.975 us (the rims' particles); broken ones keep it (1.04 us) but
# leave the voids' particles held by contacts alone, whose bound is 0.939 us (at 1 us seed 6
# blew up at step 5010)
VARIANTS = [("intact", "prism", ()),
            ("remove", "prism_voids", ("defects.voids.mode=\"remove\"", "solver.dt=9e-7")),
            ("break", "prism_voids", ("defects.voids.mode=\"break\"", "solver.dt=9e-7"))]
LABEL = {"intact": "intact (`prism`, dt 1 µs)", "remove": "`\"remove\"`", "break": "`\"break\"`"}


def run_one(exe, out, name, case, sets, seed):
    d = os.path.join(out, name.replace(", ", "_").replace(" ", "_"), "seed%d" % seed)
    os.makedirs(os.path.dirname(d), exist_ok=True)
    done = os.path.join(d, "summary.json")
    t0 = time.time()
    if not os.path.exists(done) or '"completed"' not in open(done).read():
        bp2d.run(os.path.join(validate.ROOT, "cases", case + ".json"), d, exe=exe,
                 sets=["seed=%d" % seed, "output.frames=0", "output.snapshots=%d" % validate.SNAPSHOTS] + list(sets))
    return d, time.time() - t0


def density(run, cell):
    m = run.model
    nx = max(1, int(round((m["right"] - m["left"]) / cell)))
    ny = max(1, int(round((m["top"] - m["bottom"]) / cell)))
    h, _, _ = np.histogram2d(run.cx, run.cy, bins=[nx, ny], range=[[m["left"], m["right"]], [m["bottom"], m["top"]]])
    return h.ravel()


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--out", default=os.path.join(validate.ROOT, "out", "voids_mode"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--bp2d", default=validate.BP2D)
    ap.add_argument("--doc", default=os.path.join(validate.ROOT, "docs", "validation", "prism_voids_mode.md"))
    a = ap.parse_args()
    t0 = time.time()
    jobs = {}
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        for name, case, sets in VARIANTS:
            for s in range(1, a.seeds + 1):
                jobs[(name, s)] = pool.submit(run_one, a.bp2d, a.out, name, case, sets, s)
    runs = {k: validate.Run(f.result()[0]) for k, f in jobs.items()}
    wall = {k: r.summary["wall_s"] for k, r in runs.items()}  # bp2d's own, also for a run reused from --out
    M = {k: validate.measure(r, k[1]) for k, r in runs.items()}
    d = validate.diameter(runs[("intact", 1)].model)
    rows = []
    w = rows.append
    w("| voids | failure peak MPa, median (range) | modes at the end (band test) | one band | dominant crack coincides "
      "with the intact prism's, same seed | crack-density correlation with the intact prism, median (range) | "
      "per seed: coincides (peak MPa) |")
    w("|---|---|---|---|---|---|---|")
    for name, _, _ in VARIANTS:
        ms = [M[(name, s)] for s in range(1, a.seeds + 1)]
        peaks = [m["peak"] for m in ms]
        one = sum(m["band"]["mode"] == "one band" for m in ms)
        if name == "intact":
            co, corr, per = "-", "-", "-"
        else:
            flags = [validate.coincide(M[(name, s)]["band"], M[("intact", s)]["band"]) for s in range(1, a.seeds + 1)]
            cs = [float(np.corrcoef(density(runs[(name, s)], 2 * d), density(runs[("intact", s)], 2 * d))[0, 1])
                  for s in range(1, a.seeds + 1)]
            co = "%d of %d" % (sum(flags), a.seeds)
            corr = "%+.2f (%+.2f to %+.2f)" % (np.median(cs), min(cs), max(cs))
            per = ", ".join("%d: %s (%.1f)" % (s, "yes" if f else "no", p) for s, f, p in zip(range(1, a.seeds + 1), flags, peaks))
        w("| %s | %.1f (%.1f–%.1f) | %s | %d of %d | %s | %s | %s |" %
          (LABEL[name], np.median(peaks), min(peaks), max(peaks),
           validate.modes([m["band"] for m in ms]), one, a.seeds, co, corr, per))
    w("")
    w("Wall time per run (summary.json's `wall_s`, s), median (range): " + "; ".join(
        "%s %.1f (%.1f–%.1f)" % (name, np.median([wall[(name, s)] for s in range(1, a.seeds + 1)]),
                                 min(wall[(name, s)] for s in range(1, a.seeds + 1)),
                                 max(wall[(name, s)] for s in range(1, a.seeds + 1)))
        for name, _, _ in VARIANTS) + "; %d runs, %d at a time on a shared 2-core machine." % (len(jobs), a.jobs))
    text = "\n".join(rows) + "\n"
    os.makedirs(os.path.dirname(a.doc), exist_ok=True)
    open(a.doc, "w").write(text)
    print(text)


if __name__ == "__main__":
    main()
