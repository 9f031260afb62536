# SPDX-License-Identifier: MIT
"""python3 -m bp2d plot DIR [--x X --y Y [--kind band|box] [--by COLUMN]]
python3 -m bp2d summary RUN_DIR"""

import argparse
import json
import sys

from .plot import plot, plot_all
from .readers import read_run, read_sweep


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python3 -m bp2d", description="bp2d outputs from the command line")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("plot", help="plots of a sweep folder (its sweep file's \"plots\", or --x/--y)")
    p.add_argument("dir")
    p.add_argument("--x")
    p.add_argument("--y")
    p.add_argument("--kind", default="band", choices=["band", "box"])
    p.add_argument("--by")
    s = sub.add_parser("summary", help="a run's summary.json")
    s.add_argument("dir")
    a = ap.parse_args(argv)
    try:
        if a.command == "plot":
            if bool(a.x) != bool(a.y):
                ap.error("give both --x and --y, or neither (the sweep file's plots)")
            paths = [plot(read_sweep(a.dir), a.x, a.y, kind=a.kind, by=a.by).path] if a.x else plot_all(a.dir)
            for path in paths:
                print(path)
        else:
            json.dump(read_run(a.dir).summary, sys.stdout, indent=2)
            print()
    except (FileNotFoundError, KeyError, ValueError) as e:
        print("python3 -m bp2d: error: %s" % e, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
