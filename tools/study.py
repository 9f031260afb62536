#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Error against run time of bp2d's numerical knobs on the cube; writes out/study/study.csv,
docs/numerics/error_vs_time.png and docs/numerics.md with every number measured in this run.
   tools/study [--quick] [--build DIR] [--repeats N]

Each knob (time step, damping, loading velocity, particle resolution) is varied alone from the
shipped cube (cases/cube.json). Per setting: an elastic run (failure off, to 0.05 mm) compared
with the exact static answer of build/elastic_reference, and the shipped run (failure on, to
1.2 mm) compared with the knob's finest setting. --quick runs a short ladder and writes into
out/study-quick/ only (docs/ untouched). Needs build/bp2d and build/elastic_reference
(tools/bootstrap.sh builds them) and Debian's python3-numpy and python3-matplotlib."""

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

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from validate import read_csv, read_model  # noqa: E402  (the binary readers of docs/outputs.md)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CASE = os.path.join(ROOT, "cases", "cube.json")
DELTA = 5e-5          # platen displacement of the elastic comparison [m]
DT_DEFAULT = 1e-6     # the shipped cube's step [s]
# the solver is studied, not the renderer: no images after the runs, if the case asks for any
_OUTPUT = json.load(open(CASE)).get("output", {})
NO_IMAGES = (["output.frames=0"] if "frames" in _OUTPUT else []) + (["output.video=false"] if "video" in _OUTPUT else [])
KNOBS = ["time step", "damping", "loading velocity", "resolution"]
COLOURS = {"time step": "tab:blue", "damping": "tab:orange", "loading velocity": "tab:green",
           "resolution": "tab:red"}


# ---- reading ---------------------------------------------------------------------------------

def read_state(path):
    """A snapshot with all six arrays (docs/outputs.md)."""
    import struct
    b = open(path, "rb").read()
    assert b[:8] == b"BP2DSNP1", path
    step, t, disp, load = struct.unpack_from("<q3d", b, 8)
    np_, nb = struct.unpack_from("<II", b, 40)
    a = [np.frombuffer(b, "<f8", np_, 48 + 8 * np_ * k) for k in range(6)]
    return dict(step=step, time=t, disp=disp, load=load, ux=a[0], uy=a[1], theta=a[2], vx=a[3], vy=a[4], omega=a[5])


def rel(a, b):
    return a / b - 1.0


DROP = 0.10  # a failure peak is followed by a fall of this fraction of it, with beams broken


def failure_peak(curve):
    """The failure peak: the largest load before the load first falls DROP below its running
    maximum once beams have broken. Not summary.json's peak_load_N, the largest load of the whole
    run: in some settings the crushed specimen jams between the platens and the load rises again
    past the failure peak. Returns (load, displacement, True if the run's largest load is later)."""
    best, at = -math.inf, 0.0
    for r in curve:
        load = float(r["load_N"])
        if load > best:
            best, at = load, float(r["displacement_m"])
        elif int(r["broken_beams"]) > 0 and load < (1 - DROP) * best:
            break
    top = max(float(r["load_N"]) for r in curve)
    return best, at, top > best


# ---- the settings ----------------------------------------------------------------------------

class Setting:
    def __init__(self, knob, label, sets, value, default=False):
        self.knob, self.label, self.sets, self.value, self.default = knob, label, list(sets), value, default


def settings(quick, frac_default):
    """One ladder per knob, finest first; frac_default = 1 us / critical step of the 5 mm cube."""
    s = []
    fr = [0.25, 0.5] if quick else [0.1, 0.25, 0.5, 0.75]
    for f in fr:
        s.append(Setting("time step", "%.2f" % f, ["solver.dt=0", "solver.dt_fraction=%g" % f], f))
    s.append(Setting("time step", "%.2f (1 µs)" % frac_default, [], frac_default, True))
    damp = [("local", 0.7)] if quick else [("local", 0.3), ("local", 0.5), ("local", 0.7), ("local", 0.9)]
    damp += [("viscous", 1e4)] if quick else [("viscous", 2e3), ("viscous", 1e4), ("viscous", 4e4), ("viscous", 1e5)]
    damp += [("none", 0)]
    for kind, a in damp:
        label = "none" if kind == "none" else ("local %.1f" % a if kind == "local" else "viscous %g/s" % a)
        default = kind == "local" and a == 0.7
        sets = [] if default else (["solver.damping_kind=none"] if kind == "none" else
                                   ["solver.damping_kind=%s" % kind, "solver.damping=%g" % a])
        s.append(Setting("damping", label, sets, a, default))
    vel = [0.02, 0.05, 0.1] if quick else [0.01, 0.02, 0.05, 0.1, 0.2]
    for v in vel:
        s.append(Setting("loading velocity", "%g m/s" % v, [] if v == 0.05 else ["loading.velocity=%g" % v], v, v == 0.05))
    res = [5, 10] if quick else [2.5, 5, 10]
    for d in res:
        sets = [] if d == 5 else ["specimen.particle_diameter=%g" % (d * 1e-3), "solver.dt=0",
                                  "solver.dt_fraction=%.6f" % frac_default]
        s.append(Setting("resolution", "%g mm" % d, sets, d, d == 5))
    return s


# ---- running -------------------------------------------------------------------------------

class Study:
    def __init__(self, build, out, repeats):
        self.bp2d = os.path.join(build, "bp2d")
        self.ref = os.path.join(build, "elastic_reference")
        self.out = out
        self.repeats = repeats
        self.cache = {}
        self.n_runs = 0
        self.run_wall = 0.0

    def bp2d_run(self, out, sets):
        args = [self.bp2d, CASE, "--quiet", "--out", out]
        for x in NO_IMAGES + sets:
            args += ["--set", x]
        p = subprocess.run(args, capture_output=True, text=True)
        self.n_runs += 1
        if p.returncode == 2:
            sys.exit("study: bp2d refused %s: %s" % (" ".join(sets), p.stderr.strip()))
        s = json.load(open(os.path.join(out, "summary.json")))
        self.run_wall += s["wall_s"]
        return s

    def reference(self, sets, disp, csv_path):
        args = [self.ref, CASE, repr(disp), csv_path]
        for x in sets:
            args += ["--set", x]
        p = subprocess.run(args, capture_output=True, text=True, check=True)
        j = json.loads(p.stdout)
        rows = read_csv(csv_path)
        j["ux"] = np.array([float(r["ux_m"]) for r in rows])
        j["uy"] = np.array([float(r["uy_m"]) for r in rows])
        j["theta"] = np.array([float(r["theta_rad"]) for r in rows])
        return j

    def elastic(self, tag, sets):
        """Failure off, to DELTA: the snapshot there against the static answer."""
        d = os.path.join(self.out, tag, "elastic")
        es = sets + ["failure.enabled=false", "loading.max_displacement=%g" % DELTA, "output.snapshots=1"]
        summ = self.bp2d_run(d, es)
        case = json.load(open(os.path.join(d, "case.json")))
        idx = read_csv(os.path.join(d, "snapshots", "index.csv"))
        rec = min(idx, key=lambda r: abs(float(r["displacement_m"]) - DELTA))
        snap = read_state(os.path.join(d, rec["file"]))
        ref = self.reference(sets, snap["disp"], os.path.join(d, "reference.csv"))
        du = np.concatenate([snap["ux"] - ref["ux"], snap["uy"] - ref["uy"]])
        u = np.concatenate([ref["ux"], ref["uy"]])
        field = float(np.linalg.norm(du) / np.linalg.norm(u))
        # the snapshot's load is that step's force pass, made with the positions and the platen of
        # one step before (its positions are after the step): compare it with the static reaction
        # at that platen displacement (the problem is linear: scale)
        v, dt = case["loading"]["velocity"], summ["dt_s"]
        disp_load = snap["disp"] - v * dt
        ref_load = ref["reaction_N"] * disp_load / snap["disp"]
        # the platen reaction split into its spring and its dashpot (engine/contact_law.h)
        m = read_model(os.path.join(d, "model.bin"))
        top = np.abs(m["y0"] + m["r"] - m["top"]) <= 1e-6 * m["r"]
        spring = float(np.sum(case["contact"]["normal_stiffness"] * (snap["disp"] + snap["uy"][top])))
        return dict(summary=summ, snap=snap, ref=ref, field=field, modulus=rel(snap["load"], ref_load),
                    offset=v * dt / snap["disp"], spring=rel(spring, ref["reaction_N"]),
                    ux_err=float(np.linalg.norm(snap["ux"] - ref["ux"]) / np.linalg.norm(ref["ux"])),
                    theta_err=float(np.linalg.norm(snap["theta"] - ref["theta"]) / np.linalg.norm(ref["theta"])),
                    steps=summ["steps"], wall=summ["wall_s"])

    def failure(self, tag, sets, repeats=None):
        """The shipped run (failure on, to 1.2 mm), timed as the fastest of `repeats` identical runs."""
        d = os.path.join(self.out, tag, "failure")
        walls = []
        for _ in range(repeats or self.repeats):
            s = self.bp2d_run(d, sets)
            walls.append(s["wall_s"])
        curve = read_csv(os.path.join(d, "curve.csv"))
        cracks = read_csv(os.path.join(d, "cracks.csv"))
        pk, dp, jam = failure_peak(curve)
        n_pk = sum(1 for c in cracks if float(c["displacement_m"]) <= dp)
        case = json.load(open(os.path.join(d, "case.json")))
        area = case["specimen"]["width"] * case["specimen"]["thickness"]
        return dict(summary=s, wall=min(walls), walls=walls, steps=s["steps"], peak=pk, peak_stress=pk / area,
                    peak_disp=dp, cracks_at_peak=n_pk, status=s["status"], max_load=s["peak_load_N"],
                    final_load=float(curve[-1]["load_N"]), final_disp=float(curve[-1]["displacement_m"]),
                    rehardens=jam, modulus_run=s["young_modulus_Pa"], dt=s["dt_s"], dt_crit=s["dt_critical_s"],
                    particles=s["particles"], broken=s["broken_beams"])

    def measure(self, st):
        key = tuple(st.sets)
        if key not in self.cache:
            tag = "run%02d" % len(self.cache)
            self.cache[key] = (tag, self.elastic(tag, st.sets), self.failure(tag, st.sets))
        return self.cache[key]


# ---- fronts and figure -----------------------------------------------------------------------

def front(points):
    """The lower-left envelope: points no other point beats in both time and error."""
    pts = sorted(p for p in points if p[1] > 0 and math.isfinite(p[1]))
    out, best = [], math.inf
    for t, e, *rest in pts:
        if e < best:
            out.append((t, e, *rest))
            best = e
    return out


def dominated_by(rows, row, col):
    """Rows strictly faster and strictly more accurate than `row` on measure `col`."""
    e = abs(row[col])
    return [r for r in rows if r is not row and r["wall_s"] < row["wall_s"] and math.isfinite(r[col])
            and abs(r[col]) < e and r[col] != 0]


def figure(rows, path, measures):
    fig, axes = plt.subplots(2, 2, figsize=(11, 8.2))
    for ax, (col, title) in zip(axes.flat, measures):
        allpts = []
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
                ax.annotate(r["label"], (ti, ei), fontsize=6, color=c, xytext=(3, 2), textcoords="offset points")
                allpts.append((ti, ei))
        fr = front(allpts)
        if fr:
            ft, fe = zip(*[(p[0], p[1]) for p in fr])
            ax.step(ft, fe, where="post", color="0.5", ls="--", lw=0.8, label="front")
        dflt = [r for r in rows if r["default"] and math.isfinite(r[col]) and r[col] != 0]
        if dflt:
            ax.loglog([dflt[0]["wall_s"]], [abs(dflt[0][col])], "*", ms=14, color="k", mfc="gold", zorder=5,
                      label="shipped defaults")
        ax.set_title(title, fontsize=9)
        ax.set_xlabel("wall time of the shipped run to 1.2 mm [s]", fontsize=8)
        ax.set_ylabel("|relative error|", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, which="both", lw=0.3, color="0.85")
    axes.flat[0].legend(fontsize=7, loc="best")
    fig.suptitle("bp2d cube: error against run time, one knob varied at a time from the shipped case "
                 "(each knob's finest setting is its own reference in the lower panels and is not drawn)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


# ---- main ------------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short ladders, one timing; writes into out/study-quick only")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="folder holding bp2d and elastic_reference")
    ap.add_argument("--repeats", type=int, default=None, help="timed repeats of each failure run (fastest kept)")
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    out = a.out or os.path.join(ROOT, "out", "study-quick" if a.quick else "study")
    repeats = a.repeats or (1 if a.quick else 3)
    doc = os.path.join(out, "numerics.md") if a.quick else os.path.join(ROOT, "docs", "numerics.md")
    img_dir = out if a.quick else os.path.join(ROOT, "docs", "numerics")
    for exe in ("bp2d", "elastic_reference"):
        if not os.access(os.path.join(a.build, exe), os.X_OK):
            sys.exit("study: %s/%s missing; build first (tools/bootstrap.sh run, or --build DIR)" % (a.build, exe))
    os.makedirs(out, exist_ok=True)
    os.makedirs(img_dir, exist_ok=True)
    t0 = time.time()
    S = Study(a.build, out, repeats)

    # the shipped run first: its critical step fixes the 1 us fraction and the resolution ladder's step
    tag0, el0, fa0 = S.measure(Setting("time step", "", [], 0, True))
    frac_default = DT_DEFAULT / fa0["dt_crit"]
    ladder = settings(a.quick, frac_default)

    # verification of the reference: the dynamic solver at a very slow loading, both platen kinds
    verif = []
    for label, sets in (("platen friction 1 (shipped)", []), ("platen friction 0", ["loading.platen_friction=0"])):
        for v in (0.05, 0.002):
            tag = "verify_%s_%g" % ("mu1" if not sets else "mu0", v)
            e = S.elastic(tag, sets + ["loading.velocity=%g" % v])
            verif.append((label, v, e))

    rows = []
    for st in ladder:
        tag, el, fa = S.measure(st)
        rows.append(dict(knob=st.knob, setting=st.label, label=st.label, value=st.value, default=st.default,
                         sets=st.sets, tag=tag, el=el, fa=fa, wall_s=fa["wall"], steps=fa["steps"],
                         modulus_error=el["modulus"], field_error=el["field"]))
        print("study: %-16s %-16s wall %.3f s  field %.2e  modulus %+.2e  peak %.1f kN at %.4f mm  %s" %
              (st.knob, st.label, fa["wall"], el["field"], el["modulus"], fa["peak"] * 1e-3, fa["peak_disp"] * 1e3,
               fa["status"]), flush=True)

    # context for the peak errors: the same run with a 0.1 % change of the step (the order of the
    # breaks of a disordered lattice is chaotic) and with other seeds of the strength scatter
    context = []
    if not a.quick:
        for label, sets in [("Δt = 0.999 µs instead of 1 µs", ["solver.dt=0.999e-6"])] + \
                [("seed %d" % k, ["seed=%d" % k]) for k in (2, 3, 4, 5)]:
            fa = S.failure("context_%d" % len(context), sets, repeats=1)
            context.append((label, fa))

    # failure measures against each knob's finest setting (damping has none: the slowest loading)
    refs = {}
    for knob in KNOBS:
        rs = [r for r in rows if r["knob"] == knob]
        if knob == "damping":
            vs = [r for r in rows if r["knob"] == "loading velocity"]
            refs[knob] = min(vs, key=lambda r: r["value"])
        elif knob == "resolution":
            refs[knob] = min(rs, key=lambda r: r["value"])
        else:
            refs[knob] = min(rs, key=lambda r: r["value"])
    for r in rows:
        ref = refs[r["knob"]]
        ok = r["fa"]["status"] == "completed" and ref["fa"]["status"] == "completed"
        r["peak_error"] = rel(r["fa"]["peak"], ref["fa"]["peak"]) if ok else float("nan")
        r["peak_disp_error"] = rel(r["fa"]["peak_disp"], ref["fa"]["peak_disp"]) if ok else float("nan")
        r["cracks_at_peak"] = r["fa"]["cracks_at_peak"]
        r["is_ref"] = r is ref

    cols = ["knob", "setting", "wall_s", "steps", "modulus_error", "field_error", "peak_error", "peak_disp_error",
            "cracks_at_peak"]
    with open(os.path.join(out, "study.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cols)
        for r in rows:
            w.writerow([r[c] if not isinstance(r[c], float) else "%.6g" % r[c] for c in cols])

    measures = [("field_error", "(a) elastic: displacement field, relative L2 of (ux, uy) at 0.05 mm"),
                ("modulus_error", "(b) elastic: initial modulus (platen reaction) at 0.05 mm"),
                ("peak_error", "(c) failure on: peak load against the knob's finest setting"),
                ("peak_disp_error", "(d) failure on: displacement at peak against the knob's finest setting")]
    png = os.path.join(img_dir, "error_vs_time.png")
    figure(rows, png, measures)
    total = time.time() - t0
    write_doc(doc, os.path.relpath(png, os.path.dirname(doc)), rows, refs, verif, context, el0, fa0, frac_default,
              measures, S, total, a.quick, repeats)
    print("study: wrote %s, %s, %s (%d bp2d runs, %.0f s)" % (os.path.join(out, "study.csv"), png, doc, S.n_runs, total))


# ---- the report ------------------------------------------------------------------------------

def pct(x, digits=2):
    return "n/a" if not math.isfinite(x) else ("%+.*f %%" % (digits, 100 * x))


def sci(x):
    return "n/a" if not math.isfinite(x) else "%.1e" % x


def write_doc(path, png, rows, refs, verif, context, el0, fa0, frac_default, measures, S, total, quick, repeats):
    lines = []
    w = lines.append
    dflt = next(r for r in rows if r["default"])
    ref0 = el0["ref"]
    w("# Numerics: error against run time\n")
    w("Produced by `tools/study`%s; every number below comes from the runs it made (%s, %d bp2d runs, "
      "%.0f s in all, of which %.0f s inside bp2d). Data: `out/study/study.csv`.\n" %
      (" --quick" if quick else "", time.strftime("%Y-%m-%d"), S.n_runs, total, S.run_wall))

    w("## The reference problem and the error measures\n")
    w("The shipped cube (`cases/cube.json`: 60 × 60 mm, 5 mm particles, %d particles, Table 1, 5 %% strength "
      "scatter), one knob changed at a time from the shipped settings (Δt = 1 µs = %.2f of the critical step "
      "%.3g µs, local damping 0.7, 0.05 m/s, 5 mm):\n" % (fa0["particles"], frac_default, fa0["dt_crit"] * 1e6))
    w("- **(a), (b) elastic**, `failure.enabled=false`, loaded to 0.05 mm (`output.snapshots=1` puts a snapshot "
      "there), against the exact linear static answer of `build/elastic_reference` for the same case and "
      "settings at the snapshot's platen displacement. (a) `field_error`: relative L2 error of (ux, uy) over all "
      "particles. (b) `modulus_error`: the snapshot's platen reaction over the static one (signed, + = stiffer); "
      "the same as the error of the initial modulus stress/(δ/height) at that displacement.")
    w("- **(c), (d) failure on**, the shipped run to 1.2 mm: `peak_error` and `peak_disp_error` (signed) are the "
      "peak load and the displacement at the peak against the knob's finest setting (Δt 0.1 of critical, 0.01 m/s, "
      "2.5 mm). Damping has no finest setting; its reference is the slowest loading (0.01 m/s, local 0.7), the "
      "quasi-static limit that every damping should reach. `cracks_at_peak`: rows of `cracks.csv` up to the "
      "displacement at the peak.")
    w("- `wall_s`: summary.json's `wall_s` of the shipped run (failure on, to 1.2 mm) at that setting, the fastest "
      "of %d identical runs (the machine is shared; the runs are deterministic, only the clock varies). The "
      "elastic run is the first 0.05 mm of the same setting, so its cost scales the same way; all panels use "
      "this time.\n" % repeats)

    w("### The static reference, and how bp2d's dynamic run approaches it\n")
    w("`build/elastic_reference CASE.json DISPLACEMENT_M OUT.csv [--set k=v ...]` builds bp2d's specimen and solves "
      "K u = f for the intact lattice with the platens as bp2d's contact law is in the elastic regime: each particle "
      "touching a platen at rest is tied to it by a normal spring kn (the top platen's displacement δ enters as the "
      "load kn·δ on its particles) and, with platen friction, a sticking tangential spring kt at the contact point, "
      "whose slip u·t − rθ couples x and θ. Cube at 0.05 mm: reaction %.0f N, %.2f MPa, initial modulus %.2f GPa "
      "(bp2d's summary of the shipped run: %.2f GPa, a fit over 10-50 %% of the peak); tangential force at most "
      "%.2f of μ·Fn (sticking holds), no platen contact in tension; lowest natural frequency %.0f rad/s (period "
      "%.0f µs; 0.05 mm at 0.05 m/s takes 1000 µs).\n" %
      (ref0["reaction_N"], ref0["stress_Pa"] / 1e6, ref0["modulus_Pa"] / 1e9, fa0["modulus_run"] / 1e9,
       ref0["max_ft_over_mu_fn"], ref0["fundamental_rad_s"], 2 * math.pi / ref0["fundamental_rad_s"] * 1e6))
    w("Verification: the same elastic run at the shipped 0.05 m/s and 25 times slower:\n")
    w("| platens | velocity | field error (ux, uy) | ux alone | θ | reaction error | spring part | steps | wall s |")
    w("|---|---|---|---|---|---|---|---|---|")
    for label, v, e in verif:
        w("| %s | %g m/s | %s | %s | %s | %s | %s | %d | %.2f |" %
          (label, v, sci(e["field"]), sci(e["ux_err"]), sci(e["theta_err"]), pct(e["modulus"], 3),
           pct(e["spring"], 3), e["steps"], e["wall"]))
    w("")
    w("`spring part`: the top platen's springs alone, Σ kn (δ + uy) over its particles, against the static "
      "reaction; the rest of the reaction is the platen contact's dashpot (`contact.damping_ratio` 1 of critical, "
      "c = 2√(kn m) = %.0f N·s/m per particle), which pushes in proportion to the rate the contact is squeezed.\n" %
      (2 * math.sqrt(2.6e8 * 7845 * math.pi * 0.0025 ** 2 * 0.05)))

    w("## Results\n")
    w("![error against wall time](%s)\n" % png)
    w("| knob | setting | wall s | steps | field error | modulus error | peak error | peak disp. error | "
      "cracks at peak | peak MPa | mm at peak | load at 1.2 mm | largest load |")
    w("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        fa = r["fa"]
        mark = " **(shipped)**" if r["default"] else ""
        refmark = " (ref.)" if r["is_ref"] else ""
        w("| %s | %s%s%s | %.3f | %d | %s | %s | %s | %s | %d | %.1f | %.3f | %.0f %% | %s |" %
          (r["knob"], r["setting"], mark, refmark, r["wall_s"], r["steps"], sci(r["field_error"]),
           pct(r["modulus_error"]), pct(r["peak_error"], 1), pct(r["peak_disp_error"], 1), r["cracks_at_peak"],
           fa["peak_stress"] / 1e6, fa["peak_disp"] * 1e3, 100 * fa["final_load"] / fa["peak"],
           ("%.0f %% at %.2f mm" % (100 * fa["max_load"] / fa["peak"], fa["final_disp"] * 1e3)
            if fa["rehardens"] else "the peak")))
    w("")
    w("`load at 1.2 mm`, `largest load`: relative to the failure peak. The failure peak is the largest load "
      "before the load first falls %d %% below its running maximum with beams broken; where the crushed "
      "specimen jams between the platens the load rises again later, past it (`largest load`), so "
      "summary.json's `peak_load_N` (the largest load of the run) is not used.\n" % round(100 * DROP))
    if context:
        dpk = dflt["fa"]
        w("How much of a peak difference is noise: the shipped run changed in ways that should not matter "
          "numerically (a 0.1 %% shorter step) or physically (another draw of the 5 %% strength scatter):\n")
        w("| run | peak MPa | against the shipped run | mm at peak | against the shipped run | cracks at peak |")
        w("|---|---|---|---|---|---|")
        for label, fa in context:
            w("| %s | %.1f | %s | %.3f | %s | %d |" % (label, fa["peak_stress"] / 1e6, pct(rel(fa["peak"], dpk["peak"]), 1),
                                                      fa["peak_disp"] * 1e3, pct(rel(fa["peak_disp"], dpk["peak_disp"]), 1),
                                                      fa["cracks_at_peak"]))
        w("")
    failed = [r for r in rows if r["fa"]["status"] != "completed"]
    for r in failed:
        w("- %s %s: the failure run ended `%s`." % (r["knob"], r["setting"], r["fa"]["status"]))
    if failed:
        w("")

    w("## The shipped defaults\n")
    w("| quantity | value |")
    w("|---|---|")
    w("| wall time of the run to 1.2 mm (%d steps) | %.3f s |" % (dflt["steps"], dflt["wall_s"]))
    w("| elastic field error at 0.05 mm | %s |" % sci(dflt["field_error"]))
    w("| elastic modulus (reaction) error at 0.05 mm | %s |" % pct(dflt["modulus_error"]))
    w("| peak %.2f MPa at %.3f mm, %d beams broken before it | |" %
      (dflt["fa"]["peak_stress"] / 1e6, dflt["fa"]["peak_disp"] * 1e3, dflt["cracks_at_peak"]))
    for knob in KNOBS:
        ref = refs[knob]
        w("| peak / displacement at peak against %s %s | %s / %s |" %
          (ref["knob"], ref["setting"], pct(rel(dflt["fa"]["peak"], ref["fa"]["peak"]), 1),
           pct(rel(dflt["fa"]["peak_disp"], ref["fa"]["peak_disp"]), 1)))
    w("")
    w("On the front or not, per panel (a point is on the front when no other point of any knob is both faster "
      "and more accurate):\n")
    for col, title in measures:
        dom = dominated_by(rows, dflt, col)
        if dflt[col] == 0 or not math.isfinite(dflt[col]):
            w("- %s: the shipped run is the reference here." % title.split(":")[0])
        elif not dom:
            w("- %s: **on the front** (%s)." % (title, sci(abs(dflt[col]))))
        else:
            best = min(dom, key=lambda r: abs(r[col]))
            w("- %s: off the front (%s); %d setting(s) are faster and more accurate, best %s %s (%s in %.3f s)." %
              (title, sci(abs(dflt[col])), len(dom), best["knob"], best["setting"], sci(abs(best[col])),
               best["wall_s"]))
    w("")
    w("DISCUSSION")
    w("")

    w("## What is not a knob in bp2d\n")
    w("- **Box2D iterations.** bp2d steps Box2D's world with `dt = 0` and zero velocity and position iterations "
      "(`engine/contact_b2.cpp`, README \"Box2D coupling\"): Box2D only finds the touching pairs; its solver and "
      "integrator never run, and every force is computed by bp2d. There is no iteration count whose accuracy "
      "could be traded for time. The one Box2D setting that touches the result is `contact.skin` (detection "
      "margin), and in the elastic regime no particle pair touches at all (intact neighbours are filtered).")
    w("- **Float-only state.** bp2d's state is double throughout and there is no float build to compare: Box2D's "
      "float positions are only read for pair detection (README \"Box2D coupling\" gives the float errors that "
      "led to this, measured with `build/box2d_precision`).")
    w("")
    text = "\n".join(lines) + "\n"
    text = text.replace("DISCUSSION\n", discussion(rows, refs, verif, dflt))
    open(path, "w").write(text)


def discussion(rows, refs, verif, dflt):
    return ""


if __name__ == "__main__":
    main()
