# SPDX-License-Identifier: MIT
"""Plots of a sweep's outputs against its parameters, with the spread over the seeds: a band
(mean, mean +- one standard deviation, min-max) or box plots, one per value of the parameter."""

import os
import re

import numpy as np

from .readers import read_sweep


def _pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _numeric(a):
    return np.issubdtype(np.asarray(a).dtype, np.number)


# sweep.csv's columns as axis labels: (name, unit, factor from the SI value to the unit)
LABELS = {
    "failure_peak_stress_Pa": ("Failure peak stress", "MPa", 1e-6),
    "failure_peak_load_N": ("Failure peak load", "kN", 1e-3),
    "displacement_at_failure_peak_m": ("Displacement at the failure peak", "mm", 1e3),
    "peak_stress_Pa": ("Largest stress", "MPa", 1e-6),
    "peak_load_N": ("Largest load", "kN", 1e-3),
    "displacement_at_peak_m": ("Displacement at the largest load", "mm", 1e3),
    "young_modulus_Pa": ("Initial modulus E0", "GPa", 1e-9),
    "final_displacement_m": ("Final platen displacement", "mm", 1e3),
    "broken_beams": ("Broken beams", "", 1),
    "steps": ("Steps", "", 1),
    "wall_s": ("Wall time", "s", 1),
    "fractal_dimension_at_peak": ("Fractal dimension D at the failure peak", "", 1),
    "fractal_dimension_final": ("Fractal dimension D at the end", "", 1),
    "b_value": ("b-value (Aki, moment magnitude)", "", 1),
    "events": ("Acoustic-emission events", "", 1),
    "energy_residual": ("Energy residual (of the work)", "", 1),
    "seed": ("Seed", "", 1),
    "specimen.width": ("Specimen width", "mm", 1e3),
    "specimen.height": ("Specimen height", "mm", 1e3),
    "specimen.thickness": ("Specimen thickness", "mm", 1e3),
    "specimen.particle_diameter": ("Particle diameter", "mm", 1e3),
    "loading.platen_friction": ("Platen friction coefficient", "", 1),
    "loading.max_displacement": ("Maximum platen displacement", "mm", 1e3),
    "loading.velocity": ("Platen velocity", "m/s", 1),
    "contact.friction_angle_deg": ("Particle friction angle", "deg", 1),
    "defects.voids.count": ("Voids", "", 1),
    "defects.voids.radius": ("Void radius", "mm", 1e3),
    "mesostructure.aggregates.area_fraction": ("Aggregate area fraction", "", 1),
}
# by the SI suffix of a key not in LABELS
_SUFFIXES = (("_Pa", "MPa", 1e-6), ("_N", "kN", 1e-3), ("_m", "mm", 1e3), ("_J", "J", 1), ("_s", "s", 1))


def label(key):
    """(axis label with its unit, factor from the SI value) of a sweep.csv column: "Failure peak
    stress [MPa]", 1e-6 for failure_peak_stress_Pa; a key it does not know by its SI suffix (and a
    material's modulus or strength by its name), else the key itself."""
    if key in LABELS:
        name, unit, f = LABELS[key]
    else:
        leaf = key.rsplit(".", 1)[-1]
        name, unit, f = key, "", 1
        if key.startswith("materials.") and leaf in ("E", "G"):
            unit, f = "GPa", 1e-9
        elif key.startswith("materials.") and leaf.endswith("_strength"):
            unit, f = "MPa", 1e-6
        else:
            for suffix, u, factor in _SUFFIXES:
                if key.endswith(suffix):
                    name, unit, f = key[: -len(suffix)], u, factor
                    break
        name = name.replace("_", " ")
    return ("%s [%s]" % (name, unit) if unit else name), f


def groups(sweep, x, y, by=None):
    """The completed members as {group: [(x value, [y over the seeds]), ...]}, x sorted."""
    t = sweep.table
    for column in [x, y] + ([by] if by else []):
        if column not in t:
            raise KeyError("%s: no column %r in sweep.csv (columns: %s)" % (sweep.dir, column, ", ".join(t)))
    done = sweep.completed() & np.isfinite(np.asarray(t[y], dtype=float))
    out = {}
    keys = t[by][done] if by else np.array([""] * int(done.sum()))
    for g in dict.fromkeys(keys.tolist()):
        sel = done.copy()
        if by:
            sel &= t[by] == g
        xs, ys = t[x][sel], np.asarray(t[y][sel], dtype=float)
        values = sorted(set(xs.tolist()))
        out[g] = [(v, ys[xs == v]) for v in values]
    return out


def _figure_class():
    from matplotlib.figure import Figure

    class PlotFigure(Figure):
        """A matplotlib Figure that also names the PNG it was saved to (.path; os.fspath(fig))."""
        path = None

        def __fspath__(self):
            return self.path

    return PlotFigure


def plot(sweep, x, y, kind="band", by=None, path=None, logx=False, logy=False, title=None):
    """Draws y against x over the completed members of a sweep (a SweepResult or its folder),
    saves it (default DIR/plots/<y>-vs-<x>.png) and returns the matplotlib Figure, its .path the
    PNG's (the figure is also a path: os.path.getsize(fig)). Axes are labelled with names and
    units (label()), values scaled to them (MPa, kN, mm), without an offset."""
    if isinstance(sweep, str):
        sweep = read_sweep(sweep)
    if kind not in ("band", "box"):
        raise ValueError("kind is 'band' or 'box', not %r" % kind)
    plt = _pyplot()
    data = groups(sweep, x, y, by)
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=110, FigureClass=_figure_class())
    categorical = not _numeric(sweep.table[x])
    xlabel, fx = label(x)
    ylabel, fy = label(y)
    fx = 1 if categorical else fx
    bylabel, fb = label(by) if by else ("", 1)
    labels = sorted({v for series in data.values() for v, _ in series}) if categorical else None
    for k, (g, series) in enumerate(data.items()):
        if not series:
            continue
        xs = np.array([labels.index(v) if categorical else float(v) * fx for v, _ in series])
        series = [(v, np.asarray(s, dtype=float) * fy) for v, s in series]
        colour = "C%d" % k
        gv = "%g" % (g * fb) if by and isinstance(g, (int, float, np.number)) and not isinstance(g, bool) else g
        name = "%s = %s" % (bylabel, gv) if by else None
        if kind == "band":
            mean = np.array([s.mean() for _, s in series])
            std = np.array([s.std(ddof=1) if len(s) > 1 else 0.0 for _, s in series])
            lo = np.array([s.min() for _, s in series])
            hi = np.array([s.max() for _, s in series])
            ax.fill_between(xs, lo, hi, color=colour, alpha=0.12, lw=0)
            ax.fill_between(xs, mean - std, mean + std, color=colour, alpha=0.3, lw=0)
            ax.plot(xs, mean, "-o", color=colour, ms=3, label=name)
            for xv, (_, s) in zip(xs, series):
                ax.plot(np.full(len(s), xv), s, ".", color=colour, ms=2, alpha=0.6)
        else:
            width = 0.6 if categorical or len(xs) < 2 else 0.6 * np.min(np.diff(xs)) / max(1, len(data))
            offset = (k - (len(data) - 1) / 2) * width if len(data) > 1 else 0
            bp = ax.boxplot([s for _, s in series], positions=xs + offset, widths=width, manage_ticks=False,
                            patch_artist=True)
            for box in bp["boxes"]:
                box.set(facecolor=colour, alpha=0.4)
            if name:
                ax.plot([], [], "s", color=colour, alpha=0.4, label=name)
    if categorical:
        ax.set_xticks(range(len(labels)))
        ax.set_xticklabels([os.path.basename(str(v)) for v in labels])
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    for axis, log in ((ax.xaxis, logx or categorical), (ax.yaxis, logy)):
        if not log:
            axis.get_major_formatter().set_useOffset(False)
    n = int(sweep.completed().sum())
    ax.set_title(title or "%s: %s against %s (%d of %d members completed)"
                 % (sweep.name, ylabel.split(" [")[0], xlabel.split(" [")[0].lower() if x not in ("seed",) else x,
                    n, len(sweep)), fontsize=9)
    if by:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    if path is None:
        os.makedirs(os.path.join(sweep.dir, "plots"), exist_ok=True)
        stem = "%s-vs-%s%s" % (y, x, "-by-" + by if by else "")
        path = os.path.join(sweep.dir, "plots", re.sub(r"[^A-Za-z0-9_.-]+", "_", stem) + ".png")
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)  # out of pyplot's keeping; the Figure itself stays whole
    fig.path = path
    return fig


def plot_all(folder):
    """Every plot the sweep file asks for ("plots"); returns their paths."""
    sweep = read_sweep(folder)
    paths = []
    for p in sweep.plots:
        paths.append(os.fspath(plot(sweep, p["x"], p["y"], kind=p.get("kind", "band"), by=p.get("by"),
                          logx=p.get("logx", False), logy=p.get("logy", False), title=p.get("title"))))
    return paths
