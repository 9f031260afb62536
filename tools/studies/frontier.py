#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The frontier of issue 9's three targets over the parameter families that can move them.

    tools/studies/frontier.py [--quick] [--seeds 5] [--final-seeds 10] [--out out/frontier]
                      [--doc docs/validation/frontier.md] [--png docs/validation/frontier.png]

Targets: (a) D just before the peak >= 1.3 on the cube (summary.json fractal_dimension_at_peak;
the paper's 1.38), (b) one dominant shear band in the prism in >= 7 of 10 seeds (tools/validate.py's
band test, imported), (c) the cube's failure peak 30 MPa +- 5 %.

Families (each point: cube and prism, seeds 1..N):
  homogeneous   cases/cube.json, cases/prism.json (5 mm lattice, uniform 5 % scatter) with xi/eta
                in 0.45..0.65;
  meso          cases/cube_meso.json, cases/prism_meso.json (2.5 mm lattice, Fuller 5-12 mm
                aggregates) with the bond (interface) strength 0.4..0.9 x the matrix's and the
                aggregate area fraction 0.3..0.5, uniform 5 % scatter;
  meso-weibull  the same with Weibull matrix strengths (modulus 3, 5, 10; the bond and reinforcing
                beams keep the uniform 5 % scatter), area 0.4.
Every point is put at the cube's 30 MPa first: the cube runs with the base eta, xi over the
calibration seeds, and eta, xi are then scaled by one factor (their ratio kept) by the median
peak's ratio to 30 MPa (Eq. 7 is linear in eta and xi, so the pre-peak response scales by it);
the cube and prism are then run at the scaled values and their measured peak is what is reported.
The best points are rerun over --final-seeds seeds. Two bp2d processes at a time.

Writes OUT/frontier.csv (one row per point), the plot (D before the peak against the prism's
one-band fraction, one marker per family, the cube's peak as colour) and a Markdown table that
tools/validate.py includes in docs/validation.md ("The frontier")."""

import argparse
import concurrent.futures as cf
import copy
import csv
import json
import os
import statistics
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tools/studies/ -> the source tree
sys.path.insert(0, os.path.join(ROOT, "tools"))
import validate  # noqa: E402  (the band test)
import bp2d  # noqa: E402  (tools/python, on the path validate puts it)

BP2D = os.path.join(ROOT, "build", "bp2d")
TARGET_PEAK = 30e6
D_TARGET, BAND_TARGET, PEAK_TOL = 1.3, 0.7, 0.05


def load_case(name):
    return json.load(open(os.path.join(ROOT, "cases", name + ".json")))


def variant(base, p, scale):
    """the case base with the point's parameters p and eta, xi = scale x the point's base values"""
    c = copy.deepcopy(base)
    c.setdefault("output", {}).update({"snapshots": 0, "frames": 0, "video": False})
    mats = c["materials"]
    m = mats["matrix"]
    if "ratio" in p:
        m["eta"], m["xi"] = p["eta0"], p["eta0"] * p["ratio"]
    m["eta"], m["xi"] = m["eta"] * scale, m["xi"] * scale
    if "bond" in p:
        mats.setdefault("bond", {}).update({"tensile_strength": p["bond"] * m["tensile_strength"],
                                            "compressive_strength": p["bond"] * m["compressive_strength"]})
    if "area" in p:
        c["mesostructure"]["aggregates"]["area_fraction"] = p["area"]
    if p.get("weibull"):
        scatter = m.pop("strength_scatter", 0.0)
        m.update({"strength_law": "weibull", "weibull_modulus": p["weibull"]})
        for t in ("bond", "reinforcing"):   # the other types keep the uniform scatter
            mats.setdefault(t, {}).update({"strength_law": "uniform", "strength_scatter": scatter})
    return c


def run_one(case, out, seed):
    """bp2d on the case dict; returns the measurements, or None when the case is refused"""
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "in.json")
    json.dump(case, open(path, "w"), indent=1)
    d = os.path.join(out, "run")
    try:
        bp2d.run(path, d, exe=BP2D, seed=seed)
    except bp2d.RunError as e:   # refused: no outputs; failed or interrupted: measured as they stand
        if e.code == 2:
            return dict(refused=e.stderr.strip().splitlines()[-1] if e.stderr.strip() else "refused")
    s = json.load(open(os.path.join(d, "summary.json")))
    peak = s["failure_peak_stress_Pa"] if s.get("failure_peak_load_N", 0) > 0 else s["peak_stress_Pa"]
    model = validate.read_model(os.path.join(d, "model.bin"))
    cracks = validate.read_rows(os.path.join(d, "cracks.csv"))

    class R:
        pass
    run = R()
    run.model = model
    frame = validate.band_frame(run)
    b = validate.classify(frame, [float(c["x_m"]) for c in cracks], [float(c["y_m"]) for c in cracks], seed=seed)
    return dict(peak=peak / 1e6, D=s["fractal_dimension_at_peak"], mode=b["mode"], ratio=b["ratio"],
                angle=b["angle1"], x1=b["x1"], status=s["status"], wall=s["wall_s"], refused=None)


def grid(quick):
    pts = []
    ratios = (0.45, 0.55, 0.65) if quick else (0.45, 0.50, 0.55, 0.60, 0.65, 1.32 / 1.7)
    for r in ratios:   # 1.32 / 1.7: the shipped cube and prism, for reference
        pts.append(dict(family="homogeneous", label="xi/eta %.2f" % r, ratio=r, eta0=1.7))
    bonds, areas = ((0.4, 0.9), (0.4,)) if quick else ((0.4, 0.6, 0.75, 0.9), (0.3, 0.4, 0.5))
    for a in areas:
        for b in bonds:
            pts.append(dict(family="meso", label="bond %.2f, area %.2f" % (b, a), bond=b, area=a))
    for m in ((5,) if quick else (3, 5, 10)):
        for b in ((0.6,) if quick else (0.4, 0.6, 0.9)):
            pts.append(dict(family="meso-weibull", label="Weibull m %d, bond %.2f, area 0.40" % (m, b),
                            bond=b, area=0.4, weibull=m))
    return pts


def bases(p):
    return ("cube", "prism") if p["family"] == "homogeneous" else ("cube_meso", "prism_meso")


def key(p):
    return p["label"].replace(" ", "").replace(",", "_").replace("/", "")


def evaluate(points, seeds, cal_seeds, out, pool, tag):
    """calibrate every point on the cube, then run cube and prism at the scaled eta, xi"""
    cal = {}
    jobs = {}
    for p in points:
        cb, _ = bases(p)
        for s in cal_seeds:
            jobs[pool.submit(run_one, variant(load_case(cb), p, 1.0),
                             os.path.join(out, "runs", key(p), "cal", "s%d" % s), s)] = (key(p), s)
    for f in cf.as_completed(jobs):
        cal.setdefault(jobs[f][0], []).append(f.result())
    scale = {}
    for p in points:
        ok = [r["peak"] for r in cal[key(p)] if not r.get("refused")]
        scale[key(p)] = statistics.median(ok) * 1e6 / TARGET_PEAK if ok else None
    jobs = {}
    for p in points:
        if scale[key(p)] is None:
            continue
        for which, cb in zip(("cube", "prism"), bases(p)):
            for s in seeds:
                jobs[pool.submit(run_one, variant(load_case(cb), p, scale[key(p)]),
                                 os.path.join(out, "runs", key(p), tag, which, "s%d" % s), s)] = (key(p), which, s)
    res = {}
    for f in cf.as_completed(jobs):
        k, which, s = jobs[f]
        res.setdefault(k, {}).setdefault(which, {})[s] = f.result()
    rows = []
    for p in points:
        k = key(p)
        row = dict(family=p["family"], point=p["label"], ratio=p.get("ratio", ""), bond=p.get("bond", ""),
                   area=p.get("area", ""), weibull=p.get("weibull", ""), seeds=len(seeds), scale=scale[k])
        if scale[k] is None:
            row.update(note="refused: " + cal[k][0]["refused"])
            rows.append(row)
            continue
        base = load_case(bases(p)[0])["materials"]["matrix"]
        eta0 = p["eta0"] if "ratio" in p else base["eta"]
        xi0 = p["eta0"] * p["ratio"] if "ratio" in p else base["xi"]
        cube = [res[k]["cube"][s] for s in seeds]
        prism = [res[k]["prism"][s] for s in seeds]
        refused = [r for r in cube + prism if r.get("refused")]
        cube = [r for r in cube if not r.get("refused")]
        prism = [r for r in prism if not r.get("refused")]
        cp, cd = [r["peak"] for r in cube], [r["D"] for r in cube]
        one = sum(r["mode"] == "one band" for r in prism)
        row.update(eta=eta0 * scale[k], xi=xi0 * scale[k],
                   cube_peak_MPa=statistics.median(cp), cube_peak_min=min(cp), cube_peak_max=max(cp),
                   D_peak=statistics.median(cd), D_min=min(cd), D_max=max(cd),
                   prism_one_band=one, prism_runs=len(prism), one_band_fraction=one / max(len(prism), 1),
                   prism_peak_MPa=statistics.median([r["peak"] for r in prism]),
                   cube_hourglass=sum(r["mode"] == "hourglass" for r in cube), cube_runs=len(cube),
                   prism_modes="; ".join("%s %d" % (m, [r["mode"] for r in prism].count(m))
                                         for m in sorted(set(r["mode"] for r in prism))),
                   note=("%d runs refused" % len(refused)) if refused else "")
        row["meets_D"] = row["D_peak"] >= D_TARGET
        row["meets_band"] = row["one_band_fraction"] >= BAND_TARGET
        row["meets_peak"] = abs(row["cube_peak_MPa"] * 1e6 - TARGET_PEAK) <= PEAK_TOL * TARGET_PEAK
        row["targets_met"] = int(row["meets_D"]) + int(row["meets_band"]) + int(row["meets_peak"])
        row["per_seed"] = [dict(seed=s, cube=res[k]["cube"][s], prism=res[k]["prism"][s]) for s in seeds]
        rows.append(row)
    return rows


COLS = ["family", "point", "ratio", "bond", "area", "weibull", "seeds", "scale", "eta", "xi", "cube_peak_MPa",
        "cube_peak_min", "cube_peak_max", "D_peak", "D_min", "D_max", "prism_one_band", "prism_runs",
        "one_band_fraction", "prism_modes", "prism_peak_MPa", "cube_hourglass", "cube_runs", "meets_D",
        "meets_band", "meets_peak", "targets_met", "note"]


def write_csv(rows, path):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, COLS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("%.4g" % v if isinstance(v, float) else v) for k, v in r.items()})


def plot(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7.5, 5))
    marks = {"homogeneous": "s", "meso": "o", "meso-weibull": "^"}
    ok = [r for r in rows if "D_peak" in r]
    sc = None
    shift = {"homogeneous": 0.0, "meso": -0.02, "meso-weibull": 0.02}   # apart where they share a fraction
    for fam, mk in marks.items():
        rs = [r for r in ok if r["family"] == fam and r["stage"] == "screen"]
        if not rs:
            continue
        x = [r["one_band_fraction"] + shift[fam] for r in rs]
        y = [r["D_peak"] for r in rs]
        ax.errorbar(x, y, yerr=[[r["D_peak"] - r["D_min"] for r in rs], [r["D_max"] - r["D_peak"] for r in rs]],
                    fmt="none", ecolor="0.8", lw=0.8, zorder=1)
        sc = ax.scatter(x, y, c=[r["cube_peak_MPa"] for r in rs], cmap="coolwarm", vmin=25, vmax=35, marker=mk,
                        s=60, edgecolors="k", linewidths=0.5, label="%s (%d seeds)" % (fam, rs[0]["seeds"]), zorder=2)
        if fam == "homogeneous":
            for r, xx in zip(rs, x):
                ax.annotate("%.2f" % r["ratio"], (xx, r["D_peak"]), fontsize=6, xytext=(5, 3), textcoords="offset points")
    nf = 0
    for r in ok:
        if r["stage"] == "final":
            nf += 1
            ax.scatter([r["one_band_fraction"] + shift[r["family"]]], [r["D_peak"]], c=[r["cube_peak_MPa"]], cmap="coolwarm", vmin=25,
                       vmax=35, marker=marks[r["family"]], s=160, edgecolors="k", linewidths=1.6, zorder=3)
            ax.annotate("F%d: %s, %.1f MPa" % (nf, r["point"], r["cube_peak_MPa"]), (0.55, 1.02 - 0.05 * nf),
                        xycoords=("axes fraction", "data"), fontsize=6)
            ax.annotate("F%d" % nf, (r["one_band_fraction"] + shift[r["family"]], r["D_peak"]), fontsize=7,
                        xytext=(8, -4), textcoords="offset points", weight="bold")
    ax.axhline(D_TARGET, color="0.4", ls="--", lw=0.8)
    ax.axvline(BAND_TARGET, color="0.4", ls="--", lw=0.8)
    ax.text(BAND_TARGET + 0.01, ax.get_ylim()[0] + 0.02, "target: prism one band >= 7 of 10", fontsize=7, color="0.3")
    ax.text(0.01, D_TARGET + 0.01, "target: D before the peak >= 1.3 (paper 1.38)", fontsize=7, color="0.3")
    ax.set_xlim(-0.05, 1.05)
    ax.set_xlabel("prism: fraction of seeds with one dominant shear band (validate.py band test)")
    ax.set_ylabel("cube: D just before the peak (median; bar: range over seeds)")
    if sc is not None:
        cb = fig.colorbar(sc, ax=ax)
        cb.set_label("cube failure peak [MPa], median (target 30 +- 1.5)")
    ax.legend(fontsize=7, loc="center right")
    ax.set_title("issue 9's frontier; large markers F1..: final candidates, 10 seeds; squares' labels: xi/eta", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def table(rows):
    out = ["| family | point | η, ξ | cube peak MPa, median (range) | D before the peak, median (range) | "
           "prism: one band | prism modes | cube: hourglass | targets met (D, band, peak) |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "D_peak" not in r:
            out.append("| %s | %s | - | %s | | | | | |" % (r["family"], r["point"], r.get("note", "")))
            continue
        out.append("| %s | %s%s | %.3f, %.3f | %.1f (%.1f–%.1f) | %.2f (%.2f–%.2f) | %d of %d | %s | %d of %d | %s%s |" % (
            r["family"], r["point"], " **(%d seeds)**" % r["seeds"] if r["stage"] == "final" else "", r["eta"], r["xi"],
            r["cube_peak_MPa"], r["cube_peak_min"], r["cube_peak_max"], r["D_peak"], r["D_min"], r["D_max"],
            r["prism_one_band"], r["prism_runs"], r["prism_modes"], r["cube_hourglass"], r["cube_runs"],
            "".join("✓" if r[k] else "✗" for k in ("meets_D", "meets_band", "meets_peak")),
            (" (" + r["note"] + ")") if r.get("note") else ""))
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a few points, 2 seeds, no final rerun (a smoke test)")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--cal-seeds", type=int, default=3, help="cube seeds that put a point at 30 MPa")
    ap.add_argument("--final-seeds", type=int, default=10)
    ap.add_argument("--finalists", type=int, default=3, help="best points rerun over --final-seeds")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "frontier"))
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "validation", "frontier.md"))
    ap.add_argument("--png", default=os.path.join(ROOT, "docs", "validation", "frontier.png"))
    ap.add_argument("--replot", action="store_true", help="redraw the plot and table from OUT/frontier.json, no run")
    a = ap.parse_args()
    if a.replot:
        rows = json.load(open(os.path.join(a.out, "frontier.json")))
        plot(rows, a.png)
        md = open(a.doc).read().split("\n\n")
        md[1] = table(rows)
        open(a.doc, "w").write("\n\n".join(md))
        return
    if a.quick:   # into OUT/quick: the full run's frontier.csv/json and docs stay as they are
        a.seeds, a.cal_seeds, a.finalists = 2, 1, 0
        a.out = os.path.join(a.out, "quick")
        a.doc, a.png = os.path.join(a.out, "frontier.md"), os.path.join(a.out, "frontier.png")
    os.makedirs(a.out, exist_ok=True)
    t0 = time.time()
    with cf.ThreadPoolExecutor(max_workers=2) as pool:
        rows = evaluate(grid(a.quick), list(range(1, a.seeds + 1)), list(range(1, a.cal_seeds + 1)), a.out, pool, "screen")
        for r in rows:
            r["stage"] = "screen"
        print("frontier: %d points screened (%.0f s)" % (len(rows), time.time() - t0), file=sys.stderr)
        done = [r for r in rows if "D_peak" in r]
        # finalists: most targets met, then the larger one-band fraction, then D
        best = sorted(done, key=lambda r: (-r["targets_met"], -r["one_band_fraction"], -r["D_peak"]))[:a.finalists]
        finals = []
        if best:
            pts = [p for p in grid(False) if p["label"] in {r["point"] for r in best}]
            finals = evaluate(pts, list(range(1, a.final_seeds + 1)), list(range(1, a.cal_seeds + 1)), a.out, pool, "final")
            for r in finals:
                r["stage"] = "final"
    rows = rows + finals
    write_csv(rows, os.path.join(a.out, "frontier.csv"))
    json.dump(rows, open(os.path.join(a.out, "frontier.json"), "w"), indent=1, default=str)
    os.makedirs(os.path.dirname(a.png), exist_ok=True)
    plot(rows, a.png)
    wall = time.time() - t0
    md = ["Produced by `tools/studies/frontier.py` (%s, %.0f s on this machine, two runs at a time): %d points × %d seeds "
          "(cube and prism each), η and ξ of every point first scaled by one factor to put the cube at 30 MPa "
          "(median of %d calibration seeds); the %d best points rerun over %d seeds (bold). ✓/✗: D before the "
          "peak ≥ %.1f (median), prism one band in ≥ %d %% of the seeds, cube peak within ±%d %% of 30 MPa (median)." %
          (time.strftime("%Y-%m-%d"), wall, len(rows) - len(finals), a.seeds, a.cal_seeds, len(finals), a.final_seeds,
           D_TARGET, round(100 * BAND_TARGET), round(100 * PEAK_TOL)), "", table(rows), "",
          "![frontier](validation/frontier.png)", ""]
    os.makedirs(os.path.dirname(a.doc), exist_ok=True)
    open(a.doc, "w").write("\n".join(md))
    print(table(rows))
    print("frontier: wrote %s, %s, %s (%.0f s)" % (os.path.join(a.out, "frontier.csv"), a.png, a.doc, wall), file=sys.stderr)


if __name__ == "__main__":
    main()
