# SPDX-License-Identifier: MIT
"""Readers of the files a bp2d run and a bp2d sweep write (docs/outputs.md, docs/usage.md "Sweeps")."""

import csv
import functools
import json
import os
import struct

import numpy as np

MODEL_MAGIC = b"BP2DMOD1"
SNAPSHOT_MAGIC = b"BP2DSNP1"
MODEL_FRAME = ["thickness", "left", "right", "bottom", "top", "nominal_width", "nominal_height"]
SNAPSHOT_ARRAYS = ["ux", "uy", "theta", "vx", "vy", "omega"]


# ---- text files ------------------------------------------------------------------------------

def read_rows(path):
    """A CSV file as a list of dicts of strings, one per row (exactly as written)."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _column(values):
    """Strings -> int64 if all are integers, float64 if all are numbers (empty cells NaN), else str."""
    if not values:
        return np.zeros(0)
    try:
        return np.array([int(v) for v in values], dtype=np.int64)
    except ValueError:
        pass
    try:
        return np.array([float(v) if v != "" else np.nan for v in values], dtype=np.float64)
    except ValueError:
        return np.array(values, dtype=str)


def read_csv(path):
    """A CSV file as a dict column -> numpy array, in the file's column order: integers as int64,
    numbers as float64 (an empty cell is NaN), anything else as str."""
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader, [])
        rows = list(reader)
    return {name: _column([r[k] if k < len(r) else "" for r in rows]) for k, name in enumerate(header)}


def read_curve(path):
    """curve.csv: step, time_s, displacement_m, load_N, stress_Pa, broken_beams, kinetic_energy_J."""
    return read_csv(path)


def read_cracks(path):
    """cracks.csv: one row per beam the loading broke (step, ..., x_m, y_m, type, mode, sigma_Pa, strength_Pa)."""
    return read_csv(path)


def read_fractal(path):
    """fractal.csv: displacement_m, load_N, stage, D, r2, n_boxes_min, n_boxes_max, eps_min_m, eps_max_m,
    sizes (the fit range; runs before issue 25 lack the last three). `stage` is a
    str array (the snapshot stages' numbers, and "peak" for the last row)."""
    table = read_csv(path)
    if "stage" in table:
        table["stage"] = table["stage"].astype(str)
    return table


def read_fractal_boxes(path):
    """fractal_boxes.csv: stage, displacement_m, eps_m, boxes (stage as str, as in fractal.csv)."""
    table = read_csv(path)
    if "stage" in table:
        table["stage"] = table["stage"].astype(str)
    return table


def read_snapshot_index(path):
    """snapshots/index.csv: index, step, time_s, displacement_m, load_N, broken_beams, file."""
    table = read_csv(path)
    if "file" in table:
        table["file"] = table["file"].astype(str)
    return table


def read_summary(path):
    """summary.json as a dict."""
    with open(path) as f:
        return json.load(f)


def read_case(path):
    """case.json (the effective case) as a dict."""
    with open(path) as f:
        return json.load(f)


# ---- binary files ----------------------------------------------------------------------------

class _Cursor:
    def __init__(self, data, path):
        self.data, self.path, self.at = data, path, 0

    def take(self, fmt):
        size = struct.calcsize(fmt)
        if self.at + size > len(self.data):
            raise ValueError("%s: cut short at byte %d (docs/outputs.md gives the layout)" % (self.path, self.at))
        values = struct.unpack_from(fmt, self.data, self.at)
        self.at += size
        return values

    def array(self, dtype, n):
        size = np.dtype(dtype).itemsize * n
        if self.at + size > len(self.data):
            raise ValueError("%s: cut short at byte %d (docs/outputs.md gives the layout)" % (self.path, self.at))
        a = np.frombuffer(self.data, dtype, n, self.at)
        self.at += size
        return a


def _open_binary(path, magic):
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != magic:
        raise ValueError("%s: not a bp2d %s file (it starts %r)" % (path, magic.decode(), data[:8]))
    c = _Cursor(data, path)
    c.at = 8
    return c


def read_model(path):
    """model.bin -> dict: np, nb, the frame (thickness, left, right, bottom, top, nominal_width,
    nominal_height [m]), x0, y0, radius [m], particle_type (0 matrix, 1 reinforcing), beam_i,
    beam_j, beam_type (0 matrix, 1 reinforcing, 2 bond), void_x, void_y, void_r [m]."""
    c = _open_binary(path, MODEL_MAGIC)
    n_particles, n_beams = c.take("<II")
    m = dict(zip(MODEL_FRAME, c.take("<7d")))
    m["np"], m["nb"] = n_particles, n_beams
    for key in ("x0", "y0", "radius"):
        m[key] = c.array("<f8", n_particles)
    m["particle_type"] = c.array("u1", n_particles)
    m["beam_i"] = c.array("<i4", n_beams)
    m["beam_j"] = c.array("<i4", n_beams)
    m["beam_type"] = c.array("u1", n_beams)
    (n_voids,) = c.take("<I")
    for key in ("void_x", "void_y", "void_r"):
        m[key] = c.array("<f8", n_voids)
    return m


def read_snapshot(path):
    """snapshots/snap_NNNN.bin -> dict: step, time [s], displacement (the platen's) [m], load [N],
    np, nb, ux, uy [m], theta [rad], vx, vy [m/s], omega [rad/s], beam_status (0 intact, 1 broken
    in tension, 2 in compression, 3 pre-broken)."""
    c = _open_binary(path, SNAPSHOT_MAGIC)
    (step,) = c.take("<q")
    time, displacement, load = c.take("<3d")
    n_particles, n_beams = c.take("<II")
    s = dict(step=step, time=time, displacement=displacement, load=load, np=n_particles, nb=n_beams)
    for key in SNAPSHOT_ARRAYS:
        s[key] = c.array("<f8", n_particles)
    s["beam_status"] = c.array("u1", n_beams)
    return s


# ---- one run ---------------------------------------------------------------------------------

class Run:
    """One run folder; every file read when first asked for."""

    def __init__(self, folder):
        if not os.path.isfile(os.path.join(folder, "summary.json")):
            raise FileNotFoundError("%s: no summary.json; give a bp2d run folder (--out of bp2d)" % folder)
        self.dir = folder

    def path(self, name):
        return os.path.join(self.dir, name)

    @functools.cached_property
    def summary(self):
        return read_summary(self.path("summary.json"))

    @functools.cached_property
    def case(self):
        return read_case(self.path("case.json"))

    @functools.cached_property
    def curve(self):
        return read_curve(self.path("curve.csv"))

    @functools.cached_property
    def cracks(self):
        return read_cracks(self.path("cracks.csv"))

    @functools.cached_property
    def fractal(self):
        return read_fractal(self.path("fractal.csv"))

    @functools.cached_property
    def fractal_boxes(self):
        return read_fractal_boxes(self.path("fractal_boxes.csv"))

    @functools.cached_property
    def model(self):
        return read_model(self.path("model.bin"))

    @functools.cached_property
    def snapshots(self):
        """The snapshot index (snapshots/index.csv) as columns."""
        return read_snapshot_index(self.path(os.path.join("snapshots", "index.csv")))

    def snapshot(self, k):
        """The k-th snapshot listed in snapshots/index.csv (negative from the end: -1 the last)."""
        files = self.snapshots["file"]
        if not -len(files) <= k < len(files):
            raise IndexError("%s has %d snapshots; no snapshot %d" % (self.dir, len(files), k))
        return read_snapshot(self.path(str(files[k])))

    @property
    def status(self):
        return self.summary.get("status")

    def __repr__(self):
        return "bp2d.Run(%r, status=%r)" % (self.dir, self.status)


def read_run(folder):
    """One run's folder -> Run (.summary .case .curve .cracks .fractal .fractal_boxes .model
    .snapshots .snapshot(k))."""
    return Run(folder)


# ---- a sweep ---------------------------------------------------------------------------------

class SweepResult:
    """A bp2d sweep folder: .table (sweep.csv as columns), .params (the parameter columns),
    .folders, .plots (the sweep file's), .run(i) (member i's Run)."""

    def __init__(self, folder):
        record_path = os.path.join(folder, "sweep.json")
        if not os.path.isfile(record_path):
            raise FileNotFoundError("%s: no sweep.json; give the --out folder of bp2d sweep" % folder)
        with open(record_path) as f:
            record = json.load(f)
        self.dir = folder
        self.name = record["name"]
        self.params = list(record["columns"])
        self.plots = record.get("plots", [])
        self.folders = [m["folder"] for m in record["members"]]
        csv_path = os.path.join(folder, "sweep.csv")
        if not os.path.isfile(csv_path):
            raise FileNotFoundError("%s: no sweep.csv yet; run bp2d sweep --collect %s" % (folder, folder))
        self.table = read_csv(csv_path)
        for key in ("folder", "status"):
            self.table[key] = self.table[key].astype(str)
        # folder names are zero-padded numbers: kept as written
        self.table["folder"] = np.array(read_column_text(csv_path, "folder"), dtype=str)

    def completed(self):
        """A mask of the members that completed."""
        return self.table["status"] == "completed"

    def run(self, i):
        return Run(os.path.join(self.dir, self.folders[i]))

    def __len__(self):
        return len(self.folders)

    def __repr__(self):
        return "bp2d.SweepResult(%r, %d members, %d completed)" % (self.dir, len(self), int(self.completed().sum()))


def read_column_text(path, column):
    return [r[column] for r in read_rows(path)]


def read_sweep(folder):
    """A bp2d sweep folder (after bp2d sweep or --collect) -> SweepResult."""
    return SweepResult(folder)
