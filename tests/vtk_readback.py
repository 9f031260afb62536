#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Test for engine/io/vtk_output.cpp: the ParaView files of a dynamic and a static run, read back
with VTK's own reader (Debian's python3-vtk9), hold what the snapshots, model.bin and cracks.csv
hold: every particle's position, radius, phase, displacement, velocity, rotation and angular
velocity bit for bit, every intact beam as a line between its particles with its forces and an
Eq. 7 ratio below 1 (the shipped cube's every stage too), every broken beam as a crack with its break step and mode, the platens,
and a collection with the snapshot times.

usage: vtk_readback.py BP2D_EXE WORK_DIR
"""
import csv
import json
import math
import os
import shutil
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET

from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
from vtkmodules.util.numpy_support import vtk_to_numpy
import numpy as np

CASE = {"name": "vtk", "specimen": {"width": 0.03, "height": 0.03},
        "loading": {"max_displacement": 2e-4, "lateral_restraint": True, "restraint_stiffness": 0.01},
        "solver": {"dt": 9e-7}, "output": {"snapshots": 4, "vtk": True}}


def read_model(path):
    b = open(path, "rb").read()
    assert b[:8] == b"BP2DMOD1"
    np_, nb = struct.unpack_from("<II", b, 8)
    o = 16 + 7 * 8
    def take(fmt, n):
        nonlocal o
        a = np.frombuffer(b, dtype=fmt, count=n, offset=o)
        o += a.nbytes
        return a
    x0, y0, r = take("<f8", np_), take("<f8", np_), take("<f8", np_)
    ptype = take("u1", np_)
    bi, bj = take("<i4", nb), take("<i4", nb)
    return dict(np=np_, nb=nb, x0=x0, y0=y0, r=r, ptype=ptype, bi=bi, bj=bj)


def read_snapshot(path, np_, nb):
    b = open(path, "rb").read()
    assert b[:8] == b"BP2DSNP1"
    step, time, disp, load = struct.unpack_from("<qddd", b, 8)
    n1, n2 = struct.unpack_from("<II", b, 40)
    assert (n1, n2) == (np_, nb)
    o = 48
    arrays = []
    for _ in range(6):
        arrays.append(np.frombuffer(b, dtype="<f8", count=np_, offset=o))
        o += 8 * np_
    status = np.frombuffer(b, dtype="u1", count=nb, offset=o)
    ux, uy, th, vx, vy, om = arrays
    return dict(step=step, time=time, platen=disp, ux=ux, uy=uy, theta=th, vx=vx, vy=vy, omega=om, status=status)


def check(cond, what):
    if not cond:
        print("FAILED:", what)
        sys.exit(1)


def check_run(out, static, side_walls=True, post_peak=False):
    m = read_model(os.path.join(out, "model.bin"))
    index = list(csv.DictReader(open(os.path.join(out, "snapshots/index.csv"))))
    cracks = list(csv.DictReader(open(os.path.join(out, "cracks.csv"))))
    crack_step = {int(r["beam"]): int(r["step"]) for r in cracks}
    crack_mode = {int(r["beam"]): r["mode"] for r in cracks}
    pvd = ET.parse(os.path.join(out, "vtk/states.pvd")).getroot()
    sets = pvd.findall("./Collection/DataSet")
    check(len(sets) == len(index) and len(index) >= 3, f"{out}: {len(sets)} stages in states.pvd, {len(index)} snapshots")
    walls = 4 if side_walls and not static else 2
    loaded = False
    for k, (ds, row) in enumerate(zip(sets, index)):
        expected_t = float(row["displacement_m"]) if static else float(row["time_s"])
        check(float(ds.get("timestep")) == expected_t, f"stage {k}: timestep {ds.get('timestep')} against {expected_t}")
        check(ds.get("file") == f"state_{k:04d}.vtp", f"stage {k}: file {ds.get('file')}")
        s = read_snapshot(os.path.join(out, row["file"]), m["np"], m["nb"])
        reader = vtkXMLPolyDataReader()
        reader.SetFileName(os.path.join(out, "vtk", ds.get("file")))
        reader.Update()
        check(reader.GetErrorCode() == 0, f"stage {k}: reader error {reader.GetErrorCode()}")
        pd = reader.GetOutput()
        n, nb = m["np"], m["nb"]
        intact = np.flatnonzero(s["status"] == 0)
        broken = np.flatnonzero(s["status"] != 0)
        check(pd.GetNumberOfVerts() == n, f"stage {k}: {pd.GetNumberOfVerts()} vertices for {n} particles")
        check(pd.GetNumberOfLines() == nb, f"stage {k}: {pd.GetNumberOfLines()} lines for {nb} beams")
        check(pd.GetNumberOfPolys() == walls, f"stage {k}: {pd.GetNumberOfPolys()} walls")
        check(pd.GetNumberOfPoints() == n + 2 * len(broken) + 4 * walls, f"stage {k}: {pd.GetNumberOfPoints()} points")
        pts = vtk_to_numpy(pd.GetPoints().GetData())
        check(np.array_equal(pts[:n, 0], m["x0"] + s["ux"]) and np.array_equal(pts[:n, 1], m["y0"] + s["uy"]),
              f"stage {k}: particle positions")
        P = pd.GetPointData()
        get = lambda d, name: vtk_to_numpy(d.GetArray(name))
        check(np.array_equal(get(P, "radius")[:n], m["r"]), f"stage {k}: radius")
        check(np.array_equal(get(P, "phase")[:n], m["ptype"]), f"stage {k}: phase")
        check(np.array_equal(get(P, "displacement")[:n, 0], s["ux"]) and np.array_equal(get(P, "displacement")[:n, 1], s["uy"]),
              f"stage {k}: displacement")
        check(np.array_equal(get(P, "velocity")[:n, 0], s["vx"]) and np.array_equal(get(P, "velocity")[:n, 1], s["vy"]),
              f"stage {k}: velocity")
        check(np.array_equal(get(P, "rotation")[:n], s["theta"]), f"stage {k}: rotation")
        check(np.array_equal(get(P, "angular_velocity")[:n], s["omega"]), f"stage {k}: angular velocity")
        C = pd.GetCellData()
        element, idx = get(C, "element"), get(C, "index")
        check(list(element) == [0] * n + [1] * len(intact) + [2] * len(broken) + [3] * walls, f"stage {k}: element order")
        check(np.array_equal(idx[:n], np.arange(n)), f"stage {k}: particle index")
        check(np.array_equal(idx[n:n + len(intact)], intact), f"stage {k}: intact beams")
        check(np.array_equal(idx[n + len(intact):n + nb], broken), f"stage {k}: broken beams")
        # the lines of the intact beams join their two particles
        lines = vtk_to_numpy(pd.GetLines().GetConnectivityArray()).reshape(-1, 2)
        check(np.array_equal(lines[:len(intact), 0], m["bi"][intact]) and np.array_equal(lines[:len(intact), 1], m["bj"][intact]),
              f"stage {k}: beam lines")
        ratio = get(C, "failure_ratio")[n:n + len(intact)]
        N, Q, Mi, Mj = (get(C, a)[n:n + len(intact)] for a in ("N", "Q", "M_i", "M_j"))
        check(np.all(np.isfinite(np.concatenate([N, Q, Mi, Mj]))), f"stage {k}: forces finite")
        # a dynamic beam at 1 breaks in that very force pass; the static solver's weakened lattice
        # may hold beams past 1 at the displacement of the last removal (removed one by one there)
        check(np.all(ratio >= 0) and (static or np.all(ratio < 1)), f"stage {k}: an intact beam at Eq. 7 ratio {ratio.max()}")
        if s["platen"] > 0 and len(intact):
            # past the peak (post_peak) the broken cube's pieces can rest with no beam loaded
            check(post_peak or (np.abs(N).max() > 0 and ratio.max() > 0.01), f"stage {k}: loaded but no beam force")
            loaded = True
        else:
            check(np.abs(N).max() == 0 if len(intact) else True, f"stage {k}: forces at rest")
        # cracks: the beams the loading broke, at cracks.csv's step and mode
        step, mode = get(C, "break_step")[n + len(intact):n + nb], get(C, "break_mode")[n + len(intact):n + nb]
        for b, st, md in zip(broken, step, mode):
            check(crack_step.get(int(b)) == st, f"stage {k}: beam {b} broke at step {crack_step.get(int(b))}, the file says {st}")
            check({1: "tension", 2: "compression"}.get(int(md)) == crack_mode[int(b)], f"stage {k}: beam {b} mode {md}")
        check(set(int(b) for b in broken) == {b for b, st in crack_step.items() if st <= s["step"]}, f"stage {k}: crack set")
        tv = vtk_to_numpy(pd.GetFieldData().GetArray("TimeValue"))
        check(tv[0] == s["time"], f"stage {k}: TimeValue")
    check(loaded, f"{out}: no loaded stage")
    check(len(cracks) > 10, f"{out}: only {len(cracks)} cracks")
    return len(index)


def main():
    exe, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    for static in (False, True):
        c = json.loads(json.dumps(CASE))
        if static:
            c["solver"]["type"] = "static"
        path = os.path.join(work, "c.json")
        json.dump(c, open(path, "w"))
        out = os.path.join(work, "static" if static else "dynamic")
        subprocess.run([exe, path, "--out", out, "--quiet"], check=True)
        stages = check_run(out, static)
        print(f"{'static' if static else 'dynamic'}: {stages} stages read back, every value as in the snapshots")
    # the shipped cube, whose failure stage breaks beams at every stage: the ratio written is the
    # one its check saw, so no intact beam is past 1 (issue 25: written on the positions after the
    # step's motion, stage 6 showed two intact beams at 1.06)
    cube = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "cases", "cube.json")
    out = os.path.join(work, "cube")
    subprocess.run([exe, cube, "--out", out, "--quiet", "--set", "output.vtk=true", "--set", "output.frames=0"], check=True)
    print(f"cube: {check_run(out, False, side_walls=False, post_peak=True)} stages read back, no intact beam past Eq. 7")
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
