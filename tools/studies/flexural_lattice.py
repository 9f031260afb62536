#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""What sets the concrete's flexural (unnotched) / direct tension ratio (issue 27): the hexagonal
lattice's direction. cases/concrete/ pulls its direct tension in y (the crack horizontal, cut by the
+-60 deg beams) but bends in x (the crack vertical, cut by the 0 deg beams). This study measures the
same material in both directions and on two other lattices, seeds 1..N, with cases/concrete's
tests put back on the hexagonal lattice and its calibration of that round (on_hexagonal_lattice):
  tension_y      cases/concrete/tension.json on that lattice (pulled in y)
  tension_x      the same 60 x 60 mm specimen pulled in x (loading.groups on its left and right 3 mm)
  tension_x_rot  the lattice turned 90 deg (rows vertical, an imported packing), pulled in x:
                 the same beams to the load as tension_y (a check of the groups test: equal to it)
  bend           the suite's unnotched 300 x 60 mm beam (cases/concrete/bending.json, no notch)
  bend_rot       the same beam on the turned lattice: its bending stress meets the beams as the
                 shipped direct tension's does
  bend_rand      the same beam on the random packing (the ablation's: diameter spread 0.3, dt 0.5 us)
  tension_rand   the direct tension on that packing (its own ft)
  notched_long   the notched beam run to 3 mm (RILEM TC-50 work of fracture W / (t (D - a)) and the
                 damage's own dissipation over the ligament)
For each bending run: the beams softened (D >= 0.5) at the peak, the damage dissipated by the peak
over G_F t D, and from the VTK state nearest the peak the damaged beams by orientation and the
extent of the softened band. No fit: the material is the hexagonal lattice's calibration.
   tools/studies/flexural_lattice.py [--bp2d build/bp2d] [--out out/flexural_lattice] [--seeds 3] [--jobs 2] [--reuse]
Debian's python3-numpy."""

import argparse
import copy
import json
import math
import os
import re
import struct
import subprocess
import sys
import zlib

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "tools", "python"))
sys.path.insert(0, os.path.join(ROOT, "tools"))
from bp2d import readers  # noqa: E402
from validate_lab import hex_turned  # noqa: E402

# The concrete as it was calibrated on the hexagonal lattice (Dec 24, third session), where this study
# found the lattice's direction: cases/concrete/ has since moved to the random packing, so the study
# puts that lattice, material and beam (span 0.29 m, one particle at each support) back.
HEX_MATERIAL = {"tensile_strength": 3.051e6, "compressive_strength": 335.5e6, "cohesion": 5.592e6,
                "fracture_energy": 85, "fracture_energy_shear": 850}


def on_hexagonal_lattice(c):
    c = copy.deepcopy(c)
    c["specimen"].pop("packing", None)
    c["specimen"].pop("diameter_spread", None)
    c["solver"]["dt"] = 1e-6
    c["materials"]["matrix"].update(HEX_MATERIAL)
    if c["loading"].get("test") == "bending":
        c["loading"]["span"] = 0.29
        c["loading"].pop("bearing_strip_width", None)
    return c

GF_DIRECT = None  # filled from tension_y


def pulled_in_x(tension):
    c = copy.deepcopy(tension)
    v = c["loading"].get("velocity", 0.05)
    c["groups"] = {"L": {"edge": "left", "within": 0.003}, "R": {"edge": "right", "within": 0.003}}
    c["loading"] = {"test": "groups", "ramp_time": c["loading"].get("ramp_time", 0),
                    "max_displacement": c["loading"]["max_displacement"],
                    "groups": {"L": {"velocity": [0, 0], "rotation": "held"}, "R": {"velocity": [v, 0], "rotation": "held"}}}
    return c


def cases(out):
    t = on_hexagonal_lattice(json.load(open(os.path.join(ROOT, "cases", "concrete", "tension.json"))))
    b = on_hexagonal_lattice(json.load(open(os.path.join(ROOT, "cases", "concrete", "bending.json"))))
    d = b["specimen"]["particle_diameter"]
    u = copy.deepcopy(b)
    u.get("defects", {}).pop("notches", None)
    if not u.get("defects"):
        u.pop("defects", None)
    u["loading"]["stop_load_fraction"] = 0.3
    u["output"].update(vtk=True, snapshots=40)
    os.makedirs(out, exist_ok=True)
    beam_file, square_file = os.path.join(out, "hex_turned_beam.csv"), os.path.join(out, "hex_turned_square.csv")
    hex_turned(beam_file, b["specimen"]["width"], b["specimen"]["height"], d)
    hex_turned(square_file, t["specimen"]["width"], t["specimen"]["height"], d)
    turned = lambda c, f: {**c, "specimen": {**c["specimen"], "packing": {"file": f, "overlap_tolerance": 1e-6}}}
    rand = lambda c: {**c, "specimen": {**c["specimen"], "packing": "random", "diameter_spread": 0.3},
                      "solver": {**c["solver"], "dt": 5e-7}}
    n = copy.deepcopy(b)
    n["loading"]["max_displacement"] = 0.003
    n["output"]["snapshots"] = 10
    tx = pulled_in_x(t)
    return {"tension_y": t, "tension_x": tx, "tension_x_rot": turned(tx, square_file), "bend": u,
            "bend_rot": turned(u, beam_file), "bend_rand": rand(u), "tension_rand": rand(t), "notched_long": n}


class Pool:
    def __init__(self, exe, jobs):
        self.exe, self.jobs, self.running = exe, jobs, []

    def run(self, case, out, seed, reuse):
        os.makedirs(out, exist_ok=True)
        path = os.path.join(out, "input.json")
        text = json.dumps(case, indent=1, sort_keys=True)
        done = os.path.join(out, "run", "summary.json")
        if reuse and os.path.exists(done) and os.path.exists(path) and open(path).read() == text:
            if json.load(open(done)).get("stage") == "done":
                return
        open(path, "w").write(text)
        while len(self.running) >= self.jobs:
            self.running = [p for p in self.running if p.poll() is None]
            if len(self.running) >= self.jobs:
                self.running[0].wait()
        log = open(os.path.join(out, "log.txt"), "w")
        self.running.append(subprocess.Popen(["nice", self.exe, path, "--out", os.path.join(out, "run"), "--overwrite",
                                              "--quiet", "--set", "seed=%d" % seed], stdout=log, stderr=log))

    def finish(self):
        for p in self.running:
            p.wait()


# VTK XML PolyData as engine/io/vtk_output.cpp writes it: appended raw, zlib blocks, UInt64 headers.
_T = {"Float64": "<f8", "Int32": "<i4", "Int64": "<i8", "UInt8": "u1"}


def read_vtp(path):
    raw = open(path, "rb").read()
    i = raw.index(b"<AppendedData")
    head, data = raw[:i].decode(), raw[raw.index(b"_", i) + 1:]
    out, sect = {}, None
    for m in re.finditer(r"<(PointData|CellData|FieldData|Points|Lines|Verts|Polys)\b|<DataArray([^>]*)>", head):
        if m.group(1):
            sect = m.group(1)
            continue
        a = dict(re.findall(r'(\w+)="([^"]*)"', m.group(2)))
        p = int(a["offset"])
        nb = struct.unpack_from("<Q", data, p)[0]
        sizes = struct.unpack_from("<%dQ" % nb, data, p + 24)
        p += 24 + 8 * nb
        buf = b""
        for s in sizes:
            buf += zlib.decompress(data[p:p + s])
            p += s
        arr = np.frombuffer(buf, _T[a["type"]])
        nc = int(a.get("NumberOfComponents", "1"))
        out[(sect, a.get("Name", ""))] = arr.reshape(-1, nc) if nc > 1 else arr
    return out


def intact_beams(path):
    """The intact beams of a VTK state: rest midpoints, orientation (0, +-60 deg) and damage."""
    d = read_vtp(path)
    P = d[("Points", "Points")][:, :2] - d[("PointData", "displacement")][:, :2]
    el = d[("CellData", "element")]
    lines = np.where((el == 1) | (el == 2))[0]
    con = d[("Lines", "connectivity")].reshape(-1, 2)[el[lines] == 1]
    dv = P[con[:, 1]] - P[con[:, 0]]
    ang = np.degrees(np.arctan2(dv[:, 1], dv[:, 0])) % 180
    ang = np.where(ang > 90, ang - 180, ang)
    return 0.5 * (P[con[:, 0]] + P[con[:, 1]]), ang, d[("CellData", "damage")][lines][el[lines] == 1]


def med(v, fmt="%.2f"):
    v = [x for x in v if x is not None and x == x]
    if not v:
        return "—"
    return (fmt + " (" + fmt + "–" + fmt + ")") % (float(np.median(v)), min(v), max(v))


def peak_row(c, col="load_N"):
    F = np.abs(np.asarray(c[col], float))
    return int(F.argmax()), F


def measure(run, name):
    s = json.load(open(os.path.join(run, "summary.json")))
    c = readers.read_curve(os.path.join(run, "curve.csv"))
    e = readers.read_csv(os.path.join(run, "energy.csv"))
    case = json.load(open(os.path.join(run, "case.json")))
    t, h, w = case["specimen"]["thickness"], case["specimen"]["height"], case["specimen"]["width"]
    m = {}
    if name.startswith("tension"):
        col = "R_fx_N" if "R_fx_N" in c else "load_N"
        k, F = peak_row(c, col)
        u = np.asarray(c["R_ux_m"]) - np.asarray(c["L_ux_m"]) if "R_ux_m" in c else np.asarray(c["displacement_m"])
        A = (h if "R_fx_N" in c else w) * t
        m["ft"] = F[k] / A
        m["G_F"] = float(np.sum(0.5 * (F[1:] + F[:-1]) * np.diff(u))) / A
        m["u_peak"] = float(u[k])
        m["softened"] = float(c["beams_softened"][k])
        m["pre_peak"] = float(c["damage_I_J"][k] + c["damage_II_J"][k]) / A
        return m
    k, F = peak_row(c)
    D = h
    if name == "notched_long":
        a = max(n["y1"] for n in case["defects"]["notches"])
        lig = t * (D - a)
        d = np.asarray(c["displacement_m"])
        W = np.concatenate([[0], np.cumsum(0.5 * (F[1:] + F[:-1]) * np.diff(d))])
        for x in (0.5e-3, 1e-3, 3e-3):
            i = min(np.searchsorted(d, x), len(d) - 1)
            m["wof_%g" % x] = W[i] / lig
        m["end_load"] = F[-1] / F[k]
        m["damage_lig"] = float(e["damage_J"][-1]) / lig
        m["damping_lig"] = float(e["damping_J"][-1]) / lig
        m["mode_II"] = float(c["damage_II_J"][-1]) / max(float(c["damage_I_J"][-1] + c["damage_II_J"][-1]), 1e-300)
        return m
    m["sigma_fl"] = float(c["stress_Pa"][k])  # 3 P L / (2 t h^2) at the largest load (the load then drops)
    kf = k
    m["softened"] = float(c["beams_softened"][kf])
    m["damage_peak"] = float(c["damage_I_J"][kf] + c["damage_II_J"][kf]) / (GF_DIRECT * t * D)
    d = np.asarray(c["displacement_m"])
    m["secant_ratio"] = (F[k // 4] / d[k // 4]) / (F[k] / d[k]) if d[k // 4] > 0 else math.nan  # 1: linear to the peak
    vdir = os.path.join(run, "vtk")
    idx = os.path.join(run, "snapshots", "index.csv")
    if os.path.isdir(vdir) and os.path.exists(idx):
        rows = readers.read_csv(idx)
        j = int(np.argmin(np.abs(np.asarray(rows["displacement_m"]) - d[k])))
        xy, ang, Dm = intact_beams(os.path.join(vdir, "state_%04d.vtp" % int(rows["index"][j])))
        along = np.abs(ang) < 15  # the beams along the bending stress (x)
        m["soft_0"] = int(((Dm >= 0.5) & along).sum())
        m["soft_60"] = int(((Dm >= 0.5) & ~along).sum())
        sel = Dm >= 0.5
        m["band_mm"] = float(np.ptp(xy[sel, 0])) * 1e3 if sel.any() else 0.0
        m["columns"] = m["band_mm"] * 1e-3 / case["specimen"]["particle_diameter"]  # particle diameters
    return m


def main():
    global GF_DIRECT
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bp2d", default=os.path.join(ROOT, "build", "bp2d"))
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "flexural_lattice"))
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--reuse", action="store_true")
    a = ap.parse_args()
    C = cases(a.out)
    pool = Pool(a.bp2d, a.jobs)
    for s in range(1, a.seeds + 1):
        for name, c in C.items():
            pool.run(c, os.path.join(a.out, name, "seed%d" % s), s, a.reuse)
    pool.finish()
    S = range(1, a.seeds + 1)
    R = {name: [measure(os.path.join(a.out, name, "seed%d" % s, "run"), name) for s in S] for name in ("tension_y",)}
    GF_DIRECT = float(np.median([m["G_F"] for m in R["tension_y"]]))
    for name in C:
        if name != "tension_y":
            R[name] = [measure(os.path.join(a.out, name, "seed%d" % s, "run"), name) for s in S]
    g = lambda name, k, f=1.0: [m.get(k, math.nan) * f for m in R[name]]
    print("# Flexural / direct tension and the lattice's direction (concrete, seeds 1–%d)\n" % a.seeds)
    print("`tools/studies/flexural_lattice.py --seeds %d`; median (min–max).\n" % a.seeds)
    print("| direct tension | ft [MPa] | G_F [N/m] | opening at the peak [µm] | beams softened at the peak | damage by the peak [N/m] |")
    print("|---|---|---|---|---|---|")
    for name, label in (("tension_y", "hexagonal lattice, pulled in y (the suite's)"), ("tension_x", "hexagonal lattice, pulled in x (the bending stress's direction)"),
                        ("tension_x_rot", "lattice turned 90°, pulled in x (= the suite's by symmetry)"), ("tension_rand", "random packing, pulled in y")):
        print("| %s | %s | %s | %s | %s | %s |" % (label, med(g(name, "ft", 1e-6)), med(g(name, "G_F"), "%.0f"),
                                              med(g(name, "u_peak", 1e6), "%.1f"), med(g(name, "softened"), "%.0f"), med(g(name, "pre_peak"), "%.1f")))
    print("\n| unnotched beam, D 60 mm | σ_fl [MPa] | / ft of the same beams' direction | / ft (y) | beams softened (D ≥ 0.5) at the peak: along x, the others | softened band along x [mm] (diameters) | damage by the peak / (G_F t D) | secant at P/4 over at the peak |")
    print("|---|---|---|---|---|---|---|---|")
    ft_y, ft_x, ft_r = g("tension_y", "ft"), g("tension_x", "ft"), g("tension_rand", "ft")
    for name, label, ft_dir in (("bend", "hexagonal lattice (rows horizontal)", ft_x), ("bend_rot", "lattice turned 90° (rows vertical)", ft_y),
                                ("bend_rand", "random packing", ft_r)):
        fl = g(name, "sigma_fl")
        print("| %s | %s | %s | %s | %s, %s | %s (%s) | %s | %s |" % (
            label, med([x * 1e-6 for x in fl]), med([f / t for f, t in zip(fl, ft_dir)]), med([f / t for f, t in zip(fl, ft_y)]),
            med(g(name, "soft_0"), "%.0f"), med(g(name, "soft_60"), "%.0f"), med(g(name, "band_mm"), "%.0f"), med(g(name, "columns"), "%.0f"),
            med(g(name, "damage_peak")), med(g(name, "secant_ratio"))))
    print("\n| notched beam (a/D 0.2) run to 3 mm | value |")
    print("|---|---|")
    for k, label in (("wof_0.0005", "RILEM work of fracture W / (t (D − a)) to 0.5 mm [N/m]"), ("wof_0.001", "... to 1 mm"),
                     ("wof_0.003", "... to 3 mm"), ("end_load", "load at 3 mm / peak"), ("damage_lig", "the damage's dissipation / (t (D − a)) [N/m]"),
                     ("damping_lig", "the damping's / (t (D − a)) [N/m]"), ("mode_II", "mode II share of the damage's dissipation")):
        print("| %s | %s |" % (label, med(g("notched_long", k), "%.3f" if k in ("end_load", "mode_II") else "%.0f")))
    print("\nDirect tension's G_F (y): %.0f N/m." % GF_DIRECT)


if __name__ == "__main__":
    main()
