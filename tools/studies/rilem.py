#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Platen friction x slenderness (the RILEM TC 148-SSC round robin) from the sweep
cases/sweeps/rilem.json: the failure peak against h/d and platen friction, and whether the
post-peak stress against the post-peak displacement (displacement minus the displacement at the
peak, not a strain) collapses for the different h/d. Writes docs/validation/rilem.md and
docs/validation/rilem.png; every number from the runs in the sweep folder.
   build/bp2d sweep cases/sweeps/rilem.json --out out/sweeps/rilem -j2
   build/bp2d sweep cases/sweeps/rilem_cube.json --out out/sweeps/rilem_cube -j2
   tools/studies/rilem.py [--runs out/sweeps] [--doc docs/validation/rilem.md]
Reads the runs with the bp2d package (tools/python); Debian's python3-numpy and python3-matplotlib."""

import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))  # tools/python
import bp2d  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tools/studies/ -> the source tree
# post-peak displacements at which the curves are compared [m]
AT = [0.05e-3, 0.1e-3, 0.2e-3, 0.3e-3, 0.5e-3]
GRID = np.linspace(0, 0.6e-3, 121)  # the figure's post-peak displacement axis [m]


def med(a, fmt="%.1f"):
    return bp2d.median_range(a, fmt)


def post_peak(run):
    """(the failure peak [Pa], its displacement [m], post-peak displacement [m], stress [Pa]) of a
    run, the post-peak part only; None without a failure peak."""
    s = run.summary
    peak = s.get("failure_peak_stress_Pa") or 0
    if not peak > 0:
        return None
    d_peak = s["displacement_at_failure_peak_m"]
    c = run.curve
    after = c["displacement_m"] >= d_peak
    return peak, d_peak, c["displacement_m"][after] - d_peak, c["stress_Pa"][after]


def fall_to(curve, level):
    """The post-peak displacement [m] at which the stress first falls to `level` x the failure
    peak (NaN if it never does)."""
    peak, _, d, s = curve
    below = np.nonzero(s <= level * peak)[0]
    return d[below[0]] if len(below) else np.nan


def spread_of(vals):
    """max - min of the finite values, as text ("-" with fewer than two)."""
    v = np.asarray(vals, dtype=float)
    v = v[np.isfinite(v)]
    return "%.2f" % (v.max() - v.min()) if len(v) > 1 else "-"


def at(curve, x):
    """The curve's stress over its peak at post-peak displacement x (NaN past the run's end)."""
    peak, _, d, s = curve
    return np.interp(x, d, s / peak, right=np.nan)


def draw(ax, what, frictions, heights, width, cells, colours):
    """One sweep's row of the figure: the peak against h/d, then the post-peak curves per friction."""
    for k, f in enumerate(frictions):
        x = [h / width for h in heights]
        y = [[p[0] / 1e6 for _, p in cells.get((f, h), []) if p] for h in heights]
        m = [np.median(v) if v else np.nan for v in y]
        lo = [min(v) if v else np.nan for v in y]
        hi = [max(v) if v else np.nan for v in y]
        ax[0].errorbar(x, m, yerr=[np.subtract(m, lo), np.subtract(hi, m)], marker="o", capsize=3,
                       label="friction %g" % f, color=colours[k])
    ax[0].set_xscale("log")
    ax[0].set_xticks([h / width for h in heights])
    ax[0].set_xticklabels(["%g" % (h / width) for h in heights])
    ax[0].minorticks_off()
    ax[0].set_title(what.split(" (")[0], fontsize=9)
    ax[0].set_xlabel("h/d")
    ax[0].set_ylabel("failure peak [MPa]")
    ax[0].legend()
    for k, f in enumerate(frictions):
        axk = ax[1 + k]
        for j, h in enumerate(heights):
            curves = [p for _, p in cells.get((f, h), []) if p]
            if not curves:
                continue
            ys = np.array([at(c, GRID) for c in curves])
            axk.plot(GRID * 1e3, np.nanmedian(ys, axis=0), color=colours[j], label="h/d %g" % (h / width))
            axk.fill_between(GRID * 1e3, np.nanmin(ys, axis=0), np.nanmax(ys, axis=0), color=colours[j], alpha=0.2)
        axk.set_xlabel("post-peak displacement δ − δ_peak [mm]")
        axk.set_ylabel("stress / failure peak")
        axk.set_title("%s\nplaten friction %g" % (what.split(" (")[0], f), fontsize=9)
        axk.set_ylim(0, 1.6)
        axk.legend()


SWEEPS = [("rilem", "the laboratory cases' calibrated material (η 7.645, ξ 1.201: ft/fc 0.10)"),
          ("rilem_cube", "the paper's cube material (η 1.7, ξ 1.32: ft/fc 0.34), for comparison")]


def section(w, sw, name, what):
    """One sweep's tables, written with w; returns what the figure needs."""
    t = sw.table
    frictions = sorted(set(t["loading.platen_friction"].tolist()))
    heights = sorted(set(t["specimen.height"].tolist()))
    width = float(sw.run(0).case["specimen"]["width"])
    cells = {}  # (friction, height) -> list of (run, post-peak curve or None)
    for i in range(len(sw)):
        if t["status"][i] != "completed":
            continue
        r = sw.run(i)
        cells.setdefault((t["loading.platen_friction"][i], t["specimen.height"][i]), []).append((r, post_peak(r)))
    done = sum(len(v) for v in cells.values())

    w("### %s\n" % (what[0].upper() + what[1:].split(" (")[0]))
    w("`bp2d sweep cases/sweeps/%s.json --out out/sweeps/%s -j2` (%d members completed of %d): %.0f mm wide "
      "specimens of %s, h/d %s, platen friction %s, %d seeds each. Median (min–max) over the seeds.\n"
      % (name, name, done, len(sw), width * 1e3, what, ", ".join("%g" % (h / width) for h in heights),
         " and ".join("%g" % f for f in frictions), len(sw) // (len(frictions) * len(heights))))
    w("| platen friction | " + " | ".join("h/d %g" % (h / width) for h in heights) + " |")
    w("|---" * (len(heights) + 1) + "|")
    for f in frictions:
        row = []
        for h in heights:
            runs = cells.get((f, h), [])
            peaks = [p[0] / 1e6 for _, p in runs if p]
            largest = [r.summary["peak_stress_Pa"] / 1e6 for r, _ in runs]
            cell = med(peaks) + " MPa" if peaks else "no failure peak (%d of %d)" % (len(runs), len(runs))
            if peaks and len(peaks) < len(runs):
                cell += "; %d of %d without a failure peak" % (len(runs) - len(peaks), len(runs))
            jam = [l for (r, p), l in zip(runs, largest) if p and l > 1.2 * p[0] / 1e6]
            if jam or len(peaks) < len(runs):
                cell += "; largest stress %s" % med(largest)
            row.append(cell)
        w("| %g | %s |" % (f, " | ".join(row)))
    w("")
    w("Failure peak: the largest stress before the load first falls 10 % below its running maximum "
      "(`failure_peak_stress_Pa`); \"largest stress\" is the run's largest, given when it differs from the failure "
      "peak by over 20 % (the broken specimen re-hardens between the platens) or when a run has no failure peak.\n")

    # the peak's dependence on h/d, per friction: the ratio of the medians at the extremes
    for f in frictions:
        meds = [np.median([p[0] for _, p in cells.get((f, h), []) if p] or [np.nan]) for h in heights]
        if np.isfinite(meds[0]) and np.isfinite(meds[-1]):
            w("- friction %g: the median failure peak at h/d %g over that at h/d %g is %.2f (%.1f, %.1f MPa)."
              % (f, heights[0] / width, heights[-1] / width, meds[0] / meds[-1], meds[0] / 1e6, meds[-1] / 1e6))
        else:
            w("- friction %g: no ratio of the failure peaks at h/d %g and %g (a cell without one)."
              % (f, heights[0] / width, heights[-1] / width))
    w("")

    # the collapse: the median over the seeds of stress / failure peak at fixed post-peak
    # displacement, per h/d; the spread over h/d is max - min of those medians. The same against
    # the post-peak strain (displacement / height) at the same strains of the h/d 1 specimen.
    w("Post-peak stress over the failure peak, median over the seeds, at fixed post-peak displacement "
      "δ − δ_peak; \"spread\" is the largest minus the smallest of the h/d medians (a collapse makes it small). "
      "\"spread in strain\" compares the h/d at the same post-peak strain (δ − δ_peak)/h instead, taken at the "
      "strains the h/d 1 specimen has at those displacements.\n")
    h_ref = min(heights, key=lambda h: abs(h / width - 1))
    w("| platen friction | δ − δ_peak [mm] | " + " | ".join("h/d %g" % (h / width) for h in heights)
      + " | spread | spread in strain |")
    w("|---" * (len(heights) + 4) + "|")
    collapse = {}
    for f in frictions:
        for x in AT:
            vals, vals_strain = [], []
            for h in heights:
                curves = [p for _, p in cells.get((f, h), []) if p]
                vals.append(np.nanmedian([at(c, x) for c in curves]) if curves else np.nan)
                vals_strain.append(np.nanmedian([at(c, x * h / h_ref) for c in curves]) if curves else np.nan)
            collapse[(f, x)] = (spread_of(vals), spread_of(vals_strain))
            w("| %g | %.2f | %s | %s | %s |" % (f, x * 1e3, " | ".join("%.2f" % v if np.isfinite(v) else "-" for v in vals),
                                                 *collapse[(f, x)]))
    w("")
    w("The first softening branch alone (robust to a later re-hardening): the post-peak displacement at which the "
      "stress first falls to 75, 50 and 25 %% of the failure peak [mm], median (min–max) over the seeds that get there "
      "[how many of the seeds with a failure peak]; \"max/min\" is the ratio of the largest to the smallest h/d median (1 is a perfect collapse), the same "
      "for the post-peak strain (δ − δ_peak)/h (a collapse in displacement makes it the ratio of the heights, %g).\n"
      % (heights[-1] / heights[0]))
    w("| platen friction | stress / peak | " + " | ".join("h/d %g" % (h / width) for h in heights)
      + " | max/min in displacement | max/min in strain |")
    w("|---" * (len(heights) + 4) + "|")
    for f in frictions:
        for level in (0.75, 0.5, 0.25):
            per_h, meds, meds_strain = [], [], []
            for h in heights:
                v = [fall_to(p, level) for _, p in cells.get((f, h), []) if p]
                n = len(v)
                v = [x for x in v if np.isfinite(x)]
                per_h.append((med(np.multiply(v, 1e3), "%.3f") if v else "-") + " [%d of %d]" % (len(v), n) if n else "-")
                if v:
                    meds.append(np.median(v))
                    meds_strain.append(np.median(v) / h)
            ratio = "%.2f" % (max(meds) / min(meds)) if len(meds) > 1 and min(meds) > 0 else "-"
            ratio_s = "%.2f" % (max(meds_strain) / min(meds_strain)) if len(meds_strain) > 1 and min(meds_strain) > 0 else "-"
            w("| %g | %.2f | %s | %s | %s |" % (f, level, " | ".join(per_h), ratio, ratio_s))
    w("")

    return frictions, heights, width, cells


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", default=os.path.join(ROOT, "out", "sweeps"),
                    help="the folder holding the sweeps' --out folders rilem/ and rilem_cube/")
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "validation", "rilem.md"))
    a = ap.parse_args()
    out = ["Produced by `tools/studies/rilem.py` from the sweeps below; the notes after the tables are hand-written "
           "(`rilem_notes.md`).\n"]
    w = out.append
    figs = []
    for name, what in SWEEPS:
        folder = os.path.join(a.runs, name)
        if not os.path.isdir(folder):
            sys.exit("tools/studies/rilem.py: %s: not found; run build/bp2d sweep cases/sweeps/%s.json --out %s -j2 first"
                     % (folder, name, folder))
        figs.append((name, what, section(w, bp2d.read_sweep(folder), name, what)))
    w("![RILEM: peak and post-peak](validation/rilem.png)\n")

    # the figure: the peak against h/d, and per friction the post-peak curves (median and range)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    ncol = 1 + max(len(f[2][0]) for f in figs)
    fig, axes = plt.subplots(len(figs), ncol, figsize=(4.2 * ncol, 3.6 * len(figs)), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for row, (name, what, (frictions, heights, width, cells)) in enumerate(figs):
        draw(axes[row], what, frictions, heights, width, cells, colours)
    fig.tight_layout()
    png = os.path.join(os.path.dirname(a.doc), "rilem.png")
    fig.savefig(png, dpi=110)
    with open(a.doc, "w") as fh:
        fh.write("\n".join(out))
    print("wrote %s and %s" % (a.doc, png))


if __name__ == "__main__":
    main()
