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


def plot(sweep, x, y, kind="band", by=None, path=None, logx=False, logy=False, title=None):
    """Draws y against x over the completed members of a sweep (a SweepResult or its folder) and
    returns the image's path (default DIR/plots/<y>-vs-<x>.png)."""
    if isinstance(sweep, str):
        sweep = read_sweep(sweep)
    if kind not in ("band", "box"):
        raise ValueError("kind is 'band' or 'box', not %r" % kind)
    plt = _pyplot()
    data = groups(sweep, x, y, by)
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=110)
    categorical = not _numeric(sweep.table[x])
    labels = sorted({v for series in data.values() for v, _ in series}) if categorical else None
    for k, (g, series) in enumerate(data.items()):
        if not series:
            continue
        xs = np.array([labels.index(v) if categorical else float(v) for v, _ in series])
        colour = "C%d" % k
        name = "%s=%s" % (by, g) if by else None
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
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    n = int(sweep.completed().sum())
    ax.set_title(title or "%s: %s against %s (%d of %d members completed)" % (sweep.name, y, x, n, len(sweep)),
                 fontsize=9)
    if by:
        ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    if path is None:
        os.makedirs(os.path.join(sweep.dir, "plots"), exist_ok=True)
        stem = "%s-vs-%s%s" % (y, x, "-by-" + by if by else "")
        path = os.path.join(sweep.dir, "plots", re.sub(r"[^A-Za-z0-9_.-]+", "_", stem) + ".png")
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    return path


def plot_all(folder):
    """Every plot the sweep file asks for ("plots"); returns their paths."""
    sweep = read_sweep(folder)
    paths = []
    for p in sweep.plots:
        paths.append(plot(sweep, p["x"], p["y"], kind=p.get("kind", "band"), by=p.get("by"),
                          logx=p.get("logx", False), logy=p.get("logy", False), title=p.get("title")))
    return paths
