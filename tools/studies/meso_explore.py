#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Seed statistics of a meso-structure case under a few parameter variants.

    tools/studies/meso_explore.py CASE.json [--seeds 10] [--variant "name:key=value,key=value" ...]
                          [--bp2d build/bp2d] [--out /tmp/meso_explore]

Runs CASE once per seed (--set seed=N) and variant, one run at a time (the machine is shared),
and prints per variant the median and range over the seeds of the failure peak [MPa], the
fractal dimension at it, the wall time, and how many runs formed one dominant shear band
(tools/validate.py's band test, imported: the second band, searched at least 30 degrees from the
first, holds less than half the first's cracks or is not above chance). A variant is a name and
--set assignments; "base" is the case.

    tools/studies/meso_explore.py pairs INTACT.json VOIDED.json [--modes remove,break] [--seeds 10]
                          [--doc FILE]

The voided case in each defects.voids.mode against the intact case over the same seeds: the
failure peak and whether the dominant crack coincides with the intact one's on the same seed
(tools/validate.py's coincide: angle within 20 degrees, x at mid-height within 7.5 mm).

    tools/studies/meso_explore.py ladder CASE.json [--velocities 0.1,0.05,0.01,0.005,0.0025] [--seeds 3]
                          [--max-displacement M] [--doc FILE] [--png FILE]

The load left at twice the failure peak's displacement, as a share of the peak, per loading
velocity (loading.stop_load_fraction 0, output.snapshots 0, loading.max_displacement M).
    tools/studies/meso_explore.py ladder-plot PNG NAME=LADDER.json ...   several ladders in one plot
Two bp2d processes at a time for pairs and ladder.
"""
import concurrent.futures as cf
import argparse
import csv
import json
import math
import os
import statistics
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tools/studies/ -> the source tree


sys.path.insert(0, os.path.join(ROOT, "tools"))
import validate  # noqa: E402  (the band test, tools/validate.py)
import bp2d  # noqa: E402  (tools/python, on the path validate puts it)


def band(d, seed):
    """tools/validate.py's band test on the run in d (cracks.csv at the end of the run)"""
    class R:
        pass
    run = R()
    run.model = validate.read_model(os.path.join(d, "model.bin"))
    with open(os.path.join(d, "cracks.csv")) as f:
        cracks = list(csv.DictReader(f))
    return validate.classify(validate.band_frame(run), [float(c["x_m"]) for c in cracks],
                             [float(c["y_m"]) for c in cracks], seed=seed)


def run(exe, case, out, sets):
    try:
        bp2d.run(case, out, exe=exe, sets=["output.frames=0", "output.snapshots=0"] + list(sets))
    except bp2d.RunError as e:
        sys.stderr.write(e.stderr)
        if e.code == 2:
            return None  # refused (bad input): said on stderr
    return measure(out)


def measure(out):
    s = json.load(open(os.path.join(out, "summary.json")))
    seed = json.load(open(os.path.join(out, "case.json")))["seed"]
    b = band(out, seed)
    peak = s["failure_peak_stress_Pa"] if s.get("failure_peak_load_N", 0) > 0 else s["peak_stress_Pa"]
    return dict(peak=peak * 1e-6, D=s["fractal_dimension_at_peak"], wall=s["wall_s"], status=s["status"],
                one_band=b["mode"] == "one band", band=b, broken=s["broken_by_type"],
                agg=s["aggregate_area_fraction"])


def stat(v):
    return "%.3g [%.3g, %.3g]" % (statistics.median(v), min(v), max(v))


def after_peak(out):
    """the load at twice the failure peak's displacement over the peak (None: not reached)"""
    s = json.load(open(os.path.join(out, "summary.json")))
    fp, fd = s.get("failure_peak_load_N", 0), s.get("displacement_at_failure_peak_m", 0)
    if fp <= 0:
        return None, None
    with open(os.path.join(out, "curve.csv")) as f:
        after = [float(r["load_N"]) for r in csv.DictReader(f) if float(r["displacement_m"]) >= 2 * fd]
    return (after[0] / fp if after else None), fd


def pairs(a):
    """the voided case per void mode against the intact one, same seeds (two runs at a time)"""
    modes = a.modes.split(",")
    seeds = list(range(a.first_seed, a.first_seed + a.seeds))
    jobs = {}
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        for s in seeds:
            jobs[pool.submit(run, a.bp2d, a.intact, os.path.join(a.out, "intact", "seed%d" % s), ["seed=%d" % s])] = ("intact", s)
            for m in modes:
                jobs[pool.submit(run, a.bp2d, a.voided, os.path.join(a.out, m, "seed%d" % s),
                                 ["seed=%d" % s, "defects.voids.mode=%s" % m])] = (m, s)
        res = {}
        for f in cf.as_completed(jobs):
            res[jobs[f]] = f.result()
    lines = ["| voids | failure peak MPa, median (range) | D at peak | modes (band test) | one band | "
             "dominant crack coincides with the intact prism's, same seed | per seed: coincides (peak MPa) |",
             "|---|---|---|---|---|---|---|"]
    for m in ["intact"] + modes:
        rs = [res[(m, s)] for s in seeds]
        co = [validate.coincide(res[(m, s)]["band"], res[("intact", s)]["band"]) for s in seeds]
        names = [r["band"]["mode"] for r in rs]
        lines.append("| %s | %s | %s | %s | %d of %d | %s | %s |" % (
            m if m == "intact" else '`"%s"`' % m, validate.rng_of([r["peak"] for r in rs], "%.1f"),
            validate.rng_of([r["D"] for r in rs]),
            ", ".join("%s %d" % (k, names.count(k)) for k in sorted(set(names), key=lambda k: -names.count(k))),
            sum(r["one_band"] for r in rs), len(rs), "-" if m == "intact" else "%d of %d" % (sum(co), len(co)),
            "-" if m == "intact" else ", ".join("%d: %s (%.1f)" % (s, "yes" if c else "no", r["peak"])
                                                 for s, c, r in zip(seeds, co, rs))))
    text = "\n".join(lines)
    print(text)
    if a.doc:
        open(a.doc, "w").write(text + "\n")


def ladder(a):
    """post-peak load against the loading velocity (two runs at a time)"""
    vs = [float(v) for v in a.velocities.split(",")]
    seeds = list(range(a.first_seed, a.first_seed + a.seeds))
    sets = ["output.snapshots=0", "loading.stop_load_fraction=0", "loading.max_displacement=%g" % a.max_displacement]
    jobs = {}
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        for v in sorted(vs):    # the slow ones first: they take longest
            for s in seeds:
                out = os.path.join(a.out, "v%g" % v, "seed%d" % s)
                done = a.reuse and os.path.exists(os.path.join(out, "summary.json"))
                jobs[pool.submit(lambda o, ss, done: ((measure(o) if done else run(a.bp2d, a.case, o, ss)), after_peak(o)),
                                 out, sets + ["seed=%d" % s, "loading.velocity=%g" % v], done)] = (v, s)
        res = {}
        for f in cf.as_completed(jobs):
            res[jobs[f]] = f.result()
    name = os.path.splitext(os.path.basename(a.case))[0]
    lines = ["| `%s`, loading.velocity [m/s] | failure peak MPa | at mm | load left at 2x its displacement, %% of the peak, per seed | median | wall s |" % name,
             "|---|---|---|---|---|---|"]
    table = []
    for v in sorted(vs, reverse=True):
        rs = [res[(v, s)] for s in seeds]
        left = [r[1][0] for r in rs]
        ok = [x for x in left if x is not None]
        med = statistics.median(ok) if ok else None
        table.append((v, left, med))
        lines.append("| %g | %s | %s | %s | %s | %s |" % (
            v, validate.rng_of([r[0]["peak"] for r in rs], "%.1f"), validate.rng_of([r[1][1] * 1e3 if r[1][1] else None for r in rs], "%.3f"),
            " / ".join("-" if x is None else "%.0f" % (100 * x) for x in left), "-" if med is None else "%.0f" % (100 * med),
            validate.rng_of([r[0]["wall"] for r in rs], "%.0f")))
    lines.append("\nA `-`: no failure peak (the load never fell 10 %% below its running maximum) within "
                 "loading.max_displacement = %g mm; that seed's peak is then the largest load." % (a.max_displacement * 1e3))
    text = "\n".join(lines)
    print(text)
    if a.doc:
        open(a.doc, "w").write(text + "\n")
        json.dump([dict(velocity=v, left=l, median=m) for v, l, m in table],
                  open(os.path.splitext(a.doc)[0] + ".json", "w"), indent=1)
    if a.png:
        ladder_plot([os.path.splitext(a.doc)[0] + ".json"] if a.doc else [], a.png, [name])


def ladder_plot(jsons, png, names):
    """the ladders' medians (lines) and seeds (dots) against the velocity, one colour per case"""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    for path, name, colour in zip(jsons, names, ("tab:blue", "tab:orange", "tab:green")):
        table = json.load(open(path))
        for t in table:
            ys = [100 * x for x in t["left"] if x is not None]
            ax.plot([t["velocity"]] * len(ys), ys, "o", color=colour, ms=5, alpha=0.5)
        ok = [t for t in table if t["median"] is not None]
        ax.plot([t["velocity"] for t in ok], [100 * t["median"] for t in ok], "-", color=colour,
                label="%s, median of %d seeds" % (name, len(table[0]["left"])))
    ax.set_xscale("log")
    ax.set_xlabel("loading.velocity [m/s]")
    ax.set_ylabel("load at 2x the peak displacement [% of peak]")
    ax.set_ylim(-5, 105)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png, dpi=100)
    plt.close(fig)


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "ladder-plot":   # ladder-plot PNG NAME=LADDER.json ...
        ladder_plot([v.split("=", 1)[1] for v in sys.argv[3:]], sys.argv[2], [v.split("=", 1)[0] for v in sys.argv[3:]])
        return
    if len(sys.argv) > 1 and sys.argv[1] in ("pairs", "ladder"):
        cmd = sys.argv.pop(1)
        ap = argparse.ArgumentParser(prog="meso_explore.py " + cmd)
        if cmd == "pairs":
            ap.add_argument("intact")
            ap.add_argument("voided")
            ap.add_argument("--modes", default="remove,break")
        else:
            ap.add_argument("case")
            ap.add_argument("--velocities", default="0.1,0.05,0.01,0.005,0.0025")
            ap.add_argument("--max-displacement", type=float, default=0.26e-3)
            ap.add_argument("--png", default=None)
            ap.add_argument("--reuse", action="store_true", help="measure the runs already in --out instead of rerunning them")
        ap.add_argument("--seeds", type=int, default=10 if cmd == "pairs" else 3)
        ap.add_argument("--first-seed", type=int, default=1)
        ap.add_argument("--bp2d", default=os.path.join(ROOT, "build", "bp2d"))
        ap.add_argument("--out", default="/tmp/meso_explore_" + cmd)
        ap.add_argument("--doc", default=None)
        a = ap.parse_args()
        (pairs if cmd == "pairs" else ladder)(a)
        return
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
