#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Every shipped case run by a bp2d binary, and two such sets compared file by file.

A refactor or an exact-tier optimisation must leave every output byte-identical; this is the
check. Fields that cannot repeat (wall times, provenance) are left out of summary.json before
comparing; every other file must be equal byte for byte.

    tools/same_outputs.py run BP2D OUT [--cases 'cases/*.json'] [--threads N] [--no-images]
    tools/same_outputs.py compare OUT_A OUT_B
"""
import argparse, glob, hashlib, json, os, subprocess, sys, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VOLATILE = {"wall_s", "estimated_wall_s", "stage_wall_s", "provenance"}


def run(args):
    cases = sorted(glob.glob(os.path.join(ROOT, args.cases)))
    os.makedirs(args.out, exist_ok=True)
    for case in cases:
        name = os.path.splitext(os.path.basename(case))[0]
        cmd = [args.bp2d, case, "--out", os.path.join(args.out, name), "--overwrite", "--quiet"]
        if args.threads:
            cmd += ["--threads", str(args.threads)]
        if args.no_images:
            cmd += ["--set", "output.frames=0", "--set", "output.video=false"]
        t = time.time()
        rc = subprocess.call(cmd)
        print("%-24s exit %d  %.1f s" % (name, rc, time.time() - t), flush=True)


def digest(path):
    if os.path.basename(path) == "summary.json":
        with open(path) as f:
            s = json.load(f)
        for k in VOLATILE:
            s.pop(k, None)
        return hashlib.sha256(json.dumps(s, sort_keys=True).encode()).hexdigest()
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def files(top):
    out = {}
    for d, _, fs in os.walk(top):
        for f in fs:
            p = os.path.join(d, f)
            out[os.path.relpath(p, top)] = digest(p)
    return out


def compare(args):
    a, b = files(args.a), files(args.b)
    same = sorted(k for k in a if k in b and a[k] == b[k])
    differ = sorted(k for k in a if k in b and a[k] != b[k])
    only_a = sorted(set(a) - set(b))
    only_b = sorted(set(b) - set(a))
    runs = sorted({k.split(os.sep)[0] for k in a})
    print("%d runs, %d files identical, %d differ, %d only in %s, %d only in %s"
          % (len(runs), len(same), len(differ), len(only_a), args.a, len(only_b), args.b))
    for k in differ:
        print("differs:", k)
    for k in only_a:
        print("only in A:", k)
    for k in only_b:
        print("only in B:", k)
    return 0 if not (differ or only_a or only_b) else 1


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="what", required=True)
    r = sub.add_parser("run")
    r.add_argument("bp2d")
    r.add_argument("out")
    r.add_argument("--cases", default="cases/*.json")
    r.add_argument("--threads", type=int, default=0)
    r.add_argument("--no-images", action="store_true")
    c = sub.add_parser("compare")
    c.add_argument("a")
    c.add_argument("b")
    args = p.parse_args()
    sys.exit(run(args) if args.what == "run" else compare(args))


if __name__ == "__main__":
    main()
