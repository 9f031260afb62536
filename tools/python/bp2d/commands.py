# SPDX-License-Identifier: MIT
"""The bp2d command line from Python: one run, a sweep, a collection."""

import json
import os
import shutil
import subprocess

from .readers import read_run, read_sweep


class RunError(RuntimeError):
    """bp2d exited with an error; .code is its exit code (1 failed, 2 bad input, 3 interrupted),
    .stderr what it said."""

    def __init__(self, args, code, stderr):
        super().__init__("%s: exit %d: %s" % (" ".join(args[:2]), code, stderr.strip().splitlines()[-1:] or ""))
        self.code, self.stderr = code, stderr


def bp2d_executable(exe=None):
    """The bp2d binary: `exe`, else $BP2D_EXE, else build/bp2d of the source tree this package
    sits in (tools/python/bp2d), else the bin/bp2d that cmake --install put beside it
    (<prefix>/lib/python3.X/dist-packages/bp2d), else bp2d on the PATH."""
    here = os.path.dirname(os.path.abspath(__file__))
    candidates = [exe, os.environ.get("BP2D_EXE"), os.path.join(here, "..", "..", "..", "build", "bp2d"),
                  os.path.join(here, "..", "..", "..", "..", "bin", "bp2d"), shutil.which("bp2d")]
    for c in candidates:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return os.path.abspath(c)
    raise FileNotFoundError("no bp2d binary: build it (tools/bootstrap.sh build), put it on the PATH or set BP2D_EXE")


def _override(key, value):
    """--set key=value, the value written as JSON (True -> true, 0.1 -> 0.1, "local" -> "local")."""
    return "%s=%s" % (key.replace("__", "."), json.dumps(value))


def _call(args, check):
    p = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if check and p.returncode != 0:
        raise RunError(args, p.returncode, p.stderr)
    return p


def run(case, out, overwrite=True, exe=None, check=True, sets=(), extra=(), **overrides):
    """Runs bp2d on a case file into `out` and returns its Run. Overrides are case keys:
    run("cases/cube.json", "out/c", seed=2, loading__platen_friction=0.1) or
    run(..., **{"loading.platen_friction": 0.1}); sets: "key=value" strings given to --set as
    written (bp2d parses the value: JSON, else a string); extra: more command line arguments,
    e.g. ["--force"]. With check, a run that does not complete raises RunError (its outputs are
    kept; a refused case, .code 2, has none)."""
    args = [bp2d_executable(exe), str(case), "--out", str(out), "--quiet"]
    if overwrite:
        args.append("--overwrite")
    for key, value in overrides.items():
        args += ["--set", _override(key, value)]
    for s in sets:
        args += ["--set", s]
    args += list(extra)
    _call(args, check)
    return read_run(str(out))


def sweep(sweep_file, out, jobs=None, slurm=False, wait=False, exe=None, check=True, extra=()):
    """Runs (or with slurm=True submits) `bp2d sweep` and returns the SweepResult (collected).
    jobs: -j; extra: more command line arguments, e.g. ["--partition", "short"]."""
    exe = bp2d_executable(exe)
    args = [exe, "sweep", str(sweep_file), "--out", str(out), "--quiet"]
    if jobs:
        args += ["-j", str(jobs)]
    if slurm:
        args.append("--slurm")
    if wait:
        args.append("--wait")
    args += list(extra)
    _call(args, check)
    return read_sweep(str(out))


def collect(out, exe=None):
    """`bp2d sweep --collect out` -> SweepResult of whichever members have finished."""
    _call([bp2d_executable(exe), "sweep", "--collect", str(out), "--quiet"], True)
    return read_sweep(str(out))
