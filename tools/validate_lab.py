#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Runs the laboratory suite (issue 27) over several seeds and writes docs/validation/concrete.md:
each row's median (min-max) over the seeds against concrete's reference, with a verdict.

  tools/validate --lab [--seeds N] [--materials paper,concrete] [--size-effect [--size-seeds N]
                       [--size-seeds-largest N]] [--ablation [--ablation-seeds N]]
                       [--flexural [--flexural-seeds N]] [--supports] [--jobs 2] [--out DIR] [--doc FILE]
                       [--reuse] [--report]
  tools/validate --lab --self-test     the measuring code on exact synthetic curves (no run, < 5 s)

Materials: `paper` is the shipped laboratory cases as they stand (the paper's brittle Eq. 7 with
the laboratory eta 7.645, xi 1.201; the cube loaded on that material at dt 0.5 us); `concrete`
is cases/concrete/ (one material block shared by every test, checked here). Each test runs once
per seed 1..N (`--set seed=S`), two runs at a time under `nice`. The size-effect series
(cases/sweeps/size_effect_bending.json, size_effect_tension.json: every depth at one platen
speed, steps x D) costs most; it runs with --size-effect only (its seeds: --size-seeds, default
5; the largest depth --size-seeds-largest, default 1), with its quasi-static check (each depth
again at half the speed, the larger ones at a quarter and an eighth) and the resolution check
(RESOLUTION: small depths on 2.5 mm rods). --ablation runs ABLATIONS (one row a line: a label
and --set style overrides; a row whose key bp2d does not know is skipped with a message);
--flexural runs FLEXURAL (what sets flexural over direct tension), the direct tension pulled in x
(the bending stress's direction) and the notched beam run on to 3 mm (RILEM TC-50's work of
fracture). --reuse keeps a completed run
of the same input (its comments aside); a run another instance has going (its pid file) is left to it. Needs a built
build/bp2d, python3-numpy and python3-matplotlib."""

import argparse
import copy
import json
import math
import os
import re
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "python"))
from bp2d import read_csv  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BP2D = os.path.join(ROOT, "build", "bp2d")
CASES = os.path.join(ROOT, "cases")

# Hordijk (1991): sigma/ft = h(w/wc), wc = 5.136 G_F / ft
C1, C2 = 3.0, 6.93
HORDIJK_WC = 5.136


# ---- the measures (pure functions of the outputs; checked by --self-test) --------------------

def hordijk(x):
    x = np.clip(np.asarray(x, dtype=float), 0, None)
    h = (1 + (C1 * x) ** 3) * np.exp(-C2 * x) - x * (1 + C1 ** 3) * math.exp(-C2)
    return np.where(x < 1, h, 0.0)


def failure_peak(disp, load, broken):
    """The engine's failure peak (engine/run/dynamic_run.cpp): the largest load before the load
    first falls 10 % below its running maximum with beams broken, on the envelope. Index or -1."""
    best, farthest = -1, -math.inf
    for k in range(len(load)):
        if best < 0 or load[k] > load[best]:
            best = k
        envelope = disp[k] >= farthest
        farthest = max(farthest, disp[k])
        if envelope and broken[k] > 0 and load[k] < 0.9 * load[best]:
            return best
    return -1


def fracture_energy(disp, load, area):
    """G_F = integral of the load over the opening, per section area [N/m]; the load's negative
    part (the end's rebound) counts as nothing."""
    f = np.clip(np.asarray(load, dtype=float), 0, None)
    d = np.asarray(disp, dtype=float)
    return float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(d))) / area


def elastic_slope(disp, stress, peak):
    """The initial slope of stress against displacement: a line through the rows between 10 % and
    50 % of the peak stress before it."""
    d, s = np.asarray(disp[:peak + 1], float), np.asarray(stress[:peak + 1], float)
    top = s[peak]
    sel = (s >= 0.1 * top) & (s <= 0.5 * top)
    if sel.sum() < 2:
        return top / d[peak] if d[peak] > 0 else math.nan
    return float(np.polyfit(d[sel], s[sel], 1)[0])


def softening_curve(disp, stress, peak):
    """Past the peak, the opening w = displacement - stress / elastic slope (the elastic part
    recovered) and stress: the tension softening curve [m], [Pa]."""
    k = elastic_slope(disp, stress, peak)
    d, s = np.asarray(disp[peak:], float), np.asarray(stress[peak:], float)
    w = d - s / k
    w = w - w[0]
    return w, s


def hordijk_misfit(w, s, ft, gf):
    """RMS of sigma/ft - h(w/wc) over w/wc in [0, 1] (wc = 5.136 G_F/ft), sampled on 50 points."""
    wc = HORDIJK_WC * gf / ft
    x = np.linspace(0, 1, 51)
    got = np.interp(x * wc, w, s / ft, right=0.0)
    return float(np.sqrt(np.mean((got - hordijk(x)) ** 2))), wc


def dilation_onset(axial_strain, lateral_strain, stress, peak):
    """The stress at which the volumetric strain (compression positive: axial + lateral, plane)
    turns, i.e. reaches its largest value before the peak, over the peak stress."""
    ev = np.asarray(axial_strain[:peak + 1], float) + np.asarray(lateral_strain[:peak + 1], float)
    k = int(np.argmax(ev))
    return float(stress[k]) / float(stress[peak])


def cycles(disp, load):
    """The unloading legs of a cyclic history: for each, (stiffness loss 1 - k/k0, permanent
    displacement over the displacement the leg started at), where k is the secant from the leg's
    top to its bottom, k0 the first loading's slope, and the permanent displacement where that
    secant meets zero load."""
    d, f = np.asarray(disp, float), np.asarray(load, float)
    turns = [0]
    for k in range(1, len(d) - 1):
        if (d[k] - d[k - 1]) * (d[k + 1] - d[k]) < 0:
            turns.append(k)
    turns.append(len(d) - 1)
    first = turns[1]
    sel = (f[:first] > 0.1 * f[first]) & (f[:first] < 0.5 * f[first])
    k0 = float(np.polyfit(d[:first][sel], f[:first][sel], 1)[0]) if sel.sum() >= 2 else f[first] / d[first]
    out = []
    for a, b in zip(turns[1:-1], turns[2:]):
        if d[b] >= d[a]:
            continue  # a reloading leg
        k = (f[a] - f[b]) / (d[a] - d[b])
        permanent = d[a] - f[a] / k if k > 0 else math.nan
        out.append((1 - k / k0, max(permanent, 0.0) / d[a]))
    return out


def bazant_fit(D, sigma, ft):
    """Bazant's size effect law sigma_N = B ft / sqrt(1 + D/D0), fitted as the usual linear
    regression of (ft/sigma_N)^2 = 1/B^2 + D/(B^2 D0). Returns B, D0, R^2 (of that regression).
    The two extremes: no size effect (slope <= 0) gives D0 = inf and B = the mean sigma_N / ft;
    LEFM (sigma_N ~ D^-1/2: intercept ~ 0) gives D0 ~ 0 and B = inf (only B sqrt(D0) is finite)."""
    D, y = np.asarray(D, float), (ft / np.asarray(sigma, float)) ** 2
    slope, icpt = np.polyfit(D, y, 1)
    fit = icpt + slope * D
    r2 = 1 - np.sum((y - fit) ** 2) / np.sum((y - y.mean()) ** 2) if np.ptp(y) > 1e-12 * y.mean() else math.nan
    if slope <= 1e-12 * abs(icpt) / D.max():  # none (or an increase): no transition to fit
        return float(np.mean(np.asarray(sigma, float)) / ft), math.inf, float(r2)
    if icpt <= 1e-9 * slope * D.max():  # LEFM: the whole series on the -1/2 asymptote
        return math.inf, 0.0, float(r2)
    return 1 / math.sqrt(icpt), icpt / slope, float(r2)


def size_slope(D, sigma):
    """The log-log slope of sigma_N against D (least squares): 0 without a size effect, -1/2 on
    LEFM's asymptote; the fit-free measure beside Bazant's law."""
    return float(np.polyfit(np.log(np.asarray(D, float)), np.log(np.asarray(sigma, float)), 1)[0])


def damage_columns(header):
    """The cohesive law's damage columns, by name (another part of the tree adds them: read
    from the header, None where absent): beams damaged (D > 0), softened (D >= 0.5), and the
    damage energy of mode I and of mode II, and the damaged beams whose damage is mostly mode II."""
    cols = {"damaged": None, "softened": None, "mode_I": None, "mode_II": None, "damaged_shear": None}
    for h in header:
        low = h.lower()
        if "damaged" in low and "shear" in low:
            cols["damaged_shear"] = cols["damaged_shear"] or h
        elif "damaged" in low and cols["damaged"] is None:
            cols["damaged"] = h
        elif "softened" in low and cols["softened"] is None:
            cols["softened"] = h
        elif "damage" in low and low.endswith("_j"):
            if "_ii" in low or "mode2" in low or "shear" in low:
                cols["mode_II"] = cols["mode_II"] or h
            elif "_i" in low or "mode1" in low or "tension" in low:
                cols["mode_I"] = cols["mode_I"] or h
    return cols


def damage_measures(curve, peak_step, beams):
    """At the peak row: the shares of the beams damaged and softened, and the mode-II share of
    the damage energy dissipated up to the peak, from whichever columns the run has (a dict of
    arrays, its rows indexed by `step`); {} of what is absent."""
    cols = damage_columns(curve.keys())
    steps = np.asarray(curve["step"], float)
    k = int(np.searchsorted(steps, peak_step, side="right")) - 1
    if k < 0:
        return {}
    m = {}
    if cols["damaged"]:
        m["damaged_at_peak"] = float(curve[cols["damaged"]][k]) / beams
    if cols["softened"]:
        m["softened_at_peak"] = float(curve[cols["softened"]][k]) / beams
    if cols["mode_I"] and cols["mode_II"]:
        e1, e2 = float(curve[cols["mode_I"]][k]), float(curve[cols["mode_II"]][k])
        m["mode_II_share"] = e2 / (e1 + e2) if e1 + e2 > 0 else 0.0
    if cols["damaged"] and cols["damaged_shear"]:
        n = float(curve[cols["damaged"]][k])
        m["shear_damaged_share"] = float(curve[cols["damaged_shear"]][k]) / n if n > 0 else 0.0
    return m


def self_test():
    ok = True

    def check(name, got, want, tol):
        nonlocal ok
        good = abs(got - want) <= tol
        ok &= good
        print("  %-60s %s (got %.6g, want %.6g)" % (name, "ok" if good else "FAIL", got, want))

    # Hordijk's integral: 1/5.136
    x = np.linspace(0, 1, 200001)
    check("Hordijk's curve: h(0) = 1", float(hordijk(0.0)), 1.0, 1e-12)
    check("Hordijk's curve: its integral is 1/5.136", float(np.trapz(hordijk(x), x)), 1 / 5.136, 2e-4)
    # a synthetic tension test: linear to ft at d0, then Hordijk's curve in the opening
    E_slope, ft, gf, area = 1e12, 3e6, 100.0, 1.0  # stress per displacement [Pa/m]
    wc = HORDIJK_WC * gf / ft
    d0 = ft / E_slope
    up = np.linspace(0, d0, 200)
    w = np.linspace(0, 1.2 * wc, 4000)[1:]
    s_soft = ft * hordijk(w / wc)
    disp = np.concatenate([up, w + s_soft / E_slope])
    stress = np.concatenate([up * E_slope, s_soft])
    broken = np.concatenate([np.zeros(len(up)), np.ones(len(w))])
    peak = failure_peak(disp, stress, broken)
    check("failure peak of the synthetic tension curve = ft", stress[peak], ft, 1e-9 * ft)
    # the whole area: the elastic energy stored to the peak is given back as the stress falls
    check("G_F of it: the area under the whole curve", fracture_energy(disp, stress * area, area), gf, 2e-3 * gf)
    wm, sm = softening_curve(disp, stress, peak)
    misfit, wc_got = hordijk_misfit(wm, sm, ft, gf)
    check("its softening curve against Hordijk's: misfit", misfit, 0.0, 2e-3)
    check("  and a linear softening's misfit is large (> 0.05)", float(hordijk_misfit(
        np.linspace(0, wc, 100), ft * (1 - np.linspace(0, 1, 100)), ft, gf)[0] > 0.05), 1.0, 0)
    # the failure peak ignores a cyclic unloading, and a jammed specimen climbing past it later
    d = np.array([0, 1, 2, 1, 2, 3, 4, 5, 6.0])
    f = np.array([0, 1, 2, 1, 2, 3, 2.5, 2.0, 9.0])
    check("failure peak: unloading is no failure; the later climb is not the peak", failure_peak(d, f, np.ones(9)), 5, 0)
    # dilation: axial eps, lateral = -nu eps until the onset at 0.8 of the peak, then fast
    eps = np.linspace(0, 1e-3, 1001)
    stress_c = 30e6 * (1 - (1 - eps / 1e-3) ** 2)
    onset_eps = eps[np.argmin(np.abs(stress_c - 0.8 * 30e6))]
    lat = np.where(eps < onset_eps, -0.2 * eps, -0.2 * onset_eps - 3.0 * (eps - onset_eps))
    check("dilation onset at 0.8 of the peak", dilation_onset(eps, lat, stress_c, len(eps) - 1), 0.8, 2e-3)
    # cycles: unloading at secant k = k0 (1 - D) towards the permanent displacement p
    k0 = 1e8
    legs = [(1e-4, 0.0, 0.0), (2e-4, 0.25, 0.3), (3e-4, 0.5, 0.5)]  # top, stiffness loss, permanent share
    d, f = [0.0], [0.0]
    for top, D, share in legs:
        ftop = k0 * (1 - D) * (top - share * top)
        d += list(np.linspace(d[-1], top, 50)[1:]); f += list(np.linspace(f[-1], ftop, 50)[1:])
        bottom = share * top + 0.2 * (top - share * top)
        d += list(np.linspace(top, bottom, 50)[1:]); f += list(np.linspace(ftop, k0 * (1 - D) * (bottom - share * top), 50)[1:])
    d += [d[-1] + 1e-5]; f += [f[-1] + 1.0]
    got = cycles(np.array(d), np.array(f))
    check("cycles: three unloading legs", len(got), 3, 0)
    for (top, D, share), (loss, perm) in zip(legs, got):
        check("  stiffness loss at top %.0e" % top, loss, D, 1e-9)
        check("  permanent share at top %.0e" % top, perm, share, 1e-9)
    # Bazant's law on exact points
    Ds = np.array([0.03, 0.06, 0.12, 0.24])
    sig = 1.3 * 3e6 / np.sqrt(1 + Ds / 0.08)
    B, D0, r2 = bazant_fit(Ds, sig, 3e6)
    check("Bazant fit: B", B, 1.3, 1e-9)
    check("Bazant fit: D0", D0, 0.08, 1e-9)
    check("Bazant fit: R^2", r2, 1.0, 1e-9)
    check("  its log-log slope lies between 0 and -1/2", float(-0.5 < size_slope(Ds, sig) < 0), 1.0, 0)
    # the extremes: no size effect at all, and LEFM's slope -1/2
    B, D0, r2 = bazant_fit(Ds, np.full(4, 1.2 * 3e6), 3e6)
    check("Bazant fit, no size effect: D0 = inf", float(D0 == math.inf), 1.0, 0)
    check("  B = sigma_N / ft", B, 1.2, 1e-9)
    check("  log-log slope 0", size_slope(Ds, np.full(4, 1.2 * 3e6)), 0.0, 1e-12)
    lefm = 2e6 * np.sqrt(0.03 / Ds)
    B, D0, r2 = bazant_fit(Ds, lefm, 3e6)
    check("Bazant fit, LEFM (sigma_N ~ D^-1/2): D0 = 0", D0, 0.0, 0)
    check("  R^2 = 1", r2, 1.0, 1e-9)
    check("  log-log slope -1/2", size_slope(Ds, lefm), -0.5, 1e-12)
    rising = 3e6 * (Ds / 0.03) ** 0.1
    check("Bazant fit, a strength rising with D: D0 = inf", float(bazant_fit(Ds, rising, 3e6)[1] == math.inf), 1.0, 0)
    # 2 % noise on the transitional series: still found (D0 within 30 %, R^2 >= 0.8)
    noisy = sig * (1 + 0.02 * np.array([1, -1, 1, -1]))
    B, D0, r2 = bazant_fit(Ds, noisy, 3e6)
    check("Bazant fit, 2 % alternating noise: D0 within 30 % of 80 mm", float(abs(D0 / 0.08 - 1) < 0.3), 1.0, 0)
    check("  R^2 >= 0.8", float(r2 >= 0.8), 1.0, 0)
    # the damage rows on a synthetic cohesive run: 1000 beams, damage spreading linearly with the
    # step, mode-II energy a quarter of the total before step 500 (the peak), all of it after
    st = np.arange(0, 1001, 10.0)
    curve = {"step": st, "load_N": st, "beams_damaged": np.minimum(st, 1000), "beams_softened": st / 4,
             "damage_I_J": np.where(st <= 500, 0.75 * st, 375.0), "damage_II_J": np.where(st <= 500, 0.25 * st, st - 375),
             "beams_damaged_shear": np.minimum(st, 1000) / 10}
    dm = damage_measures(curve, 500, 1000)
    check("damage: share of the beams damaged at the peak", dm["damaged_at_peak"], 0.5, 1e-12)
    check("  softened (D >= 0.5)", dm["softened_at_peak"], 0.125, 1e-12)
    check("  mode-II share of the damage energy up to the peak", dm["mode_II_share"], 0.25, 1e-12)
    check("  the damaged beams' share damaged mostly in mode II", dm["shear_damaged_share"], 0.1, 1e-12)
    check("  the peak between two rows reads the row before it", damage_measures(curve, 505, 1000)["damaged_at_peak"], 0.5, 1e-12)
    renamed = {"step": st, "beams_damaged_count": st, "damage_mode_II_J": st, "damage_mode_I_J": 3 * st}
    check("  the columns found by name (renamed: mode II share)", damage_measures(renamed, 500, 1000)["mode_II_share"], 0.25, 1e-12)
    check("  absent columns: no measure", float(damage_measures({"step": st, "load_N": st}, 500, 1000) == {}), 1.0, 0)
    # the cycled envelope over the monotonic peak, seed by seed; a missing run is no ratio
    Mr = {"cyclic": [{"peak": 27.0}, {"peak": 33.0}, None], "cyclic_monotonic": [{"peak": 30.0}, {"peak": 30.0}, {"peak": 30.0}]}
    ratio = envelope_over_monotonic(Mr, 3)
    check("cyclic envelope / monotonic peak, per seed", ratio[0] + 10 * ratio[1], 0.9 + 11.0, 1e-12)
    check("  a missing cycled run gives none", float(ratio[2] is None), 1.0, 0)
    print("validate_lab self-test:", "passed" if ok else "FAILED")
    return ok


# ---- the suite -----------------------------------------------------------------------------

def load_json(path):
    with open(path) as f:
        return json.load(f)


def lab_material():
    """The shipped laboratory cases (the paper's brittle law, eta 7.645, xi 1.201)."""
    cube = load_json(os.path.join(CASES, "cube.json"))
    cube["materials"]["matrix"].update({"eta": 7.645, "xi": 1.201})
    cube["solver"]["dt"] = 5e-7
    cube["name"] = "compression"
    # at the shipped 1 us seed 3 blows up once the crushed packing is reloaded (energy residual -10 %):
    # the cube's 0.5 us, as the compression runs
    cyclic = load_json(os.path.join(CASES, "cyclic.json"))
    cyclic["solver"]["dt"] = 5e-7
    return {
        "compression": cube,
        "tension": load_json(os.path.join(CASES, "tension.json")),
        "brazilian": load_json(os.path.join(CASES, "brazilian.json")),
        "bending": load_json(os.path.join(CASES, "bending.json")),
        "biaxial": load_json(os.path.join(CASES, "biaxial.json")),
        "cyclic": cyclic,
    }


def concrete_material():
    d = os.path.join(CASES, "concrete")
    names = ["compression", "tension", "brazilian", "bending", "biaxial", "cyclic"]
    if not all(os.path.exists(os.path.join(d, n + ".json")) for n in names):
        return None
    return {n: load_json(os.path.join(d, n + ".json")) for n in names}


def variants(base):
    """The suite's runs from a material's six case files: name -> case json."""
    v = {}
    v["compression"] = base["compression"]
    v["tension"] = base["tension"]
    br = base["brazilian"]
    v["brazilian_flat"] = copy.deepcopy(br)
    v["brazilian_flat"]["loading"].pop("bearing_strip_width", None)
    v["brazilian_strips"] = copy.deepcopy(br)
    D = min(br["specimen"]["width"], br["specimen"]["height"])
    v["brazilian_strips"]["loading"]["bearing_strip_width"] = D / 12
    b = base["bending"]
    v["bending_notched"] = copy.deepcopy(b)
    if not b.get("defects", {}).get("notches"):
        n = v["bending_notched"].setdefault("defects", {})
        w, h = b["specimen"]["width"], b["specimen"]["height"]
        n["notches"] = [{"x0": w / 2, "y0": 0, "x1": w / 2, "y1": 0.2 * h}]
    v["bending_unnotched"] = copy.deepcopy(b)
    v["bending_unnotched"].get("defects", {}).pop("notches", None)
    for k, name in [(0, "biaxial_0"), (0.5, "biaxial_0.5"), (1, "biaxial_1")]:
        c = copy.deepcopy(base["biaxial"])
        c["loading"].pop("lateral_pressure", None)
        c["loading"]["lateral_ratio"] = k
        v[name] = c
    v["cyclic"] = base["cyclic"]
    # the same case loaded once (its history dropped, to the same max_displacement): the monotonic
    # curve the cycled one's envelope is held against (Karsan & Jirsa 1969)
    v["cyclic_monotonic"] = copy.deepcopy(base["cyclic"])
    v["cyclic_monotonic"]["loading"].pop("history", None)
    return v


class Pool:
    """Runs bp2d, `jobs` at a time, under nice."""

    def __init__(self, jobs, no_run=False):
        self.jobs, self.running, self.no_run = jobs, [], no_run

    def wait(self, limit):
        while len(self.running) > limit:
            for p in list(self.running):
                if p[0].poll() is not None:
                    self.running.remove(p)
                    if p[0].returncode != 0:
                        print("validate_lab: %s failed (exit %d), see %s" % (p[1], p[0].returncode, p[2]),
                              file=sys.stderr)
            time.sleep(0.2)

    def run(self, case, out, seed, reuse):
        os.makedirs(out, exist_ok=True)
        path = os.path.join(out, "input.json")
        text = json.dumps(case, indent=1, sort_keys=True)
        done = os.path.join(out, "run", "summary.json")
        if reuse and os.path.exists(done) and os.path.exists(path) and same_input(open(path).read(), case):
            try:
                if load_json(done).get("stage") == "done":
                    return
            except (ValueError, OSError):
                pass
        if self.no_run:  # --report: what is there, as it is
            return
        try:  # a run another `validate --lab` still has going: leave it (--reuse reads it once done)
            pid = int(open(os.path.join(out, "pid")).read())
            os.kill(pid, 0)
            print("validate_lab: %s is running (pid %d), left to it" % (out, pid), file=sys.stderr)
            return
        except (OSError, ValueError):
            pass
        with open(path, "w") as f:
            f.write(text)
        self.wait(self.jobs - 1)
        log = open(os.path.join(out, "log.txt"), "w")
        cmd = ["nice", BP2D, path, "--out", os.path.join(out, "run"), "--overwrite", "--quiet",
               "--set", "seed=%d" % seed, "--set", "output.frames=0"]
        p = subprocess.Popen(cmd, stdout=log, stderr=log)
        with open(os.path.join(out, "pid"), "w") as f:
            f.write(str(p.pid))
        self.running.append((p, " ".join(cmd[1:]), log.name))

    def finish(self):
        self.wait(0)


def read_run(d):
    s = os.path.join(d, "run", "summary.json")
    if not os.path.exists(s):
        return None
    try:
        if load_json(s).get("stage") != "done":
            return None  # running, or stopped
    except ValueError:
        return None
    r = {"summary": load_json(s), "curve": read_csv(os.path.join(d, "run", "curve.csv")),
         "case": load_json(os.path.join(d, "run", "case.json"))}
    cp = os.path.join(d, "run", "cracks.csv")
    r["cracks"] = read_csv(cp) if os.path.exists(cp) else {}
    ep = os.path.join(d, "run", "energy.csv")
    r["energy"] = read_csv(ep) if os.path.exists(ep) else {}
    return r


def stress_peak(r):
    """The failure peak's row and stress. With failure.law "cohesive" a beam softens before it is
    removed, so a specimen can soften with none removed yet: a fall counts without a removal"""
    c = r["curve"]
    cohesive = r["case"].get("failure", {}).get("law") == "cohesive"
    # (but not the ring of the dynamic start: a fall counts once the load has passed half its
    # largest of the run)
    load = np.asarray(c["load_N"], float)
    broken = np.maximum.accumulate(load) >= 0.5 * load.max() if cohesive else c["broken_beams"]
    k = failure_peak(c["displacement_m"], c["load_N"], broken)
    return k, (float(c["stress_Pa"][k]) if k >= 0 else math.nan)


def measure(name, r):
    """The numbers each run gives its rows."""
    if r is None:
        return {}
    c, s = r["curve"], r["summary"]
    k, peak = stress_peak(r)
    m = {"peak": peak, "end_stress": float(c["stress_Pa"][-1])}
    h = r["case"]["specimen"]["height"]
    if name == "compression" or name.startswith("biaxial"):
        if k >= 0:
            m["strain_at_peak"] = float(c["displacement_m"][k]) / h
            m["broken_at_peak"] = float(c["broken_beams"][k]) / s["beams"]
            cr = r["cracks"]
            if len(cr.get("mode", [])):
                pre = cr["displacement_m"] <= c["displacement_m"][k]
                m["pre_peak_breaks"] = int(pre.sum())
                m["compressive_pre_peak"] = float(np.mean(cr["mode"][pre] == "compression")) if pre.any() else 0.0
            else:
                m["pre_peak_breaks"], m["compressive_pre_peak"] = 0, 0.0
            after = (c["displacement_m"] > c["displacement_m"][k]) & (c["displacement_m"] <= 2 * c["displacement_m"][k])
            m["post_peak_at_2eps"] = float(np.min(c["stress_Pa"][after])) / peak if after.any() else math.nan
            if r["case"].get("failure", {}).get("law") == "cohesive":
                # the law softens before it removes: the spread of the damage itself, from the
                # damage columns of curve.csv (or energy.csv) where this build writes them
                dm = damage_measures(c, float(c["step"][k]), s["beams"])
                if r["energy"] and len(r["energy"].get("step", [])):
                    dm = {**damage_measures(r["energy"], float(c["step"][k]), s["beams"]), **dm}
                m.update(dm)
            if "lateral_strain" in c:
                m["dilation_onset"] = dilation_onset(c["displacement_m"] / h, c["lateral_strain"], c["stress_Pa"], k)
    if name == "tension":
        area = r["case"]["specimen"]["width"] * r["case"]["specimen"]["thickness"]
        m["G_F"] = fracture_energy(c["displacement_m"], c["load_N"], area)
        m["end_over_ft"] = float(c["stress_Pa"][-1]) / peak if k >= 0 else math.nan
        if k >= 0:
            w, st = softening_curve(c["displacement_m"], c["stress_Pa"], k)
            m["w"], m["sigma"] = w, st
            m["hordijk_misfit"], m["wc"] = hordijk_misfit(w, st, peak, m["G_F"])
            m["w_tenth"] = float(w[np.argmax(st < 0.1 * peak)]) if (st < 0.1 * peak).any() else math.nan
    if name == "cyclic":
        m["cycles"] = cycles(c["displacement_m"], c["load_N"])
    return m


def med(values):
    v = [x for x in values if x is not None and not (isinstance(x, float) and math.isnan(x))]
    if not v:
        return None
    return float(np.median(v)), float(min(v)), float(max(v)), len(v)


def fmt(stat, scale=1.0, digits=2, unit=""):
    if stat is None:
        return "—"
    m, lo, hi, n = stat
    f = "%%.%df" % digits
    return (f % (m * scale)) + " (" + (f % (lo * scale)) + "–" + (f % (hi * scale)) + ")" + unit + \
        ("" if n == 0 else "")


def verdict(stat, lo=None, hi=None):
    if stat is None:
        return "**no value**"
    m = stat[0]
    if (lo is None or m >= lo) and (hi is None or m <= hi):
        return "met"
    return "**missed**"


def ratios(a, b):
    return [None if x is None or y is None else x / y if (x == x and y == y and y) else math.nan for x, y in zip(a, b)]


def suite_rows(M, seeds, cohesive=False):
    """The table of one material: (property, reference, bp2d, verdict)."""
    # a missing run (not completed) is None, a run without the value NaN
    get = lambda run, key: [M[run][s].get(key, math.nan) if M[run][s] else None for s in range(seeds)]
    fc, ft = get("compression", "peak"), get("tension", "peak")
    rows = []
    R = rows.append
    st = med(fc); R(("compressive strength fc (failure peak)", "30 MPa (calibration target)", fmt(st, 1e-6, 1, " MPa"), "—"))
    st = med(ft); R(("tensile strength ft (direct tension)", "3 MPa (calibration target)", fmt(st, 1e-6, 2, " MPa"), "—"))
    st = med(ratios(ft, fc)); R(("ft / fc", "0.08–0.12", fmt(st, 1, 3), verdict(st, 0.08, 0.12)))
    st = med(get("compression", "compressive_pre_peak"))
    nb = med(get("compression", "pre_peak_breaks"))
    vacuous = "— (vacuous: the law softens instead of removing; the damage rows below)"
    R(("compression: share of the pre-peak breaks compressive (beams removed before the peak)", "≤ 20 %",
       fmt(st, 100, 0, " %") + " of " + fmt(nb, 1, 0),
       vacuous if cohesive and nb and nb[2] == 0 else verdict(st, None, 0.20)))
    st = med(get("compression", "broken_at_peak"))
    R(("compression: beams broken (removed) at the peak", "≤ 40 %", fmt(st, 100, 0, " %"),
       vacuous if cohesive and st and st[2] == 0 else verdict(st, None, 0.40)))
    # the cohesive law softens instead of removing (the two rows above are then vacuous): how far
    # the damage has spread at the peak, and how much of its energy is shear's (mode II: the
    # Mohr-Coulomb envelope, which in a compressed cube is shear under compression; the cap's
    # crushing is the compressive-break row above)
    for key, label, ref, hi in [
            ("damaged_at_peak", "compression (cohesive law): beams damaged (D > 0) at the peak", "≤ 40 % (the issue's broken beams, strictly)", 0.40),
            ("softened_at_peak", "compression (cohesive law): beams softened (D ≥ 0.5) at the peak", "≤ 40 % (the issue's broken beams)", 0.40),
            ("shear_damaged_share", "compression (cohesive law): share of the beams damaged before the peak whose damage is mostly mode II (shear)",
             "≤ 20 % (the issue's compressive breaks, counted as beams)", 0.20),
            ("mode_II_share", "compression (cohesive law): mode-II (shear) share of the damage energy before the peak",
             "≤ 20 % (the same, weighed in joules: a mode-II beam costs up to G_II / G_F = 10x)", 0.20)]:
        vals = get("compression", key)
        st = med(vals)
        if st is None:
            have = any(v is not None for v in vals)
            R((label, ref, "— (brittle law: the removal rows)" if not cohesive else
               "— (no damage columns in this build's curve.csv)" if have else "—", "—"))
        else:
            R((label, ref, fmt(st, 100, 0, " %"), verdict(st, None, hi)))
    st = med(get("compression", "strain_at_peak"))
    R(("compression: strain at the peak", "0.15–0.35 %", fmt(st, 100, 3, " %"), verdict(st, 0.0015, 0.0035)))
    st = med(get("biaxial_0", "dilation_onset"))
    R(("onset of dilation (σ at the volumetric strain's turn / peak; biaxial k = 0's walls follow the outermost particles)",
       "≥ 0.7 fc (concrete 0.75–0.9)", fmt(st, 1, 2), verdict(st, 0.7, None)))
    st = med(get("compression", "post_peak_at_2eps"))
    R(("compression post-peak: lowest σ between ε_peak and 2 ε_peak / peak", "a softening branch (< 0.9)",
       fmt(st, 1, 2), verdict(st, None, 0.9)))
    st = med(get("tension", "G_F"))
    R(("G_F = ∫σ dδ in direct tension", "60–150 N/m", fmt(st, 1, 1, " N/m"), verdict(st, 60, 150)))
    st = med(get("tension", "end_over_ft"))
    R(("  σ / ft at the end of the tension run (is the tail in G_F?)", "≈ 0", fmt(st, 1, 2), "—"))
    st = med(get("tension", "w_tenth"))
    R(("tension softening: opening w where σ falls to 0.1 ft", "Hordijk: 0.57 wc (0.098 mm at G_F 100, ft 3)",
       fmt(st, 1e6, 1, " µm"), "—"))
    st = med(get("tension", "hordijk_misfit"))
    R(("tension softening: RMS of σ/ft − h(w/wc), w/wc in [0, 1]", "Hordijk's shape (≤ 0.10)", fmt(st, 1, 3),
       verdict(st, None, 0.10)))
    for run, label in [("brazilian_flat", "flat platens"), ("brazilian_strips", "bearing strips D/12")]:
        st = med(ratios(get(run, "peak"), ft))
        R(("Brazilian / direct tension, %s" % label, "0.8–1.3 (codes 0.9–1.1)", fmt(st, 1, 3), verdict(st, 0.8, 1.3)))
    st = med(ratios(get("bending_unnotched", "peak"), ft))
    R(("flexural (unnotched) / direct tension", "1.4–2.2", fmt(st, 1, 2), verdict(st, 1.4, 2.2)))
    st = med(ratios(get("bending_notched", "peak"), ft))
    R(("flexural (notched a/D 0.2, over the full depth) / direct tension", "— (no goal; < unnotched)", fmt(st, 1, 2), "—"))
    for k, lo, hi in [("0", 0.9, 1.1), ("0.5", 1.1, 1.4), ("1", 1.0, 1.35)]:
        peaks = get("biaxial_" + k, "peak")
        n_none = sum(1 for p in peaks if p is not None and p != p)
        n_have = sum(1 for p in peaks if p is not None)
        st = med(ratios(peaks, fc))
        ref = {"0": "1 (= uniaxial)", "0.5": "1.25 (goal 1.1–1.4)", "1": "1.16 (goal 1.0–1.35)"}[k]
        txt = fmt(st, 1, 2) + ("" if not n_none else "; %d of %d runs without a failure peak" % (n_none, n_have))
        if n_none and n_none == n_have:
            ends = med(ratios(get("biaxial_" + k, "end_stress"), fc))
            txt = "no failure peak; σ1 at the end / fc " + fmt(ends, 1, 2)
        R(("Kupfer σ2/σ1 = %s: σ1 at the failure peak / fc" % k, ref, txt,
           "**missed**" if n_none and n_none == n_have else verdict(st, lo, hi)))
    cyc = [M["cyclic"][s]["cycles"] for s in range(seeds) if M["cyclic"][s]]
    for j in range(4):  # the shipped histories unload four times
        loss = med([c[j][0] for c in cyc if len(c) > j])
        perm = med([c[j][1] for c in cyc if len(c) > j])
        R(("cyclic, unloading %d: stiffness loss; permanent / unloading displacement" % (j + 1),
           "permanent strain grows with the stiffness loss",
           fmt(loss, 100, 0, " %") + "; " + fmt(perm, 100, 0, " %"), "—"))
    # verdict for cyclic: at the first unloading with >= 20 % stiffness loss, permanent >= 10 %
    st = med(first_permanent_share(cyc))
    R(("cyclic: permanent share at the first unloading past 20 % stiffness loss", "≥ 10 % (concrete: 30–50 %)",
       fmt(st, 100, 0, " %"), verdict(st, 0.10, None)))
    st = med(envelope_over_monotonic(M, seeds))
    R(("cyclic: envelope peak / the same case's monotonic peak (same seed)",
       "≈ 1: the envelope is the monotonic curve (Sinha et al. 1964, Karsan & Jirsa 1969); goal 0.95–1.05",
       fmt(st, 1, 3), verdict(st, 0.95, 1.05)))
    return rows


# Ablations of the concrete: each row one ingredient changed in every test, the rest as calibrated,
# no refit. A row is (label, overrides[, runs]): overrides are --set style paths, each value a JSON
# value or a function of the calibrated value (`times(0.1)`); runs default to ABLATION_RUNS. A row
# whose key this bp2d does not know (`bp2d keys`) is skipped with a message, and runs once it does.
def times(f):
    return lambda v: v * f


MESO = {  # aggregates + ITZ on a lattice that resolves them (2.5 mm rods: an aggregate 2-5 rods across)
    "specimen.particle_diameter": 0.0025, "solver.dt": 2e-7,  # the stiffer aggregates' bound on 2.5 mm random discs: about 2.7e-7 s
    "mesostructure.aggregates.area_fraction": 0.4,
    "mesostructure.aggregates.grading": {"type": "fuller", "d_min": 0.005, "d_max": 0.012, "exponent": 0.5},
    "mesostructure.aggregates.min_spacing": 0.001,
    # the aggregate (reinforcing beams, both ends in one): twice as stiff, three times as strong;
    # the ITZ (bond beams): 0.6 x the mortar's strengths and half its fracture energies
    "materials.reinforcing": lambda _, m: {"E": 2 * m["E"], "G": 2 * m["G"], "tensile_strength": 3 * m["tensile_strength"],
                                           "cohesion": 3 * m["cohesion"], "compressive_strength": 3 * m["compressive_strength"]},
    "materials.bond": lambda _, m: {"tensile_strength": 0.6 * m["tensile_strength"], "cohesion": 0.6 * m["cohesion"],
                                    "fracture_energy": 0.5 * m["fracture_energy"],
                                    "fracture_energy_shear": 0.5 * m["fracture_energy_shear"]},
}
MESO_RUNS = ["compression", "tension", "brazilian_strips"]
DROP = object()  # an override's value that removes the key (e.g. a random packing's diameter_spread)
# the paper's hexagonal lattice of equal discs, in place of the shipped random packing
_HEX = {"specimen.packing": "hexagonal", "specimen.diameter_spread": DROP}
ABLATIONS = [
    ("no friction on the section (envelope: mu = 0)", {"materials.matrix.friction_coefficient": 0}),
    ("softening 10x shorter (G_F, G_II / 10)", {"materials.matrix.fracture_energy": times(0.1),
                                                "materials.matrix.fracture_energy_shear": times(0.1)}),
    ("linear softening in place of Hordijk's", {"materials.matrix.softening": "linear"}),
    ("hexagonal lattice of equal 5 mm rods (the paper's), the material as calibrated on the random packing", _HEX),
    ("2.5 mm discs, no aggregates (the meso row's lattice alone; dt 0.25 us)",
     {"specimen.particle_diameter": 0.0025, "solver.dt": 2.5e-7}, MESO_RUNS),
    ("meso-structure: 2.5 mm rods, aggregates 5-12 mm (Fuller) over 40 %, aggregate 2x stiff 3x strong, ITZ 0.6x strong",
     MESO, MESO_RUNS),
    ("rolling resistance on the contacts (contact.rolling_coefficient 0.1)", {"contact.rolling_coefficient": 0.1}),
    ("plastic part of the unloading, plastic_fraction 0.3 (Karsan & Jirsa: 0.275 of the strain kept at the peak strain)",
     {"materials.%s.plastic_fraction" % t: 0.3 for t in ("matrix", "reinforcing", "bond")},
     ["compression", "tension", "cyclic", "cyclic_monotonic"]),
]
ABLATION_RUNS = ["compression", "tension", "brazilian_strips", "biaxial_0.5"]
ABLATION_TABLE_RUNS = ABLATION_RUNS + ["cyclic", "cyclic_monotonic"]  # cyclic only in the rows that ask for it



def without_comments(node):
    """A case without its "$comment" keys (they change no run)."""
    if isinstance(node, dict):
        return {k: without_comments(v) for k, v in node.items() if k != "$comment"}
    if isinstance(node, list):
        return [without_comments(v) for v in node]
    return node


def same_input(text, case):
    """--reuse: a run's input.json is this case, but for comments."""
    try:
        return without_comments(json.loads(text)) == without_comments(json.loads(json.dumps(case)))
    except ValueError:
        return False


def apply_overrides(case, overrides):
    """The case with each dotted path set (a function value gets the calibrated value and the
    matrix's material block; DROP removes the key)."""
    c = copy.deepcopy(case)
    matrix = case.get("materials", {}).get("matrix", {})
    for path, v in overrides.items():
        node, keys = c, path.split(".")
        for k in keys[:-1]:
            node = node.setdefault(k, {})
        if v is DROP:
            node.pop(keys[-1], None)
            continue
        if callable(v):
            try:
                v = v(node.get(keys[-1]), matrix)
            except TypeError:
                v = v(node.get(keys[-1]))
        node[keys[-1]] = v
    return c


def known_keys():
    """The case keys this bp2d accepts (`bp2d keys`' table), to skip an ablation row it refuses."""
    try:
        out = subprocess.run([BP2D, "keys"], capture_output=True, text=True, timeout=60).stdout
    except (OSError, subprocess.SubprocessError):
        return None
    return set(re.findall(r"^\| `([^`]+)`", out, flags=re.M))


def key_known(path, keys):
    if keys is None:
        return True
    return path in keys or re.sub(r"^materials\.(matrix|reinforcing|bond)\.", "materials.<type>.", path) in keys


def envelope_over_monotonic(M, seeds):
    """Per seed: the cycled run's failure peak (the envelope's largest stress; an unloading is no
    failure) over the same case's monotonic run's (run cyclic_monotonic, same seed)."""
    cyc, mono = M.get("cyclic", []), M.get("cyclic_monotonic", [])
    return [c.get("peak", math.nan) / m["peak"] if c and m and m.get("peak") else None
            for c, m in zip(cyc[:seeds], mono[:seeds])]


def first_permanent_share(cyc):
    """Per seed's unloadings (stiffness loss, permanent share): the share at the first unloading
    that lost at least 20 % of the stiffness (nan where none did)."""
    first = []
    for c in cyc:
        hit = [p for (l, p) in c if l >= 0.2]
        first.append(hit[0] if hit else math.nan)
    return first


def ablation_rows(M, seeds):
    get = lambda run, key: [M[run][s].get(key, math.nan) if M[run][s] else None for s in range(seeds)]
    fc, ft = get("compression", "peak"), get("tension", "peak")
    kupfer = med(ratios(get("biaxial_0.5", "peak"), fc))
    return [fmt(med(fc), 1e-6, 1), fmt(med(ft), 1e-6, 2), fmt(med(get("tension", "G_F")), 1, 0),
            fmt(med(get("compression", "strain_at_peak")), 100, 2), fmt(med(ratios(get("brazilian_strips", "peak"), ft)), 1, 2),
            fmt(kupfer, 1, 2) if kupfer else "—" if all(m is None for m in M["biaxial_0.5"]) else "no failure peak",
            (fmt(med(first_permanent_share([m["cycles"] for m in M.get("cyclic", []) if m])), 100, 0, " %") +
             ("; " + fmt(med(envelope_over_monotonic(M, seeds)), 1, 2)
              if any(M.get("cyclic_monotonic", [])) else ""))
            if any(M.get("cyclic", [])) else "—"]


# What sets flexural (unnotched) over direct tension: the suite's 60 mm beam, one thing changed per
# row, 3 seeds. A row is (label, overrides, material): overrides on the suite's unnotched beam;
# material True when the overrides change the material, so its own direct tension is run too (the
# ratio is over the same material's ft). The depths keep the suite's span/depth 4 and platen
# speed 0.01 m/s, with the ramp and the travel x D (as the size series).
def _depth(D):
    return {"specimen.width": 5 * D, "specimen.height": D, "loading.span": 4 * D,
            "loading.ramp_time": 0.002 * D / 0.06, "loading.max_displacement": 0.0004 * D / 0.06,
            "loading.bearing_strip_width": max(D / 6, 0.015), "loading.stop_load_fraction": 0.5}


FLEXURAL = [
    ("D 30 mm", _depth(0.03), False),
    ("D 45 mm", _depth(0.045), False),
    ("D 60 mm (the suite's beam)", {}, False),
    ("D 90 mm", _depth(0.09), False),
    ("D 120 mm", _depth(0.12), False),
    ("D 120 mm at half the platen speed", {**_depth(0.12), "loading.velocity": 0.005}, False),
    ("D 60 mm on 2.5 mm discs (over the same lattice's direct tension)",
     {"specimen.particle_diameter": 0.0025, "solver.dt": 2.5e-7, "loading.stop_load_fraction": 0.5}, True),
    ("span 3 D (0.18 m; the suite's 4 D)", {"loading.span": 0.18, "loading.stop_load_fraction": 0.5}, False),
    ("span 8 D (0.48 m on a 0.54 m beam)", {"specimen.width": 0.54, "loading.span": 0.48, "loading.max_displacement": 0.0008,
                                            "loading.stop_load_fraction": 0.5}, False),
    ("half the platen speed (0.005 m/s)", {"loading.velocity": 0.005, "loading.stop_load_fraction": 0.5}, False),
    ("G_F and G_II / 10 (the measured l_ch / 5)", {"materials.matrix.fracture_energy": times(0.1),
                                       "materials.matrix.fracture_energy_shear": times(0.1), "loading.stop_load_fraction": 0.5}, True),
    ("linear softening (the same G_F; the initial slope 2.7x shallower)", {"materials.matrix.softening": "linear",
                                                                          "loading.stop_load_fraction": 0.5}, True),
    # the lattice's direction (tools/studies/flexural_lattice.py): on the hexagonal lattice (rows
    # horizontal) the suite's direct tension, pulled in y, is cut by the +-60 deg beams, the bending
    # in x by the 0 deg beams, which soften over some 30 diameters before the peak; the shipped
    # random packing has no such direction. The hexagonal rows keep the material (not recalibrated
    # for that lattice) and divide by their own lattice's direct tension (in y)
    ("hexagonal lattice (rows horizontal; the material as calibrated on the random packing; over the same lattice's direct tension in y)",
     {**_HEX, "loading.stop_load_fraction": 0.5}, True),
    ("hexagonal lattice turned 90 deg (rows vertical; over the same lattice's direct tension in y)",
     {**_HEX, "specimen.packing": "hex_turned", "loading.stop_load_fraction": 0.5}, True),
]


def hex_turned(path, width, height, d):
    """The hexagonal close packing of discs of diameter d turned 90 deg (rows vertical: columns
    d sqrt(3)/2 apart, every other one shifted d/2) inside width x height, as an imported packing
    (specimen.packing {"file": ...}: x, y, r per line); the beams are the touching pairs, as the
    shipped lattice's."""
    r, dx = d / 2, d * math.sqrt(3) / 2
    rows, i, x = [], 0, r
    while x <= width - r + 1e-12:
        y = r + (0 if i % 2 == 0 else r)
        while y <= height - r + 1e-12:
            rows.append((x, y))
            y += d
        i, x = i + 1, x + dx
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        f.write("x,y,r\n" + "".join("%.9f,%.9f,%.9f\n" % (x, y, r) for x, y in rows))


def flexural_case(case, overrides, folder):
    """A FLEXURAL row's case: the overrides, "specimen.packing": "hex_turned" written as the turned
    lattice's file in folder."""
    c = apply_overrides(case, overrides)
    if c["specimen"].get("packing") == "hex_turned":
        f = os.path.abspath(os.path.join(folder, "hex_turned.csv"))
        hex_turned(f, c["specimen"]["width"], c["specimen"]["height"], c["specimen"]["particle_diameter"])
        c["specimen"]["packing"] = {"file": f, "overlap_tolerance": 1e-6}
    return c


def pulled_in_x(tension):
    """The direct tension's specimen pulled in x (the bending stress's direction) instead of y: its
    left and right 3 mm glued to grips (loading.groups, turning held, as the tension test's rows),
    the right one moved at the tension test's speed."""
    c = copy.deepcopy(tension)
    v = c["loading"].get("velocity", 0.05)
    c["groups"] = {"left": {"edge": "left", "within": 0.003}, "right": {"edge": "right", "within": 0.003}}
    c["loading"] = {"test": "groups", "ramp_time": c["loading"].get("ramp_time", 0),
                    "max_displacement": c["loading"]["max_displacement"],
                    "groups": {"left": {"velocity": [0, 0], "rotation": "held"},
                               "right": {"velocity": [v, 0], "rotation": "held"}}}
    c["name"] = c.get("name", "tension") + "_x"
    return c


def tension_x_measures(r):
    """ft and G_F of a pulled_in_x run: the right grip's x reaction over height x thickness, against
    the grips' relative x travel."""
    if r is None:
        return {}
    c, sp = r["curve"], r["case"]["specimen"]
    F = np.abs(np.asarray(c["right_fx_N"], float))
    u = np.asarray(c["right_ux_m"], float) - np.asarray(c["left_ux_m"], float)
    A = sp["height"] * sp["thickness"]
    k = int(F.argmax())
    return {"ft": F[k] / A, "G_F": fracture_energy(u, F, A), "u_peak": float(u[k])}


def tension_y_opening(r):
    """The suite's direct tension's platen travel at its failure peak [m]."""
    if r is None:
        return None
    k, _ = stress_peak(r)
    return float(r["curve"]["displacement_m"][k]) if k >= 0 else None


def rilem_case(notched, travel=0.003):
    """The suite's notched beam run on to `travel` of deflection (the load's tail: RILEM TC-50's work
    of fracture needs the load-deflection curve to its end)."""
    c = copy.deepcopy(notched)
    c["loading"]["max_displacement"] = travel
    c["output"]["snapshots"] = 2
    return c


def rilem_measures(r):
    """RILEM TC-50 (1985) work of fracture W / (t (D - a)) at 0.5, 1 and 3 mm of deflection (W the
    area under the load-deflection curve), the load left at the end over the peak, and the damage's
    own dissipation (energy.csv's damage_J) and the damping's over the same ligament."""
    if r is None:
        return {}
    c, sp = r["curve"], r["case"]["specimen"]
    a = max(n["y1"] for n in r["case"]["defects"]["notches"])
    lig = sp["thickness"] * (sp["height"] - a)
    d, F = np.asarray(c["displacement_m"], float), np.clip(np.asarray(c["load_N"], float), 0, None)
    W = np.concatenate([[0.0], np.cumsum(0.5 * (F[1:] + F[:-1]) * np.diff(d))])
    m = {"wof_%g" % x: W[min(int(np.searchsorted(d, x)), len(d) - 1)] / lig for x in (0.5e-3, 1e-3, 3e-3)}
    m["end_over_peak"] = F[-1] / F.max()
    if r["energy"] and len(r["energy"].get("step", [])):
        m["damage"] = float(r["energy"]["damage_J"][-1]) / lig
        m["damping"] = float(r["energy"]["damping_J"][-1]) / lig
    return m


# The lattice's resolution at the series' small depths: the same beams and squares on 2.5 mm rods
# (half the 5 mm of the series: twice the particles across the depth), 3 seeds; (label, base run
# of the suite, overrides, the series' 5 mm depth it is set beside, kind).
_FINE = {"specimen.particle_diameter": 0.0025, "solver.dt": 2.5e-7, "loading.stop_load_fraction": 0.5}
RESOLUTION = [
    ("notched bending, D 30 mm", "bending_notched",
     {**_depth(0.03), **_FINE, "defects.notches": [{"x0": 0.075, "y0": 0, "x1": 0.075, "y1": 0.006}]}, 0.03, "bending"),
    ("notched bending, D 60 mm", "bending_notched", _FINE, 0.06, "bending"),
    ("direct tension, D 30 mm", "tension", {**_FINE, "specimen.width": 0.03, "specimen.height": 0.03,
                                            "loading.ramp_time": 5e-5, "loading.max_displacement": 0.0002}, 0.03, "tension"),
    ("direct tension, D 60 mm", "tension", _FINE, 0.06, "tension"),
]


def on_plates(case, width, speed_fraction=1.0):
    """A bending case rebuilt from loading.groups with bearing plates: the loading point and the
    two supports are each the particles of one row within `width` of their place (the top row at
    mid-span; the bottom row at the span's ends), moved as one rigid plate in y (the pin held in
    x too, every plate free to turn its particles), where the bending test puts one particle each.
    The plates spread the reaction a single particle's beams must carry (about 1.6 kN on 50 mm
    here, measured) over width / d particles."""
    c = copy.deepcopy(case)
    d = c["specimen"]["particle_diameter"]
    D, W = c["specimen"]["height"], c["specimen"]["width"]
    mid = W / 2
    L = c["loading"].get("span") or W - d
    ramp = c["loading"].get("ramp_time", 0)
    v = speed_fraction * c["loading"].get("velocity", 0.05)
    dy = d * math.sqrt(3) / 2  # the hexagonal rows' spacing: the top row's centre
    top = d / 2 + dy * math.floor((D - d) / dy + 1e-9)
    c["groups"] = {"load": {"box": [mid - width / 2, top - d / 5, mid + width / 2, top + d / 5]},
                   "pin": {"box": [mid - L / 2 - width / 2, d / 2 - d / 5, mid - L / 2 + width / 2, d / 2 + d / 5]},
                   "roller": {"box": [mid + L / 2 - width / 2, d / 2 - d / 5, mid + L / 2 + width / 2, d / 2 + d / 5]}}
    lo = {k: v2 for k, v2 in c["loading"].items() if k in ("max_displacement", "stop_load_fraction")}
    c["loading"] = {"test": "groups", "velocity": v, "ramp_time": ramp, "control": "load", **lo,
                    "groups": {"load": {"velocity": [None, [[0, 0], [ramp, -v]]], "rotation": "free"},
                               "pin": {"velocity": [0, 0], "rotation": "free"},
                               "roller": {"velocity": [None, 0], "rotation": "free"}}}
    c["name"] = c.get("name", "bending") + "_plates"
    return c


def plates_sigma(r):
    """sigma_N = 3 P L / (2 t D^2) of an on_plates run at its failure peak, L between the support
    plates' centres (the mean x of each plate's particles at the start is not in the outputs:
    the span asked, within a particle)."""
    k, _ = stress_peak(r)
    c = r["case"]
    D, t = c["specimen"]["height"], c["specimen"]["thickness"]
    L = c["specimen"]["width"] - c["specimen"]["particle_diameter"]
    return float(abs(r["curve"]["load_N"][k])) * 3 * L / (2 * t * D * D) if k >= 0 else math.nan


def mc2010_flexural(h_mm):
    """fib Model Code 2010 §5.1.5.1 (its α_fl), from Hillerborg's fictitious-crack analyses of unnotched
    beams (Hillerborg, Modeer, Petersson 1976): f_ct,fl / f_ct = (1 + 0.06 h^0.7) / (0.06 h^0.7),
    h the depth in mm, for ordinary concrete (l_ch of about 0.2-0.5 m)."""
    x = 0.06 * h_mm ** 0.7
    return (1 + x) / x


SPEED_TAGS = {"half_speed": 0.5, "quarter_speed": 0.25, "eighth_speed": 0.125}


def size_series(sweep_path, seeds, seeds_largest, out, pool, reuse):
    sw = load_json(sweep_path)
    d = os.path.dirname(sweep_path)
    bases = sw["base"] if isinstance(sw["base"], list) else [sw["base"]]
    members = []
    for b in bases:
        c = load_json(os.path.join(d, b))
        for k, v in sw.get("set", {}).items():
            node = c
            ks = k.split(".")
            for kk in ks[:-1]:
                node = node.setdefault(kk, {})
            node[ks[-1]] = v
        vary = sw.get("vary", {})
        n = len(next(iter(vary.values()))) if vary else 1
        for i in range(n):
            ci = copy.deepcopy(c)
            for k, vals in vary.items():
                node = ci
                ks = k.split(".")
                for kk in ks[:-1]:
                    node = node.setdefault(kk, {})
                node[ks[-1]] = vals[i]
            members.append(ci)
    runs, slow = [], []
    largest = max(ci["specimen"]["height"] for ci in members)
    smallest = min(ci["specimen"]["height"] for ci in members)
    # a quarter speed too at the depths between the smallest and the largest (the largest's costs most)
    big_mid = sorted(ci["specimen"]["height"] for ci in members)[1:-1] if len(members) >= 4 else []
    for j, ci in enumerate(members):
        n = min(seeds, seeds_largest) if ci["specimen"]["height"] == largest else seeds
        for s in range(1, n + 1):
            o = os.path.join(out, sw["name"], "m%d" % j, "seed%d" % s)
            pool.run(ci, o, s, reuse)
            runs.append((ci["specimen"]["height"], o))
        # the quasi-static check: each depth again at half the platen speed (the same travel, so
        # twice the steps; the smallest depth at every seed, the others at their first), the
        # larger depths at a quarter, the two largest at an eighth: one speed and the travel x D keep the loading time over the
        # wave transit time the same at every depth only if the deflection at the peak grows as D
        H = ci["specimen"]["height"]
        for frac, tag, n in [(0.5, "half_speed", seeds if H == smallest else min(seeds, 1)),
                             (0.25, "quarter_speed", min(seeds, 1) if H in big_mid or H == largest else 0),
                             (0.125, "eighth_speed", min(seeds, 1) if big_mid and H in (big_mid[-1], largest) else 0)]:
            c2 = copy.deepcopy(ci)
            c2["loading"]["velocity"] = frac * ci["loading"].get("velocity", 0.05)
            for s in range(1, n + 1):
                o = os.path.join(out, sw["name"], "m%d_%s" % (j, tag), "seed%d" % s)
                pool.run(c2, o, s, reuse)
                slow.append((H, o))
    return runs, slow


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "validation_lab"))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--materials", default="paper,concrete")
    ap.add_argument("--size-effect", action="store_true", help="also the size series (costly)")
    ap.add_argument("--size-seeds", type=int, default=5)
    ap.add_argument("--size-seeds-largest", type=int, default=1,
                    help="seeds of the series' largest depth (it costs 8x the next: cost x D^3)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--ablation", action="store_true", help="also the concrete's ablations (--ablation-seeds each)")
    ap.add_argument("--ablation-seeds", type=int, default=3)
    ap.add_argument("--flexural", action="store_true", help="also what sets flexural / direct tension (FLEXURAL, --flexural-seeds each)")
    ap.add_argument("--supports", action="store_true", help="with --size-effect: the larger beams again on 20 mm bearing plates under the loading point and both supports (loading.groups; seed 1)")
    ap.add_argument("--flexural-seeds", type=int, default=3)
    ap.add_argument("--doc", default=os.path.join(ROOT, "docs", "validation", "concrete.md"))
    ap.add_argument("--reuse", action="store_true", help="keep a completed run of the same input and seed")
    ap.add_argument("--report", action="store_true", help="run nothing: write the doc from the runs in --out")
    ap.add_argument("--self-test", action="store_true", help="the measures on exact synthetic curves, then exit")
    a = ap.parse_args()
    if a.self_test:
        sys.exit(0 if self_test() else 1)
    if a.seeds < 1 or a.jobs < 1:
        sys.exit("validate --lab: --seeds and --jobs must be at least 1")
    if not os.access(BP2D, os.X_OK):
        sys.exit("validate --lab: build bp2d first (tools/bootstrap.sh build)")
    t0 = time.time()
    pool = Pool(a.jobs, a.report)
    mats = {}
    for name in a.materials.split(","):
        base = {"paper": lab_material, "concrete": concrete_material}.get(name)
        if base is None:
            sys.exit("validate --lab: --materials takes paper and/or concrete, got %r" % name)
        b = base()
        if b is None:
            print("validate --lab: no cases/concrete/ on this branch; skipping that material", file=sys.stderr)
            continue
        mats[name] = b
    shared = {}
    for name, b in mats.items():
        blocks = {json.dumps(c.get("materials"), sort_keys=True) for c in b.values()}
        fails = {json.dumps(c.get("failure", {}), sort_keys=True) for c in b.values()}
        shared[name] = len(blocks) == 1 and len(fails) == 1
        for run, case in variants(b).items():
            for s in range(1, a.seeds + 1):
                pool.run(case, os.path.join(a.out, name, run, "seed%d" % s), s, a.reuse)
    size = {}
    if a.size_effect:
        for name in mats:
            for kind in ["bending", "tension"]:
                p = os.path.join(CASES, "sweeps", "size_effect_%s%s.json" % (kind, "" if name == "concrete" else "_paper"))
                if os.path.exists(p):
                    size[(name, kind)] = size_series(p, a.size_seeds, a.size_seeds_largest, os.path.join(a.out, name), pool, a.reuse)
    abl = []
    if a.ablation and "concrete" in mats:
        base_v = variants(mats["concrete"])
        keys = known_keys()
        for j, row in enumerate(ABLATIONS):
            label, overrides = row[0], row[1]
            runs = row[2] if len(row) > 2 else ABLATION_RUNS
            unknown = [k for k in overrides if not key_known(k, keys)]
            if unknown:
                print("validate --lab: ablation row %r skipped: this bp2d does not know %s (bp2d keys)" % (
                    label, ", ".join(unknown)), file=sys.stderr)
                abl.append((label, None, runs, "skipped: this bp2d refuses `%s` (not in `bp2d keys`)" % ", ".join(unknown)))
                continue
            d = os.path.join(a.out, "ablation_" + "".join(ch if ch.isalnum() else "_" for ch in label[:40]).strip("_"))
            for run in runs:
                c = apply_overrides(base_v[run], overrides)
                for s in range(1, a.ablation_seeds + 1):
                    pool.run(c, os.path.join(d, run, "seed%d" % s), s, a.reuse)
            abl.append((label, d, runs, None))
    resolution = []
    if a.size_effect and "concrete" in mats:
        base_v = variants(mats["concrete"])
        for label, run, overrides, D, kind in RESOLUTION:
            d = os.path.join(a.out, "resolution_" + "".join(ch if ch.isalnum() else "_" for ch in label).strip("_"))
            c = apply_overrides(base_v[run], overrides)
            for s in range(1, 4):
                pool.run(c, os.path.join(d, "seed%d" % s), s, a.reuse)
            resolution.append((label, d, D, kind))
    plates = []
    if a.size_effect and a.supports and "concrete" in mats:
        # the supports' check: the largest beams' peaks with bearing plates in place of the one
        # particle each of the bending test (seed 1)
        members = {}
        size_series(os.path.join(CASES, "sweeps", "size_effect_bending.json"), 1, 1, "", type(
            "Collect", (), {"run": lambda self, c, o, s, r: members.setdefault((round(c["specimen"]["height"], 6),
                                                                                 c["loading"]["velocity"]), c)})(), False)
        base_v = variants(mats["concrete"])
        unnotched_120 = apply_overrides(base_v["bending_unnotched"], {**_depth(0.12), "loading.velocity": 0.005})
        for label, case, frac, fast in [
                ("notched, D 120 mm, v/4", members.get((0.12, 0.0025)), 0.25, None),
                ("notched, D 240 mm, v/2", members.get((0.24, 0.005)), 0.5, None),
                ("notched, D 240 mm, v/4", members.get((0.24, 0.0025)), 0.25, None),
                ("notched, D 480 mm, v/2", members.get((0.48, 0.005)), 0.5, None),
                ("unnotched, D 120 mm, v/2 (over the direct tension)", unnotched_120, 1.0, None)]:
            if case is None:
                continue
            base = case if frac == 1.0 else members[(round(case["specimen"]["height"], 6), 0.01)]
            pc = on_plates(base, 0.02, frac)
            o = os.path.join(a.out, "plates_" + "".join(ch if ch.isalnum() else "_" for ch in label).strip("_"), "seed1")
            pool.run(pc, o, 1, a.reuse)
            plates.append((label, o, case))
    flex = []
    if a.flexural and "concrete" in mats:
        base_v = variants(mats["concrete"])
        for label, overrides, material in FLEXURAL:
            if not overrides:
                flex.append((label, os.path.join(a.out, "concrete"), False, 0.06))
                continue
            d = os.path.join(a.out, "flexural_" + "".join(ch if ch.isalnum() else "_" for ch in label[:30]).strip("_"))
            c = flexural_case(base_v["bending_unnotched"], overrides, d)
            for s in range(1, a.flexural_seeds + 1):
                pool.run(c, os.path.join(d, "bending_unnotched", "seed%d" % s), s, a.reuse)
                if material:
                    lattice = ("specimen.particle_diameter", "specimen.packing", "specimen.diameter_spread")
                    t = flexural_case(base_v["tension"], {k: v for k, v in overrides.items()
                                                          if k.split(".")[0] in ("materials", "solver") or k in lattice},
                                      os.path.join(d, "tension"))
                    pool.run(t, os.path.join(d, "tension", "seed%d" % s), s, a.reuse)
            flex.append((label, d, material, c["specimen"]["height"]))
        # the direct tension across the bending's direction, and the notched beam's work of fracture
        for s in range(1, a.flexural_seeds + 1):
            pool.run(pulled_in_x(base_v["tension"]), os.path.join(a.out, "flexural_tension_x", "seed%d" % s), s, a.reuse)
            pool.run(rilem_case(base_v["bending_notched"]), os.path.join(a.out, "flexural_rilem", "seed%d" % s), s, a.reuse)
    pool.finish()
    wall = time.time() - t0

    lines = []
    w = lines.append
    w("# Laboratory validation: one concrete, every test (issue 27)\n")
    w("Produced by `tools/validate --lab --seeds %d%s` (%s, %s; every number below from "
      "these runs, median (min–max) over seeds 1–%d; the verdict is on the median). Materials: %s.\n" %
      (a.seeds, (" --size-effect" + (" --size-seeds %d" % a.size_seeds if a.size_seeds != 5 else "") +
                 (" --size-seeds-largest %d" % a.size_seeds_largest if a.size_seeds_largest != 1 else "")
                 if a.size_effect else "") +
       (" --ablation --ablation-seeds %d" % a.ablation_seeds if a.ablation else "") +
       (" --flexural" + (" --flexural-seeds %d" % a.flexural_seeds if a.flexural_seeds != 3 else "") if a.flexural else ""),
       time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
       "%.0f s on this machine" % wall if not (a.reuse or a.report) else "--reuse/--report: completed runs of the same input read from --out",
       a.seeds, ", ".join("`%s`%s" % (n, " (one material block shared by all its tests: checked)" if shared[n] else
                                      " (**material blocks differ between its tests**)") for n in mats)))
    tables = {}
    for name, b in mats.items():
        M = {}
        for run in variants(b):
            M[run] = [measure(run, read_run(os.path.join(a.out, name, run, "seed%d" % s))) for s in range(1, a.seeds + 1)]
        tables[name] = (M, suite_rows(M, a.seeds, b["compression"].get("failure", {}).get("law") == "cohesive"))
    names = list(tables)
    missing = [(n, run, s) for n in names for run in tables[n][0] for s, m in enumerate(tables[n][0][run], 1) if not m]
    if missing:
        w("**%d of %d runs missing** (not completed when this was written; their cells count without them): %s.\n" % (
            len(missing), sum(len(v) for n in names for v in tables[n][0].values()),
            ", ".join("%s %s seed %d" % m for m in missing[:20]) + (" …" if len(missing) > 20 else "")))
    w("| property | reference | " + " | ".join("%s | verdict" % n for n in names) + " |")
    w("|---|---|" + "---|---|" * len(names))
    for i, row in enumerate(tables[names[0]][1]):
        cells = []
        for n in names:
            r = tables[n][1][i]
            cells += [r[2], r[3]]
        w("| %s | %s | %s |" % (row[0], row[1], " | ".join(cells)))
    w("")
    # the softening curves against Hordijk's
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4))
        x = np.linspace(0, 1.2, 200)
        ax.plot(x, hordijk(x), "k-", lw=2, label="Hordijk (1991)")
        for n in names:
            for s, m in enumerate(tables[n][0]["tension"]):
                if "w" in m:
                    ax.plot(m["w"] / m["wc"], m["sigma"] / m["peak"], lw=0.8, alpha=0.7,
                            label="%s" % n if s == 0 else None, color="C%d" % names.index(n))
        ax.set_xlim(0, 1.2)
        ax.set_ylim(-0.05, 1.05)
        ax.set_xlabel("w / wc  (wc = 5.136 G_F / ft, G_F and ft measured)")
        ax.set_ylabel("σ / ft")
        ax.legend()
        img = os.path.join(os.path.dirname(a.doc), "concrete_softening.png")
        fig.tight_layout()
        fig.savefig(img, dpi=100)
        w("![tension softening against Hordijk's curve](concrete_softening.png)\n")
        w("Every seed's direct-tension softening curve (the opening w = δ − σ/k, k the initial slope) in "
          "Hordijk's coordinates, against his curve.\n")
    except ImportError:
        w("(matplotlib missing: no softening plot)\n")
    if size:
        w("## Size effect\n")
        w("Every depth at one platen speed with its ramp and travel x D (steps x D), meant to keep the loading "
          "time over the specimen's wave transit time the same at every depth (the law has no rate; only inertia "
          "could make one) — which holds only if the deflection at the peak grows as D. The quasi-static check runs every depth again at half the speed (the smallest at every seed, the others at seed 1), the larger depths at a quarter and the two largest at an eighth (seed 1); Δσ is against the same seed at v. σN: bending "
          "3PL/(2tD²) over the full depth; tension the load over the section. The fit is over the depths' "
          "medians; ft is the suite's direct tension (60 mm).\n")
        w("| material | series | D [mm] : σN median (min–max) [MPa] (seeds) | log-log slope (0 none, −1/2 LEFM) | Bažant B | D0 [mm] | R² | half-speed check: Δσ, D [mm]: median (range) | verdict |")
        w("|---|---|---|---|---|---|---|---|---|")
        plot_series = {}
        for (n, kind), (runs, slow) in size.items():
            by, by_slow = {}, {}
            for D, o in runs:
                r = read_run(o)
                if r is not None:
                    by.setdefault(D, []).append(stress_peak(r)[1])
            slowest = {}  # D -> (speed fraction, sigma_N) of the slowest run of seed 1
            sig1 = {}  # D -> {speed fraction: sigma_N of seed 1}
            for D, o in runs:
                r = read_run(o) if o.endswith("seed1") else None
                if r is not None:
                    sig1.setdefault(D, {})[1.0] = stress_peak(r)[1]
            for D, o in slow:
                tag = next(t for t in SPEED_TAGS if "_" + t in o)
                r, rf = read_run(o), read_run(o.replace("_" + tag, ""))
                if r is not None and rf is not None:
                    by_slow.setdefault((D, tag), []).append(stress_peak(r)[1] / stress_peak(rf)[1] - 1)
                    frac = SPEED_TAGS[tag]
                    if o.endswith("seed1"):
                        sig1.setdefault(D, {})[frac] = stress_peak(r)[1]
                        if frac < slowest.get(D, (1, 0))[0]:
                            slowest[D] = (frac, stress_peak(r)[1])

            def converged(D, frac):
                """Halving the speed from frac moved seed 1's peak < 2 % (None: not run)."""
                f = sig1.get(D, {})
                here = None if frac not in f or frac / 2 not in f else abs(f[frac / 2] / f[frac] - 1) < 0.02
                if here is None and any(abs(f[g / 2] / f[g] - 1) < 0.02 for g in f if g > frac and g / 2 in f):
                    return True  # quasi-static already at a faster speed
                return here
            ft_med = med(tables[n][0] and [m.get("peak", math.nan) for m in tables[n][0]["tension"]])
            dq = "; ".join("v/%d %.0f: %s" % (round(1 / SPEED_TAGS[tag]), D * 1e3, fmt(med(v), 100, 1, " %"))
                           for (D, tag), v in sorted(by_slow.items(), key=lambda x: (-SPEED_TAGS[x[0][1]], x[0][0])) if med(v))
            d_rod = read_run(runs[0][1])["case"]["specimen"]["particle_diameter"] if runs and read_run(runs[0][1]) else 0.005
            # every depth, and (bending) only the depths at least 12 rods deep: below that the notch
            # (0.2 D) is one or two rows of beams and the section a handful of rods
            plot_series[(n, kind)] = (by, sig1, ft_med[0] if ft_med else math.nan)
            # the slowest run of each depth (seed 1): the series nearest the quasi-static limit
            by_q = {D: ([by[D][0]] if D not in slowest else [slowest[D][1]]) for D in by}
            for label, keep, src in [(kind, lambda D: True, by)] + (
                    [(kind + ", D ≥ 12 rods", lambda D: D >= 12 * d_rod - 1e-9, by)] if kind == "bending" else []) + (
                    [(kind + ", each depth's slowest run (seed 1: " + ", ".join(
                        "%.0f at %s" % (D * 1e3, "v/%d" % round(1 / slowest[D][0]) if D in slowest else "v")
                        for D in sorted(by)) + ")", lambda D: True, by_q)] if slowest else []):
                Ds = sorted(D for D in src if keep(D))
                meds = [med(src[D]) for D in Ds]
                pts = [(D, m[0]) for D, m in zip(Ds, meds) if m]
                if len(pts) >= 3 and ft_med:
                    B, D0, r2 = bazant_fit([p[0] for p in pts], [p[1] for p in pts], ft_med[0])
                    slope = size_slope([p[0] for p in pts], [p[1] for p in pts])
                else:
                    B = D0 = r2 = slope = math.nan
                good = kind == "bending" and 0 < D0 < math.inf and r2 >= 0.8
                # the verdict needs every depth's points quasi-static: halving the speed from the
                # speed used moved the peak < 2 % (checked, not assumed)
                # (a slowest run at v/k is checked by the halving that led to it, from 2v/k)
                qs = [converged(D, 1.0) for D in Ds] if src is by else [
                    (converged(D, 2 * slowest[D][0]) if D in slowest else converged(D, 1.0)) for D in Ds]
                not_qs = [D for D, q in zip(Ds, qs) if q is False]
                unchecked = [D for D, q in zip(Ds, qs) if q is None]
                verdict_txt = ("met" if good and not not_qs and not unchecked else "**missed**" if not good
                               else "**not confirmed**: the fit meets the goal on points that are not all quasi-static"
                               if not_qs else "unconfirmed") if kind == "bending" else "—"
                if not_qs:
                    verdict_txt += " (not quasi-static at %s mm: halving the speed moves the peak ≥ 2 %%)" % ", ".join(
                        "%.0f" % (D * 1e3) for D in not_qs)
                if unchecked:
                    verdict_txt += " (speed unchecked at %s mm)" % ", ".join("%.0f" % (D * 1e3) for D in unchecked)
                w("| %s | %s | %s | %.2f | %s | %s | %.2f | %s | %s |" % (
                    n, label, "; ".join("%.0f: %s (%d)" % (D * 1e3, fmt(m, 1e-6, 2), m[3]) for D, m in zip(Ds, meds) if m), slope,
                    "%.2f" % B if B < math.inf else "∞", "∞ (no decrease)" if D0 == math.inf else "%.0f" % (D0 * 1e3), r2,
                    (dq or "—") if label == kind else "", verdict_txt))
        w("")
    if size and plot_series:
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
            fig, ax = plt.subplots(figsize=(6, 4.2))
            for i, ((n, kind), (by, sig1, ft0)) in enumerate(plot_series.items()):
                Ds = sorted(by)
                col = "C%d" % i
                ax.plot([D * 1e3 for D in Ds], [np.median(by[D]) / ft0 for D in Ds], "o-", color=col,
                        label="%s, %s: median at v" % (n, kind))
                for frac, mk in [(0.5, "s"), (0.25, "^"), (0.125, "v")]:
                    pts = [(D, sig1[D][frac]) for D in Ds if frac in sig1.get(D, {})]
                    if pts:
                        ax.plot([p[0] * 1e3 for p in pts], [p[1] / ft0 for p in pts], mk, color=col, mfc="none",
                                label="%s, %s: seed 1 at v/%d" % (n, kind, round(1 / frac)))
            x = np.array([20, 600.0])
            ax.plot(x, 1.2 * (x / 30) ** -0.5, "k:", lw=1, label="slope −1/2 (LEFM)")
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("D [mm]")
            ax.set_ylabel("σN / ft  (ft: the 60 mm direct tension)")
            ax.legend(fontsize=7)
            fig.tight_layout()
            fig.savefig(os.path.join(os.path.dirname(a.doc), "concrete_size_effect.png"), dpi=100)
            w("![size effect](concrete_size_effect.png)\n")
            w("σN / ft against the depth: each series' medians at its platen speed v, and seed 1 at v/2, v/4, v/8 "
              "(open marks: the quasi-static check).\n")
        except ImportError:
            pass
    if resolution:
        w("The lattice's resolution at the small depths: the same specimens on 2.5 mm rods (twice the "
          "particles across; the crack band keeps the beams' ft and G_F), seeds 1–3, against the series' 5 mm "
          "rods at the same depth and speed:\n")
        w("| specimen | σN on 5 mm rods [MPa] | σN on 2.5 mm rods [MPa] | change |")
        w("|---|---|---|---|")
        for label, d, D, kind in resolution:
            fine = med([stress_peak(r)[1] if r else None for r in (read_run(os.path.join(d, "seed%d" % s)) for s in range(1, 4))])
            coarse = None
            for (n, k2), (runs, _) in size.items():
                if n == "concrete" and k2 == kind:
                    coarse = med([stress_peak(r)[1] for r in (read_run(o) for DD, o in runs if abs(DD - D) < 1e-9) if r])
            w("| %s | %s | %s | %s |" % (label, fmt(coarse, 1e-6, 2), fmt(fine, 1e-6, 2),
                                          "%+.1f %%" % (100 * (fine[0] / coarse[0] - 1)) if fine and coarse else "—"))
        w("")
    if plates:
        w("The supports: the bending test's loading point and supports are one particle each; the largest "
          "beams peak at about the same load (3.1–3.4 kN on 50 mm, 1.5–1.7 kN per support) and their first "
          "removed beams are at the roller. The same beams with 20 mm bearing plates (`on_plates`: "
          "loading.groups, each plate a row's particles moved as one in y), seed 1:\n")
        w("| beam | σN, one particle each [MPa] | σN, 20 mm plates [MPa] | change |")
        w("|---|---|---|---|")
        ft0 = med([m.get("peak") for m in tables["concrete"][0]["tension"]])
        plate_pts = {}
        for label, o, case in plates:
            r = read_run(o)
            one = None
            for root in [os.path.join(a.out, "concrete", "size_effect_bending"), a.out]:
                for dirpath, _, files in os.walk(root):
                    if dirpath.endswith("seed1") and "input.json" in files and "plates_" not in dirpath:
                        try:
                            if load_json(os.path.join(dirpath, "input.json")) == case:
                                one = read_run(dirpath)
                        except ValueError:
                            pass
                    if one:
                        break
                if one:
                    break
            s1 = stress_peak(one)[1] if one else math.nan
            s2 = plates_sigma(r) if r else math.nan
            per = " (ratio %.2f → %.2f)" % (s1 / ft0[0], s2 / ft0[0]) if "unnotched" in label and ft0 else ""
            if "unnotched" not in label and s2 == s2:
                D = case["specimen"]["height"]
                frac = case["loading"]["velocity"] / 0.01
                if frac <= plate_pts.get(D, (1.0, 0))[0]:
                    plate_pts[D] = (frac, s2)
            w("| %s | %.2f | %.2f | %s |" % (label, s1 * 1e-6, s2 * 1e-6,
                                          ("%+.0f %%" % (100 * (s2 / s1 - 1)) if s1 == s1 and s2 == s2 else "—") + per))
        w("")
        # Bazant's law over the depths the one-particle supports do not cap (30, 60 mm: their slowest
        # runs) and the plates' slowest runs at the larger depths
        sw_runs = size.get(("concrete", "bending"))
        if plate_pts and sw_runs and ft0:
            pts = dict(plate_pts)
            for D, o in sw_runs[1]:
                if D < min(plate_pts) and o.endswith("seed1"):
                    r = read_run(o)
                    tag = next(t for t in SPEED_TAGS if "_" + t in o)
                    if r is not None and SPEED_TAGS[tag] <= pts.get(D, (1.0, 0))[0]:
                        pts[D] = (SPEED_TAGS[tag], stress_peak(r)[1])
            Ds = sorted(pts)
            if len(Ds) >= 3:
                B, D0, r2 = bazant_fit(Ds, [pts[D][1] for D in Ds], ft0[0])
                sl = size_slope(Ds, [pts[D][1] for D in Ds])
                w("Bažant's law over each depth's slowest run, on the plates from %.0f mm (seed 1: %s): log-log "
                  "slope %.2f, B %s, D0 %s mm, R² %.2f — %s.\n" % (
                      min(plate_pts) * 1e3, ", ".join("%.0f mm %.2f MPa at v/%d" % (D * 1e3, pts[D][1] * 1e-6, round(1 / pts[D][0]))
                                                      for D in Ds), sl,
                      "%.2f" % B if B < math.inf else "∞", "∞" if D0 == math.inf else "%.0f" % (D0 * 1e3), r2,
                      "the goal's form (D0 > 0, R² ≥ 0.8) but on points not all quasi-static within 2 % (the 240 mm "
                      "beam −3.5 % from v/2 to v/4; the 480 mm beam's one speed): **not confirmed**"
                      if 0 < D0 < math.inf and r2 >= 0.8 else "**missed**"))
    if abl:
        w("## Ablation: which ingredient moves which row (concrete, seeds 1–%d, no refit)\n" % a.ablation_seeds)
        w("| variant | fc [MPa] | ft [MPa] | G_F [N/m] | strain at peak [%] | Brazilian (strips) / direct | Kupfer 0.5 / fc "
          "| cyclic: permanent share past 20 % stiffness loss; envelope / monotonic peak |")
        w("|---|---|---|---|---|---|---|---|")
        Mc = {r: tables["concrete"][0][r][:a.ablation_seeds] for r in ABLATION_TABLE_RUNS}
        w("| as calibrated | " + " | ".join(ablation_rows(Mc, a.ablation_seeds)) + " |")
        for label, d, runs, skipped in abl:
            if skipped:
                w("| %s | %s |" % (label, " | ".join([skipped] + ["—"] * 6)))
                continue
            Ma = {r: [measure(r, read_run(os.path.join(d, r, "seed%d" % s))) if r in runs else None
                      for s in range(1, a.ablation_seeds + 1)] for r in ABLATION_TABLE_RUNS}
            w("| %s | " % label + " | ".join(ablation_rows(Ma, a.ablation_seeds)) + " |")
        w("")
    if flex:
        Mc = tables["concrete"][0]
        E = med([r["summary"].get("interior_modulus_Pa") for r in
                 (read_run(os.path.join(a.out, "concrete", "compression", "seed%d" % s)) for s in range(1, a.seeds + 1)) if r])
        base_ft = med([m.get("peak") for m in Mc["tension"]])
        base_gf = med([m.get("G_F") for m in Mc["tension"]])
        lch0 = E[0] * base_gf[0] / base_ft[0] ** 2 if E and base_ft and base_gf else math.nan
        w("## Flexural (unnotched) over direct tension: what sets it (concrete, seeds 1–%d)\n" % a.flexural_seeds)
        w("The material's characteristic length l_ch = E G_F / ft² = %.0f mm (E %.1f GPa, the lattice's interior "
          "modulus; G_F %.0f N/m and ft %.2f MPa, the suite's direct tension). Reference: fib Model Code 2010 "
          "§5.1.5.1 (its α_fl), flexural over axial tensile strength (1 + 0.06 h^0.7) / (0.06 h^0.7) with h in mm — the "
          "code's form of the depth dependence that Hillerborg's fictitious-crack model explains (Hillerborg, Modéer, "
          "Petersson 1976, Cem. Concr. Res. 6, 773–782) for ordinary concrete — read at the "
          "depth h whose D/l_ch is the row's, taking ordinary concrete's l_ch as this material's %.0f mm.\n" % (
              lch0 * 1e3, E[0] * 1e-9 if E else math.nan, base_gf[0] if base_gf else math.nan,
              base_ft[0] * 1e-6 if base_ft else math.nan, lch0 * 1e3))
        w("| variant | D [mm] | l_ch [mm] | D / l_ch | flexural / direct | MC2010 at the same D / l_ch |")
        w("|---|---|---|---|---|---|")
        for label, d, material, D in flex:
            S = range(1, a.flexural_seeds + 1)
            bend = [measure("bending_unnotched", read_run(os.path.join(d, "bending_unnotched", "seed%d" % s))) for s in S]
            if material:
                ten = [measure("tension", read_run(os.path.join(d, "tension", "seed%d" % s))) for s in S]
            else:
                ten = Mc["tension"][:a.flexural_seeds]
            ft_s = [m.get("peak") if m else None for m in ten]
            st = med(ratios([m.get("peak") if m else None for m in bend], ft_s))
            ft_m, gf_m = med(ft_s), med([m.get("G_F") if m else None for m in ten])
            lch = E[0] * gf_m[0] / ft_m[0] ** 2 if E and ft_m and gf_m else math.nan
            ref = mc2010_flexural(D / lch * lch0 * 1e3) if lch == lch else math.nan
            w("| %s | %.0f | %.0f | %.3f | %s | %.2f |" % (label, D * 1e3, lch * 1e3, D / lch, fmt(st, 1, 2), ref))
        w("")
        S = range(1, a.flexural_seeds + 1)
        tx = [tension_x_measures(read_run(os.path.join(a.out, "flexural_tension_x", "seed%d" % s))) for s in S]
        ty = Mc["tension"][:a.flexural_seeds]
        w("The lattice's two directions: the suite's direct tension is pulled in y, the beam bends in x. The same "
          "60 × 60 mm specimen pulled in x (its left and right 3 mm glued to grips, `loading.groups`), seeds 1–%d:\n"
          % a.flexural_seeds)
        w("| direct tension | ft [MPa] | G_F [N/m] | opening at the peak [µm] |")
        w("|---|---|---|---|")
        w("| pulled in y (the suite's) | %s | %s | %s |" % (
            fmt(med([m.get("peak") for m in ty]), 1e-6, 2), fmt(med([m.get("G_F") for m in ty]), 1, 0),
            fmt(med([tension_y_opening(read_run(os.path.join(a.out, "concrete", "tension", "seed%d" % s))) for s in S]), 1e6, 1)))
        w("| pulled in x (the bending stress's direction) | %s | %s | %s |" % (
            fmt(med([m.get("ft") for m in tx]), 1e-6, 2), fmt(med([m.get("G_F") for m in tx]), 1, 0),
            fmt(med([m.get("u_peak") for m in tx]), 1e6, 1)))
        bend = [m.get("peak") for m in Mc["bending_unnotched"][:a.flexural_seeds]]
        w("\nFlexural (unnotched) over the x direction's ft: %s.\n" % fmt(med(ratios(bend, [m.get("ft") for m in tx])), 1, 2))
        rl = [rilem_measures(read_run(os.path.join(a.out, "flexural_rilem", "seed%d" % s))) for s in S]
        w("RILEM TC-50 work of fracture of the suite's notched beam (a/D 0.2) run on to 3 mm, W / (t (D − a)), "
          "against the direct tension's G_F %s N/m (seeds 1–%d):\n" % (fmt(med([m.get("G_F") for m in ty]), 1, 0), a.flexural_seeds))
        w("| to 0.5 mm | to 1 mm | to 3 mm | load at 3 mm / peak | the damage's dissipation / (t (D − a)) | the damping's |")
        w("|---|---|---|---|---|---|")
        w("| %s |" % " | ".join([fmt(med([m.get(k) for m in rl]), 1, 0, " N/m") for k in ("wof_0.0005", "wof_0.001", "wof_0.003")] +
                                [fmt(med([m.get("end_over_peak") for m in rl]), 1, 3)] +
                                [fmt(med([m.get(k) for m in rl]), 1, 0, " N/m") for k in ("damage", "damping")]))
        w("")
    w("Rows: strengths are failure peaks (the largest load before the load first falls 10 % with beams "
      "broken: a jammed broken specimen can climb past it later). ft/fc, Brazilian/direct, flexural/direct "
      "and Kupfer pair the runs of the same seed. The measuring code is checked on exact synthetic curves "
      "by `tools/validate --lab --self-test` (CTest `validate_lab_self_test`).\n")
    notes = os.path.join(os.path.dirname(a.doc), "concrete_notes.md")
    if os.path.exists(notes):
        w(open(notes).read())
    os.makedirs(os.path.dirname(a.doc), exist_ok=True)
    with open(a.doc, "w") as f:
        f.write("\n".join(lines) + "\n")
    print("validate --lab: wrote %s (%.0f s)" % (a.doc, wall), file=sys.stderr)


if __name__ == "__main__":
    main()
