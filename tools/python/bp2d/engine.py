# SPDX-License-Identifier: MIT
"""The engine in process: bp2d._core (python/bp2d_module.cpp), found beside this package when
installed (cmake --install), else in $BP2D_CORE_DIR, else in build/python/bp2d of the source tree
this package sits in (tools/python/bp2d). Without it the readers, run() and sweep() still work and
bp2d.Simulation says how to build it."""

import os

from . import __path__ as _package_path

_here = os.path.dirname(os.path.abspath(__file__))
for _d in (os.environ.get("BP2D_CORE_DIR"), os.path.join(_here, "..", "..", "..", "build", "python", "bp2d")):
    if _d and os.path.isdir(_d) and os.path.abspath(_d) not in map(os.path.abspath, _package_path):
        _package_path.append(os.path.abspath(_d))

try:
    from . import _core
except ImportError as e:  # not built, or built for another Python
    _core, _why = None, str(e)

if _core is not None:
    CaseError, OutputError, Simulation = _core.CaseError, _core.OutputError, _core.Simulation
else:
    class CaseError(ValueError):
        """A case bp2d refuses (bp2d._core's, once built)."""

    class OutputError(OSError):
        """An output bp2d could not write (bp2d._core's, once built)."""

    class Simulation:
        """bp2d._core is not built: bp2d.Simulation needs it."""

        def __init__(self, *args, **kwargs):
            raise ImportError("bp2d.Simulation needs bp2d's extension bp2d._core (%s): build it with "
                              "cmake --build build (Debian's pybind11-dev and python3-dev; tools/bootstrap.sh build), "
                              "or set BP2D_CORE_DIR to the folder holding _core*.so" % _why)


def core_available():
    """Whether bp2d._core (bp2d.Simulation) was found."""
    return _core is not None
