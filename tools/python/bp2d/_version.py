# SPDX-License-Identifier: MIT
"""The package's version: bp2d's, written once, in project(bp2d VERSION ...) of the top
CMakeLists.txt. In the source tree it is read from there; cmake --install puts a copy of this
module with the version written in; a pip-installed package has it in its metadata."""

import os
import re


def _version():
    cmakelists = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "CMakeLists.txt")
    try:
        with open(cmakelists) as f:
            m = re.search(r"project\(\s*bp2d\s+VERSION\s+([0-9][0-9.]*)", f.read())
        if m:
            return m.group(1)
    except OSError:
        pass
    try:
        from importlib.metadata import version
        return version("bp2d")
    except Exception:  # not installed by pip either
        return "unknown"


__version__ = _version()
