# SPDX-License-Identifier: MIT
"""Numbers as the docs print them (tools/studies/sweep_report.py, tools/studies/rilem.py)."""

import numpy as np


def median_range(a, fmt="%.2f"):
    """'median (min–max)' of the finite values of a, each in fmt; '-' when there are none."""
    a = np.asarray(a, dtype=float)
    a = a[np.isfinite(a)]
    if len(a) == 0:
        return "-"
    return (fmt + " (" + fmt + "–" + fmt + ")") % (np.median(a), a.min(), a.max())
