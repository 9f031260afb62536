#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Runs every command of docs/tutorial.md, in order, as a reader would: its ```sh blocks in bash
(one shell's exports carried to the next block), its ```python blocks in python3, and its
```json file=NAME blocks written to NAME, all in a fresh folder laid out like the source tree (build/,
tools/, cases/ linked to this build's and this checkout's). A non-zero exit fails the test.

    tests/tutorial_test.py docs/tutorial.md          (BP2D_EXE: the build's bp2d; default build/bp2d)
"""
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

FENCE = re.compile(r"^```([a-z]+)([^\n]*)\n(.*?)^```\s*$", re.S | re.M)


def blocks(text):
    for m in FENCE.finditer(text):
        lang, info, body = m.group(1), m.group(2).strip(), m.group(3)
        line = text.count("\n", 0, m.start()) + 1
        if lang in ("sh", "python"):
            yield lang, None, body, line
        elif lang == "json" and info.startswith("file="):
            yield "file", info[len("file="):], body, line


def main():
    doc = os.path.abspath(sys.argv[1])
    source = os.path.dirname(os.path.dirname(doc))
    exe = os.path.abspath(os.environ.get("BP2D_EXE") or os.path.join(source, "build", "bp2d"))
    build = os.path.dirname(exe)
    work = tempfile.mkdtemp(prefix="bp2d_tutorial_")
    for name, target in (("build", build), ("tools", os.path.join(source, "tools")), ("cases", os.path.join(source, "cases"))):
        os.symlink(target, os.path.join(work, name))
    env = {k: v for k, v in os.environ.items() if k not in ("BP2D_EXE", "BP2D_CORE_DIR", "PYTHONPATH")}
    env["MPLBACKEND"] = "Agg"
    # a Debian shell's: python3 is /usr/bin/python3 (numpy and matplotlib from Debian's packages)
    env["PATH"] = "/usr/bin:/bin:" + env.get("PATH", "")
    env_file = os.path.join(work, ".tutorial_env")
    with open(env_file, "w") as f:
        f.write("")
    with open(doc) as f:
        text = f.read()
    ran = 0
    for lang, name, body, line in blocks(text):
        where = "%s:%d" % (os.path.relpath(doc, source), line)
        if lang == "file":
            with open(os.path.join(work, name), "w") as f:
                f.write(body)
            print("== %s: wrote %s" % (where, name), flush=True)
            continue
        print("== %s: %s block" % (where, lang), flush=True)
        if lang == "sh":
            script = "set -euo pipefail\nsource %s\n%s\nexport -p > %s\n" % (shlex.quote(env_file), body, shlex.quote(env_file))
            p = subprocess.run(["bash", "-c", script], cwd=work, env=env)
        else:
            # the environment the shell blocks exported (PATH, PYTHONPATH)
            script = "source %s && exec /usr/bin/python3 -c %s" % (shlex.quote(env_file), shlex.quote(body))
            p = subprocess.run(["bash", "-c", script], cwd=work, env=env)
        if p.returncode != 0:
            print("tutorial_test: %s: the %s block exited %d (outputs kept in %s)" % (where, lang, p.returncode, work))
            return 1
        ran += 1
    if ran < 5:
        print("tutorial_test: only %d blocks ran; the tutorial's commands are in ```sh and ```python blocks" % ran)
        return 1
    print("tutorial_test: %d blocks of %s ran" % (ran, os.path.relpath(doc, source)))
    if not os.environ.get("BP2D_KEEP_TEST_DIRS"):
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
