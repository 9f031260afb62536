#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Runs the paper's four experiments and writes docs/validation.md with every number measured in
this run, side by side with the paper's.   tools/validate [--out DIR] [--seeds N]

Needs a built build/bp2d and Debian's python3-numpy and python3-matplotlib (tools/bootstrap.sh
installs them)."""

import argparse
import csv
import json
import math
import os
import struct
import subprocess
import sys
import time

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BP2D = os.path.join(ROOT, "build", "bp2d")
CASES = ["cube", "prism", "prism_voids", "prism_restrained"]


# ---- reading a run -------------------------------------------------------------------------

def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def read_model(path):
    b = open(path, "rb").read()
    assert b[:8] == b"BP2DMOD1", path
    np_, nb = struct.unpack_from("<II", b, 8)
    o = 16
    frame = struct.unpack_from("<7d", b, o); o += 56
    x0 = np.frombuffer(b, "<f8", np_, o); o += 8 * np_
    y0 = np.frombuffer(b, "<f8", np_, o); o += 8 * np_
    r = np.frombuffer(b, "<f8", np_, o); o += 8 * np_
    o += np_  # particle types
    bi = np.frombuffer(b, "<i4", nb, o); o += 4 * nb
    bj = np.frombuffer(b, "<i4", nb, o); o += 4 * nb
    o += nb  # beam types
    (nv,) = struct.unpack_from("<I", b, o); o += 4
    vx = np.frombuffer(b, "<f8", nv, o); o += 8 * nv
    vy = np.frombuffer(b, "<f8", nv, o); o += 8 * nv
    vr = np.frombuffer(b, "<f8", nv, o)
    keys = ["thickness", "left", "right", "bottom", "top", "nominal_width", "nominal_height"]
    return dict(zip(keys, frame), x0=x0, y0=y0, r=r, bi=bi, bj=bj, void_x=vx, void_y=vy, void_r=vr)


def read_snapshot(path):
    b = open(path, "rb").read()
    assert b[:8] == b"BP2DSNP1", path
    step, t, disp, load = struct.unpack_from("<q3d", b, 8)
    np_, nb = struct.unpack_from("<II", b, 40)
    o = 48
    arr = [np.frombuffer(b, "<f8", np_, o + 8 * np_ * k) for k in range(6)]
    return dict(step=step, disp=disp, load=load, ux=arr[0], uy=arr[1])


class Run:
    def __init__(self, d):
        self.dir = d
        self.summary = json.load(open(os.path.join(d, "summary.json")))
        # "the peak" below is the failure peak (the strength): the largest load before the load
        # first falls 10 % below its running maximum; a broken specimen can re-harden past it
        s = self.summary
        s["largest_stress_Pa"], s["displacement_at_largest_m"] = s["peak_stress_Pa"], s["displacement_at_peak_m"]
        if s.get("failure_peak_load_N", 0) > 0:
            s["peak_load_N"], s["peak_stress_Pa"] = s["failure_peak_load_N"], s["failure_peak_stress_Pa"]
            s["displacement_at_peak_m"] = s["displacement_at_failure_peak_m"]
        self.curve = read_csv(os.path.join(d, "curve.csv"))
        self.cracks = read_csv(os.path.join(d, "cracks.csv"))
        self.fractal = read_csv(os.path.join(d, "fractal.csv"))
        self.model = read_model(os.path.join(d, "model.bin"))
        self.index = read_csv(os.path.join(d, "snapshots", "index.csv"))
        self.disp = np.array([float(r["displacement_m"]) for r in self.curve])
        self.load = np.array([float(r["load_N"]) for r in self.curve])
        self.cx = np.array([float(c["x_m"]) for c in self.cracks])
        self.cy = np.array([float(c["y_m"]) for c in self.cracks])
        self.cd = np.array([float(c["displacement_m"]) for c in self.cracks])


def run_case(case, out, sets=()):
    args = [BP2D, os.path.join(ROOT, "cases", case + ".json"), "--out", out, "--overwrite", "--quiet", "--set", "output.frames=0"]
    for s in sets:
        args += ["--set", s]
    subprocess.run(args, check=True)
    return Run(out)


# ---- measures ------------------------------------------------------------------------------

def crack_bands(run, half_width):
    """Best straight band of each inclined family (slope > 0 and < 0): the line holding the most
    crack midpoints within half_width. Returns per family (angle_deg, fraction, x at mid-height)."""
    m = run.model
    x, y = run.cx, run.cy
    n = len(x)
    ymid = 0.5 * (m["bottom"] + m["top"])
    out = {}
    for fam, angles in (("+", range(15, 76)), ("-", range(105, 166))):
        best = (0, 0, 0)
        for a in angles:
            th = math.radians(a)
            # distance of each point from the line through (xc, ymid) at angle th: offsets
            nx, ny = -math.sin(th), math.cos(th)
            d = (x * nx + y * ny)
            for xc in np.arange(m["left"], m["right"], 0.25 * half_width):
                c = xc * nx + ymid * ny
                k = int(np.sum(np.abs(d - c) <= half_width))
                if k > best[0]:
                    best = (k, a, xc)
        out[fam] = (best[1], best[0] / max(n, 1), best[2])
    return out


def mirror_symmetry(run, cell):
    """Overlap of the crack-density histogram with its mirror about the vertical axis (1: symmetric)."""
    m = run.model
    nx = max(1, int(round((m["right"] - m["left"]) / cell)))
    ny = max(1, int(round((m["top"] - m["bottom"]) / cell)))
    h, _, _ = np.histogram2d(run.cx, run.cy, bins=[nx, ny], range=[[m["left"], m["right"]], [m["bottom"], m["top"]]])
    if h.sum() == 0:
        return float("nan")
    return float(np.minimum(h, h[::-1, :]).sum() / h.sum())


def area_history(run):
    """Specimen area from its boundary particles at every snapshot: per row of the rest lattice,
    the span of its particles' current x (plus a diameter), averaged, times the platen gap."""
    m = run.model
    rows = np.round((m["y0"] - m["y0"].min()) / (0.5 * math.sqrt(3) * 2 * m["r"][0])).astype(int)
    out = []
    for rec in run.index:
        s = read_snapshot(os.path.join(run.dir, rec["file"]))
        x = m["x0"] + s["ux"]
        widths = [x[rows == k].max() - x[rows == k].min() + 2 * m["r"][0] for k in np.unique(rows)]
        gap = (m["top"] - s["disp"]) - m["bottom"]
        out.append((s["disp"], float(np.mean(widths)) * gap))
    return out


def snapback(run):
    """Largest load drop after the peak within 1 % of the peak displacement (a vertical drop under
    displacement control is where the equilibrium path turns back)."""
    dp = run.summary["displacement_at_peak_m"]
    ipk = int(np.argmin(np.abs(run.disp - dp)))
    best = 0.0
    for i in range(ipk, len(run.load)):
        j = i
        while j + 1 < len(run.load) and run.disp[j + 1] - run.disp[i] <= 0.01 * dp:
            j += 1
        best = max(best, (run.load[i] - run.load[i:j + 1].min()) / run.load[ipk])
        if run.disp[i] > 2 * dp:
            break
    return best


def fractal_at(run, disp):
    rows = run.fractal
    k = min(range(len(rows)), key=lambda i: abs(float(rows[i]["displacement_m"]) - disp))
    return float(rows[k]["D"]), float(rows[k]["displacement_m"]), float(rows[k]["r2"])


def fractal_band(runs):
    """Per run: D at the peak (load can still rise up to here) and D when the load has first
    fallen to half the peak (the cracks connect); fractal stages are 0.01 mm apart."""
    d_peak, d_half = [], []
    for r in runs:
        d_peak.append(r.summary["fractal_dimension_at_peak"])
        dp = r.summary["displacement_at_peak_m"]
        pk = r.summary["peak_load_N"]
        after = [row for row in r.fractal if float(row["displacement_m"]) > dp and float(row["load_N"]) < 0.5 * pk]
        d_half.append(float(after[0]["D"]) if after else float("nan"))
    return d_peak, d_half


def voids_touched(run, margin):
    m = run.model
    touched = 0
    for vx, vy, vr in zip(m["void_x"], m["void_y"], m["void_r"]):
        if len(run.cx) and np.min(np.hypot(run.cx - vx, run.cy - vy)) <= vr + margin:
            touched += 1
    return touched, len(m["void_x"])


# ---- figures -------------------------------------------------------------------------------

def crack_figure(runs, path):
    fig, axes = plt.subplots(1, len(runs), figsize=(3.2 * len(runs), 5.2))
    for ax, (name, r) in zip(axes, runs.items()):
        m = r.model
        ax.add_patch(plt.Rectangle((m["left"] * 1e3, m["bottom"] * 1e3), (m["right"] - m["left"]) * 1e3,
                                   (m["top"] - m["bottom"]) * 1e3, fill=False, lw=0.8))
        for vx, vy, vr in zip(m["void_x"], m["void_y"], m["void_r"]):
            ax.add_patch(plt.Circle((vx * 1e3, vy * 1e3), vr * 1e3, color="0.8"))
        dp = r.summary["displacement_at_peak_m"]
        pre = r.cd <= dp
        ax.plot(r.cx[~pre] * 1e3, r.cy[~pre] * 1e3, ".", ms=3, color="tab:red", label="after peak")
        ax.plot(r.cx[pre] * 1e3, r.cy[pre] * 1e3, ".", ms=4, color="k", label="before peak")
        ax.set_aspect("equal")
        ax.set_title(name, fontsize=9)
        ax.set_xlabel("x [mm]")
    axes[0].set_ylabel("y [mm]")
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("broken beams (midpoints) at the end of each run", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def curve_figure(runs, path):
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for name, r in runs.items():
        ax.plot(r.disp * 1e3, r.load * 1e-3, lw=1, label=name)
    ax.set_xlabel("displacement [mm]")
    ax.set_ylabel("load [kN]")
    ax.axhline(30e6 * 0.06 * 0.05 * 1e-3, color="0.6", ls="--", lw=0.8)
    ax.text(0.02, 30e6 * 0.06 * 0.05 * 1e-3 + 2, "30 MPa x 60 x 50 mm", fontsize=7, color="0.4")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def fractal_figure(run, path, stages):
    """log N against log eps at the given stages, slope labelled, like Fig. 9."""
    boxes = read_csv(os.path.join(run.dir, "fractal_boxes.csv"))
    fig, ax = plt.subplots(figsize=(5, 4))
    for (label, stage), colour in zip(stages, ("tab:blue", "tab:red", "tab:green")):
        rows = [b for b in boxes if b["stage"] == stage]
        e = np.array([float(b["eps_m"]) for b in rows]) * 1e3
        n = np.array([float(b["boxes"]) for b in rows])
        slope, icpt = np.polyfit(np.log10(e), np.log10(n), 1)
        ax.loglog(e, n, "o", ms=4, color=colour)
        ax.loglog(e, 10 ** (icpt + slope * np.log10(e)), "-", lw=1, color=colour,
                  label="%s: D = %.2f" % (label, -slope))
    ax.set_xlabel("box size eps [mm]")
    ax.set_ylabel("boxes holding crack N")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


# ---- the report ----------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "validation"))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "validation.md"))
    a = ap.parse_args()
    if not os.access(BP2D, os.X_OK):
        sys.exit("validate: build bp2d first (tools/bootstrap.sh run)")
    t0 = time.time()
    img = os.path.join(os.path.dirname(a.doc), "validation")
    os.makedirs(img, exist_ok=True)

    runs = {c: run_case(c, os.path.join(a.out, c), ["output.snapshots=120"]) for c in CASES}
    # disorder for the band of D: 5 % uniform strength scatter, one seed per run
    seed_runs = [run_case("cube", os.path.join(a.out, "cube_seed%d" % s),
                          ["seed=%d" % s, "materials.matrix.strength_scatter=0.05", "output.snapshots=120"])
                 for s in range(1, a.seeds + 1)]

    d = 2 * runs["cube"].model["r"][0]
    lines = []
    w = lines.append
    w("# Validation against the paper\n")
    w("Produced by `tools/validate` from a clean build; every number below comes from the runs it made "
      "(%s, %d runs, %.0f s). Paper: `../shared/paper/beam-particle-model.txt`.\n" %
      (time.strftime("%Y-%m-%d"), len(runs) + len(seed_runs), time.time() - t0))
    w("![load-displacement](validation/curves.png)\n")
    w("![cracks](validation/cracks.png)\n")

    cube, prism, voids, restr = (runs[c] for c in CASES)
    s = cube.summary
    w("## Peak\n")
    w("The peak is the failure peak: the largest load before the load first falls 10 % below its "
      "running maximum (`failure_peak_*` in summary.json); the largest load of the run is given too.\n")
    w("| case | peak stress [MPa] | paper | displacement at peak [mm] | initial modulus [GPa] | largest stress of the run [MPa] |")
    w("|---|---|---|---|---|---|")
    for name, r in runs.items():
        paper = "30 (specimen strength)" if name == "cube" else "-"
        w("| %s | %.1f | %s | %.3f | %.1f | %.1f at %.3f mm |" % (
            name, r.summary["peak_stress_Pa"] / 1e6, paper, r.summary["displacement_at_peak_m"] * 1e3,
            r.summary["young_modulus_Pa"] / 1e9, r.summary["largest_stress_Pa"] / 1e6,
            r.summary["displacement_at_largest_m"] * 1e3))
    h = cube.model["nominal_height"]
    w("")
    w("The lattice of Table 1 alone has E = 22.4 GPa (homogenisation), so 30 MPa would come at "
      "%.3f mm on this %.1f mm high cube. bp2d's platens push through Table 1's contact stiffness "
      "(260 kN/mm per particle), in series at both ends, so the measured initial modulus is %.1f GPa "
      "and the peak comes at %.3f mm. Fig. 3 runs to 1.15 mm with the peak \"at the same level and "
      "position\" as the experiment; the figure's data are not in the text, so the position cannot be "
      "checked here. A peak several times later than %.2f mm needs a compliance several times that of "
      "the lattice: the testing machine's, which the LVDTs on the platen include and the paper's model "
      "would have to include to match. Table 1 gives no such stiffness.\n" %
      (30e6 / 22.4e9 * h * 1e3, h * 1e3, s["young_modulus_Pa"] / 1e9, s["displacement_at_peak_m"] * 1e3,
       s["displacement_at_peak_m"] * 1e3))

    w("## Failure mode, measured\n")
    w("Bands: for each inclined family (rising to the right, 15-75°; falling, 105-165°) the straight "
      "band %.1f mm wide (three diameters) holding most broken-beam midpoints; `dominance` is the larger "
      "fraction over the smaller. Symmetry: overlap of the crack-density histogram (cells of two "
      "diameters) with its mirror about the vertical axis (1 = mirror-symmetric). An hourglass has two "
      "comparable conjugate bands and high symmetry; one dominant shear crack has dominance well above "
      "1 and lower symmetry.\n" % (3 * d * 1e3))
    w("| case | band + angle, fraction | band − angle, fraction | dominance | mirror symmetry | reading |")
    w("|---|---|---|---|---|---|")
    bands = {}
    for name, r in runs.items():
        b = crack_bands(r, 1.5 * d)
        bands[name] = b
        hi, lo = max(b["+"][1], b["-"][1]), max(min(b["+"][1], b["-"][1]), 1e-9)
        sym = mirror_symmetry(r, 2 * d)
        reading = "one dominant band" if hi / lo > 1.3 else "two conjugate bands (hourglass-like)"
        w("| %s | %d°, %.2f | %d°, %.2f | %.2f | %.2f | %s |" % (name, b["+"][0], b["+"][1], b["-"][0], b["-"][1],
                                                            hi / lo, sym, reading))
    w("")
    w("Paper: hourglass for the cube, one dominant inclined shear crack for the prism.\n")

    w("## Dilation\n")
    w("Area from the boundary particles (mean width of the lattice rows times the platen gap) at every "
      "stage, relative to the start.\n")
    w("| case | area at peak | minimum | final | rises after the peak |")
    w("|---|---|---|---|---|")
    for name, r in runs.items():
        hist = area_history(r)
        a0 = hist[0][1]
        dp = r.summary["displacement_at_peak_m"]
        at_peak = min(hist, key=lambda t: abs(t[0] - dp))[1] / a0
        final = hist[-1][1] / a0
        w("| %s | %.4f | %.4f | %.4f | %s |" % (name, at_peak, min(t[1] for t in hist) / a0, final,
                                               "yes" if final > at_peak else "no"))
    w("")

    w("## Snapback\n")
    w("Under displacement control a snapback shows as a drop steeper than the specimen's own elastic "
      "slope: the equilibrium path turns back (it would need the platen to retreat) and the run falls to "
      "the lower branch. Measure: the largest load drop after the peak within 1 % of the peak "
      "displacement, as a multiple of what the initial stiffness E0·A/H gives over that 1 %; above 1 is "
      "a snapback.\n")
    w("| case | largest drop within 1 % of the peak displacement | × initial stiffness | snapback |")
    w("|---|---|---|---|")
    for name, r in runs.items():
        drop = snapback(r)
        s_ = r.summary
        k0 = s_["young_modulus_Pa"] * r.model["nominal_width"] * r.model["thickness"] / r.model["nominal_height"]
        ratio = drop * s_["peak_load_N"] / (k0 * 0.01 * s_["displacement_at_peak_m"])
        w("| %s | %.0f %% of the peak | %.1f | %s |" % (name, 100 * drop, ratio, "yes" if ratio > 1 else "no"))
    w("")
    w("The paper's simulated cube curve snaps back.\n")

    w("## Fractal dimension of the crack pattern\n")
    Dpk = s["fractal_dimension_at_peak"]
    D11, at11, r11 = fractal_at(cube, 1.1e-3)
    w("Box counting on the crack segments, boxes from one diameter to half the specimen's smaller side "
      "(ratio √2, 6 sizes), grid at the specimen's corner (rules in `engine/fractal.h`).\n")
    w("| quantity | bp2d | paper |")
    w("|---|---|---|")
    w("| D just before the peak (cube) | %.2f (r² %.2f, %d broken beams) | 1.38 |" %
      (Dpk, s["fractal_r2_at_peak"], int(np.sum(cube.cd <= s["displacement_at_peak_m"]))))
    w("| D at 1.1 mm (cube) | %.2f (at %.3f mm, r² %.3f) | 1.71 |" % (D11, at11 * 1e3, r11))
    w("")
    w("![fractal](validation/fractal.png)")
    w("")
    w("| quantity | bp2d | paper |")
    w("|---|---|---|")
    dpk, dhalf = fractal_band(seed_runs)
    w("| D at the peak over %d seeds (5 %% strength scatter) | %.2f ± %.2f (%.2f to %.2f) | < 1.4 |" %
      (len(seed_runs), np.mean(dpk), np.std(dpk), min(dpk), max(dpk)))
    w("| D when the load has fallen to half the peak, same seeds | %.2f ± %.2f (%.2f to %.2f) | > 1.6 |" %
      (np.nanmean(dhalf), np.nanstd(dhalf), np.nanmin(dhalf), np.nanmax(dhalf)))
    w("| band between the two | %.2f to %.2f | 1.4 to 1.6 |" % (np.mean(dpk), np.nanmean(dhalf)))
    w("| peak stress over the seeds [MPa] | %s | |" %
      ", ".join("%.1f" % (r.summary["peak_stress_Pa"] / 1e6) for r in seed_runs))
    w("")

    w("## Defects and boundary conditions\n")
    bp, bv = bands["prism"], bands["prism_voids"]
    fam_p = max(bp, key=lambda f: bp[f][1])
    fam_v = max(bv, key=lambda f: bv[f][1])
    w("| quantity | bp2d | paper |")
    w("|---|---|---|")
    w("| dominant band, intact prism | family %s, %d°, x = %.1f mm at mid-height | - |" % (fam_p, bp[fam_p][0], bp[fam_p][2] * 1e3))
    w("| dominant band, prism with voids | family %s, %d°, x = %.1f mm at mid-height | \"almost coincide\" |" %
      (fam_v, bv[fam_v][0], bv[fam_v][2] * 1e3))
    same = fam_p == fam_v
    w("| distance between the band centres | %s | ~0 |" %
      ("%.1f mm" % (abs(bp[fam_p][2] - bv[fam_v][2]) * 1e3) if same else "different families"))
    t, n = voids_touched(restr, d)
    t0_, n0 = voids_touched(voids, d)
    w("| voids touched by a crack, with lateral restraint | %d of %d | \"most of the voids\" |" % (t, n))
    w("| voids touched by a crack, without restraint | %d of %d | - |" % (t0_, n0))
    w("")

    crack_figure(runs, os.path.join(img, "cracks.png"))
    k11 = min(range(len(cube.fractal)), key=lambda i: abs(float(cube.fractal[i]["displacement_m"]) - 1.1e-3))
    fractal_figure(cube, os.path.join(img, "fractal.png"),
                   [("a: at the peak", "peak"), ("b: at %.2f mm" % (float(cube.fractal[k11]["displacement_m"]) * 1e3),
                                                 cube.fractal[k11]["stage"])])
    curve_figure(runs, os.path.join(img, "curves.png"))
    open(a.doc, "w").write("\n".join(lines) + "\n")
    print("validate: wrote %s (%.0f s)" % (a.doc, time.time() - t0))


if __name__ == "__main__":
    main()
