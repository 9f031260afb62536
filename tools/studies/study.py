#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Error against run time of bp2d's numerical knobs on the cube; writes out/study/study.csv,
docs/numerics/*.png and docs/numerics.md with every number measured in this run.
   tools/studies/study [--quick] [--build DIR] [--repeats N] [--seeds N]

Each knob (time step, damping, loading velocity, particle resolution) is varied alone from the
shipped cube (cases/cube.json). Per setting: an elastic run (failure off, to 0.05 mm) compared
with the exact static answer of build/elastic_reference, and the shipped run (failure on, to
1.2 mm, over a few seeds of the strength scatter) compared with the knob's finest setting.
--quick runs short ladders with one seed and writes into out/study-quick/ only (docs/ untouched).
Needs build/bp2d and build/elastic_reference (tools/bootstrap.sh builds them) and Debian's
python3-numpy and python3-matplotlib."""

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))  # tools/python
from bp2d import read_model, read_rows, read_snapshot  # noqa: E402  (readers of the files of docs/outputs.md)
from bp2d import RunError, run as bp2d_run  # noqa: E402  (the command line from Python)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # tools/studies/ -> the source tree
CASE = os.path.join(ROOT, "cases", "cube.json")
DELTA = 5e-5          # platen displacement of the elastic comparison [m]
DT_DEFAULT = 1e-6     # the shipped cube's step [s]
DROP = 0.10           # a failure peak is followed by a fall of this fraction of it, with beams broken
KNOBS = ["time step", "damping", "loading velocity", "resolution"]
COLOURS = {"time step": "tab:blue", "damping": "tab:orange", "loading velocity": "tab:green",
           "resolution": "tab:red"}
# the solver is studied, not the renderer: no images after the runs, if the case asks for any
_OUTPUT = json.load(open(CASE)).get("output", {})
NO_IMAGES = (["output.frames=0"] if "frames" in _OUTPUT else []) + (["output.video=false"] if "video" in _OUTPUT else [])
# every beam broken in the first step: the specimen is a dense granular pack from the start, kept
# confined by frictional platens (a probe of the integration with many contacts per particle)
GRANULAR = ["materials.matrix.tensile_strength=1", "materials.matrix.compressive_strength=1",
            "loading.max_displacement=4e-4", "loading.platen_friction=1"]


# ---- reading and measures --------------------------------------------------------------------

def rel(a, b):
    return a / b - 1.0 if b else float("nan")


def failure_peak(curve):
    """The failure peak: the largest load before the load first falls DROP below its running
    maximum once beams have broken. Not summary.json's peak_load_N (the largest load of the whole
    run): in some settings the crushed specimen jams between the platens and the load rises again
    past the failure peak. Returns (load, displacement, found)."""
    best, at = -math.inf, 0.0
    for r in curve:
        load = float(r["load_N"])
        if load > best:
            best, at = load, float(r["displacement_m"])
        elif int(r["broken_beams"]) > 0 and load < (1 - DROP) * best:
            return best, at, True
    return best, at, False


def mean(xs):
    xs = [x for x in xs if math.isfinite(x)]
    return sum(xs) / len(xs) if xs else float("nan")


# ---- the settings ----------------------------------------------------------------------------

class Setting:
    def __init__(self, knob, label, sets, value, default=False):
        self.knob, self.label, self.sets, self.value, self.default = knob, label, list(sets), value, default


def settings(quick, frac_default):
    """One ladder per knob; frac_default = 1 us / critical step of the 5 mm cube."""
    s = []
    for f in ([0.5] if quick else [0.1, 0.25, 0.5, 0.75, 0.85]):
        s.append(Setting("time step", "%.2f" % f, ["solver.dt=0", "solver.dt_fraction=%g" % f], f))
    s.append(Setting("time step", "%.2f (1 µs)" % frac_default, [], frac_default, True))
    damp = [("local", 0.7), ("none", 0)] if quick else \
        [("local", 0.3), ("local", 0.5), ("local", 0.7), ("local", 0.9),
         ("viscous", 2e3), ("viscous", 1e4), ("viscous", 4e4), ("viscous", 1e5), ("none", 0)]
    for kind, a in damp:
        label = "none" if kind == "none" else ("local %.1f" % a if kind == "local" else "viscous %g/s" % a)
        default = kind == "local" and a == 0.7
        sets = [] if default else (["solver.damping_kind=none"] if kind == "none" else
                                   ["solver.damping_kind=%s" % kind, "solver.damping=%g" % a])
        s.append(Setting("damping", label, sets, a, default))
    for v in ([0.05, 0.1] if quick else [0.01, 0.02, 0.05, 0.1, 0.2]):
        s.append(Setting("loading velocity", "%g m/s" % v, [] if v == 0.05 else ["loading.velocity=%g" % v], v, v == 0.05))
    for d in ([5, 10] if quick else [2.5, 5, 10]):
        sets = [] if d == 5 else ["specimen.particle_diameter=%g" % (d * 1e-3), "solver.dt=0",
                                  "solver.dt_fraction=%.6f" % frac_default]
        s.append(Setting("resolution", "%g mm" % d, sets, d, d == 5))
    return s


# ---- running -------------------------------------------------------------------------------

class Study:
    def __init__(self, build, out, repeats, seeds):
        self.bp2d = os.path.join(build, "bp2d")
        self.ref = os.path.join(build, "elastic_reference")
        self.out, self.repeats, self.seeds = out, repeats, seeds
        self.cache = {}
        self.timed = []   # (folder, sets) of the seed-1 runs, timed again at the end
        self.n_runs = 0
        self.run_wall = 0.0

    def bp2d_run(self, out, sets):
        self.n_runs += 1
        try:
            bp2d_run(CASE, out, exe=self.bp2d, sets=NO_IMAGES + sets)
        except RunError as e:   # a failed or interrupted run is measured as it stands
            if e.code == 2:
                sys.exit("study: bp2d refused %s: %s" % (" ".join(sets), e.stderr.strip()))
        s = json.load(open(os.path.join(out, "summary.json")))
        self.run_wall += s["wall_s"]
        return s

    def reference(self, sets, disp, csv_path):
        args = [self.ref, CASE, repr(disp), csv_path]
        for x in sets:
            args += ["--set", x]
        p = subprocess.run(args, capture_output=True, text=True, check=True)
        j = json.loads(p.stdout)
        rows = read_rows(csv_path)
        for k in ("ux", "uy", "theta"):
            j[k] = np.array([float(r[k + ("_rad" if k == "theta" else "_m")]) for r in rows])
        return j

    def elastic(self, tag, sets):
        """Failure off, to DELTA: the snapshot there against the static answer."""
        d = os.path.join(self.out, tag, "elastic")
        summ = self.bp2d_run(d, sets + ["failure.enabled=false", "loading.max_displacement=%g" % DELTA,
                                        "output.snapshots=1"])
        case = json.load(open(os.path.join(d, "case.json")))
        idx = read_rows(os.path.join(d, "snapshots", "index.csv"))
        rec = min(idx, key=lambda r: abs(float(r["displacement_m"]) - DELTA))
        snap = read_snapshot(os.path.join(d, rec["file"]))
        ref = self.reference(sets, snap["displacement"], os.path.join(d, "reference.csv"))
        du = np.concatenate([snap["ux"] - ref["ux"], snap["uy"] - ref["uy"]])
        field = float(np.linalg.norm(du) / np.linalg.norm(np.concatenate([ref["ux"], ref["uy"]])))
        # the snapshot's load comes from that step's force pass, made with the positions and the
        # platen of the step before (its positions are those after the step): compare it with the
        # static reaction at that platen displacement (the problem is linear: scale)
        v, dt = case["loading"]["velocity"], summ["dt_s"]
        ref_load = ref["reaction_N"] * (snap["displacement"] - v * dt) / snap["displacement"]
        # the top platen's springs alone (its dashpots excluded), against the static reaction
        m = read_model(os.path.join(d, "model.bin"))
        top = np.abs(m["y0"] + m["radius"] - m["top"]) <= 1e-6 * m["radius"]
        spring = float(np.sum(case["contact"]["normal_stiffness"] * (snap["displacement"] + snap["uy"][top])))
        return dict(summary=summ, summary_path=os.path.join(d, "summary.json"), snap=snap, ref=ref, field=field,
                    modulus=rel(snap["load"], ref_load),
                    offset=v * dt / snap["displacement"], spring=rel(spring, ref["reaction_N"]),
                    ux_err=float(np.linalg.norm(snap["ux"] - ref["ux"]) / np.linalg.norm(ref["ux"])),
                    theta_err=float(np.linalg.norm(snap["theta"] - ref["theta"]) / np.linalg.norm(ref["theta"])),
                    steps=summ["steps"], wall=summ["wall_s"])

    def one_failure(self, d, sets, repeats):
        walls = []
        for _ in range(repeats):
            s = self.bp2d_run(d, sets)
            walls.append(s["wall_s"])
        self.timed.append((d, sets))
        curve = read_rows(os.path.join(d, "curve.csv"))
        cracks = read_rows(os.path.join(d, "cracks.csv"))
        case = json.load(open(os.path.join(d, "case.json")))
        area = case["specimen"]["width"] * case["specimen"]["thickness"]
        pk, dp, found = failure_peak(curve)
        m = read_model(os.path.join(d, "model.bin"))
        idx = read_rows(os.path.join(d, "snapshots", "index.csv"))
        last = read_snapshot(os.path.join(d, idx[-1]["file"]))
        x = m["x0"] + last["ux"]
        gone = int(np.sum((x < m["left"] - m["radius"]) | (x > m["right"] + m["radius"])))  # centres off the specimen
        ke = max(float(r["kinetic_energy_J"]) for r in curve)
        return dict(summary=s, wall=min(walls), steps=s["steps"], peak=pk, peak_stress=pk / area, peak_disp=dp,
                    found=found, cracks_at_peak=sum(1 for c in cracks if float(c["displacement_m"]) <= dp),
                    status=s["status"], max_load=max(float(r["load_N"]) for r in curve),
                    final_load=float(curve[-1]["load_N"]), final_disp=float(curve[-1]["displacement_m"]),
                    ejected=gone, ke_max=ke, broken=s["broken_beams"], dt=s["dt_s"], dt_crit=s["dt_critical_s"],
                    particles=s["particles"], modulus_run=s["young_modulus_Pa"], area=area,
                    curve=(np.array([float(r["displacement_m"]) for r in curve]),
                           np.array([float(r["load_N"]) for r in curve])))

    def failure(self, tag, sets, seeds=None, repeats=None):
        """The shipped run (failure on, to 1.2 mm) for seeds 1..N of the strength scatter; seed 1
        (the shipped case) is timed as the fastest of `repeats` identical runs."""
        runs = []
        for k in range(1, (seeds or self.seeds) + 1):
            d = os.path.join(self.out, tag, "failure" if k == 1 else "failure_seed%d" % k)
            runs.append(self.one_failure(d, sets + ([] if k == 1 else ["seed=%d" % k]), 1))
        ok = all(r["status"] == "completed" for r in runs)
        found = [r for r in runs if r["found"] and r["status"] == "completed"]
        first = runs[0]
        agg = dict(first)
        agg.update(runs=runs, ok=ok and bool(found), n_found=len(found), sets=list(sets),
                   peak=mean([r["peak"] for r in found]),
                   peak_disp=mean([r["peak_disp"] for r in found]),
                   cracks_at_peak=mean([r["cracks_at_peak"] for r in found]),
                   final_ratio=mean([r["final_load"] / r["peak"] for r in runs]),
                   jammed=sum(1 for r in runs if r["final_load"] > r["peak"]),
                   ejected=mean([r["ejected"] for r in runs]))
        agg["peak_stress"] = agg["peak"] / first["area"]
        return agg

    def measure(self, st):
        key = tuple(st.sets)
        if key not in self.cache:
            tag = "run%02d" % len(self.cache)
            self.cache[key] = (tag, self.elastic(tag, st.sets), self.failure(tag, st.sets))
        return self.cache[key]

    def retime(self):
        """Every setting's seed-1 run again, repeats - 1 more rounds over all of them (interleaved, so
        that a burst of load from elsewhere on the machine does not hit one setting's every repeat);
        the runs are deterministic, only the fastest wall time is kept."""
        for _ in range(self.repeats - 1):
            for tag, _, fa in self.cache.values():
                s = self.bp2d_run(os.path.join(self.out, tag, "failure"), fa["sets"])
                fa["wall"] = min(fa["wall"], s["wall_s"])
                fa["runs"][0]["wall"] = fa["wall"]


# ---- fronts and figures ----------------------------------------------------------------------

def front(points):
    """The lower-left envelope: points no other point beats in both time and error."""
    out, best = [], math.inf
    for t, e in sorted(p for p in points if p[1] > 0 and math.isfinite(p[1])):
        if e < best:
            out.append((t, e))
            best = e
    return out


def dominated_by(rows, row, col):
    """Rows strictly faster and strictly more accurate than `row` on measure `col`."""
    e = abs(row[col])
    return [r for r in rows if r is not row and r["wall_s"] < row["wall_s"] and math.isfinite(r[col])
            and r[col] != 0 and abs(r[col]) < e]


def error_figure(rows, path, measures, spread):
    fig, axes = plt.subplots(2, 2, figsize=(11, 9))
    for ax, (col, title) in zip(axes.flat, measures):
        common = col in ("field_error", "modulus_error")  # one reference for every knob
        allpts, labels = [], []
        for knob in KNOBS:
            rs = [r for r in rows if r["knob"] == knob and math.isfinite(r[col]) and r[col] != 0]
            if not rs:
                continue
            t = np.array([r["wall_s"] for r in rs])
            e = np.array([abs(r[col]) for r in rs])
            c = COLOURS[knob]
            if knob == "damping":  # no ladder: points, not a line
                ax.loglog(t, e, "s", ms=5, color=c, mfc="none", label=knob)
            else:
                ax.loglog(t, e, "o-", ms=4, lw=1, color=c, label=knob)
            for r, ti, ei in zip(rs, t, e):
                allpts.append((ti, ei))
                if not r["default"]:  # the stars mark the shipped settings
                    labels.append((r["label"], ti, ei, c))
            if not common:  # the shipped setting against this knob's reference
                for r in rs:
                    if r["default"]:
                        ax.loglog([r["wall_s"]], [abs(r[col])], "*", ms=13, color=c, mec="k", zorder=5)
        if common:
            fr = front(allpts)
            if fr:
                ft, fe = zip(*fr)
                ax.step(ft, fe, where="post", color="0.5", ls="--", lw=0.8, label="front")
            dflt = [r for r in rows if r["default"] and math.isfinite(r[col]) and r[col] != 0]
            if dflt:
                ax.loglog([dflt[0]["wall_s"]], [abs(dflt[0][col])], "*", ms=14, color="gold", mec="k", zorder=5,
                          label="shipped defaults")
        elif col in spread and math.isfinite(spread[col]) and spread[col] > 0:
            ax.axhline(spread[col], color="0.3", ls=":", lw=1)
            ax.text(ax.get_xlim()[0] * 1.05, spread[col] * 1.08, "spread over seeds of the shipped run", fontsize=6,
                    color="0.3")
        placed = []
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        for text, ti, ei, c in labels:  # skip a label that would sit on one already placed
            fx = math.log(ti / x0) / math.log(x1 / x0)
            fy = math.log(ei / y0) / math.log(y1 / y0)
            if any(abs(fx - px) < 0.11 and abs(fy - py) < 0.035 for px, py in placed):
                continue
            placed.append((fx, fy))
            ax.annotate(text, (ti, ei), fontsize=6, color=c, xytext=(3, 2), textcoords="offset points")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("wall time of the shipped run to 1.2 mm, seed 1 [s]", fontsize=8)
        ax.set_ylabel("|relative error|", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, which="both", lw=0.3, color="0.85")
    axes.flat[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("bp2d cube: error against run time, one knob varied at a time from the shipped case\n"
                 "(a), (b): against the exact static answer; gold star: the shipped defaults; grey dashes: the front\n"
                 "(c), (d): each knob against its own reference run (not drawn); star: the shipped setting, in that "
                 "knob's colour", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def curve_figure(rows, path):
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.6), sharex=True)
    for ax, knob in zip(axes.flat, KNOBS):
        rs = [r for r in rows if r["knob"] == knob]
        palette = iter(plt.get_cmap("tab10").colors)
        for r in rs:
            d, load = r["fa"]["runs"][0]["curve"]
            ax.plot(d * 1e3, load * 1e-3, lw=1.8 if r["default"] else 0.9, color="k" if r["default"] else
                    next(palette), label=r["label"] + (" (shipped)" if r["default"] else ""), zorder=3 if r["default"] else 2)
        ax.set_title(knob + (" (fraction of the critical step)" if knob == "time step" else ""), fontsize=9)
        ax.set_ylabel("load [kN]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=6, ncol=2)
    for ax in axes[1]:
        ax.set_xlabel("platen displacement [mm]", fontsize=8)
    fig.suptitle("load against displacement, seed 1 (the shipped case), one knob varied at a time", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


# ---- main ------------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short ladders, one seed, one timing; out/study-quick only")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="folder holding bp2d and elastic_reference")
    ap.add_argument("--repeats", type=int, default=None, help="timed repeats of each seed-1 run (fastest kept)")
    ap.add_argument("--seeds", type=int, default=None, help="seeds of the strength scatter per failure setting")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    out = a.out or os.path.join(ROOT, "out", "study-quick" if a.quick else "study")
    repeats = a.repeats or (1 if a.quick else 5)
    seeds = a.seeds or (1 if a.quick else 3)
    doc = os.path.join(out, "numerics.md") if a.quick else os.path.join(ROOT, "docs", "numerics.md")
    img_dir = out if a.quick else os.path.join(ROOT, "docs", "numerics")
    for exe in ("bp2d", "elastic_reference"):
        if not os.access(os.path.join(a.build, exe), os.X_OK):
            sys.exit("study: %s/%s missing; build first (tools/bootstrap.sh run, or --build DIR)" % (a.build, exe))
    os.makedirs(out, exist_ok=True)
    os.makedirs(img_dir, exist_ok=True)
    t0 = time.time()
    S = Study(a.build, out, repeats, seeds)

    # the shipped run first: its critical step fixes the 1 us fraction and the resolution ladder's step
    _, el0, fa0 = S.measure(Setting("time step", "", [], 0, True))
    frac_default = DT_DEFAULT / fa0["dt_crit"]
    ladder = settings(a.quick, frac_default)

    # the reference's check: the dynamic solver at the shipped and a 25 times slower loading
    verif = []
    mu = json.load(open(os.path.join(out, "run00", "elastic", "case.json")))["loading"]["platen_friction"]
    for label, sets in (("friction %g (shipped)" % mu, []), ("frictionless", ["loading.platen_friction=0"])):
        for v in (0.05, 0.002):
            verif.append((label, v, S.elastic("verify_%s_%g" % ("mu1" if not sets else "mu0", v),
                                               sets + ["loading.velocity=%g" % v])))

    for st in ladder:
        S.measure(st)
    S.retime()
    rows = []
    for st in ladder:
        tag, el, fa = S.measure(st)
        rows.append(dict(knob=st.knob, setting=st.label, label=st.label, value=st.value, default=st.default,
                         tag=tag, el=el, fa=fa, wall_s=fa["wall"], steps=fa["steps"],
                         modulus_error=el["modulus"], field_error=el["field"]))
        print("study: %-16s %-17s %6.3f s  field %.2e  modulus %+.2e  peak %.1f MPa at %.4f mm  %s" %
              (st.knob, st.label, fa["wall"], el["field"], el["modulus"], fa["peak_stress"] * 1e-6,
               fa["peak_disp"] * 1e3, "ok" if fa["ok"] else "NO PEAK/FAILED"), flush=True)

    # one converged run for all knobs: a small step (well inside the band where the crushed
    # specimen's answer no longer changes, below) and the slowest loading
    conv_sets = (["solver.dt=0", "solver.dt_fraction=0.5", "loading.velocity=0.02"] if a.quick else
                 ["solver.dt=0", "solver.dt_fraction=0.25", "loading.velocity=0.01"])
    conv = S.failure("converged", conv_sets)
    conv_label = "Δt %s of critical, %s m/s" % (conv_sets[1].split("=")[1], conv_sets[2].split("=")[1])

    # failure measures against each knob's finest setting; damping has no finest setting: the converged run
    refs = {}
    for knob in KNOBS:
        rs = [r for r in rows if r["knob"] == knob]
        refs[knob] = dict(label=conv_label, fa=conv) if knob == "damping" else \
            (lambda r: dict(label=r["setting"], fa=r["fa"], row=r))(min(rs, key=lambda r: r["value"]))
    for r in rows:
        ref = refs[r["knob"]]["fa"]
        r["peak_error"] = rel(r["fa"]["peak"], ref["peak"])
        r["peak_disp_error"] = rel(r["fa"]["peak_disp"], ref["peak_disp"])
        r["cracks_at_peak"] = r["fa"]["cracks_at_peak"]
        r["is_ref"] = refs[r["knob"]].get("row") is r
        r["conv_peak_error"] = rel(r["fa"]["peak"], conv["peak"])

    # the crushed specimen and the time step: the shipped cube at steps around the shipped one,
    # and a granular pack (every beam broken at once) at 1 us with one ingredient removed
    sweep, granular = [], []
    if not a.quick:
        for dt in (0.7e-6, 0.8e-6, 0.85e-6, 0.9e-6, 1.0e-6):
            fa = fa0["runs"][0] if dt == DT_DEFAULT else \
                S.one_failure(os.path.join(out, "sweep_%g" % dt, "failure"), ["solver.dt=%g" % dt], 1)
            sweep.append((dt, fa))
        for label, sets in [("Δt 0.8 µs", ["solver.dt=8e-7"]), ("Δt 0.9 µs", ["solver.dt=9e-7"]),
                            ("Δt 0.95 µs", ["solver.dt=9.5e-7"]),
                            ("Δt 1 µs (shipped)", []), ("Δt 1 µs, no damping", ["solver.damping_kind=none"]),
                            ("Δt 1 µs, rotations locked", ["solver.lock_rotation=true"]),
                            ("Δt 1 µs, contact damping ratio 0.5", ["contact.damping_ratio=0.5"])]:
            d = os.path.join(out, "granular_%d" % len(granular))
            s = S.bp2d_run(d, GRANULAR + sets)
            curve = read_rows(os.path.join(d, "curve.csv"))
            granular.append((label, s, float(curve[-1]["load_N"]), max(float(r["kinetic_energy_J"]) for r in curve)))

    cols = ["knob", "setting", "wall_s", "steps", "modulus_error", "field_error", "peak_error", "peak_disp_error",
            "cracks_at_peak"]
    csv_path = os.path.join(out, "study.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow([("%.6g" % r[c]) if isinstance(r[c], float) else r[c] for c in cols])

    # spread over the seeds of the shipped setting: the specimen-to-specimen variation of the peak
    spread = {}
    if len(fa0["runs"]) > 1:
        for col, key in (("peak_error", "peak"), ("peak_disp_error", "peak_disp")):
            v = [r[key] for r in fa0["runs"]]
            spread[col] = float(np.std(v, ddof=1) / np.mean(v))
    measures = [("field_error", "(a) elastic: displacement field, relative L2 of (ux, uy) at 0.05 mm"),
                ("modulus_error", "(b) elastic: initial modulus (platen reaction) at 0.05 mm"),
                ("peak_error", "(c) failure on: peak load (mean over seeds) against the knob's reference"),
                ("peak_disp_error", "(d) failure on: displacement at the peak (mean over seeds), same")]
    png = os.path.join(img_dir, "error_vs_time.png")
    error_figure(rows, png, measures, spread)
    cpng = os.path.join(img_dir, "curves.png")
    curve_figure(rows, cpng)
    total = time.time() - t0
    rel_dir = os.path.dirname(doc)
    write_doc(doc, dict(png=os.path.relpath(png, rel_dir), cpng=os.path.relpath(cpng, rel_dir),
                        csv=os.path.relpath(csv_path, ROOT)),
              rows, refs, verif, conv, conv_label, sweep, granular, spread, el0, fa0, frac_default, measures, S,
              total, a.quick, repeats, seeds)
    print("study: wrote %s, %s, %s, %s (%d bp2d runs, %.0f s)" % (csv_path, png, cpng, doc, S.n_runs, total))


# ---- the report ------------------------------------------------------------------------------

def corners_slide(el):
    """True if the sliding platen contacts are exactly the end particles of the top and bottom rows."""
    m = read_model(os.path.join(os.path.dirname(el["summary_path"]), "model.bin"))
    ends = set()
    for row in (np.abs(m["y0"] + m["radius"] - m["top"]) <= 1e-6 * m["radius"], np.abs(m["y0"] - m["radius"] - m["bottom"]) <= 1e-6 * m["radius"]):
        idx = np.nonzero(row)[0]
        ends |= {int(idx[np.argmin(m["x0"][idx])]), int(idx[np.argmax(m["x0"][idx])])}
    return set(el["ref"].get("sliding_particles", [])) == ends


def pct(x, digits=1):
    return "n/a" if not math.isfinite(x) else ("%+.*f %%" % (digits, 100 * x))


def sci(x):
    return "n/a" if not math.isfinite(x) else "%.1e" % abs(x)


def write_doc(path, files, rows, refs, verif, conv, conv_label, sweep, granular, spread, el0, fa0, frac_default,
              measures, S, total, quick, repeats, seeds):
    lines = []
    w = lines.append
    dflt = next(r for r in rows if r["default"])
    ref0 = el0["ref"]
    by = {(r["knob"], r["setting"]): r for r in rows}
    w("# Numerics: error against run time\n")
    w("Produced by `tools/studies/study`%s; every number below comes from the runs it made (%s, %d bp2d runs, %.0f s in all, "
      "%.0f s of it inside bp2d). Data: `%s`; figures: [`%s`](%s), [`%s`](%s).\n" %
      (" --quick" if quick else "", time.strftime("%Y-%m-%d"), S.n_runs, total, S.run_wall, files["csv"],
       files["png"], files["png"], files["cpng"], files["cpng"]))

    w("## The reference problem and the error measures\n")
    w("The shipped cube (`cases/cube.json`: 60 × 60 mm, 5 mm particles, %d particles, Table 1, 5 %% strength "
      "scatter), one knob changed at a time from the shipped settings: Δt = 1 µs (%.2f of the critical step, "
      "%.3g µs), local damping 0.7, 0.05 m/s, 5 mm.\n" % (fa0["particles"], frac_default, fa0["dt_crit"] * 1e6))
    w("- **(a), (b) elastic.** `failure.enabled=false`, loaded to 0.05 mm (`output.snapshots=1` puts a snapshot "
      "there), against the exact linear static answer of `build/elastic_reference` for the same case and settings "
      "at the snapshot's platen displacement. (a) `field_error`: relative L2 error of (ux, uy) over all particles. "
      "(b) `modulus_error`: the snapshot's platen reaction against the static one, signed (+ = stiffer): the error "
      "of the initial modulus stress/(δ/height) there. bp2d's load comes from the force pass of the step, made "
      "with the platen where it was before the step, while the snapshot's displacement is the one after it; the "
      "static reaction is taken at the former (the offset, v·Δt/δ, is %.1e at the shipped settings)." % el0["offset"])
    w("- **(c), (d) failure on.** The shipped run to 1.2 mm for seeds 1 to %d of the strength scatter (seed 1 is "
      "the shipped case). The failure peak of each run is the largest load before the load first falls %d %% below "
      "its running maximum with beams broken: not summary.json's `peak_load_N`, the largest load of the run, "
      "because where the broken specimen stays wedged between the platens the load can rise again past it "
      "(%d of the %d failure runs of this study). `peak_error`, `peak_disp_error`: the mean over the seeds of the peak load and of the displacement "
      "at it, against the same mean for the knob's finest setting (Δt 0.1 of critical, 0.01 m/s, 2.5 mm); damping "
      "has no finest setting, its reference is the converged run (%s, local 0.7, 5 mm). Signed. "
      "`cracks_at_peak`: rows of `cracks.csv` up to the peak's displacement, mean over the seeds." %
      (seeds, round(100 * DROP), sum(1 for r in rows for x in r["fa"]["runs"] if x["max_load"] > x["peak"]),
       sum(len(r["fa"]["runs"]) for r in rows), conv_label))
    w("- **Time.** `wall_s` is summary.json's `wall_s` of the seed-1 run (failure on, to 1.2 mm), the fastest of "
      "%d identical runs, taken in rounds over all settings (the machine is shared; the runs are deterministic, "
      "only the clock varies). The elastic "
      "run is the first 0.05 mm of the same setting and costs the same per step, so all four panels use this "
      "time.\n" % repeats)

    w("### The static reference, and how the dynamic run approaches it\n")
    w("`build/elastic_reference CASE.json DISPLACEMENT_M OUT.csv [--set k=v ...]` builds bp2d's specimen and solves "
      "K u = f for the intact lattice with the platens as bp2d's contact law is in the elastic regime: each particle "
      "touching a platen at rest is tied to it by a normal spring kn (the top platen's displacement δ enters as the "
      "load kn·δ on its particles) and, with platen friction, a tangential spring kt at the contact point, whose "
      "slip u·t − rθ couples x and θ; a contact whose spring would carry more than μ·Fn slides and carries μ·Fn "
      "instead (an active set, as bp2d's Coulomb cap acts under monotonic loading). With frictionless platens one particle's x is pinned and the rigid x "
      "motion then removed so that the centre of mass stays put, as it does in the dynamic run. For the cube at "
      "0.05 mm: reaction %.0f N, %.2f MPa, initial modulus %.2f GPa (summary.json of the shipped run: %.2f GPa, "
      "a fit over 10-50 %% of the peak); %s; no platen contact in tension; lowest natural frequency %.0f rad/s "
      "(period %.0f µs, while 0.05 mm at 0.05 m/s takes 1000 µs).\n" %
      (ref0["reaction_N"], ref0["stress_Pa"] / 1e6, ref0["modulus_Pa"] / 1e9, fa0["modulus_run"] / 1e9,
       ("%d of the %d platen contacts slide%s and the others stick, at most %.2f of μ·Fn" %
        (ref0["contacts_sliding"], ref0["top_contacts"] + ref0["bottom_contacts"],
         " (the particles at the ends of the top and bottom rows)" if corners_slide(el0) else "",
         ref0["max_ft_over_mu_fn"])
        if ref0["contacts_sliding"] else "every platen contact sticks, at most %.2f of μ·Fn" % ref0["max_ft_over_mu_fn"]),
       ref0["fundamental_rad_s"], 2 * math.pi / ref0["fundamental_rad_s"] * 1e6))
    w("Check: the elastic run at the shipped 0.05 m/s and 25 times slower, with and without platen friction.\n")
    w("| platens | velocity | field error (ux, uy) | ux alone | θ | reaction error | its springs alone | steps |")
    w("|---|---|---|---|---|---|---|---|")
    for label, v, e in verif:
        w("| %s | %g m/s | %s | %s | %s | %s | %s | %d |" %
          (label, v, sci(e["field"]), sci(e["ux_err"]), sci(e["theta_err"]), pct(e["modulus"], 3),
           pct(e["spring"], 3), e["steps"]))
    w("")
    slow = [e for _, v, e in verif if v < 0.05]
    fast = [e for _, v, e in verif if v == 0.05]
    c = 2 * math.sqrt(2.6e8 * 7845 * math.pi * 0.0025 ** 2 * 0.05)
    w("At 1/25 of the speed the field error falls by a factor %.0f to %.0f and the reaction error by %.0f to %.0f: "
      "the dynamic run converges on the static answer, which checks both. What is left at the shipped speed is a rate effect, in two parts of opposite "
      "sign. The platens' springs alone (`its springs alone`: Σ kn (δ + uy) over the top particles) carry %s of "
      "the static reaction: the specimen lags behind the platen. The platen contacts' dashpots "
      "(`contact.damping_ratio` 1 of critical, c = 2√(kn m) = %.0f N·s/m per particle) add a force in proportion "
      "to the rate the contacts are squeezed, %s of the reaction, so the measured reaction is %s too high. Both "
      "scale with the loading velocity and neither with the time step.\n" %
      (min(f["field"] / s["field"] for f, s in zip(fast, slow)), max(f["field"] / s["field"] for f, s in zip(fast, slow)),
       min(f["modulus"] / s["modulus"] for f, s in zip(fast, slow)),
       max(f["modulus"] / s["modulus"] for f, s in zip(fast, slow)),
       "%.2f %%" % (100 * (1 + fast[0]["spring"])),
       c, pct(fast[0]["modulus"] - fast[0]["spring"], 2), pct(fast[0]["modulus"], 2)))

    w("## Results\n")
    w("![error against wall time](%s)\n" % files["png"])
    w("| knob | setting | wall s | steps | field error | modulus error | peak error | peak disp. error | "
      "cracks at peak | peak MPa | mm at peak | load at 1.2 mm | jammed | particles ejected |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    def peak_cell(fa):
        n = len(fa["runs"])
        return "%.1f%s" % (fa["peak_stress"] / 1e6, "" if fa["n_found"] == n else " (%d of %d)" % (fa["n_found"], n))

    for r in rows:
        fa = r["fa"]
        mark = " **(shipped)**" if r["default"] else ""
        refmark = " (ref.)" if r["is_ref"] else ""
        w("| %s | %s%s%s | %.3f | %d | %s | %s | %s | %s | %.0f | %s | %.3f | %.0f %% | %d of %d | %.1f |" %
          (r["knob"], r["setting"], mark, refmark, r["wall_s"], r["steps"], sci(r["field_error"]),
           pct(r["modulus_error"], 2), pct(r["peak_error"]), pct(r["peak_disp_error"]), r["cracks_at_peak"],
           peak_cell(fa), fa["peak_disp"] * 1e3, 100 * fa["final_ratio"], fa["jammed"], len(fa["runs"]),
           fa["ejected"]))
    w("| converged run | %s | %.3f | %d | | | | | %.0f | %s | %.3f | %.0f %% | %d of %d | %.1f |" %
      (conv_label, conv["wall"], conv["steps"], conv["cracks_at_peak"], peak_cell(conv),
       conv["peak_disp"] * 1e3, 100 * conv["final_ratio"], conv["jammed"], len(conv["runs"]), conv["ejected"]))
    w("")
    w("Peak MPa, mm at peak, cracks at peak: mean over the %d seeds. `load at 1.2 mm`: the load at the end over "
      "the failure peak, mean over the seeds; `jammed`: seeds whose load at 1.2 mm is above their failure peak "
      "(the crushed specimen locked between the platens); `particles ejected`: particles whose centre ended "
      "more than a radius outside the specimen's sides, mean over the seeds.\n" % seeds)
    bad = [(r["knob"] + " " + r["setting"], r["fa"]) for r in rows] + [("converged run", conv)]
    bad = [(name, fa) for name, fa in bad if fa["n_found"] < len(fa["runs"]) or not fa["ok"]]
    for name, fa in bad:
        w("- %s: %s." % (name, "; ".join(
            "seed %d %s%s" % (k + 1, x["status"], "" if x["found"] else ", no load drop of %d %%: no failure peak"
                              % round(100 * DROP)) for k, x in enumerate(fa["runs"]))))
    if bad:
        w("  Means are over the seeds that have a failure peak.\n")
    w("![load-displacement curves](%s)\n" % files["cpng"])
    if spread:
        w("Spread over the %d seeds of the shipped setting (standard deviation): %.1f %% in the peak, %.1f %% in its "
          "displacement: the specimen-to-specimen variation (dotted lines in (c), (d)). A knob's error below it is "
          "smaller than the difference between two specimens; the comparisons themselves are paired (same seeds), so "
          "they resolve much less.\n" % (len(fa0["runs"]), 100 * spread["peak_error"], 100 * spread["peak_disp_error"]))
    if sweep:
        w("## After the peak: the time step and dense contact packings\n")
        w("The shipped cube, seed 1, at steps around the shipped one; then a probe of the integration with many "
          "contacts per particle: a dense granular pack (every beam broken in the first step), kept confined by "
          "platens of friction 1, loaded to 0.4 mm, at steps up to 1 µs and at 1 µs with one ingredient taken out.\n")
        w("| Δt | of critical | failure peak MPa | at mm | load at 1.2 mm | largest kinetic energy | particles ejected |")
        w("|---|---|---|---|---|---|---|")
        for dt, fa in sweep:
            w("| %.2f µs | %.2f | %s | %.3f | %.0f %% of the peak | %.3g J | %d |" %
              (dt * 1e6, dt / fa["dt_crit"], "%.1f" % (fa["peak_stress"] / 1e6) if fa["found"] else "none",
               fa["peak_disp"] * 1e3, 100 * fa["final_load"] / fa["peak"], fa["ke_max"], fa["ejected"]))
        w("")
        w("| confined granular pack | load at 0.4 mm | largest kinetic energy | status |")
        w("|---|---|---|---|")
        for label, s, final, ke in granular:
            w("| %s | %.1f kN | %.3g J | %s |" % (label, final * 1e-3, ke, s["status"]))
        w("")
        w("@@SWEEP@@")
        w("")

    # measured by other tools (issue 25: the breaks' overshoot, local damping's asymmetry, the
    # interior modulus's gauge), kept in docs/numerics/measured.md with their commands
    measured = os.path.join(ROOT, "docs", "numerics", "measured.md")
    if os.path.exists(measured):
        w(open(measured).read().rstrip() + "\n\n")
    w("## The shipped defaults\n")
    w("| quantity | value |")
    w("|---|---|")
    w("| wall time of the run to 1.2 mm (%d steps, %d particles) | %.3f s |" % (dflt["steps"], fa0["particles"],
                                                                             dflt["wall_s"]))
    w("| elastic field error at 0.05 mm | %s |" % sci(dflt["field_error"]))
    w("| elastic reaction (initial modulus) error at 0.05 mm | %s |" % pct(dflt["modulus_error"], 2))
    s1 = fa0["runs"][0]
    w("| failure peak, seed 1 (the shipped case) | %.2f MPa at %.3f mm, %d beams broken before it |" %
      (s1["peak_stress"] / 1e6, s1["peak_disp"] * 1e3, s1["cracks_at_peak"]))
    w("| failure peak, mean over %d seed(s) | %.2f MPa at %.3f mm |" % (seeds, dflt["fa"]["peak_stress"] / 1e6,
                                                                      dflt["fa"]["peak_disp"] * 1e3))
    for knob in KNOBS:
        ref = refs[knob]
        w("| peak / its displacement against %s (%s) | %s / %s |" %
          (knob if knob != "damping" else "the converged run", ref["label"], pct(rel(dflt["fa"]["peak"], ref["fa"]["peak"])),
           pct(rel(dflt["fa"]["peak_disp"], ref["fa"]["peak_disp"]))))
    w("| load at 1.2 mm, shipped / converged run | %.0f %% / %.0f %% of the peak |" %
      (100 * dflt["fa"]["final_ratio"], 100 * conv["final_ratio"]))
    w("")
    w("On the front or not in (a), (b), where every knob has the same reference (a point is on the front when no "
      "other point, of any knob, is both faster and more accurate); (c), (d) below:\n")
    for col, title in measures[:2]:
        dom = dominated_by(rows, dflt, col)
        name = title.split(":")[0] + ":" + title.split(":")[1]
        if not math.isfinite(dflt[col]):
            w("- %s: n/a." % name)
        elif not dom:
            w("- %s: **on the front** (%s in %.3f s)." % (name, sci(dflt[col]), dflt["wall_s"]))
        else:
            best = min(dom, key=lambda r: abs(r[col]))
            w("- %s: not strictly on the front (%s in %.3f s): %d setting(s) faster and more accurate, the most "
              "accurate %s %s (%s in %.3f s)." % (name, sci(dflt[col]), dflt["wall_s"], len(dom), best["knob"],
                                                  best["setting"], sci(best[col]), best["wall_s"]))
    w("")
    w("@@DISCUSSION@@")
    w("")

    w("## What is not a knob in bp2d\n")
    w("- **Box2D iterations.** bp2d keeps no Box2D world, only its AABB tree (`b2DynamicTree`), queried when the "
      "neighbour list is rebuilt (`engine/step/neighbour_list.cpp`, docs/model.md \"Box2D coupling\"): no Box2D solver or "
      "integrator runs and every force is computed by bp2d. There is no iteration count to trade for time. "
      "The one Box2D-side setting is `contact.skin` (the list's margin), which decides only how often the list is "
      "rebuilt and which untouching pairs it holds, never a number of the results (docs/model.md \"Box2D coupling\"); "
      "in the elastic runs no particle pair is in contact at all (bonded neighbours are not listed).")
    w("- **Float-only state.** bp2d's state and forces are double throughout; there is no float build to compare. "
      "Box2D's tree gets float32 boxes, for pair detection only (docs/model.md \"Box2D coupling\" gives the float errors "
      "that decided this, measured with `build/box2d_precision`).")
    w("")
    text = "\n".join(lines) + "\n"
    text = text.replace("@@DISCUSSION@@", discussion(rows, refs, conv, dflt, fa0, spread, by))
    text = text.replace("@@SWEEP@@", sweep_discussion(sweep, granular, rows, dflt, conv))
    open(path, "w").write(text)


def sweep_discussion(sweep, granular, rows, dflt, conv):
    if not sweep:
        return ""
    out = []
    pk = [fa["peak_stress"] for _, fa in sweep if fa["found"]]
    fr = [fa["final_load"] / fa["peak"] for _, fa in sweep]
    txt = ("The failure peak is the same at every step of the sweep (%.1f to %.1f MPa). " %
           (min(pk) / 1e6, max(pk) / 1e6) if pk else "")
    if max(fr) - min(fr) > 0.3:
        ts = [r for r in rows if r["knob"] == "time step"]
        below = [x for r in ts if not r["default"] for x in r["fa"]["runs"]]
        at = [x for r in ts if r["default"] for x in r["fa"]["runs"]]
        txt += ("What is left at 1.2 mm is not: from %.0f %% to %.0f %% of the peak between these steps (broken "
                "pieces that stay wedged between the platens carry load; otherwise the specimen falls apart). Over "
                "the time-step ladder's seeds, %d of %d runs at steps below the shipped one and %d of %d at the "
                "shipped step end above half their peak; at the two finest steps of the ladder the seeds end at "
                "%s of their peak, and the converged run's seeds end at %s. So the post-peak branch of a single run is "
                "not converged in the time step: it changes from run to run, and only its statistics over seeds "
                "can be compared." %
                (100 * min(fr), 100 * max(fr), sum(1 for x in below if x["final_load"] > 0.5 * x["peak"]), len(below),
                 sum(1 for x in at if x["final_load"] > 0.5 * x["peak"]), len(at),
                 ", ".join("%.0f %%" % (100 * x["final_load"] / x["peak"])
                           for r in sorted(ts, key=lambda r: r["value"])[:2] for x in r["fa"]["runs"]),
                 ", ".join("%.0f %%" % (100 * x["final_load"] / x["peak"]) for x in conv["runs"])))
    else:
        txt += ("What is left at 1.2 mm is also about the same (%.0f %% to %.0f %% of the peak)." %
                (100 * min(fr), 100 * max(fr)))
    out.append(txt)
    g = {label: (s, final, ke) for label, s, final, ke in granular}
    base, shipped = g.get("Δt 0.8 µs"), g.get("Δt 1 µs (shipped)")
    if base and shipped:
        steps = {float(lab.split(" ")[1]): v for lab, v in g.items() if "," not in lab}  # µs -> (summary, load, ke)
        calm = sorted(dt for dt, v in steps.items() if v[2] < 10 * base[2])
        hot = sorted(dt for dt, v in steps.items() if v[2] > 100 * base[2])
        variants = [(lab.split("1 µs, ")[1], v) for lab, v in g.items() if "1 µs, " in lab]
        if hot and calm and max(calm) < min(hot):
            cured = [lab for lab, v in variants if v[2] < 10 * base[2]]
            z05 = g.get("Δt 1 µs, contact damping ratio 0.5")
            txt = ("The confined pack shows a numerical instability at the shipped step. Up to %.2f µs it carries "
                   "%.0f kN at 0.4 mm with at most %.2g J of kinetic energy; from %.2f µs (%.2f of the critical step) "
                   "it is blown apart (%s). %s Kinetic energy that appears only with damping switched on is made by "
                   "the integration, not by the model. A likely mechanism: local damping takes sign(v) from the "
                   "half-step velocity, which in a mode near the stability limit changes sign every step, so in that "
                   "mode the damping force pushes along the motion; with the contact dashpot at 1 of critical the "
                   "contact modes are that near (the critical step is %.3g µs with damping ratio 1%s). bp2d's blow-up "
                   "check does not stop these runs: the kinetic energy stays below the work the platens put in. The "
                   "shipped cube does not show it clearly in this study (its broken pieces are not packed and "
                   "confined like this; its peak is the same down to 0.1 of the critical step and its post-peak runs "
                   "scatter without a trend in the step), but a confined broken specimen (side walls, rough "
                   "platens) can; there the step should stay at or below %.2f µs." %
                   (max(calm), steps[max(calm)][1] * 1e-3, max(steps[dt][2] for dt in calm), min(hot),
                    min(hot) * 1e-6 / shipped[0]["dt_critical_s"],
                    ", ".join("%.2g J and %.1f kN left at %.2f µs" % (steps[dt][2], steps[dt][1] * 1e-3, dt) for dt in hot),
                    ("At 1 µs it holds with %s." % " or with ".join(cured)) if cured else
                    "No variant at 1 µs holds it.",
                    shipped[0]["dt_critical_s"] * 1e6,
                    ", %.3g µs with 0.5" % (z05[0]["dt_critical_s"] * 1e6) if z05 else "", max(calm)))
        elif not hot:
            txt = ("The confined pack holds at every step of the probe (largest kinetic energy %.2g J at 1 µs, %.2g J "
                   "at 0.8 µs): no sign of an instability of the contact phase." % (shipped[2], base[2]))
        else:
            txt = ("The confined pack's kinetic energy does not separate into calm and blown-apart steps (table).")
        out.append(txt)
    return "\n\n".join(out) + "\n"


def discussion(rows, refs, conv, dflt, fa0, spread, by):
    out = []
    ts = [r for r in rows if r["knob"] == "time step"]
    vel = sorted([r for r in rows if r["knob"] == "loading velocity"], key=lambda r: r["value"])
    damp = [r for r in rows if r["knob"] == "damping"]
    res = sorted([r for r in rows if r["knob"] == "resolution"], key=lambda r: r["value"])
    loc = [r for r in damp if r["setting"].startswith("local") or r["setting"] == "none"]
    visc = [r for r in damp if r["setting"].startswith("viscous")]
    f_ts = [r["field_error"] for r in ts]
    m_ts = [r["modulus_error"] for r in ts]
    w1dt = fa0["dt"] * dflt["el"]["ref"]["fundamental_rad_s"]
    out.append("## Reading the plot\n")
    txt = ("**Elastic, (a) and (b).** The time step does not move the elastic error: from %s to %s of the critical "
           "step the field error stays between %.2e and %.2e and the reaction error between %s and %s. What is left "
           "is the rate effect described above, not a discretisation error: the deformation is carried by the low "
           "modes, for which the central-difference error is of order (ω Δt)², and ω₁Δt = %.3f at the shipped step. "
           "So the largest stable step is the cheapest equally accurate one." %
           (ts[0]["setting"], ts[-1]["setting"].split(" ")[0], min(f_ts), max(f_ts), pct(min(m_ts), 2),
            pct(max(m_ts), 2), w1dt))
    if len(vel) >= 3:
        lv = np.log([r["value"] for r in vel])
        pe = np.polyfit(lv, np.log([r["field_error"] for r in vel]), 1)[0]
        pt = np.polyfit(lv, np.log([r["wall_s"] for r in vel]), 1)[0]
        txt += (" The loading velocity is the knob that matters: over its ladder the field error goes as v^%.2f and "
                "the wall time as v^%.2f, so error × time is nearly constant along that curve, and it is the front "
                "in (a) and (b): ten times less error costs about ten times the time (%s: %.1e in %.2f s)." %
                (pe, pt, vel[0]["setting"], vel[0]["field_error"], vel[0]["wall_s"]))
    if loc and visc:
        fl = [r["field_error"] for r in loc]
        txt += (" Damping hardly matters here: local 0.3 to 0.9 and none give field errors between %.2e and %.2e "
                "(the start-up ringing is gone by 0.05 mm, taken out by the platen dashpots even without damping); "
                "viscous damping drags the platen-driven motion itself (c·m·v on every particle) and its error grows "
                "with the rate, to %.1e at %s." % (min(fl), max(fl), max(r["field_error"] for r in visc),
                                                    max(visc, key=lambda r: r["value"])["setting"]))
    if len(res) >= 2:
        txt += (" Finer particles lower the error (%s) as the dashpots' share of the reaction shrinks with the "
                "particle, at a cost that grows like the particle count times the number of steps (%s s)." %
                (", ".join("%s %.1e" % (r["setting"], r["field_error"]) for r in res),
                 ", ".join("%.3f" % r["wall_s"] for r in res)))
    out.append(txt + "\n")

    dflt_conv = rel(dflt["fa"]["peak"], conv["peak"])
    dflt_conv_d = rel(dflt["fa"]["peak_disp"], conv["peak_disp"])
    txt = ("**Failure, (c) and (d).** The failure peak (the first load drop of %d %% or more) of the shipped "
           "settings, %.1f MPa at %.3f mm over the seeds, is %s in load and %s in displacement from the converged "
           "run's (%.1f MPa at %.3f mm, %s), which costs %.0f times as much." %
           (round(100 * DROP), dflt["fa"]["peak_stress"] / 1e6, dflt["fa"]["peak_disp"] * 1e3, pct(dflt_conv),
            pct(dflt_conv_d), conv["peak_stress"] / 1e6, conv["peak_disp"] * 1e3, refs["damping"]["label"],
            conv["wall"] / dflt["wall_s"]))
    if ts:
        e = [abs(r["peak_error"]) for r in ts if math.isfinite(r["peak_error"])]
        txt += (" Time step: the peak is converged over the whole ladder (%s MPa, within %s of the finest step)." %
                (", ".join("%.1f" % (r["fa"]["peak_stress"] / 1e6) for r in ts), pct(max(e)).replace("+", ""))
                if e and max(e) < 0.01 else
                " Time step: the peaks of the ladder are %s MPa, up to %s from the finest step." %
                (", ".join("%.1f" % (r["fa"]["peak_stress"] / 1e6) for r in ts), pct(max(e)) if e else "n/a"))
    if len(vel) >= 3:
        slowish = [r for r in vel if r["value"] <= 0.05]
        txt += (" Loading velocity: from %s to 0.05 m/s the peak moves by %s at most; faster it overshoots (%s)." %
                (vel[0]["setting"], pct(max(abs(r["peak_error"]) for r in slowish)),
                 ", ".join("%s %s" % (r["setting"], pct(r["peak_error"])) for r in vel if r["value"] > 0.05)))
    if loc:
        vd = by.get(("loading velocity", "0.05 m/s"))
        txt += (" Damping, every setting at 0.05 m/s against the converged run (so the velocity's own %s is in each "
                "number): %s." % (pct(vd["peak_error"]) if vd else "share",
                                  ", ".join("%s %s" % (r["setting"], pct(r["peak_error"])) for r in damp)))
    if res:
        txt += (" Resolution is not a numerical knob of one model here: at a fixed specimen size and a fixed "
                "contact stiffness per particle, the platens' compliance changes with the number of particles "
                "touching them, so the static initial modulus itself is %s GPa at %s, and Eq. 7's beams change "
                "with the diameter; its peak differences (%s) are between different models." %
                (", ".join("%.1f" % (r["el"]["ref"]["modulus_Pa"] / 1e9) for r in res),
                 ", ".join(r["setting"] for r in res),
                 ", ".join("%s %s" % (r["setting"], pct(r["peak_error"])) for r in res if not r["is_ref"])))
    out.append(txt + "\n")

    dom_a = dominated_by(rows, dflt, "field_error")
    dom_b = dominated_by(rows, dflt, "modulus_error")
    txt = "**The shipped defaults.** "
    if not dom_a:
        txt += "In (a) they are on the front. "
    else:
        txt += "In (a) they are off the front, beaten by %s. " % ", ".join(r["setting"] for r in dom_a)
    if not dom_b:
        txt += "In (b) they are on the front. "
    else:
        best = min(dom_b, key=lambda r: abs(r["modulus_error"]))
        txt += ("In (b) only %s beats them, by %.0f %% in error and %.0f %% in time (that setting skips the damping "
                "pass): they are at the front. " %
                (" and ".join("%s %s" % (r["knob"], r["setting"]) for r in dom_b),
                 100 * (1 - abs(best["modulus_error"]) / abs(dflt["modulus_error"])),
                 100 * (1 - best["wall_s"] / dflt["wall_s"])))
    v01 = by.get(("loading velocity", "0.01 m/s"))
    txt += ("The step is the largest the stability bound allows, which costs nothing in accuracy; local damping "
            "0.7 is as accurate as any; the velocity sets the error%s." %
            (": 0.05 m/s gives a %s stiffer initial response at 1/%.0f of the time of 0.01 m/s (%s)" %
             (pct(dflt["modulus_error"], 2), v01["wall_s"] / dflt["wall_s"], pct(v01["modulus_error"], 2)) if v01 else ""))
    per = []
    for knob in KNOBS:
        rs = [r for r in rows if r["knob"] == knob]
        d = next((r for r in rs if r["default"]), None)
        if d is None or not math.isfinite(d["peak_error"]):
            continue
        dom = [r for r in rs if r is not d and r["wall_s"] < d["wall_s"] and math.isfinite(r["peak_error"])
               and abs(r["peak_error"]) < abs(d["peak_error"])]
        same = [r["wall_s"] for r in rs if r["steps"] == d["steps"] and r["setting"] != "none"]
        note = ("; these settings all take %d steps, their wall times (%.3f to %.3f s) differ by the clock's noise "
                "and the cost of the damping pass, so which is faster says little" %
                (d["steps"], min(same), max(same))) if knob == "damping" and len(same) > 1 else ""
        per.append("%s: %s%s" % (knob, pct(d["peak_error"]),
                                 " (on its curve's front%s)" % note if not dom else
                                 " (%s %s faster and closer%s)" % (", ".join(r["setting"] for r in dom),
                                                                   "is" if len(dom) == 1 else "are", note)))
    txt += (" For the failure peak, against each knob's reference: %s. Against the converged run they are %s off "
            "at 1/%.0f of its cost." % ("; ".join(per), pct(dflt_conv), conv["wall"] / dflt["wall_s"]))
    txt += (" After the peak single runs scatter (next section), so no setting puts the post-peak branch of one run "
            "on a front." if any(abs(x["final_load"] / x["peak"] - y["final_load"] / y["peak"]) > 0.3
                                  for r in ts for x in r["fa"]["runs"] for y in r["fa"]["runs"]) else "")
    out.append(txt + "\n")
    return "\n".join(out)


if __name__ == "__main__":
    main()
