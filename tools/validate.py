#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Runs the paper's experiments over several seeds and writes docs/validation.md with every number
measured in these runs, side by side with the paper's.

  tools/validate [--seeds N] [--cases cube,prism,...] [--out DIR] [--doc FILE] [--reuse]
  tools/validate --self-test      the band classifier on synthetic crack sets (no run, < 5 s)

Every case runs once per seed 1..N (`--set seed=S`: the seed draws the strength scatter and places
the voids); the figures are drawn from seed 1. Needs a built build/bp2d and Debian's python3-numpy
and python3-matplotlib (tools/bootstrap.sh installs them)."""

import argparse
import csv
import json
import math
import os
import sys
import time

import numpy as np

# the readers of the files of docs/outputs.md: the bp2d package (tools/python), installed or not
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "python"))
from bp2d import read_model, read_rows, read_snapshot  # noqa: E402
from bp2d import run as bp2d_run  # noqa: E402  (the command line from Python)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BP2D = os.path.join(ROOT, "build", "bp2d")
SHIPPED = ["cube", "prism", "prism_voids", "prism_restrained"]
MESO = ["cube_meso", "prism_meso", "prism_meso_voids", "concrete_meso", "sandstone"]
RANDOM = ["cube_random", "prism_random", "prism_random_voids"]  # the paper's specimens on irregular lattices
# measured by other tools, written to docs/validation/ and included here when present: (title, files)
INCLUDED = [("The box-counting ladder before and after (issue 25)", ["ladder.md"]),
            ("The frontier", ["frontier_notes.md", "frontier.md"]),
            ("Voids in the paper's prism (`prism_voids`): remove or break", ["prism_voids_notes.md", "prism_voids_mode.md"]),
            ("Voids in the meso prism: remove or break", ["voids_notes.md", "voids_mode.md"]),
            ("Post-peak against loading rate", ["post_peak_notes.md", "post_peak.md", "post_peak_cube.md",
                                                "post_peak_meso_random_notes.md", "post_peak_meso_random.md"]),
            ("The laboratory tests (issue 10)", ["laboratory.md"]),
            ("Platen friction × slenderness (RILEM TC 148-SSC)", ["rilem.md", "rilem_notes.md"])]
SNAPSHOTS = 120          # fractal stages 1/120 of the loading apart (0.01 mm for the cube)

# what the paper says, per case (None: it says nothing about that case)
PAPER_MODE = {"cube": "hourglass", "prism": "one dominant shear crack",
              "prism_voids": "one dominant shear crack", "prism_restrained": "\"quite irregular\"",
              "cube_meso": "hourglass (height = width)", "prism_meso": "one dominant shear crack (tall)",
              "prism_meso_voids": "one dominant shear crack (tall)",
              "cube_random": "hourglass", "prism_random": "one dominant shear crack",
              "prism_random_voids": "one dominant shear crack"}
PAPER_MODE_KEY = {"cube": "hourglass", "prism": "one band", "prism_voids": "one band",
                  "cube_meso": "hourglass", "prism_meso": "one band", "prism_meso_voids": "one band",
                  "cube_random": "hourglass", "prism_random": "one band", "prism_random_voids": "one band"}


# ---- reading a run -------------------------------------------------------------------------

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
        self.curve = read_rows(os.path.join(d, "curve.csv"))
        self.cracks = read_rows(os.path.join(d, "cracks.csv"))
        self.fractal = read_rows(os.path.join(d, "fractal.csv"))
        self.model = read_model(os.path.join(d, "model.bin"))
        self.index = read_rows(os.path.join(d, "snapshots", "index.csv"))
        self.disp = np.array([float(r["displacement_m"]) for r in self.curve])
        self.load = np.array([float(r["load_N"]) for r in self.curve])
        self.cx = np.array([float(c["x_m"]) for c in self.cracks])
        self.cy = np.array([float(c["y_m"]) for c in self.cracks])
        self.cd = np.array([float(c["displacement_m"]) for c in self.cracks])


# ---- the band test -------------------------------------------------------------------------
#
# The failure mode from the crack midpoints (cracks.csv), one weight per broken beam:
# 1. a Hough-style search over the angle (0-179 deg, 1 deg steps) and the offset (steps of a
#    quarter half-width) of a straight band of half-width BAND_HALF_WIDTH (one particle diameter):
#    the band holding the most cracks is the first band;
# 2. its cracks removed, the same search over the angles at least SECOND_BAND_MIN_SEP away from the
#    first gives the second band;
# 3. each band is tested against chance: NULL_DRAWS crack sets of the same size drawn at random from
#    the specimen's beams (for the second band: from the beams outside the first band); a band is
#    real if it holds more cracks than the best band of every one of them (p < 1/(NULL_DRAWS+1));
# 4. no real first band: "no band"; the second holds less than ONE_BAND_RATIO of the first's
#    cracks or is not real: "one band"; else two bands, "hourglass" when one rises and the other
#    falls and they cross (their centre lines meet inside the specimen, and each band's cracks
#    reach the meeting point within a half-width), "two crossing bands" when they cross but lean
#    the same way, "two bands" when they do not cross.

BAND_HALF_WIDTH = 1.0          # particle diameters
SECOND_BAND_MIN_SEP = 30.0     # degrees
ONE_BAND_RATIO = 0.5           # second band's cracks / first band's
NULL_DRAWS = 19
ANGLES = np.arange(0.0, 180.0, 1.0)


class BandFrame:
    """The search grid over one specimen: rect (left, right, bottom, top), the population of sites
    a crack can sit at (px, py: the beams' rest midpoints, or a fine grid), the half-width h."""

    def __init__(self, rect, px, py, h):
        left, right, bottom, top = rect
        self.rect, self.h = rect, h
        self.cx, self.cy = 0.5 * (left + right), 0.5 * (bottom + top)
        rmax = 0.5 * math.hypot(right - left, top - bottom)
        th = np.radians(ANGLES)[:, None]
        self.s, self.c = np.sin(th), np.cos(th)
        self.cand = np.arange(-rmax, rmax + 1e-12, 0.25 * h)
        self.rowoff = (4 * rmax + 10 * h) * np.arange(len(ANGLES))[:, None]
        self.px, self.py = np.asarray(px, float), np.asarray(py, float)
        self.pop_frac = self._counts(self.px, self.py, np.ones(len(self.px))) / len(self.px)

    def _counts(self, x, y, w):
        """weight within h of the line (angle a, offset rho) for every angle and candidate offset"""
        rho = -(x - self.cx)[None, :] * self.s + (y - self.cy)[None, :] * self.c
        o = np.argsort(rho, axis=1, kind="stable")
        flat = (np.take_along_axis(rho, o, 1) + self.rowoff).ravel()
        cw = np.concatenate(([0.0], np.cumsum(w[o].ravel())))
        cg = self.cand[None, :] + self.rowoff
        hi = np.searchsorted(flat, (cg + self.h).ravel(), side="right")
        lo = np.searchsorted(flat, (cg - self.h).ravel(), side="left")
        return (cw[hi] - cw[lo]).reshape(cg.shape)

    def best(self, x, y, w, avoid=None):
        """(count, angle, offset, population fraction) of the band holding the most weight"""
        cnt = self._counts(x, y, w)
        if avoid is not None:
            sep = np.abs(ANGLES - avoid) % 180.0
            cnt = np.where((np.minimum(sep, 180.0 - sep) >= SECOND_BAND_MIN_SEP)[:, None], cnt, -1.0)
        i, j = np.unravel_index(int(np.argmax(cnt)), cnt.shape)
        return float(cnt[i, j]), float(ANGLES[i]), float(self.cand[j]), float(self.pop_frac[i, j])

    def inside(self, x, y, angle, rho):
        t = math.radians(angle)
        return np.abs(-(x - self.cx) * math.sin(t) + (y - self.cy) * math.cos(t) - rho) <= self.h

    def chance(self, n, keep, avoid, rng):
        """the largest best-band count of NULL_DRAWS random sets of n sites among the kept ones"""
        sx, sy = self.px[keep], self.py[keep]
        n = int(round(n))
        if n <= 0 or len(sx) == 0:
            return 0.0
        top = 0.0
        for _ in range(NULL_DRAWS):
            k = rng.choice(len(sx), n, replace=n > len(sx))
            top = max(top, self.best(sx[k], sy[k], np.ones(n), avoid)[0])
        return top

    def reaches(self, x, y, angle, qx, qy):
        """the band's cracks (x, y) extend along it to the point (qx, qy), give or take h"""
        if len(x) == 0:
            return False
        t = math.radians(angle)
        along = (x - qx) * math.cos(t) + (y - qy) * math.sin(t)
        return bool(along.min() <= self.h and along.max() >= -self.h)

    def x_at_mid(self, angle, rho):
        """x where the band's centre line crosses mid-height"""
        t = math.radians(angle)
        return self.cx - rho / math.sin(t) if abs(math.sin(t)) > 1e-9 else float("nan")


def classify(frame, x, y, w=None, seed=0):
    """The band test (above) on cracks at (x, y). Returns a dict: mode, the two bands (angle in
    degrees from the horizontal, x at mid-height, share of the cracks, enrichment over the sites'
    share), ratio (second band's cracks over the first's), and whether each band beats chance."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    w = np.ones(len(x)) if w is None else np.asarray(w, float)
    total = float(w.sum())
    nan = float("nan")
    out = dict(n=len(x), mode="no band", angle1=nan, x1=nan, share1=nan, enrich1=nan, real1=False,
               angle2=nan, x2=nan, share2=nan, enrich2=nan, real2=False, ratio=nan, crossing=False)
    if total < 3:
        return out
    rng = np.random.default_rng(seed)
    c1, a1, r1, p1 = frame.best(x, y, w)
    in1 = frame.inside(x, y, a1, r1)
    c2, a2, r2, p2 = frame.best(x, y, w * ~in1, avoid=a1)
    everywhere = np.ones(len(frame.px), bool)
    real1 = c1 > frame.chance(total, everywhere, None, rng)
    real2 = c2 > frame.chance(total - c1, ~frame.inside(frame.px, frame.py, a1, r1), a1, rng)
    t1, t2 = math.radians(a1), math.radians(a2)
    m = np.array([[-math.sin(t1), math.cos(t1)], [-math.sin(t2), math.cos(t2)]])
    px_, py_ = np.linalg.solve(m, [r1, r2]) + [frame.cx, frame.cy]
    left, right, bottom, top = frame.rect
    in2 = frame.inside(x, y, a2, r2) & ~in1
    crossing = bool(left <= px_ <= right and bottom <= py_ <= top
                    and frame.reaches(x[in1], y[in1], a1, px_, py_) and frame.reaches(x[in2], y[in2], a2, px_, py_))
    conjugate = (0 < a1 < 90 < a2 < 180) or (0 < a2 < 90 < a1 < 180)
    ratio = c2 / c1 if c1 > 0 else nan
    if not real1:
        mode = "no band"
    elif ratio < ONE_BAND_RATIO or not real2:
        mode = "one band"
    elif crossing and conjugate:
        mode = "hourglass"
    elif crossing:
        mode = "two crossing bands"
    else:
        mode = "two bands"
    out.update(mode=mode, angle1=a1, x1=frame.x_at_mid(a1, r1), share1=c1 / total, enrich1=c1 / total / max(p1, 1e-12),
               real1=bool(real1), angle2=a2, x2=frame.x_at_mid(a2, r2), share2=c2 / total,
               enrich2=c2 / total / max(p2, 1e-12), real2=bool(real2), ratio=ratio, crossing=crossing,
               cross_xy=(float(px_), float(py_)))
    return out


def coincide(b1, b2, max_angle=20.0, max_offset=7.5e-3):
    """dominant bands coincide: angle within max_angle degrees, x at mid-height within max_offset"""
    if b1["mode"] == "no band" or b2["mode"] == "no band":
        return False
    da = abs(b1["angle1"] - b2["angle1"]) % 180.0
    return bool(min(da, 180.0 - da) <= max_angle and abs(b1["x1"] - b2["x1"]) <= max_offset)


# ---- synthetic crack sets: the self-test ---------------------------------------------------

def synth_segment(rng, centre, angle, length, spacing, jitter):
    t = np.arange(-0.5 * length, 0.5 * length + 1e-12, spacing)
    th = math.radians(angle)
    x = centre[0] + t * math.cos(th) + rng.normal(0, jitter, len(t))
    y = centre[1] + t * math.sin(th) + rng.normal(0, jitter, len(t))
    return x, y


def synth_uniform(rng, rect, n):
    return rng.uniform(rect[0], rect[1], n), rng.uniform(rect[2], rect[3], n)


def clip(rect, *parts):
    x = np.concatenate([p[0] for p in parts])
    y = np.concatenate([p[1] for p in parts])
    k = (x >= rect[0]) & (x <= rect[1]) & (y >= rect[2]) & (y <= rect[3])
    return x[k], y[k]


def self_test():
    """The classifier on synthetic crack sets in a 60 x 60 mm cube and a 60 x 150 mm prism
    (particle diameter 5 mm: cracks every 2.5 mm along a line, scattered by 1.25 mm), sites on a
    2 mm grid. Every set must read as stated."""
    t0 = time.time()
    d = 0.005
    cube, prism = (0.0, 0.06, 0.0, 0.06), (0.0, 0.06, 0.0, 0.15)
    frames = {r: BandFrame(r, *grid_sites(r, 0.002), BAND_HALF_WIDTH * d) for r in (cube, prism)}
    cc, cp = (0.03, 0.03), (0.03, 0.075)
    sp, jit = 0.5 * d, 0.25 * d
    cases = [
        ("single line 60 deg, prism", prism, "one band",
         lambda g: clip(prism, synth_segment(g, cp, 60, 0.13, sp, jit))),
        ("steep single line 75 deg, prism", prism, "one band",
         lambda g: clip(prism, synth_segment(g, cp, 75, 0.16, sp, jit))),
        ("steep single line 75 deg + 100 random, prism", prism, "one band",
         lambda g: clip(prism, synth_segment(g, cp, 75, 0.16, sp, jit), synth_uniform(g, prism, 100))),
        ("single line 120 deg + 60 random, cube", cube, "one band",
         lambda g: clip(cube, synth_segment(g, cc, 120, 0.07, sp, jit), synth_uniform(g, cube, 60))),
        ("line + a third as strong line at 60 deg to it", prism, "one band",
         lambda g: clip(prism, synth_segment(g, cp, 60, 0.13, sp, jit),
                        synth_segment(g, (0.03, 0.05), 120, 0.13, 3 * sp, jit))),
        ("X: 45 and 135 deg through the centre, cube", cube, "hourglass",
         lambda g: clip(cube, synth_segment(g, cc, 45, 0.085, sp, jit), synth_segment(g, cc, 135, 0.085, sp, jit))),
        ("X: 60 and 120 deg + 100 random, prism", prism, "hourglass",
         lambda g: clip(prism, synth_segment(g, cp, 60, 0.13, sp, jit), synth_segment(g, cp, 120, 0.13, sp, jit),
                        synth_uniform(g, prism, 100))),
        ("two crossing lines 50 and 110 deg off-centre, cube", cube, "hourglass",
         lambda g: clip(cube, synth_segment(g, (0.025, 0.035), 50, 0.06, sp, jit),
                        synth_segment(g, (0.025, 0.035), 110, 0.06, sp, jit))),
        ("two crossing lines leaning the same way, 30 and 80 deg, cube", cube, "two crossing bands",
         lambda g: clip(cube, synth_segment(g, cc, 30, 0.06, sp, jit), synth_segment(g, cc, 80, 0.06, sp, jit))),
        ("two lines 60 and 120 deg not crossing (a V apart), prism", prism, "two bands",
         lambda g: clip(prism, synth_segment(g, (0.03, 0.035), 60, 0.06, sp, jit),
                        synth_segment(g, (0.03, 0.115), 120, 0.06, sp, jit))),
        ("random scatter 300, cube", cube, "no band", lambda g: synth_uniform(g, cube, 300)),
        ("random scatter 400, prism", prism, "no band", lambda g: synth_uniform(g, prism, 400)),
        ("random scatter 60, prism", prism, "no band", lambda g: synth_uniform(g, prism, 60)),
    ]
    failed = 0
    for i, (name, rect, want, gen) in enumerate(cases):
        x, y = gen(np.random.default_rng(100 + i))
        r = classify(frames[rect], x, y, seed=i)
        ok = r["mode"] == want
        failed += not ok
        print("%s %-62s %-18s (want %s; %d cracks, first %3.0f deg %.2f of them x%.1f, second %3.0f deg, ratio %.2f)" % (
            "ok  " if ok else "FAIL", name, r["mode"], want, r["n"], r["angle1"], r["share1"], r["enrich1"],
            r["angle2"], r["ratio"]))
    print("self-test: %d of %d synthetic sets read as stated (%.1f s)" % (len(cases) - failed, len(cases), time.time() - t0))
    return failed == 0


def grid_sites(rect, step):
    gx, gy = np.meshgrid(np.arange(rect[0] + 0.5 * step, rect[1], step), np.arange(rect[2] + 0.5 * step, rect[3], step))
    return gx.ravel(), gy.ravel()


def diameter(m):
    """The particle diameter: a random packing's mean (the engine's Model::diameter)."""
    r = m["radius"]
    return 2 * float(r[0]) if np.all(r == r[0]) else 2 * float(np.sum(r)) / len(r)


# ---- running and measuring -----------------------------------------------------------------

def run_case(case, out, seed, reuse=False):
    """bp2d on cases/CASE.json with the given seed into out (replacing an earlier run there)"""
    done = os.path.join(out, "summary.json")
    if reuse and os.path.exists(done):
        s = json.load(open(done))
        c = json.load(open(os.path.join(out, "case.json")))
        if s.get("status") == "completed" and c.get("seed") == seed:
            return Run(out)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    bp2d_run(os.path.join(ROOT, "cases", case + ".json"), out, exe=BP2D,
             sets=["seed=%d" % seed, "output.frames=0", "output.snapshots=%d" % SNAPSHOTS])
    return Run(out)


def band_frame(run):
    m = run.model
    d = diameter(m)
    px = 0.5 * (m["x0"][m["beam_i"]] + m["x0"][m["beam_j"]])
    py = 0.5 * (m["y0"][m["beam_i"]] + m["y0"][m["beam_j"]])
    return BandFrame((m["left"], m["right"], m["bottom"], m["top"]), px, py, BAND_HALF_WIDTH * d)


def mirror_symmetry(run, cell):
    """Overlap of the crack-density histogram with its mirror about the vertical axis (1: symmetric)."""
    m = run.model
    nx = max(1, int(round((m["right"] - m["left"]) / cell)))
    ny = max(1, int(round((m["top"] - m["bottom"]) / cell)))
    h, _, _ = np.histogram2d(run.cx, run.cy, bins=[nx, ny], range=[[m["left"], m["right"]], [m["bottom"], m["top"]]])
    if h.sum() == 0:
        return float("nan")
    return float(np.minimum(h, h[::-1, :]).sum() / h.sum())


def area_at(run, rec):
    """Specimen area from its boundary particles in one snapshot: per row of the rest lattice, the
    span of its particles' current x (plus a diameter), averaged, times the platen gap."""
    m = run.model
    rows = np.round((m["y0"] - m["y0"].min()) / (0.5 * math.sqrt(3) * diameter(m))).astype(int)
    s = read_snapshot(os.path.join(run.dir, rec["file"]))
    x = m["x0"] + s["ux"]
    widths = [x[rows == k].max() - x[rows == k].min() + diameter(m) for k in np.unique(rows)]
    return float(np.mean(widths)) * ((m["top"] - s["displacement"]) - m["bottom"])


def dilation(run):
    """area at the peak and at the end of the run, relative to the start"""
    idx = run.index
    dp = run.summary["displacement_at_peak_m"]
    a0 = area_at(run, idx[0])
    at_peak = area_at(run, min(idx, key=lambda r: abs(float(r["displacement_m"]) - dp))) / a0
    return at_peak, area_at(run, idx[-1]) / a0


def snapback(run):
    """Largest load drop after the peak within 1 % of the peak displacement, as a multiple of what
    the initial stiffness E0*A/H gives over that 1 % (above 1: the equilibrium path turns back)."""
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
    s, m = run.summary, run.model
    k0 = s["young_modulus_Pa"] * m["nominal_width"] * m["thickness"] / m["nominal_height"]
    return best * s["peak_load_N"] / (k0 * 0.01 * dp)


def fractal_stages(run):
    return [r for r in run.fractal if r["stage"] != "peak"]


def fractal_at(run, disp):
    rows = fractal_stages(run)
    k = min(range(len(rows)), key=lambda i: abs(float(rows[i]["displacement_m"]) - disp))
    return float(rows[k]["D"]), float(rows[k]["displacement_m"]), float(rows[k]["r2"])


def half_load_displacement(run):
    """first displacement after the peak at which the load has fallen to half the peak (None: never)"""
    dp, pk = run.summary["displacement_at_peak_m"], run.summary["peak_load_N"]
    k = np.nonzero((run.disp > dp) & (run.load < 0.5 * pk))[0]
    return float(run.disp[k[0]]) if len(k) else None


def voids_touched(run, margin):
    m = run.model
    touched = 0
    for vx, vy, vr in zip(m["void_x"], m["void_y"], m["void_r"]):
        if len(run.cx) and np.min(np.hypot(run.cx - vx, run.cy - vy)) <= vr + margin:
            touched += 1
    return touched, len(m["void_x"])


def measure(run, seed):
    s, m = run.summary, run.model
    d = diameter(m)
    frame = band_frame(run)
    r = dict(seed=seed, peak=s["peak_stress_Pa"] / 1e6, at_peak=s["displacement_at_peak_m"] * 1e3,
             E0=s["young_modulus_Pa"] / 1e9, largest=s["largest_stress_Pa"] / 1e6,
             D_peak=s["fractal_dimension_at_peak"], r2_peak=s["fractal_r2_at_peak"],
             pre_peak_cracks=int(np.sum(run.cd <= s["displacement_at_peak_m"])), cracks=len(run.cx))
    r["D_late"], late, r["r2_late"] = fractal_at(run, 1.1e-3)
    r["at_late"] = late * 1e3
    r["crosses"] = r["D_peak"] < 1.4 and r["D_late"] > 1.6
    dh = half_load_displacement(run)
    r["at_half"] = dh * 1e3 if dh is not None else float("nan")
    after = [row for row in fractal_stages(run) if dh is not None and float(row["displacement_m"]) >= dh]
    r["D_half"] = float(after[0]["D"]) if after else float("nan")
    r["band"] = classify(frame, run.cx, run.cy, seed=seed)
    keep = run.cd <= (dh if dh is not None else np.inf)
    r["band_half"] = classify(frame, run.cx[keep], run.cy[keep], seed=seed)
    r["symmetry"] = mirror_symmetry(run, 2 * d)
    r["voids"] = voids_touched(run, d)
    r["area_peak"], r["area_final"] = dilation(run)
    r["snapback"] = snapback(run)
    return r


# ---- figures (seed 1) ----------------------------------------------------------------------

def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def crack_figure(runs, bands, path):
    plt = _plt()
    fig, axes = plt.subplots(1, len(runs), figsize=(3.2 * len(runs), 5.2), squeeze=False)
    axes = axes[0]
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
        b = bands[name]
        ym = 0.5 * (m["bottom"] + m["top"])
        for k, style in (("1", "-"), ("2", "--")):
            a, x = b["angle" + k], b["x" + k]
            if b["mode"] == "no band" or (k == "2" and b["mode"] == "one band") or not np.isfinite(x):
                continue
            t = np.linspace(-0.3, 0.3, 2)
            th = math.radians(a)
            ax.plot((x + t * math.cos(th)) * 1e3, (ym + t * math.sin(th)) * 1e3, style, lw=1.2, color="tab:blue")
        ax.set_xlim(m["left"] * 1e3 - 2, m["right"] * 1e3 + 2)
        ax.set_ylim(m["bottom"] * 1e3 - 2, m["top"] * 1e3 + 2)
        ax.set_aspect("equal")
        ax.set_title("%s: %s" % (name, b["mode"]), fontsize=9)
        ax.set_xlabel("x [mm]")
    axes[0].set_ylabel("y [mm]")
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("broken beams (midpoints) at the end of each run, seed 1; blue: the band test's bands", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def curve_figure(runs, path):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for name, r in runs.items():
        ax.plot(r.disp * 1e3, r.load * 1e-3, lw=1, label=name)
    ax.set_xlabel("displacement [mm]")
    ax.set_ylabel("load [kN]")
    ax.axhline(30e6 * 0.06 * 0.05 * 1e-3, color="0.6", ls="--", lw=0.8)
    ax.text(0.02, 30e6 * 0.06 * 0.05 * 1e-3 + 2, "30 MPa x 60 x 50 mm", fontsize=7, color="0.4")
    ax.set_title("seed 1", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def fractal_figure(run, path, stages):
    """log N against log eps at the given stages, slope labelled, like Fig. 9."""
    plt = _plt()
    boxes = read_rows(os.path.join(run.dir, "fractal_boxes.csv"))
    fig, ax = plt.subplots(figsize=(5, 4))
    for (label, stage), colour in zip(stages, ("tab:blue", "tab:red", "tab:green")):
        rows = [b for b in boxes if b["stage"] == stage]
        if not rows:
            continue
        e = np.array([float(b["eps_m"]) for b in rows]) * 1e3
        n = np.array([float(b["boxes"]) for b in rows])
        slope, icpt = np.polyfit(np.log10(e), np.log10(n), 1)
        ax.loglog(e, n, "o", ms=4, color=colour)
        ax.loglog(e, 10 ** (icpt + slope * np.log10(e)), "-", lw=1, color=colour,
                  label="%s: D = %.2f" % (label, -slope))
    ax.set_xlabel("box size eps [mm]")
    ax.set_ylabel("boxes holding crack N")
    ax.set_title("%s, seed 1" % run.summary["case"], fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


# ---- the report ----------------------------------------------------------------------------

def rng_of(vals, f="%.2f"):
    v = [x for x in vals if x is not None and np.isfinite(x)]
    if not v:
        return "-"
    if len(v) == 1:
        return f % v[0]
    return (f + " (" + f + "–" + f + ")") % (float(np.median(v)), min(v), max(v)) + \
        ("" if len(v) == len(vals) else " [%d of %d]" % (len(v), len(vals)))


def count(flags):
    return "%d of %d" % (sum(bool(f) for f in flags), len(flags))


def modes(bands):
    names = [b["mode"] for b in bands]
    order = sorted(set(names), key=lambda k: (-names.count(k), k))
    return ", ".join("%s %d" % (k, names.count(k)) for k in order) + " of %d" % len(names)


def claims_table(w, cases, M, partner, partner_half, n_seeds):
    """one row per claim: the paper's value and the measured median (min-max) or counts per case"""
    w("| claim | paper | " + " | ".join("`%s`" % c for c in cases) + " |")
    w("|---|---|" + "---|" * len(cases))

    def row(claim, paper, cell):
        w("| %s | %s | %s |" % (claim, paper, " | ".join(cell(c) for c in cases)))

    def per(c, key):
        return [r[key] for r in M[c]]

    row("failure peak stress [MPa]", "30 (`cube`: Table 1, specimen strength)", lambda c: rng_of(per(c, "peak"), "%.1f"))
    row("displacement at the failure peak [mm]", "`cube`: \"same position\" as the test (Fig. 3; no number given)",
        lambda c: rng_of(per(c, "at_peak"), "%.3f"))
    row("initial modulus E0 [GPa]", "-", lambda c: rng_of(per(c, "E0"), "%.1f"))
    row("failure mode at the end of the run (band test)",
        "; ".join("`%s`: %s" % (c, PAPER_MODE[c]) for c in cases if c in PAPER_MODE) or "-",
        lambda c: modes([r["band"] for r in M[c]]))
    row("reads as the paper's mode", "-",
        lambda c: count([r["band"]["mode"] == PAPER_MODE_KEY[c] for r in M[c]]) if c in PAPER_MODE_KEY else "-")
    row("second band's cracks / first band's", "one band: < %.1f" % ONE_BAND_RATIO,
        lambda c: rng_of([r["band"]["ratio"] for r in M[c]]))
    row("first band: share of the cracks (× its share of the beams)", "-",
        lambda c: "%s (× %s)" % (rng_of([r["band"]["share1"] for r in M[c]]), rng_of([r["band"]["enrich1"] for r in M[c]], "%.1f")))
    row("first band's angle [°]", "-", lambda c: rng_of([r["band"]["angle1"] for r in M[c]], "%.0f"))
    row("failure mode when the load has fallen to half the peak", "-", lambda c: modes([r["band_half"] for r in M[c]]))
    row("dominant crack coincides with the intact specimen's, same seed (≤ 20°, ≤ 7.5 mm at mid-height)",
        "`prism_voids`: \"almost coincide\"",
        lambda c: count(partner[c]) + " (with `%s`)" % c.replace("_voids", "") if c in partner else "-")
    row("the same, when the load has fallen to half the peak", "-",
        lambda c: count(partner_half[c]) if c in partner_half else "-")
    row("D just before the peak", "1.38 (`cube`), < 1.4", lambda c: rng_of(per(c, "D_peak")))
    row("D < 1.4 at the peak", "yes", lambda c: count([r["D_peak"] < 1.4 for r in M[c]]))
    row("D at 1.1 mm (or at the last stage, mm)", "1.71 (`cube`), > 1.6",
        lambda c: rng_of(per(c, "D_late")) + ("" if min(per(c, "at_late")) > 1.09 else " at %s mm" % rng_of(per(c, "at_late"), "%.2f")))
    row("D > 1.6 there", "yes", lambda c: count([r["D_late"] > 1.6 for r in M[c]]))
    row("D crosses 1.4–1.6 as the peak is passed (< 1.4 at it, > 1.6 there)", "yes, \"through many repeats\"",
        lambda c: count(per(c, "crosses")))
    row("D when the load has fallen to half the peak", "-", lambda c: rng_of(per(c, "D_half")))
    row("voids touched by a crack (of the voids)", "`prism_restrained`: \"most of the voids\"",
        lambda c: rng_of([r["voids"][0] for r in M[c]], "%.0f") + " of %d" % M[c][0]["voids"][1] if M[c][0]["voids"][1] else "-")
    row("area rises after the peak (dilation)", "\"progressive dilation\"",
        lambda c: count([r["area_final"] > r["area_peak"] for r in M[c]]) + ", final %s" % rng_of([r["area_final"] for r in M[c]], "%.3f"))
    row("snapback: drop steeper than the elastic slope (× E0·A/H)", "`cube`: snaps back",
        lambda c: count([r["snapback"] > 1 for r in M[c]]) + ", × %s" % rng_of(per(c, "snapback"), "%.1f"))
    w("")


def seed_table(w, case, rows, partner):
    w("| seed | peak MPa | at mm | D at peak | D at 1.1 mm (at mm) | crosses | mode at the end: ratio, first band ° / x mm | at half load | coincides |")
    w("|---|---|---|---|---|---|---|---|---|")
    for i, r in enumerate(rows):
        b, bh = r["band"], r["band_half"]
        w("| %d | %.1f | %.3f | %.2f | %.2f (%.2f) | %s | %s: %.2f, %.0f° / %.1f | %s | %s |" % (
            r["seed"], r["peak"], r["at_peak"], r["D_peak"], r["D_late"], r["at_late"], "yes" if r["crosses"] else "no",
            b["mode"], b["ratio"], b["angle1"], b["x1"] * 1e3, bh["mode"],
            ("yes" if partner[case][i] else "no") if case in partner else "-"))
    w("")


def main():
    if "--lab" in sys.argv[1:]:  # the laboratory suite (issue 27): tools/validate_lab.py
        lab = os.path.join(os.path.dirname(os.path.abspath(__file__)), "validate_lab.py")
        os.execv(sys.executable, [sys.executable, lab] + [x for x in sys.argv[1:] if x != "--lab"])
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "validation"))
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--cases", default=None, help="comma-separated, default: the four shipped cases and the meso ones in cases/")
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "validation.md"))
    ap.add_argument("--reuse", action="store_true", help="read a completed run with the same seed in --out instead of running it again")
    ap.add_argument("--self-test", action="store_true", help="the band classifier on synthetic crack sets, then exit")
    a = ap.parse_args()
    if a.self_test:
        sys.exit(0 if self_test() else 1)
    if a.seeds < 1:
        sys.exit("validate: --seeds must be at least 1")
    if not os.access(BP2D, os.X_OK):
        sys.exit("validate: build bp2d first (tools/bootstrap.sh build)")
    exists = lambda c: os.path.exists(os.path.join(ROOT, "cases", c + ".json"))
    cases = a.cases.split(",") if a.cases else [c for c in SHIPPED + MESO + RANDOM if exists(c)]
    bad = [c for c in cases if not exists(c)]
    if bad:
        sys.exit("validate: no cases/%s.json" % bad[0])
    t0 = time.time()
    img = os.path.join(os.path.dirname(a.doc), "validation")
    os.makedirs(img, exist_ok=True)

    M, first = {}, {}
    for c in cases:
        M[c] = []
        for s in range(1, a.seeds + 1):
            run = run_case(c, os.path.join(a.out, c, "seed%d" % s), s, a.reuse)
            M[c].append(measure(run, s))
            if s == 1:
                first[c] = run
        print("validate: %s, %d seeds (%.0f s)" % (c, a.seeds, time.time() - t0), file=sys.stderr)
    partner = {c: [coincide(v["band"], p["band"]) for v, p in zip(M[c], M[c.replace("_voids", "")])]
               for c in cases if c.endswith("_voids") and c.replace("_voids", "") in cases}
    partner_half = {c: [coincide(v["band_half"], p["band_half"]) for v, p in zip(M[c], M[c.replace("_voids", "")])]
                    for c in partner}
    wall = time.time() - t0

    lines = []
    w = lines.append
    w("# Validation against the paper\n")
    w("Produced by `tools/validate --seeds %d` from a clean build (%s, %d runs%s, %.0f s on this machine). "
      "Every case ran once per seed 1–%d (`--set seed=S`: the seed draws the strength scatter and places "
      "the voids and the aggregates, so `prism_voids` and `prism_restrained` get a different void layout and "
      "the meso cases a different meso-structure per seed; a voided case and its intact partner share the seed's "
      "aggregates); every number "
      "below comes from these runs, as the median (min–max) over the seeds or a count. The figures are "
      "seed 1. Paper: `../shared/paper/beam-particle-model.txt`.\n" %
      (a.seeds, time.strftime("%Y-%m-%d"), sum(len(v) for v in M.values()),
       " (--reuse: read from earlier runs where they were complete)" if a.reuse else "", wall, a.seeds))
    w("![load-displacement](validation/curves.png)\n")
    w("![cracks](validation/cracks.png)\n")

    sets = [("The paper's specimens", [c for c in cases if c not in MESO + RANDOM]),
            ("Meso-structured specimens", [c for c in cases if c in MESO])]
    if any(c in RANDOM for c in cases):
        sets.append(("The homogeneous specimens on irregular lattices (random packings)", [c for c in cases if c in RANDOM]))
    for title, cs in sets:
        w("## %s, %d seeds\n" % (title, a.seeds))
        if not cs:
            absent = [c for c in MESO if not exists(c)]
            w("None of %s is in `cases/` on this branch: skipped. `tools/validate` adds this table by itself "
              "once they exist (or `--cases` names them).\n" % ", ".join("`%s`" % c for c in absent))
            continue
        claims_table(w, cs, M, partner, partner_half, a.seeds)

    for title, files in INCLUDED:
        found = [f for f in files if os.path.exists(os.path.join(img, f))]
        if found:
            w("## %s\n" % title)
            for f in found:
                w(open(os.path.join(img, f)).read().rstrip() + "\n")

    w("## The band test\n")
    w("The failure mode is read from the crack midpoints of `cracks.csv` at the end of the run, one weight per "
      "broken beam (and again from the cracks up to the displacement at which the load has first fallen to "
      "half the failure peak):\n")
    w("1. **First band**: a Hough-style search over the angle (0–179°, 1° steps) and the offset (steps of "
      "a quarter of the half-width) of a straight band of half-width %.0f particle diameter (%.1f mm; a "
      "band %.0f mm wide, the width of a zig-zag shear crack through the lattice with its scatter); the "
      "band holding the most cracks." % (BAND_HALF_WIDTH, BAND_HALF_WIDTH * diameter(first[cases[0]].model) * 1e3,
                                          2 * BAND_HALF_WIDTH * diameter(first[cases[0]].model) * 1e3))
    w("2. **Second band**: the first band's cracks taken out, the same search over the angles at least "
      "%.0f° from the first (a parallel strand of the same crack is not a second band)." % SECOND_BAND_MIN_SEP)
    w("3. **Against chance**: %d crack sets of the same size drawn at random from the specimen's beams (for "
      "the second band: from the beams outside the first band); a band is real if it holds more cracks than "
      "the best band of every one of them (p < %.2f). The beams, not the area, are the reference, so "
      "the lattice's rows (0°, 60°, 120°, where the beam midpoints line up) and the voids (no beams) bias "
      "nothing." % (NULL_DRAWS, 1.0 / (NULL_DRAWS + 1)))
    w("4. **Reading**: no real first band: *no band*; the second band holds less than **%.1f** of the first "
      "band's cracks, or is not real: *one band* (dominant); otherwise two bands: *hourglass* when one rises "
      "and the other falls and they cross (centre lines meeting inside the specimen, each band's cracks "
      "reaching the meeting point within a half-width), *two crossing bands* when they cross but lean "
      "the same way, *two bands* when they do not cross.\n" % ONE_BAND_RATIO)
    w("**The threshold %.1f**: \"dominant\" is read as holding at least twice the cracks of any band at "
      "another angle. It sits between the two populations the synthetic sets give: one line with or "
      "without random background puts 0–0.4 of its cracks' count in the second band (background only), "
      "two crossing lines of equal length 0.58–0.92 (the closest, 0.58, is two lines crossing off-centre; less than 1 because the crossing's cracks go to the "
      "first band, and the first band tilts to take some of the second's near the crossing). A steep "
      "single band (75°, the old `prism_voids` reading of 1.01 \"two conjugate bands\") is one band: the "
      "second is searched only at least %.0f° away and without the first band's cracks, so a steep band "
      "cannot count in both families as the old per-family search let it.\n" % (ONE_BAND_RATIO, SECOND_BAND_MIN_SEP))
    w("`tools/validate --self-test` (the ctest `validate_self_test`) checks the reading on synthetic crack "
      "sets (cracks every 2.5 mm along a line, scattered by 1.25 mm, sites on a 2 mm grid):\n")
    import io
    import contextlib
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        ok = self_test()
    w("```")
    w(buf.getvalue().rstrip())
    w("```\n")
    if not ok:
        w("**The self-test failed**: the readings above are not to be trusted.\n")

    for title, cs in sets:
        if not cs:
            continue
        w("## Per seed: %s\n" % title.lower())
        w("*ratio* is the second band's cracks over the first band's; *x* is where the first band's centre "
          "line crosses mid-height; *crosses*: D < 1.4 at the peak and > 1.6 at 1.1 mm (or the last stage).\n")
        for c in cs:
            w("### `%s`\n" % c)
            seed_table(w, c, M[c], partner)

    w("## Notes\n")
    if "cube" in M:
        s = first["cube"].summary
        h = first["cube"].model["nominal_height"]
        w("**Peak position.** The lattice of Table 1 alone has E = 22.4 GPa (homogenisation), so 30 MPa would come "
          "at %.3f mm on this %.1f mm high cube. bp2d's platens push through Table 1's contact stiffness "
          "(260 kN/mm per particle), in series at both ends, so the measured initial modulus is %s GPa and the "
          "peak comes at %s mm. Fig. 3 runs to 1.15 mm with the peak \"at the same level and position\" as the "
          "experiment; the figure's data are not in the text, so the position cannot be checked here. A peak "
          "several times later needs a compliance several times that of the lattice: the testing machine's, "
          "which the LVDTs on the platen include. Table 1 gives no such stiffness.\n" %
          (30e6 / 22.4e9 * h * 1e3, h * 1e3, rng_of([r["E0"] for r in M["cube"]], "%.1f"),
           rng_of([r["at_peak"] for r in M["cube"]], "%.3f")))
    w("**Fractal dimension.** Box counting on the crack segments on grids that tile the specimen's bounding "
      "box from its corner (rules in `engine/io/fractal.h`): k = 2, 3, 4, 6, 8, 12, ... cells across the smaller "
      "side and as many as keep them square along the larger, from half the smaller side down to about one "
      "particle diameter, so 6 sizes 4.7–29 mm on the 5 mm specimens and 8 sizes 2.5–30 mm on the meso ones "
      "(`fractal.csv` gives the range and R² of every fit); every D on this page is the engine's, read from "
      "`fractal.csv` and `summary.json`. A fully cracked lattice (every beam's crack at rest) reads 2.00 where "
      "the boxes tile: the engine's test `Fractal.FullyCrackedLatticeIsTwo` holds it at 1.95 or more on the "
      "cube, the prism and the two meso cases (the old √2 ladder's boxes hung over the specimen and read "
      "1.59–1.75 there, the \"ceiling\" of earlier versions of this page). *D at 1.1 mm* is the stage nearest 1.1 mm in `fractal.csv`; the prisms are "
      "loaded to 0.6 mm, so theirs is the last stage. Fractal stages are 1/%d of the loading apart.\n" %
      SNAPSHOTS)
    w("**Dilation and snapback.** Area: mean width of the lattice rows (boundary particles) times the platen "
      "gap, at the peak and at the end, relative to the start. Snapback: the largest load drop after the peak "
      "within 1 % of the peak displacement, as a multiple of what the initial stiffness E0·A/H gives over "
      "that 1 %; above 1 the equilibrium path turns back.\n")
    w("**Voids touched**: a void counts when a crack midpoint lies within one diameter of its edge.\n")

    show = {c: first[c] for c in cases}
    crack_figure(show, {c: M[c][0]["band"] for c in cases}, os.path.join(img, "cracks.png"))
    fr = first["cube"] if "cube" in first else first[cases[0]]
    stages = fractal_stages(fr)
    k11 = min(range(len(stages)), key=lambda i: abs(float(stages[i]["displacement_m"]) - 1.1e-3))
    fractal_figure(fr, os.path.join(img, "fractal.png"),
                   [("a: at the peak", "peak"), ("b: at %.2f mm" % (float(stages[k11]["displacement_m"]) * 1e3),
                                                 stages[k11]["stage"])])
    curve_figure(show, os.path.join(img, "curves.png"))
    w("![fractal](validation/fractal.png)\n")
    open(a.doc, "w").write("\n".join(lines) + "\n")
    print("validate: wrote %s (%.0f s)" % (a.doc, time.time() - t0))


if __name__ == "__main__":
    main()
