#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""The shipped sweeps (cases/sweeps/) collected into docs/sweeps.md with their figures in
docs/sweeps/ and each sweep's sweep.csv beside them; every number from the runs in the folders.
   tools/studies/sweep_report.py [--runs out/sweeps] [--doc docs/sweeps.md]
Run the sweeps first (docs/usage.md "Sweeps"):
   build/bp2d sweep cases/sweeps/fractal_band.json --out out/sweeps/fractal_band -j1   (and so on)
Reads them with the bp2d package (tools/python); Debian's python3-numpy and python3-matplotlib."""

import argparse
import os
import shutil
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))  # tools/python
import bp2d  # noqa: E402
import bp2d.plot  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tools/studies/ -> the source tree
PAPER_BAND = (1.4, 1.6)


def med(a, fmt="%.2f"):
    return bp2d.median_range(a, fmt)


def base_name(b):
    return os.path.splitext(os.path.basename(str(b)))[0]


# ---- fractal_band --------------------------------------------------------------------------

def d_after(run, fraction):
    """D at the first snapshot stage past the failure peak where the load is at most fraction x
    the peak (NaN if the run never fell that far)."""
    s, f = run.summary, run.fractal
    u_peak, p_peak = s["displacement_at_failure_peak_m"], s["failure_peak_load_N"]
    stages = f["stage"] != "peak"
    u, p, d = f["displacement_m"][stages], f["load_N"][stages], f["D"][stages]
    past = (u > u_peak) & (p <= fraction * p_peak)
    return float(d[past][0]) if past.any() else float("nan")


def d_before(run):
    """D at the last snapshot stage at or before the failure peak."""
    s, f = run.summary, run.fractal
    stages = f["stage"] != "peak"
    u, d = f["displacement_m"][stages], f["D"][stages]
    before = u <= s["displacement_at_failure_peak_m"]
    return float(d[before][-1]) if before.any() else float("nan")


def fractal_band(sw, img, w):
    t = sw.table
    done = sw.completed()
    bases = list(dict.fromkeys(t["base"].tolist()))
    rows = {}
    curves = {}
    grid = np.linspace(0, 3, 61)  # platen displacement over that of the failure peak
    for b in bases:
        sel = np.nonzero(done & (t["base"] == b))[0]
        r = {"n": len(sel), "of": int(np.sum(t["base"] == b))}
        runs = [sw.run(i) for i in sel]
        r["stress"] = [x.summary["failure_peak_stress_Pa"] / 1e6 for x in runs]
        r["before"] = [d_before(x) for x in runs]
        r["peak"] = [x.summary["fractal_dimension_at_peak"] for x in runs]
        r["p90"] = [d_after(x, 0.9) for x in runs]
        r["p50"] = [d_after(x, 0.5) for x in runs]
        r["final"] = [x.summary["fractal_dimension_final"] for x in runs]
        r["final_mm"] = [x.summary["final_displacement_m"] * 1e3 for x in runs]
        r["crosses"] = sum(1 for lo, hi in zip(r["peak"], r["p50"]) if lo < PAPER_BAND[0] and hi > PAPER_BAND[1])
        r["in_band_p50"] = sum(1 for v in r["p50"] if PAPER_BAND[0] <= v <= PAPER_BAND[1])
        rows[b] = r
        cs = []
        for x in runs:
            f = x.fractal
            st = f["stage"] != "peak"
            cs.append(np.interp(grid, f["displacement_m"][st] / x.summary["displacement_at_failure_peak_m"], f["D"][st]))
        curves[b] = np.array(cs)

    plt = bp2d.plot._pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=110)
    for k, b in enumerate(bases):
        c = curves[b]
        if not len(c):
            continue
        colour = "C%d" % k
        ax.fill_between(grid, c.min(0), c.max(0), color=colour, alpha=0.12, lw=0)
        ax.fill_between(grid, c.mean(0) - c.std(0), c.mean(0) + c.std(0), color=colour, alpha=0.3, lw=0)
        ax.plot(grid, c.mean(0), color=colour, label="%s (%d seeds)" % (base_name(b), len(c)))
    ax.axhspan(*PAPER_BAND, color="0.5", alpha=0.2, label="paper's critical band 1.4–1.6")
    ax.axvline(1, color="k", lw=0.8, ls="--")
    ax.set_xlabel("platen displacement / displacement at the failure peak")
    ax.set_ylabel("box-counting dimension D of the cracks")
    ax.set_title("D over the loading: mean, ±1 s.d., min–max over the seeds", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(img, "fractal_band_D.png"), metadata={"Software": None})
    plt.close(fig)
    box = bp2d.plot.plot(sw, "base", "fractal_dimension_at_peak", kind="box",
                         path=os.path.join(img, "fractal_band_D_at_peak.png"))

    w("## fractal_band: where D crosses from pre-peak to post-peak\n\n")
    w("`cases/sweeps/fractal_band.json`: `cube` and `prism_voids` over %d seeds each (%s members completed of %d), "
      "60 fractal stages over the loading (`output.snapshots: 60`). D is the box-counting dimension of the "
      "cracks the loading made (`fractal.csv`, rules in `engine/io/fractal.h`); the peak is the failure peak "
      "(`failure_peak_*`). Median (min–max) over the seeds:\n\n"
      % (max(r["of"] for r in rows.values()), sum(r["n"] for r in rows.values()), len(sw)))
    w("| | " + " | ".join("`%s`" % base_name(b) for b in bases) + " |\n|---|" + "---|" * len(bases) + "\n")
    for key, label in [("stress", "failure peak stress [MPa]"), ("before", "D at the last stage before the peak"),
                       ("peak", "D of the pattern at the peak"),
                       ("p90", "D at the first stage past the peak with the load ≤ 90 % of it"),
                       ("p50", "D at the first stage past the peak with the load ≤ 50 % of it"),
                       ("final", "D at the end of the run"), ("final_mm", "end of the run [mm]")]:
        w("| %s | %s |\n" % (label, " | ".join(med(rows[b][key]) for b in bases)))
    w("| D < 1.4 at the peak and > 1.6 at half the peak (the paper's crossing) | %s |\n"
      % " | ".join("%d of %d" % (rows[b]["crosses"], rows[b]["n"]) for b in bases))
    w("| D at half the peak inside 1.4–1.6 | %s |\n\n"
      % " | ".join("%d of %d" % (rows[b]["in_band_p50"], rows[b]["n"]) for b in bases))
    w("![D over the loading](sweeps/fractal_band_D.png)\n\n![D at the peak](sweeps/%s)\n\n" % os.path.basename(box))
    for b in bases:
        r = rows[b]
        lo, hi = np.nanmedian(r["peak"]), np.nanmedian(r["p50"])
        p50 = np.asarray(r["p50"], dtype=float)
        p50 = p50[np.isfinite(p50)]
        spread = (np.percentile(p50, 25), np.percentile(p50, 75)) if len(p50) else (np.nan, np.nan)
        w("- `%s`: D crosses from %.2f (median at the failure peak) to %.2f (median once the load has fallen to "
          "half the peak; quartiles %.2f–%.2f over %d seeds). The paper's 1.4–1.6 band %s.\n"
          % (base_name(b), lo, hi, spread[0], spread[1], len(p50),
             "holds the post-peak value" if PAPER_BAND[0] <= hi <= PAPER_BAND[1] else
             "is not reached by half the peak" if hi < PAPER_BAND[0] else "is passed by half the peak"))
    w("\n")
    return rows


# ---- size_effect ---------------------------------------------------------------------------

def bazant_fit(size, sigma, ft):
    """sigma = B ft / sqrt(1 + size/D0): (ft/sigma)^2 = 1/B^2 + size/(B^2 D0) is a line in size."""
    y = (ft / sigma) ** 2
    b_slope, a = np.polyfit(size, y, 1)
    B = 1 / np.sqrt(a) if a > 0 else float("nan")
    D0 = a / b_slope if b_slope != 0 else float("inf")
    # with a negative slope D0 < 0 and the law rises with the size; defined while 1 + size/D0 > 0
    valid = a > 0 and np.all(1 + size / D0 > 0)
    fit = B * ft / np.sqrt(1 + size / D0) if valid else np.full_like(sigma, np.nan)
    ss_res = float(np.sum((sigma - fit) ** 2))
    ss_tot = float(np.sum((sigma - sigma.mean()) ** 2))
    return B, D0, 1 - ss_res / ss_tot if ss_tot > 0 else float("nan"), b_slope


def size_effect(sw, img, w):
    t = sw.table
    done = sw.completed() & (np.asarray(t["failure_peak_stress_Pa"], dtype=float) > 0)
    size = np.asarray(t["specimen.width"][done], dtype=float)
    sigma = np.asarray(t["failure_peak_stress_Pa"][done], dtype=float)
    ft = float(sw.run(int(np.nonzero(done)[0][0])).case["materials"]["matrix"]["tensile_strength"])
    B, D0, r2, slope = bazant_fit(size, sigma, ft)
    plt = bp2d.plot._pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=110)
    sizes = sorted(set(size.tolist()))
    ax.plot(size * 1e3, sigma / 1e6, "o", ms=3, alpha=0.6, label="runs (%d)" % len(size))
    ax.plot([s * 1e3 for s in sizes], [np.median(sigma[size == s]) / 1e6 for s in sizes], "s-", label="median")
    if np.isfinite(B) and np.isfinite(r2):
        xs = np.geomspace(min(sizes) / 1.5, max(sizes) * (1.5 if slope > 0 else 1.0), 100)
        ax.plot(xs * 1e3, B * ft / np.sqrt(1 + xs / D0) / 1e6, "k--",
                label="Bažant: B = %.3f, D0 = %.0f mm, R² = %.2f" % (B, D0 * 1e3, r2))
    ax.set_xscale("log")
    ax.set_xlabel("specimen size D (width = height) [mm]")
    ax.set_ylabel("nominal strength σN (failure peak stress) [MPa]")
    ax.set_title("size effect, 5 mm particles", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(os.path.join(img, "size_effect.png"), metadata={"Software": None})
    plt.close(fig)
    w("## size_effect: nominal strength against size\n\n")
    w("`cases/sweeps/size_effect.json`: geometrically similar square specimens %s mm (1:%d) of the same 5 mm "
      "particles, the platen travel scaled with the size, %d members completed with a failure peak of %d (the "
      "seeds per size in the table); each run stops once the load has fallen to half its peak (`loading.stop_load_fraction: 0.5`). "
      "σN is the failure peak stress, ft the matrix tensile strength (%.0f MPa).\n\n"
      % ("–".join("%.0f" % (s * 1e3) for s in sizes), round(max(sizes) / min(sizes)), int(done.sum()), len(sw), ft / 1e6))
    w("| size [mm] | particles | seeds | σN [MPa] median (min–max) | σN / ft |\n|---|---|---|---|---|\n")
    parts = np.asarray(t["particles"][done], dtype=float)
    for s in sizes:
        m = size == s
        w("| %.0f | %d | %d | %s | %.3f |\n" % (s * 1e3, int(np.median(parts[m])), int(m.sum()),
                                                  med(sigma[m] / 1e6, "%.1f"), np.median(sigma[m]) / ft))
    if slope > 0:
        w("\nBažant's size-effect law σN = B·ft/√(1 + D/D0) fitted to all %d runs (least squares on (ft/σN)² = "
          "1/B² + D/(B²·D0), R² on σN): **B = %.3f, D0 = %.1f mm, R² = %.2f**.\n\n" % (len(size), B, D0 * 1e3, r2))
    else:
        sizes_arr = np.array(sizes)
        rise = np.median(sigma[size == sizes_arr.max()]) / np.median(sigma[size == sizes_arr[1 if len(sizes) > 1 else 0]]) - 1
        w("\nBažant's law σN = B·ft/√(1 + D/D0) does not describe these runs: σN does not fall with the size, it "
          "rises (by %.0f %% from %.0f to %.0f mm; the %.0f mm specimen, %d particles across, is the weakest). The "
          "least-squares fit of (ft/σN)² = 1/B² + D/(B²·D0) over all %d runs has a negative slope (%.3g per m), so "
          "**B = %.3f, D0 = %.0f mm (negative), R² = %.2f** on σN: a law that rises with the size, outside the "
          "law's meaning (D0 > 0). These specimens are unnotched, with a 5 %% strength scatter: the size effect of "
          "Bažant's law comes from a crack or notch that grows with the specimen, which they do not have.\n\n"
          % (100 * rise, sizes[1] * 1e3 if len(sizes) > 1 else sizes[0] * 1e3, max(sizes) * 1e3, min(sizes) * 1e3,
             round(min(sizes) / 0.005), len(size), slope, B, D0 * 1e3, r2))
    w("![size effect](sweeps/size_effect.png)\n\n")
    return B, D0, r2


# ---- platens -------------------------------------------------------------------------------

def platens(sw, img, w):
    t = sw.table
    done = sw.completed()
    width = float(sw.run(int(np.nonzero(done)[0][0])).case["specimen"]["width"])
    mus = sorted(set(t["loading.platen_friction"].tolist()))
    hs = sorted(set(t["specimen.height"].tolist()))
    path = bp2d.plot.plot(sw, "specimen.height", "peak_stress_Pa", by="loading.platen_friction",
                          path=os.path.join(img, "platens.png"),
                          title="largest stress against height (width 60 mm) per platen friction", logy=True)
    w("## platens: platen friction × slenderness\n\n")
    w("`cases/sweeps/platens.json`: %.0f mm wide specimens, h/w %s, platen friction %s, %d members completed of %d "
      "(counted per cell below); the platen travel is 2 %% of the height and each run stops once the load has fallen "
      "to half its peak. Failure peak stress [MPa], median (min–max) over the seeds with a failure peak, and the "
      "number of members completed [of the cell's members]; a run whose load never fell 10 %% below its running "
      "maximum has no failure peak (it hardened: a short specimen held by frictional platens), its largest stress "
      "is given apart:\n\n"
      % (width * 1e3, ", ".join("%g" % (h / width) for h in hs), ", ".join("%g" % m for m in mus), int(done.sum()), len(sw)))
    w("| platen friction | " + " | ".join("h/w %g" % (h / width) for h in hs) + " |\n|---|" + "---|" * len(hs) + "\n")
    table = {}
    for mu in mus:
        cells = []
        for h in hs:
            m = done & (t["loading.platen_friction"] == mu) & (t["specimen.height"] == h)
            n_all = int(np.sum((t["loading.platen_friction"] == mu) & (t["specimen.height"] == h)))
            v = np.asarray(t["failure_peak_stress_Pa"][m], dtype=float) / 1e6
            largest = np.asarray(t["peak_stress_Pa"][m], dtype=float) / 1e6
            table[(mu, h)] = v
            # no failure peak: the load never fell 10 % below its running maximum (it hardened)
            hardened = v <= 0
            cell = med(v[~hardened], "%.1f") if (~hardened).any() else "no failure peak"
            if hardened.any():
                cell += "; %d hardened without a failure peak, largest %s" % (int(hardened.sum()), med(largest[hardened], "%.0f"))
            rehardened = ~hardened & (largest > 1.2 * v)
            if rehardened.any():
                cell += "; %d re-hardened past it to %s" % (int(rehardened.sum()), med(largest[rehardened], "%.0f"))
            cells.append("%s [%d of %d]" % (cell, int(m.sum()), n_all))
        w("| %g | %s |\n" % (mu, " | ".join(cells)))
    w("\n\"Re-hardened\": the largest stress of the run, after the failure peak, is over 1.2 × the failure peak: "
      "the broken specimen jammed between frictional platens (docs/model.md \"Known limit\"). The figure draws the "
      "largest stress of every run (`peak_stress_Pa`), so it shows the jamming, not the strength.\n\n")
    w("![platens](sweeps/%s)\n\n" % os.path.basename(path))
    return table


def sweep_wall(runs, name):
    """The whole sweep's wall time, when the runs folder records it (times.txt: `NAME SECONDS s`)."""
    path = os.path.join(runs, "times.txt")
    if not os.path.isfile(path):
        return ""
    seconds = None
    for line in open(path):  # the last run of the sweep counts
        parts = line.split()
        if len(parts) == 3 and parts[0] == name:
            seconds = parts[1]
    return "; the whole sweep %s s of wall time on this machine (2 cores shared with other work)" % seconds if seconds else ""


# what differs between two runs of the same case: timings and where and when it ran
def timing_column(name):
    return name in ("wall_s", "estimated_wall_s") or name.startswith(("stage_wall_s.", "provenance."))


def compare_slurm(local_dir, slurm_dir):
    """fractal_band run locally and as a Slurm job array: the collected values, column by column."""
    a, b = bp2d.read_rows(os.path.join(local_dir, "sweep.csv")), bp2d.read_rows(os.path.join(slurm_dir, "sweep.csv"))
    columns = [c for c in a[0] if not timing_column(c)] if a else []
    done = [i for i in range(min(len(a), len(b))) if a[i]["status"] == b[i]["status"] == "completed"]
    differ = sorted({c for i in done for c in columns if a[i][c] != b[i][c]})
    text = ("## fractal_band through Slurm\n\n`bp2d sweep cases/sweeps/fractal_band.json --out "
            "out/sweeps/fractal_band_slurm --slurm --throttle 1 --wait` on the localhost Slurm of "
            "`tests/slurm_localhost.sh` (one node, one task at a time): %d of %d members completed in both; "
            "of the %d columns of `sweep.csv` that are not timings or provenance (`wall_s`, `estimated_wall_s`, "
            "`stage_wall_s.*`, `provenance.*`), " % (len(done), len(a), len(columns)))
    if differ:
        text += "these differ: %s.\n\n" % ", ".join("`%s`" % c for c in differ)
    else:
        text += "every value is the same, byte for byte, in every member.\n\n"
    wall = sweep_wall(os.path.dirname(slurm_dir), os.path.basename(slurm_dir))
    if wall:
        text += "Through Slurm%s, against the local pool's above: each array task waits for a pass of the " \
                "scheduler.\n\n" % wall.replace("; the whole sweep", ", the whole sweep took")
    return text


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", default=os.path.join(ROOT, "out", "sweeps"))
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "sweeps.md"))
    a = ap.parse_args()
    img = os.path.join(os.path.dirname(a.doc), "sweeps")
    os.makedirs(img, exist_ok=True)
    parts = []
    w = parts.append
    w("# The shipped sweeps\n\n")
    w("Produced by `tools/studies/sweep_report.py` (%s) from the sweeps of `cases/sweeps/`, each run with "
      "`bp2d sweep cases/sweeps/NAME.json --out out/sweeps/NAME -j1`; every number below comes from those runs. "
      "Each sweep's `sweep.csv` (one row per member: its parameters and every scalar of its `summary.json`) is "
      "copied beside this file as `sweeps/NAME.csv`.\n\n" % time.strftime("%Y-%m-%d"))
    found = {}
    for name, fn in [("fractal_band", fractal_band), ("size_effect", size_effect), ("platens", platens)]:
        folder = os.path.join(a.runs, name)
        if not os.path.isfile(os.path.join(folder, "sweep.csv")):
            w("## %s\n\nNot run here: no %s/sweep.csv.\n\n" % (name, folder))
            continue
        sw = bp2d.read_sweep(folder)
        if not sw.completed().any():
            w("## %s\n\nNo member of %s has completed.\n\n" % (name, folder))
            continue
        found[name] = fn(sw, img, w)
        shutil.copyfile(os.path.join(folder, "sweep.csv"), os.path.join(img, name + ".csv"))
        wall = np.asarray(sw.table["wall_s"][sw.completed()], dtype=float)
        w("Members' run time: %.1f s in all, %s s each (median (min–max))%s.\n\n"
          % (wall.sum(), med(wall, "%.1f"), sweep_wall(a.runs, name)))
    slurm = os.path.join(a.runs, "fractal_band_slurm")
    if "fractal_band" in found and os.path.isfile(os.path.join(slurm, "sweep.csv")):
        w(compare_slurm(os.path.join(a.runs, "fractal_band"), slurm))
    with open(a.doc, "w") as f:
        f.write("".join(parts))
    print("sweep_report: wrote %s" % a.doc)


if __name__ == "__main__":
    main()
