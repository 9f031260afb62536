# SPDX-License-Identifier: MIT
"""bp2d's outputs in Python: readers of every file of docs/outputs.md into numpy arrays and dicts,
and the command line (one run, a sweep) wrapped for notebooks.

    import bp2d
    r = bp2d.read_run("out/cube")          # one run folder
    r.summary["peak_stress_Pa"], r.curve["load_N"], r.snapshot(-1)["ux"]
    s = bp2d.read_sweep("out/fractal_band")  # a bp2d sweep folder: s.table, s.run(3)
    bp2d.run("cases/cube.json", "out/c2", seed=2, **{"loading.platen_friction": 0.1})

and the engine in process (bp2d._core, built by CMake with the rest; python/bp2d_module.cpp):

    sim = bp2d.Simulation("cases/cube.json", seed=2)   # or a dict of the case's keys
    sim.step(100); sim.positions, sim.load, sim.broken_beams
    sim.add_callback(50, lambda s: print(s.step_count, s.load))
    bp2d.Simulation("cases/cube.json").run(out="out/cube_py")  # the folder `bp2d CASE --out` writes
"""

from .readers import (Run, SweepResult, read_case, read_cracks, read_csv, read_curve, read_fractal,
                      read_fractal_boxes, read_model, read_rows, read_run, read_snapshot, read_snapshot_index,
                      read_summary, read_sweep)
from .commands import RunError, bp2d_executable, collect, run, sweep
from .report import median_range
from . import plot
from .engine import CaseError, OutputError, Simulation, core_available

__all__ = ["Run", "SweepResult", "RunError", "bp2d_executable", "collect", "read_case", "read_cracks", "read_csv",
           "read_curve", "read_fractal", "read_fractal_boxes", "read_model", "read_rows", "read_run",
           "read_snapshot", "read_snapshot_index", "read_summary", "read_sweep", "run", "sweep", "median_range",
           "CaseError", "OutputError", "Simulation", "core_available"]
from ._version import __version__  # project(bp2d VERSION ...) in CMakeLists.txt
