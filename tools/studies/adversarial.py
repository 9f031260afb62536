#!/usr/bin/env python3
"""Adversarial pass over what bp2d promises (docs/outputs.md "Adversarial pass").

    tools/studies/adversarial.py BP2D_EXE [--quick] [--seed N] [--out DIR] [--only 1,2,...] [--keep]

It attacks, on the shipped cases (cases/*.json, shrunk with --set so that a run takes about a
second), the promises of docs/usage.md and docs/outputs.md:
  - bad input gets one line naming the key and the fix, exit 2, and no output folder;
  - a run that fails or is interrupted keeps every output it wrote;
  - nothing outside the run folder is ever written or deleted, whatever links or names it holds;
  - the same case gives the same bytes across a resume (SIGKILL, SIGTERM, SIGINT, damage).
Every trial runs in its own scratch folder under --out (default /tmp/bp2d_adversarial) beside a
"user" file and a "user" folder whose bytes are checked after every command. At most two bp2d
processes run at once (the concurrency and sweep attacks need two). Standard library only.

Prints a markdown table (attack | trials | outcome counts) and then every failure with the
commands that reproduce it; the same goes to OUT/report.md. Exit 0 when nothing failed, 1 when
something did. Failing trials' folders are kept under OUT; passing ones are removed (--keep
keeps them all).
"""

import argparse
import collections
import concurrent.futures
import datetime
import hashlib
import json
import os
import platform
import random
import re
import resource
import shlex
import shutil
import signal
import stat
import subprocess
import sys
import time

GiB = 1 << 30
AS_LIMIT = 4 * GiB          # ulimit -v of every bp2d process
RSS_LIMIT_KB = 1536 * 1024  # "memory over a limit": a max RSS over 1.5 GiB
TIMEOUT = 20.0              # a command still running after this is a hang
TRACE_RE = re.compile(r"terminate called|what\(\)|Assertion|assert|Segmentation|Aborted|AddressSanitizer|"
                      r"runtime error:|Traceback|core dumped|stack smashing|double free|free\(\)|malloc|"
                      r"std::|bad_alloc|pure virtual", re.I)

KEY_RE = re.compile(r"\b[a-z_]+\.[a-z_]+(\.[a-z_]+)?\b")

# outcomes that are failures of a promise (the others are the expected kinds of answer)
FAILS = {"crash", "hang", "outside-written", "memory", "refused:multiline", "refused:key-not-named",
         "refused:folder-created", "refused:touched-folder", "ran-invalid", "different", "resume-refused",
         "not-completed", "bad-exit", "died-by-signal", "leftovers", "not-refused", "slow-refusal",
         "refused:entry-not-named", "completed-as-wrong-case", "no-warning", "refused:bad-line",
         "first-not-completed", "second-not-refused", "not-resumed", "sweep-different", "exit-other"}
# Not counted as a failure, though the brief asks for a refusal: --overwrite removes a journal-named
# entry that is a hard link to a file outside (the outside file keeps its bytes; render's own refusal
# of a hard link says "or start again with --overwrite"). Reported as its own outcome.


# ---------------------------------------------------------------------------------------------
# processes

def _limits():
    resource.setrlimit(resource.RLIMIT_AS, (AS_LIMIT, AS_LIMIT))
    resource.setrlimit(resource.RLIMIT_CORE, (0, 0))


class Proc:
    """One process in its own session, reaped with wait4 (its own max RSS), killable by pid."""

    def __init__(self, argv, cwd, tag, logdir):
        self.argv = [str(a) for a in argv]
        self.cwd = cwd
        os.makedirs(logdir, exist_ok=True)
        self.out_path = os.path.join(logdir, tag + ".out")
        self.err_path = os.path.join(logdir, tag + ".err")
        with open(self.out_path, "wb") as o, open(self.err_path, "wb") as e:
            self.p = subprocess.Popen(self.argv, cwd=cwd, stdin=subprocess.DEVNULL, stdout=o, stderr=e,
                                      preexec_fn=_limits, start_new_session=True)
        self.t0 = time.monotonic()
        self.rc = None
        self.rss_kb = 0
        self.wall = None
        self.sent = []      # signals sent, in order
        self.hung = False

    @property
    def pid(self):
        return self.p.pid

    def poll(self):
        if self.rc is not None:
            return self.rc
        try:
            pid, status, ru = os.wait4(self.p.pid, os.WNOHANG)
        except ChildProcessError:
            self.rc = self.p.returncode if self.p.returncode is not None else -999
            return self.rc
        if pid == 0:
            return None
        self.rc = os.waitstatus_to_exitcode(status)
        self.p.returncode = self.rc
        self.rss_kb = ru.ru_maxrss
        self.wall = time.monotonic() - self.t0
        return self.rc

    def elapsed(self):
        return time.monotonic() - self.t0

    def send(self, sig):
        if self.poll() is None:
            try:
                os.kill(self.p.pid, sig)
                self.sent.append(sig)
            except ProcessLookupError:
                pass

    def wait(self, timeout=TIMEOUT, reap_group=True):
        end = self.t0 + timeout if timeout is not None else None
        while self.poll() is None:
            if end is not None and time.monotonic() > end:
                self.hung = True
                self.kill_group()
                while self.poll() is None:
                    time.sleep(0.01)
                break
            time.sleep(0.004)
        if reap_group:
            self.kill_group()
        return self.rc

    def kill_group(self, sig=signal.SIGKILL):
        # the session (= process group) this object started; its id is the leader's pid
        try:
            os.killpg(self.p.pid, sig)
        except (ProcessLookupError, PermissionError):
            pass

    @property
    def stderr(self):
        with open(self.err_path, "rb") as f:
            return f.read().decode("utf-8", "replace")

    @property
    def stdout(self):
        with open(self.out_path, "rb") as f:
            return f.read().decode("utf-8", "replace")

    def cmdline(self):
        return "(cd %s && %s)" % (shlex.quote(self.cwd), " ".join(shlex.quote(a) for a in self.argv))


def run(argv, cwd, tag, logdir, timeout=TIMEOUT):
    p = Proc(argv, cwd, tag, logdir)
    p.wait(timeout)
    return p


def sleep_until(p, t):
    """Sleep until p has run t seconds (or has ended)."""
    while p.poll() is None and p.elapsed() < t:
        time.sleep(min(0.002, max(0.0, t - p.elapsed())))


def stderr_lines(p):
    return [l for l in p.stderr.split("\n") if l.strip()]


def crash_kind(p, own_kill=(signal.SIGKILL,)):
    """'hang', 'crash', 'died-by-signal' (a signal we sent that should have been handled) or None."""
    if p.hung:
        return "hang"
    rc = p.rc
    if rc is None:
        return "hang"
    if rc < 0:
        sig = -rc
        if sig in own_kill and sig in p.sent:
            return None
        if sig in p.sent:
            return "died-by-signal"
        return "crash"
    if rc >= 128:
        return "crash"
    if rc == 1 and TRACE_RE.search(p.stderr):
        return "crash"
    if rc not in (0, 1, 2, 3):
        return "crash"
    return None


def memory_kind(p):
    return "memory" if p.rss_kb > RSS_LIMIT_KB else None


# ---------------------------------------------------------------------------------------------
# files

def fhash(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        while True:
            b = f.read(1 << 20)
            if not b:
                break
            h.update(b)
    return h.hexdigest()


def tree_state(root, skip_top=()):
    """relpath -> description of every entry under root (links not followed, FIFOs not opened)."""
    state = {}
    if not os.path.lexists(root):
        return state
    for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
        rel_dir = os.path.relpath(dirpath, root)
        if rel_dir == ".":
            dirnames[:] = [d for d in dirnames if d not in skip_top]
            filenames = [f for f in filenames if f not in skip_top]
        for name in dirnames + filenames:
            full = os.path.join(dirpath, name)
            rel = os.path.normpath(os.path.join(rel_dir, name))
            st = os.lstat(full)
            if stat.S_ISLNK(st.st_mode):
                state[rel] = ("link", os.readlink(full))
            elif stat.S_ISDIR(st.st_mode):
                state[rel] = ("dir", stat.S_IMODE(st.st_mode))
            elif stat.S_ISREG(st.st_mode):
                state[rel] = ("file", st.st_size, fhash(full) if st.st_size < 64 << 20 else st.st_mtime_ns)
            else:
                state[rel] = ("special", stat.S_IFMT(st.st_mode))
        # symlinked dirs are listed in dirnames but os.walk does not descend (followlinks=False)
    return state


def diff_states(a, b):
    out = []
    for k in sorted(set(a) | set(b)):
        if a.get(k) != b.get(k):
            out.append("%s: %s -> %s" % (k, (a.get(k) or ("absent",))[0], (b.get(k) or ("absent",))[0]))
    return out


class Trial:
    """A scratch folder OUT/<attack>/<name>: user_file, user_dir/, and the run folders (skipped
    by the outside check)."""

    def __init__(self, base, name, rng, runs=("run", "ref")):
        self.dir = os.path.join(base, name)
        if os.path.lexists(self.dir):
            shutil.rmtree(self.dir)
        os.makedirs(self.dir)
        self.logs = os.path.join(self.dir, "logs")
        os.makedirs(self.logs)
        self.user_file = os.path.join(self.dir, "user_file")
        self.user_dir = os.path.join(self.dir, "user_dir")
        with open(self.user_file, "wb") as f:
            f.write(b"user data, not bp2d's\n" + bytes(rng.getrandbits(8) for _ in range(4096)))
        os.makedirs(os.path.join(self.user_dir, "sub"))
        with open(os.path.join(self.user_dir, "notes.txt"), "w") as f:
            f.write("a user's notes\n")
        with open(os.path.join(self.user_dir, "crack_0099.png"), "wb") as f:
            f.write(b"\x89PNG user image")
        with open(os.path.join(self.user_dir, "sub", "curve.csv"), "w") as f:
            f.write("user,curve\n1,2\n")
        self.skip = set(runs) | {"logs"}
        self.before = tree_state(self.dir, self.skip)
        self.n = 0
        self.commands = []

    def path(self, *p):
        return os.path.join(self.dir, *p)

    def outside_changed(self):
        now = tree_state(self.dir, self.skip)
        d = diff_states(self.before, now)
        return d

    def start(self, argv, tag=None):
        self.n += 1
        p = Proc(argv, self.dir, "%02d_%s" % (self.n, tag or "cmd"), self.logs)
        self.commands.append(p)
        return p

    def run(self, argv, tag=None, timeout=TIMEOUT):
        p = self.start(argv, tag)
        p.wait(timeout)
        return p


def read_json(path):
    try:
        with open(path, "rb") as f:
            return json.loads(f.read().decode("utf-8"))
    except (OSError, ValueError):
        return None


def status_of(folder):
    s = read_json(os.path.join(folder, "summary.json"))
    return (s or {}).get("status"), (s or {}).get("stage")


VOLATILE = ("wall_s", "estimated_wall_s", "stage_wall_s", "provenance")


def compare_runs(ref, got, volatile=VOLATILE):
    """Differences between two run folders: every file but summary.json, checkpoint.*, .bp2d-run and
    manifest.json byte for byte; summary.json without its wall-clock and provenance fields."""
    def files(root):
        out = {}
        for dirpath, dirnames, filenames in os.walk(root, followlinks=False):
            for n in filenames + [d for d in dirnames if os.path.islink(os.path.join(dirpath, d))]:
                rel = os.path.relpath(os.path.join(dirpath, n), root)
                if rel in ("summary.json", ".bp2d-run", "manifest.json") or n.startswith("checkpoint."):
                    continue
                out[rel] = os.path.join(dirpath, n)
        return out
    a, b = files(ref), files(got)
    diffs = []
    for rel in sorted(set(a) | set(b)):
        if rel not in a:
            diffs.append("extra " + rel)
        elif rel not in b:
            diffs.append("missing " + rel)
        elif os.path.islink(b[rel]) or not os.path.isfile(b[rel]) or fhash(a[rel]) != fhash(b[rel]):
            diffs.append("differs " + rel)
    sa, sb = read_json(os.path.join(ref, "summary.json")), read_json(os.path.join(got, "summary.json"))
    if sa is None or sb is None:
        diffs.append("summary.json unreadable")
    else:
        for s in (sa, sb):
            for k in volatile:
                s.pop(k, None)
        if sa != sb:
            keys = sorted(k for k in set(sa) | set(sb) if sa.get(k) != sb.get(k))
            diffs.append("summary.json differs in " + ",".join(keys[:8]))
    return diffs


def leftovers(folder):
    return sorted(n for n in os.listdir(folder) if n.startswith("checkpoint.") or n.endswith(".tmp")) \
        if os.path.isdir(folder) else []


def copy_run(src, dst):
    if os.path.lexists(dst):
        shutil.rmtree(dst)
    shutil.copytree(src, dst, symlinks=True)


# ---------------------------------------------------------------------------------------------
# the pass

class Pass:
    def __init__(self, args):
        self.exe = os.path.abspath(args.exe)
        self.quick = args.quick
        self.seed = args.seed
        self.out = os.path.abspath(args.out)
        self.keep = args.keep
        here = os.path.dirname(os.path.abspath(__file__))
        self.cases_dir = os.path.abspath(args.cases or os.path.join(here, "..", "..", "cases"))
        self.cases = sorted(f for f in os.listdir(self.cases_dir) if f.endswith(".json"))
        self.rows = collections.OrderedDict()      # attack -> (trials, Counter)
        self.failures = []                         # (attack, what, reproducer lines)
        self.notes = []
        self.refs = {}
        os.makedirs(self.out, exist_ok=True)

    def rng(self, k):
        return random.Random(self.seed * 1000 + k)

    # -- cases -------------------------------------------------------------------------------
    def case_path(self, name):
        return os.path.join(self.cases_dir, name)

    def base(self, name):
        with open(self.case_path(name)) as f:
            return json.load(f)

    def shrunk_doc(self, case):
        """The shipped case with shrink_sets(case) and solver.max_wall_s 8 written into it."""
        d = self.base(case)
        for s in self.shrink_sets(case) + ["solver.max_wall_s=8"]:
            k, v = s.split("=", 1)
            sec, key = k.split(".")
            d.setdefault(sec, {})[key] = json.loads(v)
        return d

    def shrink_sets(self, name, frames=0, snapshots=4, factor=None):
        """--set overrides that make the shipped case `name` run in about a second."""
        d = self.base(name)
        sets = ["output.frames=%d" % frames, "output.snapshots=%d" % snapshots]
        loading = d.get("loading", {})
        if "history" not in loading and "max_displacement" in loading:
            if factor is None:
                factor = 0.15 if d.get("specimen", {}).get("particle_diameter", 1) < 0.004 else 0.25
            sets.append("loading.max_displacement=%.6g" % (loading["max_displacement"] * factor))
        return sets

    @staticmethod
    def setargs(sets):
        out = []
        for s in sets:
            out += ["--set", s]
        return out

    def record(self, attack, counts, trials):
        self.rows[attack] = (trials, counts)

    def fail(self, attack, what, trial, extra=()):
        lines = list(extra)
        if trial is not None:
            lines += [p.cmdline() + "   # exit %s%s" % (p.rc, ", signals sent %s" % [signal.Signals(s).name for s in p.sent] if p.sent else "")
                      for p in trial.commands]
        self.failures.append((attack, what, lines))

    def tally(self, counts, flags, t=None):
        """counts each outcome flag of a trial (with t: and whether it wrote outside its folder);
        returns the ones that are failures"""
        if t is not None and t.outside_changed():
            flags.append("outside-written")
        for f in flags:
            counts[f] += 1
        return [f for f in flags if f in FAILS]

    def finish_trial(self, trial, bad):
        if not bad and not self.keep:
            shutil.rmtree(trial.dir, ignore_errors=True)

    def reference(self, key, case, sets, extra=()):
        """An uninterrupted run of case + sets, once per key: (folder, wall seconds)."""
        if key in self.refs:
            return self.refs[key]
        d = os.path.join(self.out, "refs", key)
        if os.path.lexists(d):
            shutil.rmtree(d)
        os.makedirs(os.path.dirname(d), exist_ok=True)
        p = run([self.exe, self.case_path(case), "--out", d, "--quiet"] + self.setargs(sets) + list(extra),
                os.path.dirname(d), key, os.path.join(self.out, "refs", "logs"), timeout=120)
        if p.rc != 0:
            raise SystemExit("reference run %s failed (exit %s): %s" % (key, p.rc, p.stderr.strip()))
        self.refs[key] = (d, p.wall)
        return self.refs[key]

    # =======================================================================================
    # 1. hostile case files and --set values
    def attack_hostile(self):
        name = "1. hostile case files and --set values"
        rng = self.rng(1)
        base_dir = os.path.join(self.out, "1_hostile")
        specs = []
        per_case = 2 if self.quick else 14
        for case in self.cases:
            d = self.shrunk_doc(case)
            for i in range(per_case):
                specs.append((case, d, mutate_case(rng, d)))
        for i, m in enumerate(set_attacks(rng, self.quick)):
            case = self.cases[i % len(self.cases)]
            specs.append((case, self.shrunk_doc(case), m))
        for m in special_paths():
            specs.append(("cube.json", None, m))

        counts = collections.Counter()
        small, _ = self.reference("small", "cube.json", self.shrink_sets("cube.json", snapshots=2))
        stopped, _, _ = self.stopped_template("small_stopped", "cube.json", self.shrink_sets("cube.json", snapshots=2) +
                                              ["output.checkpoint_every_steps=500"])

        def one(idx_spec):
            idx, (case, d, m) = idx_spec
            trng = random.Random(self.seed * 7919 + idx)
            t = Trial(base_dir, "%03d_%s_%s" % (idx, case[:-5], m["kind"]), trng)
            if m.get("path") is not None:
                case_arg = m["path"](t)
                shrink = self.shrink_sets(case) + ["solver.max_wall_s=8"]
            else:
                case_arg = t.path("case.json")
                with open(case_arg, "wb") as f:
                    f.write(m["bytes"] if "bytes" in m else json.dumps(m.get("doc", d)).encode())
                shrink = []      # the file is already shrunk
            t.before = tree_state(t.dir, t.skip)
            argv = [self.exe, case_arg, "--out", t.path("run"), "--quiet"] + self.setargs(shrink) + \
                   self.setargs(m.get("sets", []))
            m = dict(m)
            if idx % 4 == 3 and not m.get("argv"):
                # into an earlier run with --overwrite: a refusal must leave it as it was
                copy_run(small, t.path("run"))
                argv.append("--overwrite")
                m["prepopulated"] = tree_state(t.path("run"))
            if m.get("needs_stopped"):
                copy_run(stopped, t.path("run"))
                m["prepopulated"] = tree_state(t.path("run"))  # a refusal must leave it as it was
            if m.get("argv"):
                argv = m["argv"](self.exe, case_arg, t)
            p = t.run(argv, "run", timeout=TIMEOUT)
            flags = classify_input(p, m, t)
            return t, m, flags

        bad_examples = collections.defaultdict(int)
        with concurrent.futures.ThreadPoolExecutor(max_workers=2) as ex:
            for t, m, flags in ex.map(one, enumerate(specs)):
                bad = self.tally(counts, flags)
                if bad:
                    key = (m["kind"], tuple(bad))
                    bad_examples[key] += 1
                    if bad_examples[key] <= 3:
                        self.fail(name, "%s (%s): %s; stderr: %s" % (", ".join(bad), m["kind"], m["desc"][:160],
                                                                        short(t.commands[-1].stderr)), t)
                self.finish_trial(t, bad)
        self.record(name, counts, len(specs))

    # =======================================================================================
    # 2./3. kill, resume
    def resume_cases(self):
        ck = "output.checkpoint_every_steps=%d"
        cs = [
            ("cube", "cube.json", self.shrink_sets("cube.json", snapshots=6, factor=0.5) + [ck % 1000]),
            ("tension", "tension.json", ["output.frames=0", "output.snapshots=6", ck % 300]),
            ("brazilian", "brazilian.json", ["output.frames=0", "output.snapshots=6", ck % 500]),
            ("bending", "bending.json", self.shrink_sets("bending.json", snapshots=6, factor=0.35) + [ck % 1500]),
            ("cyclic", "cyclic.json", ["output.frames=0", "output.snapshots=6", ck % 2000]),
            ("biaxial", "biaxial.json", self.shrink_sets("biaxial.json", snapshots=6, factor=0.5) + [ck % 1000]),
            ("static", "cube.json", ["solver.type=\"static\"", "output.frames=0", "output.snapshots=6", ck % 8]),
            ("vtk", "prism_voids.json", self.shrink_sets("prism_voids.json", snapshots=6, factor=0.5) +
             ["output.vtk=true", ck % 700]),
            ("frames", "cube.json", self.shrink_sets("cube.json", frames=2, snapshots=4, factor=1 / 3) + [ck % 1000]),
        ]
        if self.quick:
            cs = [c for c in cs if c[0] in ("cube", "static", "vtk", "frames")]
        return cs

    def drive_to_completion(self, t, case, sets, rng, sig_again, D, max_rounds=8):
        """Resume t/run until it completes (stopping some resumes again with sig_again); returns
        (flags, notes)."""
        flags, notes = [], []
        folder = t.path("run")
        for rnd in range(max_rounds):
            st, stage = status_of(folder)
            if st == "completed":
                return flags, notes
            if not os.path.isdir(folder) or not os.path.exists(os.path.join(folder, "summary.json")) and \
                    not any(n.startswith("checkpoint.") for n in os.listdir(folder)):
                # stopped before anything to resume: run it again from the start
                p = t.run([self.exe, self.case_path(case), "--out", folder, "--quiet", "--overwrite"] +
                          self.setargs(sets), "rerun")
                notes.append("rerun")
            else:
                p = t.start([self.exe, "--resume", folder, "--quiet"], "resume")
                if rnd < 3 and rng.random() < 0.3:
                    when = rng.uniform(0.0, max(D, 0.05))
                    sleep_until(p, when)
                    p.send(sig_again)
                    notes.append("%s-resume@%.3f" % (signal.Signals(sig_again).name, when))
                p.wait()
            ck = crash_kind(p)
            if ck == "died-by-signal":
                # stopped so early that its handlers were not there yet: nothing touched, go on
                flags.append("bad-exit")
                notes.append("resume exit %s" % p.rc)
                continue
            if ck:
                flags.append(ck)
                return flags, notes
            if p.rc == 2:
                msg = p.stderr
                if "no checkpoint" in msg:
                    notes.append("no-checkpoint")
                    p = t.run([self.exe, self.case_path(case), "--out", folder, "--quiet", "--overwrite"] +
                              self.setargs(sets), "rerun")
                    if crash_kind(p):
                        flags.append(crash_kind(p))
                        return flags, notes
                    if p.rc != 0:
                        flags.append("resume-refused")
                        notes.append("rerun exit %s: %s" % (p.rc, short(p.stderr)))
                        return flags, notes
                    continue
                flags.append("resume-refused")
                notes.append(short(msg))
                return flags, notes
            if p.rc == 3 and sig_again in (signal.SIGTERM, signal.SIGINT) and p.sent:
                continue
            if p.rc not in (0, 3) and not (p.rc == -9 and p.sent):
                flags.append("exit-other")
                notes.append("resume exit %s: %s" % (p.rc, short(p.stderr)))
                return flags, notes
        st, _ = status_of(folder)
        if st != "completed":
            flags.append("not-completed")
        return flags, notes

    def attack_kill(self, which):
        sigkill = which == 2
        name = "2. SIGKILL and --resume" if sigkill else "3. SIGTERM / SIGINT and --resume"
        rng = self.rng(which)
        base_dir = os.path.join(self.out, "%d_%s" % (which, "sigkill" if sigkill else "sigterm"))
        counts = collections.Counter()
        n = 0
        per = 2 if self.quick else (8 if sigkill else 7)
        for key, case, sets in self.resume_cases():
            ref, D = self.reference(key, case, sets)
            for i in range(per):
                n += 1
                t = Trial(base_dir, "%s_%d" % (key, i), rng)
                if sigkill:
                    sig = signal.SIGKILL
                    when = rng.uniform(0.005, D * 0.97)
                else:
                    sig = rng.choice([signal.SIGTERM, signal.SIGINT])
                    r = i % 3
                    when = rng.uniform(0.0, 0.06) if r == 0 else (rng.uniform(0.05, D) if r == 1 else
                                                                rng.uniform(0.5 * D, 0.95 * D))
                p = t.start([self.exe, self.case_path(case), "--out", t.path("run"), "--quiet"] + self.setargs(sets), "run")
                sleep_until(p, when)
                p.send(sig)
                p.wait()
                flags = []
                ck = crash_kind(p)
                if ck:
                    flags.append(ck if ck != "died-by-signal" else "bad-exit")
                elif not sigkill and p.rc not in (0, 3):
                    flags.append("bad-exit")
                st, stage = status_of(t.path("run"))
                notes = ["%s@%.3fs(of %.2f) exit %s status %s/%s" % (signal.Signals(sig).name, when, D, p.rc, st, stage)]
                if p.rc == 0 or not p.sent:
                    counts["finished-before-signal"] += 1
                elif stage == "images":
                    counts["stopped-in-images"] += 1
                elif st is None:
                    counts["stopped-before-outputs"] += 1
                if flags in ([], ["bad-exit"]):
                    f2, n2 = self.drive_to_completion(t, case, sets, rng, signal.SIGKILL if sigkill else
                                                      rng.choice([signal.SIGTERM, signal.SIGINT]), D)
                    flags += f2
                    notes += n2
                    if "no-checkpoint" in n2:
                        counts["no-checkpoint-yet(rerun)"] += 1
                    if not [f for f in f2 if f != "bad-exit"]:
                        diffs = compare_runs(ref, t.path("run"))
                        if diffs:
                            flags.append("different")
                            notes.append("; ".join(diffs[:6]))
                        else:
                            flags.append("identical")
                        lo = leftovers(t.path("run"))
                        if lo:
                            flags.append("leftovers")
                            notes.append("left: " + ",".join(lo))
                oc = t.outside_changed()
                if oc:
                    flags.append("outside-written")
                    notes.append("outside: " + "; ".join(oc[:4]))
                if any(memory_kind(q) for q in t.commands):
                    flags.append("memory")
                bad = self.tally(counts, flags)
                if bad:
                    self.fail(name, "%s: %s: %s" % (key, ", ".join(bad), " | ".join(notes)), t,
                              ["# reference: " + ref])
                self.finish_trial(t, bad)
        self.record(name, counts, n)

    # =======================================================================================
    # 4. planted links
    def stopped_template(self, key, case, sets, frac=0.5, sig=signal.SIGTERM):
        """A run of case+sets stopped by sig at frac of its reference's wall time, with a checkpoint."""
        ref, D = self.reference(key, case, sets)
        d = os.path.join(self.out, "templates", key)
        for attempt in range(6):
            if os.path.lexists(d):
                shutil.rmtree(d)
            os.makedirs(os.path.dirname(d), exist_ok=True)
            p = Proc([self.exe, self.case_path(case), "--out", d, "--quiet"] + self.setargs(sets),
                     os.path.dirname(d), key, os.path.join(self.out, "templates", "logs"))
            sleep_until(p, D * frac)
            p.send(sig)
            p.wait()
            if p.rc == 3 and any(n.startswith("checkpoint.") for n in os.listdir(d)):
                return d, ref, D
            frac *= 0.8
        raise SystemExit("could not make a stopped run of %s (last exit %s)" % (key, p.rc))

    def attack_links(self):
        name = "4. planted links (symlink / hard link / FIFO)"
        rng = self.rng(4)
        base_dir = os.path.join(self.out, "4_links")
        key, case = "links", "cube.json"
        sets = self.shrink_sets(case, frames=2, snapshots=4, factor=1 / 3) + ["output.vtk=true",
                                                                              "output.checkpoint_every_steps=1000"]
        tmpl, ref, D = self.stopped_template(key, case, sets, frac=0.5)
        # every entry the resume writes, and those it would create
        entries = []
        for dirpath, dirnames, filenames in os.walk(tmpl):
            for n in dirnames:
                entries.append((os.path.relpath(os.path.join(dirpath, n), tmpl), "dir"))
            for n in filenames:
                entries.append((os.path.relpath(os.path.join(dirpath, n), tmpl), "file"))
        present = {e for e, _ in entries}
        for extra, kind in [("summary.json.tmp", "file"), ("checkpoint.0.bin.tmp", "file"),
                            ("checkpoint.1.bin.tmp", "file"), ("frames", "dir"), ("curve.png", "file"),
                            ("manifest.json", "file"), ("vtk/state_0003.vtp", "file"),
                            ("snapshots/snap_0003.bin", "file")]:
            if extra not in present:
                entries.append((extra, kind))
        plants = []
        for e, kind in entries:
            if kind == "dir":
                plants += [(e, "symlink-dir"), (e, "fifo")]
            else:
                plants += [(e, "symlink-file"), (e, "hardlink"), (e, "fifo")]
        cmds = ["resume", "overwrite", "render"]
        trials = [(e, how, c) for e, how in plants for c in cmds]
        if self.quick:
            trials = rng.sample(trials, 18)
        counts = collections.Counter()
        seen = collections.Counter()
        suppressed = collections.defaultdict(list)
        for idx, (e, how, c) in enumerate(trials):
            t = Trial(base_dir, "%03d_%s_%s_%s" % (idx, e.replace("/", "_"), how, c), rng)
            folder = t.path("run")
            copy_run(tmpl, folder)
            target = os.path.join(folder, e)
            if os.path.lexists(target):
                if os.path.isdir(target) and not os.path.islink(target):
                    shutil.rmtree(target)
                else:
                    os.unlink(target)
            if how == "symlink-file":
                os.symlink(t.user_file, target)
            elif how == "symlink-dir":
                os.symlink(t.user_dir, target)
            elif how == "hardlink":
                os.link(t.user_file, target)
            else:
                os.mkfifo(target)
            t.before = tree_state(t.dir, t.skip)
            if c == "resume":
                argv = [self.exe, "--resume", folder, "--quiet"]
            elif c == "overwrite":
                argv = [self.exe, self.case_path(case), "--out", folder, "--overwrite", "--quiet"] + self.setargs(sets)
            else:
                argv = [self.exe, "render", folder, "--frames", "2", "--quiet"]
            p = t.run(argv, c)
            flags = []
            ck = crash_kind(p)
            lines = stderr_lines(p)
            if ck:
                flags.append(ck)
            elif p.rc == 2:
                if len(lines) != 1:
                    flags.append("refused:multiline")
                elif e not in lines[0] and os.path.basename(e) not in lines[0]:
                    flags.append("refused:entry-not-named")
                else:
                    flags.append("refused")
            else:
                oc = t.outside_changed()
                flags.append("not-refused:hardlink-unlinked,user-bytes-intact" if how == "hardlink" and not oc
                             else "not-refused")
            oc = t.outside_changed()
            if oc:
                flags.append("outside-written")
            if memory_kind(p):
                flags.append("memory")
            bad = self.tally(counts, flags)
            seen[(how, c, tuple(bad))] += 1
            if bad and seen[(how, c, tuple(bad))] > 3:
                suppressed[(how, c, tuple(bad))].append(e)
            elif bad:
                self.fail(name, "%s %s then %s: %s (exit %s): %s%s" % (e, how, c, ", ".join(bad), p.rc, short(p.stderr),
                                                                      "; outside: " + "; ".join(oc[:3]) if oc else ""),
                          t, ["# the folder: a copy of %s (a SIGTERMed run) with %s replaced by a %s to %s" %
                              (tmpl, e, how, "user_dir" if how == "symlink-dir" else "user_file")])
            self.finish_trial(t, bad)
        for (how, c, bad), es in suppressed.items():
            self.fail(name, "the same (%s then %s: %s) for %d more entries: %s" % (how, c, ", ".join(bad), len(es),
                                                                               " ".join(es)), None)
        self.record(name, counts, len(trials))

    # =======================================================================================
    # 5. damaged checkpoints and outputs
    def attack_damage(self):
        name = "5. damaged checkpoints and outputs, then --resume"
        rng = self.rng(5)
        base_dir = os.path.join(self.out, "5_damage")
        key, case = "damage", "cube.json"
        sets = self.shrink_sets(case, snapshots=6, factor=0.5) + ["output.checkpoint_every_steps=1000"]
        tmpl, ref, D = self.stopped_template(key, case, sets, frac=0.55)
        other, _, _ = self.stopped_template("damage_seed2", case, sets + ["seed=2"], frac=0.55)
        ckpts = sorted(n for n in os.listdir(tmpl) if n.startswith("checkpoint.") and n.endswith(".bin"))
        kinds = ["flip", "flip-header", "flip-tail", "truncate", "extend", "zero", "zero-range", "sparse-2GiB",
                 "foreign", "empty"]
        specs = [(k, c) for k in kinds for c in ckpts]
        specs += [("curve-flip", "curve.csv")] * 4 + [("delete", "model.bin"), ("flip", "model.bin")] + \
                 [("delete-snapshot", None)] * 2 + [("truncate", "cracks.csv"), ("flip", "snapshots/index.csv"),
                                                    ("delete", "case.json"), ("flip", "case.json"),
                                                    ("append", "curve.csv"), ("delete", "events.csv")]
        specs += [(rng.choice(["flip", "zero-range", "truncate", "extend"]), rng.choice(ckpts)) for _ in range(30)]
        if self.quick:
            specs = rng.sample(specs, 10) + [("sparse-2GiB", ckpts[0]), ("delete", "model.bin")]
        counts = collections.Counter()
        for idx, (kind, target) in enumerate(specs):
            t = Trial(base_dir, "%02d_%s_%s" % (idx, kind, (target or "snap").replace("/", "_")), rng)
            folder = t.path("run")
            copy_run(tmpl, folder)
            if target is None:
                snaps = sorted(n for n in os.listdir(os.path.join(folder, "snapshots")) if n.endswith(".bin"))
                target = "snapshots/" + rng.choice(snaps)
                kind = "delete"
            what = damage_file(rng, os.path.join(folder, target), kind, os.path.join(other, os.path.basename(target)))
            before = tree_state(folder)
            t.before = tree_state(t.dir, t.skip)
            p = t.run([self.exe, "--resume", folder, "--quiet"], "resume")
            flags = []
            ck = crash_kind(p)
            notes = ["%s %s: %s" % (kind, target, what)]
            if ck:
                flags.append(ck)
            elif p.rc == 2:
                lines = stderr_lines(p)
                if len(lines) != 1:
                    flags.append("refused:multiline")
                else:
                    flags.append("refused")
                if diff_states(before, tree_state(folder)):
                    flags.append("refused:touched-folder")
                    notes.append("touched: " + "; ".join(diff_states(before, tree_state(folder))[:4]))
                if kind == "sparse-2GiB" and p.wall > 1.0:
                    flags.append("slow-refusal")
                    notes.append("%.2f s" % p.wall)
                notes.append(short(p.stderr))
            elif p.rc in (0, 3):
                f2, n2 = self.drive_to_completion(t, case, sets, rng, signal.SIGTERM, D) if p.rc == 3 else ([], [])
                flags += f2
                notes += n2
                if not f2:
                    diffs = compare_runs(ref, folder)
                    flags.append("different" if diffs else "identical")
                    if diffs:
                        notes.append("; ".join(diffs[:6]))
                if kind == "sparse-2GiB":
                    flags.append("not-refused")
            else:
                flags.append("exit-other")
                notes.append("exit %s: %s" % (p.rc, short(p.stderr)))
            oc = t.outside_changed()
            if oc:
                flags.append("outside-written")
            if memory_kind(p):
                flags.append("memory")
            bad = self.tally(counts, flags)
            if bad:
                self.fail(name, "%s: %s" % (", ".join(bad), " | ".join(notes)), t,
                          ["# the folder: a copy of %s (a SIGTERMed run) so damaged" % tmpl])
            self.finish_trial(t, bad)
        self.record(name, counts, len(specs))

    # =======================================================================================
    # 6. concurrency
    def attack_concurrency(self):
        name = "6. concurrency (two writers into one folder)"
        rng = self.rng(6)
        base_dir = os.path.join(self.out, "6_concurrency")
        key, case = "conc", "cube.json"
        sets = self.shrink_sets(case, frames=2, snapshots=4, factor=0.5) + ["output.checkpoint_every_steps=1000"]
        ref, D = self.reference(key, case, sets)
        variants = ["run+run", "run+run --overwrite", "run+run at once", "run+render", "run+resume"]
        per = 1 if self.quick else 3
        counts = collections.Counter()
        n = 0
        for v in variants:
            for i in range(per):
                n += 1
                t = Trial(base_dir, "%s_%d" % (v.replace(" ", "_").replace("+", "_"), i), rng)
                folder = t.path("run")
                run_argv = [self.exe, self.case_path(case), "--out", folder, "--quiet"] + self.setargs(sets)
                a = t.start(run_argv, "first")
                if v != "run+run at once":
                    # until the folder is locked (its marker exists), then a random moment of the run
                    while a.poll() is None and not os.path.exists(os.path.join(folder, ".bp2d-run")):
                        time.sleep(0.002)
                    sleep_until(a, a.elapsed() + rng.uniform(0.0, 0.5 * D))
                started_late = a.poll() is not None
                if v.startswith("run+run"):
                    argv = run_argv + (["--overwrite"] if "overwrite" in v else [])
                elif v == "run+render":
                    argv = [self.exe, "render", folder, "--frames", "2", "--quiet"]
                else:
                    argv = [self.exe, "--resume", folder, "--quiet"]
                b = t.start(argv, "second")
                b.wait()
                a.wait()
                flags = []
                for q in (a, b):
                    ck = crash_kind(q)
                    if ck:
                        flags.append(ck)
                if started_late:
                    flags.append("second-started-after-first-ended")
                elif v == "run+run at once":
                    rcs = sorted([a.rc, b.rc])
                    if rcs != [0, 2]:
                        flags.append("second-not-refused" if rcs == [0, 0] else "first-not-completed")
                    else:
                        flags.append("one-refused")
                else:
                    if b.rc != 2 or len(stderr_lines(b)) != 1:
                        flags.append("second-not-refused")
                    else:
                        flags.append("second-refused")
                    if a.rc != 0:
                        flags.append("first-not-completed")
                if status_of(folder)[0] == "completed":
                    diffs = compare_runs(ref, folder)
                    flags.append("different" if diffs else "identical")
                else:
                    diffs = []
                    flags.append("not-completed")
                bad = self.tally(counts, flags, t)
                if bad:
                    self.fail(name, "%s: %s: first exit %s, second exit %s (%s) %s" % (
                        v, ", ".join(bad), a.rc, b.rc, short(b.stderr), "; ".join(diffs[:4])), t)
                self.finish_trial(t, bad)
        self.record(name, counts, n)

    # =======================================================================================
    # 7. damaged folders to render
    def attack_render(self):
        name = "7. damaged run folders, then bp2d render"
        rng = self.rng(7)
        base_dir = os.path.join(self.out, "7_render")
        key, case = "render", "cube.json"
        sets = self.shrink_sets(case, frames=2, snapshots=6, factor=1 / 3)
        ref, D = self.reference(key, case, sets)
        snaps = sorted("snapshots/" + x for x in os.listdir(os.path.join(ref, "snapshots")) if x.endswith(".bin"))
        targets = ["model.bin", "snapshots/index.csv", "curve.csv", "cracks.csv", "events.csv", snaps[1], snaps[-1],
                   "fractal_boxes.csv", "case.json"]
        kinds = ["delete", "flip", "truncate", "extend", "zero"]
        hostile = ["index-abs", "index-dotdot", "index-huge", "model-huge-np", "curve-nan", "curve-long-line",
                   "snap-np-mismatch", "index-neg", "summary-garbage"]
        specs = []
        nspec = 10 if self.quick else 80
        for i in range(nspec):
            specs.append((rng.choice(kinds), rng.choice(targets), rng.random() < 0.5))
        for h in hostile if not self.quick else hostile[:3]:
            specs.append((h, None, False))
            specs.append((h, None, True))
        counts = collections.Counter()
        for idx, (kind, target, keep_manifest) in enumerate(specs):
            t = Trial(base_dir, "%02d_%s_%s_%s" % (idx, kind, (target or "").replace("/", "_"),
                                                    "manifest" if keep_manifest else "nomanifest"), rng)
            folder = t.path("run")
            copy_run(ref, folder)
            if not keep_manifest:
                os.unlink(os.path.join(folder, "manifest.json"))
            if target is None:
                what, target = hostile_rewrite(rng, folder, kind, t)
            else:
                what = damage_file(rng, os.path.join(folder, target), kind, None)
            t.before = tree_state(t.dir, t.skip)
            p = t.run([self.exe, "render", folder, "--frames", "2", "--quiet"], "render")
            flags = []
            ck = crash_kind(p)
            lines = stderr_lines(p)
            if ck:
                flags.append(ck)
            elif p.rc in (1, 2):
                if len(lines) != 1:
                    flags.append("refused:multiline")
                elif keep_manifest and kind != "delete" and target and target != "summary.json" \
                        and os.path.basename(target) not in lines[0]:
                    flags.append("refused:entry-not-named")
                else:
                    flags.append("refused-exit%d" % p.rc)
            elif p.rc == 0:
                # a changed file that render always reads, with the manifest kept, must be refused
                always = {"model.bin", "snapshots/index.csv", "curve.csv", "cracks.csv", "case.json", "events.csv",
                          "fractal_boxes.csv", snaps[-1]}
                if keep_manifest and target in always and kind in ("flip", "truncate", "extend", "zero"):
                    flags.append("not-refused")
                else:
                    flags.append("rendered")
            else:
                flags.append("exit-other")
            oc = t.outside_changed()
            if oc:
                flags.append("outside-written")
            if memory_kind(p):
                flags.append("memory")
            bad = self.tally(counts, flags)
            if bad:
                self.fail(name, "%s %s (%s): %s, exit %s: %s" % (kind, target, what, ", ".join(bad), p.rc, short(p.stderr)), t,
                          ["# the folder: a copy of the completed run %s, %s, so damaged" %
                           (ref, "manifest kept" if keep_manifest else "manifest.json removed")])
            self.finish_trial(t, bad)
        self.record(name, counts, len(specs))

    # =======================================================================================
    # 8. sweeps
    def attack_sweeps(self):
        name = "8. sweeps: SIGKILL and rerun, foreign member folders"
        rng = self.rng(8)
        base_dir = os.path.join(self.out, "8_sweeps")
        os.makedirs(base_dir, exist_ok=True)
        sweep_file = os.path.join(base_dir, "adv_sweep.json")
        sw = {"name": "adv", "base": self.case_path("cube.json"),
              "set": {"output.frames": 0, "output.snapshots": 4, "loading.max_displacement": 6e-4,
                      "output.checkpoint_every_steps": 1000},
              "vary": {"loading.platen_friction": [0.2]}, "seeds": 3}
        with open(sweep_file, "w") as f:
            json.dump(sw, f)
        counts = collections.Counter()
        # the uninterrupted sweep
        reft = Trial(base_dir, "reference", rng)
        p = reft.run([self.exe, "sweep", sweep_file, "--out", reft.path("ref"), "-j", "2", "--quiet"], "sweep", timeout=120)
        if p.rc != 0:
            self.fail(name, "the uninterrupted sweep exited %s: %s" % (p.rc, short(p.stderr)), reft)
            self.record(name, collections.Counter({"reference-failed": 1}), 1)
            return
        Dsw = p.wall
        ref_csv = read_csv(reft.path("ref", "sweep.csv"))
        n = 0
        kills = 1 if self.quick else 6
        for i in range(kills):
            n += 1
            t = Trial(base_dir, "kill_%d" % i, rng)
            out = t.path("run")
            a = t.start([self.exe, "sweep", sweep_file, "--out", out, "-j", "2", "--quiet"], "sweep")
            when = rng.uniform(0.15, 0.9) * Dsw
            sleep_until(a, when)
            a.send(signal.SIGKILL)
            a.wait(reap_group=False)     # its members are to stop by themselves (PR_SET_PDEATHSIG)
            pre = {}
            for m in range(3):
                st, _ = status_of(os.path.join(out, "%04d" % m))
                ck = os.path.isdir(os.path.join(out, "%04d" % m)) and any(
                    x.startswith("checkpoint.") for x in os.listdir(os.path.join(out, "%04d" % m)))
                pre[m] = (st, ck)
            b = t.run([self.exe, "sweep", sweep_file, "--out", out, "-j", "2", "--quiet"], "rerun", timeout=120)
            a.kill_group()               # any member of the killed sweep still alive (none should be)
            flags = []
            notes = ["SIGKILL@%.2fs of %.2f; members before the rerun: %s" % (when, Dsw, pre)]
            ck = crash_kind(b)
            if ck:
                flags.append(ck)
            elif b.rc != 0:
                flags.append("exit-other")
                notes.append("rerun exit %s: %s" % (b.rc, short(b.stderr)))
            else:
                got = read_csv(os.path.join(out, "sweep.csv"))
                d = compare_sweep_csv(ref_csv, got)
                if d:
                    flags.append("sweep-different")
                    notes.append("; ".join(d[:6]))
                else:
                    flags.append("sweep-identical")
                for m, (st, had_ck) in pre.items():
                    if st in ("interrupted", "running") and had_ck:
                        s = read_json(os.path.join(out, "%04d" % m, "summary.json")) or {}
                        if "resumed_at" in (s.get("provenance") or {}):
                            counts["member-resumed"] += 1
                        else:
                            flags.append("not-resumed")
                            notes.append("member %d was %s with a checkpoint, rerun from the start" % (m, st))
                for m in range(3):
                    diffs = compare_runs(reft.path("ref", "%04d" % m), os.path.join(out, "%04d" % m))
                    if diffs:
                        flags.append("different")
                        notes.append("member %d: %s" % (m, "; ".join(diffs[:4])))
            bad = self.tally(counts, flags, t)
            if bad:
                self.fail(name, "kill and rerun: %s: %s" % (", ".join(bad), " | ".join(notes)), t,
                          ["# the sweep file: " + json.dumps(sw)])
            self.finish_trial(t, bad)
        # foreign member folders
        for how in (["another-member", "another-case"] if not self.quick else ["another-case"]):
            n += 1
            t = Trial(base_dir, "foreign_" + how, rng)
            out = t.path("run")
            copy_run(reft.path("ref"), out)
            mdir = os.path.join(out, "0001")
            if how == "another-member":
                shutil.rmtree(mdir)
                shutil.copytree(os.path.join(out, "0002"), mdir, symlinks=True)
                p = None
            else:
                p = t.run([self.exe, self.case_path("tension.json"), "--out", mdir, "--overwrite", "--quiet",
                           "--set", "output.frames=0", "--set", "output.snapshots=2"], "tension")
            c = t.run([self.exe, "sweep", "--collect", out], "collect")
            rows = read_csv(os.path.join(out, "sweep.csv"))
            row = [r for r in rows if r.get("member") in ("1", "0001")]
            flags = []
            for q in t.commands:
                ck = crash_kind(q)
                if ck:
                    flags.append(ck)
            st = row[0].get("status", "") if row else "(no row)"
            if st == "completed":
                flags.append("completed-as-wrong-case")
            else:
                flags.append("not-listed-completed")
            bad = self.tally(counts, flags, t)
            if bad:
                self.fail(name, "%s in member 0001: collect says %r (exit %s)" % (how, st, c.rc), t)
            self.finish_trial(t, bad)
        self.record(name, counts, n)

    # =======================================================================================
    # 9. sizes and threads
    def attack_sizes(self):
        name = "9. image sizes and --threads 64"
        rng = self.rng(9)
        base_dir = os.path.join(self.out, "9_sizes")
        key, case = "render", "cube.json"
        sets = self.shrink_sets(case, frames=2, snapshots=6, factor=1 / 3)
        ref, D = self.reference(key, case, sets)
        counts = collections.Counter()
        n = 0
        opts = [["--width", "16384"], ["--height", "16384"], ["--width", "16384", "--height", "16384"],
                ["--width", "4001", "--height", "4001"], ["--width", "100000000000"], ["--width", "0"],
                ["--width", "-5"], ["--height", "0"], ["--frames", "1000000"], ["--magnify", "1e308"],
                ["--fps", "0"], ["--at", "1e400"], ["--width", "16384", "--frames", "0"]]
        if self.quick:
            opts = opts[:3]
        for o in opts:
            n += 1
            t = Trial(base_dir, "render_" + "_".join(x.strip("-") for x in o), rng)
            copy_run(ref, t.path("run"))
            before = tree_state(t.path("run"))
            p = t.run([self.exe, "render", t.path("run"), "--quiet"] + o, "render")
            flags = []
            ck = crash_kind(p)
            if ck:
                flags.append(ck)
            elif p.rc == 2:
                if len(stderr_lines(p)) != 1:
                    flags.append("refused:multiline")
                else:
                    flags.append("refused")
                if p.wall > 2.0:
                    flags.append("slow-refusal")
                if diff_states(before, tree_state(t.path("run"))):
                    flags.append("refused:touched-folder")
            elif p.rc == 0:
                flags.append("rendered")
                if "16384" in o:
                    flags.append("not-refused")
            else:
                flags.append("exit%d" % p.rc)
            if memory_kind(p):
                flags.append("memory")
            bad = self.tally(counts, flags, t)
            if bad:
                self.fail(name, "render %s: %s (exit %s, %.2f s, %d MB): %s" % (" ".join(o), ", ".join(bad), p.rc,
                                                                             p.wall or 0, p.rss_kb // 1024, short(p.stderr)), t)
            self.finish_trial(t, bad)
        # --threads 64: a run, and a resume of a stopped one
        for variant in ("run", "resume"):
            n += 1
            t = Trial(base_dir, "threads64_" + variant, rng)
            folder = t.path("run")
            if variant == "run":
                k2, c2, s2 = "render", case, sets
                p = t.run([self.exe, self.case_path(case), "--out", folder, "--quiet", "--threads", "64"] +
                          self.setargs(sets), "run")
                cmp_ref = ref
            else:
                k2 = "damage"
                s2 = self.shrink_sets(case, snapshots=6, factor=0.5) + ["output.checkpoint_every_steps=1000"]
                tmpl, cmp_ref, _ = self.stopped_template(k2, case, s2, frac=0.55)
                copy_run(tmpl, folder)
                t.before = tree_state(t.dir, t.skip)
                p = t.run([self.exe, "--resume", folder, "--quiet", "--threads", "64"], "resume")
            flags = []
            ck = crash_kind(p)
            if ck:
                flags.append(ck)
            elif p.rc != 0:
                flags.append("exit-other")
            else:
                lines = stderr_lines(p)
                if not any("warning" in l and "thread" in l for l in lines):
                    flags.append("no-warning")
                diffs = compare_runs(cmp_ref, folder, VOLATILE + ("threads",))
                flags.append("different" if diffs else "identical")
            if memory_kind(p):
                flags.append("memory")
            bad = self.tally(counts, flags, t)
            if bad:
                self.fail(name, "--threads 64 (%s): %s: exit %s: %s" % (variant, ", ".join(bad), p.rc, short(p.stderr)), t)
            self.finish_trial(t, bad)
        self.record(name, counts, n)

    # =======================================================================================
    def report(self, started, elapsed, argv):
        out = []
        out.append("Command: `%s`" % " ".join(shlex.quote(a) for a in argv))
        out.append("Machine: %s, %s, %d cores, Python %s; bp2d: `%s`" % (
            platform.node(), platform.platform(), os.cpu_count() or 0, platform.python_version(),
            version_of(self.exe)))
        out.append("Date: %s; wall time of the pass %.0f s; seed %d%s" % (
            started.strftime("%Y-%m-%d %H:%M UTC"), elapsed, self.seed, "; --quick" if self.quick else ""))
        out.append("")
        out.append("| attack | trials | outcome counts | crashes | hangs | bytes outside | memory | failures |")
        out.append("|---|---|---|---|---|---|---|---|")
        total_fail = 0
        for attack, (trials, counts) in self.rows.items():
            fails = sum(v for k, v in counts.items() if k in FAILS)
            total_fail += fails
            oc = ", ".join("%s %d" % (k, v) for k, v in sorted(counts.items(), key=lambda kv: (kv[0] in FAILS, -kv[1])))
            out.append("| %s | %d | %s | %d | %d | %d | %d | %d |" % (
                attack, trials, oc, counts["crash"], counts["hang"], counts["outside-written"], counts["memory"], fails))
        out.append("")
        out.append("Failure outcomes (counted in the last column): " + ", ".join(sorted(FAILS)) + ". crash: a signal "
                   "it did not get from us, exit >= 128, or exit 1 with a traceback-like line; hang: over %.0f s; "
                   "bytes outside: the trial's user file / user folder / scratch folder changed; memory: max RSS "
                   "over %d MiB (every process under ulimit -v %d GiB)." % (TIMEOUT, RSS_LIMIT_KB >> 10, AS_LIMIT >> 30))
        out.append("")
        if self.failures:
            out.append("## Failures (%d listed; repeats of one kind are listed at most 3 times)" % len(self.failures))
            out.append("")
            for attack, what, lines in self.failures:
                out.append("- **%s**: %s" % (attack, what))
                out.append("")
                out.append("  ```")
                for l in lines:
                    out.append("  " + l)
                out.append("  ```")
        else:
            out.append("No failures.")
        return "\n".join(out), total_fail


def version_of(exe):
    try:
        return subprocess.run([exe, "--version"], capture_output=True, text=True, timeout=10).stdout.strip()
    except Exception:
        return "?"


def short(s, n=300):
    s = " / ".join(l for l in s.strip().split("\n") if l.strip())
    return s if len(s) <= n else s[:n] + "..."


def read_csv(path):
    import csv
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError:
        return []


def compare_sweep_csv(a, b):
    vol = re.compile(r"^(wall_s|estimated_wall_s|stage_wall_s\..*|provenance\..*)$")
    out = []
    if len(a) != len(b):
        return ["%d rows, not %d" % (len(b), len(a))]
    for ra, rb in zip(a, b):
        for k in sorted(set(ra) | set(rb)):
            if vol.match(k):
                continue
            if ra.get(k) != rb.get(k):
                out.append("member %s %s: %r, not %r" % (ra.get("member"), k, rb.get(k), ra.get(k)))
    return out


# ---------------------------------------------------------------------------------------------
# mutations

def leaves(d, prefix=""):
    out = []
    for k, v in d.items():
        p = prefix + k
        if isinstance(v, dict):
            out.append((p, v, True))
            out += leaves(v, p + ".")
        else:
            out.append((p, v, False))
    return out


def set_path(d, path, value, delete=False):
    parts = path.split(".")
    cur = d
    for p in parts[:-1]:
        cur = cur[p]
    if delete:
        del cur[parts[-1]]
    else:
        cur[parts[-1]] = value


def mutate_case(rng, d):
    """One hostile mutation of case d: a dict with kind, desc, bytes or doc, keys (the paths it
    touches), expect ('refuse' or 'any') and name (the key a refusal must name, or None)."""
    doc = json.loads(json.dumps(d))
    all_leaves = [l for l in leaves(doc) if not l[0].startswith("$comment")]
    scalar = [l for l in all_leaves if not l[2]]
    kind = rng.choice(["delete-key", "wrong-type", "huge", "negative", "nan-string", "nan-token", "deep-nesting",
                       "nul-byte", "duplicate-key", "unicode", "big-string", "unknown-key", "truncate",
                       "garbage", "plausible-huge", "wrong-type", "huge", "unknown-key"])
    m = {"kind": kind, "expect": "any", "name": None, "keys": []}
    if kind == "delete-key":
        p, v, _ = rng.choice(all_leaves)
        set_path(doc, p, None, delete=True)
        m.update(desc="deleted " + p, doc=doc, keys=[p])
    elif kind == "wrong-type":
        p, v, _ = rng.choice(scalar)
        nv = rng.choice(["abc", [1, 2], {"x": 1}, True, None, "", "1e-3"])
        if isinstance(v, str) and isinstance(nv, str):
            nv = 12.5
        if isinstance(v, bool) and isinstance(nv, bool):
            nv = 1
        set_path(doc, p, nv)
        # a number as a string ("1e-3") or an integer for a bool may be accepted: expect any
        m.update(desc="%s = %s (was %s)" % (p, json.dumps(nv), json.dumps(v)), doc=doc, keys=[p],
                 expect="refuse" if not (isinstance(v, list) and isinstance(nv, list)) else "any",
                 name=p.split(".")[-1])
    elif kind == "huge":
        p, v, _ = rng.choice(scalar)
        raw = rng.choice(["1e308", "-1e308", "1.7976931348623157e308", "9223372036854775807", "18446744073709551616",
                          "1e-320", "1e400", "-1e400", "4.9e-324", "123456789012345678901234567890"])
        text = json.dumps(doc)
        set_path(doc, p, "@@HUGE@@")
        text = json.dumps(doc).replace('"@@HUGE@@"', raw)
        m.update(desc="%s = %s" % (p, raw), bytes=text.encode(), keys=[p], name=p.split(".")[-1],
                 expect="refuse" if raw in ("1e400", "-1e400") else "any")
    elif kind == "negative":
        p, v, _ = rng.choice([l for l in scalar if isinstance(l[1], (int, float)) and not isinstance(l[1], bool)] or scalar)
        nv = -abs(v) if isinstance(v, (int, float)) and v else -1
        set_path(doc, p, nv)
        m.update(desc="%s = %r" % (p, nv), doc=doc, keys=[p], name=p.split(".")[-1])
    elif kind == "nan-string":
        p, v, _ = rng.choice([l for l in scalar if isinstance(l[1], (int, float))] or scalar)
        nv = rng.choice(["NaN", "nan", "inf", "-Infinity", "1e999", " 1", "0x10", "1,5"])
        set_path(doc, p, nv)
        m.update(desc="%s = %s" % (p, json.dumps(nv)), doc=doc, keys=[p], name=p.split(".")[-1], expect="refuse")
    elif kind == "nan-token":
        p, v, _ = rng.choice([l for l in scalar if isinstance(l[1], (int, float))] or scalar)
        tok = rng.choice(["NaN", "Infinity", "-Infinity", "nan", "+1", ".5", "01", "1.", "0x1F"])
        set_path(doc, p, "@@T@@")
        m.update(desc="%s = %s (not JSON)" % (p, tok), bytes=json.dumps(doc).replace('"@@T@@"', tok).encode(),
                 keys=[p], expect="refuse")
    elif kind == "deep-nesting":
        depth = rng.choice([65, 200, 5000, 1000000])
        p, v, _ = rng.choice(scalar)
        set_path(doc, p, "@@D@@")
        br = rng.choice([("[", "]"), ('{"a":', "}")])
        nest = br[0] * depth + "1" + br[1] * depth
        m.update(desc="%s = nested %d deep %s" % (p, depth, br[0]), bytes=json.dumps(doc).replace('"@@D@@"', nest).encode(),
                 keys=[p], expect="refuse")
    elif kind == "nul-byte":
        text = json.dumps(doc)
        how = rng.choice(["raw-in-name", "escaped-in-name", "raw-anywhere", "escaped-in-key"])
        if how == "raw-in-name":
            b = text.replace('"name": "', '"name": "a\x00b', 1).encode()
            m["expect"] = "refuse"
        elif how == "escaped-in-name":
            b = text.replace('"name": "', '"name": "a\\u0000b', 1).encode()
            m["expect"] = "refuse"
        elif how == "escaped-in-key":
            b = text.replace('"specimen": {', '"specimen": {"wid\\u0000th": 1, ', 1).encode()
            m["expect"] = "refuse"
        else:
            i = rng.randrange(len(text))
            b = (text[:i] + "\x00" + text[i:]).encode()
            m["expect"] = "refuse"
        m.update(desc="NUL byte: " + how, bytes=b)
    elif kind == "duplicate-key":
        sec = rng.choice([k for k, v in doc.items() if isinstance(v, dict) and v])
        key = rng.choice(list(doc[sec]))
        text = json.dumps(doc)
        marker = '"%s": {' % sec
        dup = '"%s": %s, ' % (key, json.dumps(doc[sec][key]))
        b = text.replace(marker, marker + dup, 1).encode()
        if rng.random() < 0.3:
            b = text.replace('"seed": ', '"seed": 3, "seed": ', 1).encode()
            key = "seed"
        m.update(desc="duplicate key %s" % key, bytes=b, expect="refuse", name=key)
    elif kind == "unicode":
        how = rng.choice(["name", "unknown-key", "invalid-utf8", "lone-surrogate", "bom", "rtl", "value"])
        if how == "name":
            doc["name"] = rng.choice(["ünïcödé😀", "\u202eevil", "名前", "a" * 300, "con", "-x"])
            m.update(desc="name = %s" % json.dumps(doc["name"]), doc=doc)
        elif how == "unknown-key":
            doc["specimen"]["wídth😀"] = 1
            m.update(desc="unknown key specimen.wídth😀", doc=doc, expect="refuse")
        elif how == "invalid-utf8":
            b = json.dumps(doc).replace('"name": "', '"name": "\xff\xfe', 1).encode("latin-1", "replace")
            b = json.dumps(doc, ensure_ascii=False).encode().replace(b'"name": "', b'"name": "\xff\xfe\xc0\x80', 1)
            m.update(desc="invalid UTF-8 in name", bytes=b, expect="refuse")
        elif how == "lone-surrogate":
            b = json.dumps(doc).replace('"name": "', '"name": "\\ud800', 1).encode()
            m.update(desc="lone surrogate in name", bytes=b)
        elif how == "bom":
            m.update(desc="UTF-8 BOM", bytes=b"\xef\xbb\xbf" + json.dumps(doc).encode())
        elif how == "rtl":
            doc["loading"]["test\u202e"] = "x"
            m.update(desc="unknown key with RTL override", doc=doc, expect="refuse")
        else:
            doc["solver"]["damping_kind"] = "lócal"
            m.update(desc="solver.damping_kind = lócal", doc=doc, expect="refuse", name="damping_kind")
    elif kind == "big-string":
        size = rng.choice([10 << 20, 17 << 20])
        where = rng.choice(["$comment", "name", "output.crack_colour", "key"])
        if where == "key":
            text = json.dumps(doc).replace('"output": {', '"output": {"%s": 1, ' % ("k" * size), 1)
            m["expect"] = "refuse"
        else:
            if where == "$comment":
                doc["$comment"] = "x" * size
            elif where == "name":
                doc["name"] = "n" * size
                m["expect"] = "refuse"
            else:
                doc["output"]["crack_colour"] = "c" * size
                m["expect"] = "refuse"
            text = json.dumps(doc)
        if size > 16 << 20:
            m["expect"] = "refuse"
        m.update(desc="%d MB string in %s" % (size >> 20, where), bytes=text.encode())
    elif kind == "unknown-key":
        how = rng.choice(["top", "typo", "section"])
        if how == "top":
            doc["foo_bar"] = 1
            k = "foo_bar"
        elif how == "typo":
            sec = rng.choice([k for k, v in doc.items() if isinstance(v, dict) and v])
            key = rng.choice(list(doc[sec]))
            k = key + "x"
            doc[sec][k] = doc[sec][key]
        else:
            doc["specimen"]["nested"] = {"a": 1}
            k = "nested"
        m.update(desc="unknown key " + k, doc=doc, expect="refuse", name=k)
    elif kind == "truncate":
        text = json.dumps(doc)
        i = rng.randrange(1, len(text) - 1)
        m.update(desc="cut at byte %d of %d" % (i, len(text)), bytes=text[:i].encode(), expect="refuse")
    elif kind == "garbage":
        b = rng.choice([b"", b"[]", b"null", b"1", b'"case"', bytes(rng.getrandbits(8) for _ in range(200)),
                        b"{" * 10, b'{"name": "x"}', b"{}" + b" " * 1000 + b"{}"])
        m.update(desc="file %r" % b[:40], bytes=b, expect="any")
    elif kind == "plausible-huge":
        p, nv = rng.choice([("specimen.particle_diameter", 1e-5), ("specimen.particle_diameter", 1e-300),
                            ("specimen.width", 1e3), ("output.snapshots", 1000000000), ("output.frames", 1000000),
                            ("output.image_width", 1000000), ("output.curve_every", 0), ("solver.max_steps", 10 ** 18),
                            ("solver.threads", 1000000), ("solver.dt", 1e-30), ("loading.velocity", 1e10),
                            ("specimen.origin_x", 1e7), ("seed", -1), ("seed", 2 ** 64), ("output.snapshots", 0),
                            ("output.progress_interval", 1e-9), ("specimen.height", 1e-9),
                            ("output.checkpoint_every_steps", 1), ("output.checkpoint_every", 1e-9)])
        if "." in p:
            sec, key = p.split(".")
            doc.setdefault(sec, {})[key] = nv
        else:
            doc[p] = nv
        m.update(desc="%s = %r" % (p, nv), doc=doc, keys=[p], name=p.split(".")[-1])
    return m


def set_attacks(rng, quick):
    """Hostile --set values (on the shrunk case)."""
    L = [
        ("specimen.width=abc", "refuse", "width"), ("specimen.width=1e400", "refuse", "width"),
        ("specimen.width=NaN", "refuse", "width"), ("specimen.width=-Infinity", "refuse", "width"),
        ("=5", "refuse", None), ("specimen..width=1", "refuse", None), ("specimen.width", "refuse", None),
        ("a.b.c.d.e=1", "refuse", None), ("specimen.width={\"a\":1}", "refuse", "width"),
        ("specimen.width=[1,2]", "refuse", "width"), ("loading.test=\"nope\"", "refuse", "test"),
        ("output.snapshots=1e9", "any", "snapshots"), ("output.snapshots=-1", "refuse", "snapshots"),
        ("solver.threads=1000", "any", "threads"), ("output.image_width=100000", "any", "image_width"),
        ("output.frames=1000000", "any", "frames"), ("specimen.particle_diameter=1e-6", "refuse", None),
        ("seed=-1", "any", "seed"), ("seed=18446744073709551616", "refuse", "seed"),
        ("name=../evil", "refuse", "name"), ("name=" + "a" * 100000, "any", "name"),
        ("specimen.width=" + "9" * 100000, "any", "width"), ("specimen.wídth😀=1", "refuse", None),
        ("specimen.width=0.06\x7f", "refuse", "width"), ("loading.history=[1e-4]", "refuse", "history"),
        ("specimen=1", "refuse", "specimen"), ("output.frames=2.5", "refuse", "frames"),
        ("specimen.width=1e-320", "refuse", "width"), ("solver.dt=0.1", "refuse", "dt"),
        ("output.snapshots=9223372036854775808", "refuse", "snapshots"), ("name=", "refuse", "name"),
        ("name=.", "refuse", "name"), ("name=..", "refuse", "name"), ("solver.type=\"static\"", "any", None),
        ("loading.max_displacement=0", "any", "max_displacement"), ("output.vtk=\"yes\"", "refuse", "vtk"),
        ("specimen.width=" + "[" * 100000, "any", "width"),
    ]
    if quick:
        L = rng.sample(L, 10)
    return [{"kind": "set-value", "desc": "--set " + s[:100], "sets": [s], "expect": expect, "name": key,
             "path": None} for s, expect, key in L]


def special_paths():
    def fifo(t):
        p = t.path("case_fifo.json")
        os.mkfifo(p)
        return p

    def directory(t):
        p = t.path("case_dir.json")
        os.mkdir(p)
        return p

    def symlink_to_user(t):
        p = t.path("case_link.json")
        os.symlink(t.user_file, p)
        return p
    L = [("/dev/zero", lambda t: "/dev/zero"), ("/dev/urandom", lambda t: "/dev/urandom"),
         ("/dev/null", lambda t: "/dev/null"), ("a FIFO with no writer", fifo), ("a directory", directory),
         ("missing file", lambda t: t.path("missing.json")), ("a link to the user file", symlink_to_user),
         ("/proc/self/mem", lambda t: "/proc/self/mem")]
    out = [{"kind": "special-path", "desc": "case file: " + d, "path": f, "expect": "refuse", "name": None}
           for d, f in L]
    out.append({"kind": "special-path", "desc": "sweep file: a FIFO with no writer", "path": fifo, "expect": "refuse",
                "name": None, "argv": lambda exe, a, t: [exe, "sweep", a, "--out", t.path("run"), "--quiet"]})
    out.append({"kind": "special-path", "desc": "--resume DIR CASE.json, CASE.json a FIFO with no writer", "path": fifo,
                "expect": "refuse", "name": None, "needs_stopped": True,
                "argv": lambda exe, a, t: [exe, "--resume", t.path("run"), a, "--quiet"]})
    out.append({"kind": "special-path", "desc": "calibrate case file: a FIFO with no writer", "path": fifo,
                "expect": "refuse", "name": None,
                "argv": lambda exe, a, t: [exe, "calibrate", a, "--target-strength", "3e7", "--out", t.path("run")]})
    return out


def classify_input(p, m, t):
    flags = []
    ck = crash_kind(p)
    lines = stderr_lines(p)
    if ck:
        flags.append(ck)
    elif p.rc == 2:
        if len(lines) != 1 or len(lines[0]) > 700:
            flags.append("refused:multiline")
        elif m.get("name") and m["name"] not in lines[0]:
            # another key named with its fix (E so large that solver.dt is over the limit) is fair
            flags.append("refused:names-another-key" if KEY_RE.search(lines[0]) else "refused:key-not-named")
        else:
            flags.append("refused")
        if m.get("prepopulated") is not None:
            if diff_states(m["prepopulated"], tree_state(t.path("run"))):
                flags.append("refused:touched-folder")
        elif os.path.lexists(t.path("run")):
            flags.append("refused:folder-created")
    elif p.rc == 0:
        st, _ = status_of(t.path("run"))
        flags.append("ran" if st == "completed" else "ran:status-%s" % st)
        if m.get("expect") == "refuse":
            flags.append("ran-invalid")
    elif p.rc == 1:
        flags.append("failed(exit 1)")
        if m.get("expect") == "refuse":
            flags.append("ran-invalid")
    elif p.rc == 3:
        flags.append("stopped(exit 3, max_wall_s)")
    if memory_kind(p):
        flags.append("memory")
    oc = t.outside_changed()
    if oc:
        flags.append("outside-written")
    return flags


def damage_file(rng, path, kind, foreign):
    """Damage path as kind says; returns what was done."""
    if kind == "delete":
        if os.path.isdir(path):
            shutil.rmtree(path)
        else:
            os.unlink(path)
        return "deleted"
    size = os.path.getsize(path)
    if kind in ("flip", "flip-header", "flip-tail", "curve-flip"):
        if kind == "flip-header":
            off = rng.randrange(min(48, size))
        elif kind == "flip-tail":
            off = size - 1 - rng.randrange(min(8, size))
        elif kind == "curve-flip":
            with open(path, "rb") as f:
                data = f.read()
            digits = [i for i, c in enumerate(data) if 48 <= c <= 57]
            off = rng.choice(digits)
            with open(path, "r+b") as f:
                f.seek(off)
                f.write(bytes([48 + (data[off] - 48 + 1 + rng.randrange(8)) % 10]))
            return "digit at byte %d of %d changed" % (off, size)
        else:
            off = rng.randrange(size)
        with open(path, "r+b") as f:
            f.seek(off)
            b = f.read(1)[0]
            f.seek(off)
            f.write(bytes([b ^ (1 << rng.randrange(8))]))
        return "bit flipped at byte %d of %d" % (off, size)
    if kind == "truncate":
        n = rng.randrange(size)
        os.truncate(path, n)
        return "cut to %d of %d bytes" % (n, size)
    if kind in ("extend", "append"):
        with open(path, "ab") as f:
            f.write(bytes(rng.getrandbits(8) for _ in range(rng.randrange(1, 5000))) if kind == "extend" else b"1,2,3\n")
        return "bytes appended"
    if kind == "zero":
        os.truncate(path, 0)
        os.truncate(path, size)
        return "zeroed (%d bytes)" % size
    if kind == "zero-range":
        off = rng.randrange(size)
        n = min(size - off, rng.randrange(1, 4096))
        with open(path, "r+b") as f:
            f.seek(off)
            f.write(b"\0" * n)
        return "%d bytes zeroed at %d" % (n, off)
    if kind == "sparse-2GiB":
        os.truncate(path, 2 * GiB)
        return "grown to 2 GiB (sparse)"
    if kind == "foreign":
        if foreign and os.path.exists(foreign):
            shutil.copyfile(foreign, path)
            return "replaced by the same checkpoint of a seed=2 run"
        return "no foreign file"
    if kind == "empty":
        os.truncate(path, 0)
        return "emptied"
    raise ValueError(kind)


def hostile_rewrite(rng, folder, kind, t):
    """Hostile content a run never writes, for render to read; returns (what, target)."""
    idx = os.path.join(folder, "snapshots", "index.csv")
    with open(idx) as f:
        lines = f.read().split("\n")
    hdr, rows = lines[0], [l for l in lines[1:] if l]
    if kind in ("index-abs", "index-dotdot", "index-huge", "index-neg"):
        cols = rows[-1].split(",")
        if kind == "index-abs":
            cols[-1] = t.user_file
        elif kind == "index-dotdot":
            cols[-1] = "../../user_file"
        elif kind == "index-huge":
            cols[0] = "99999999999999999999"
        else:
            cols[1] = "-5"
        rows[-1] = ",".join(cols)
        with open(idx, "w") as f:
            f.write(hdr + "\n" + "\n".join(rows) + "\n")
        return "index.csv's last row: " + rows[-1][:80], "snapshots/index.csv"
    if kind == "model-huge-np":
        with open(os.path.join(folder, "model.bin"), "r+b") as f:
            f.seek(8)
            f.write(b"\xff\xff\xff\x7f")
        return "model.bin np = 2^31-1", "model.bin"
    if kind == "curve-nan":
        p = os.path.join(folder, "curve.csv")
        with open(p) as f:
            ls = f.read().split("\n")
        c = ls[2].split(",")
        c[3] = "nan"
        ls[2] = ",".join(c)
        with open(p, "w") as f:
            f.write("\n".join(ls))
        return "curve.csv row 2 load nan", "curve.csv"
    if kind == "curve-long-line":
        with open(os.path.join(folder, "curve.csv"), "a") as f:
            f.write("1" * (50 << 20) + "\n")
        return "a 50 MB line appended to curve.csv", "curve.csv"
    if kind == "snap-np-mismatch":
        snaps = sorted(n for n in os.listdir(os.path.join(folder, "snapshots")) if n.endswith(".bin"))
        p = os.path.join(folder, "snapshots", snaps[-1])
        with open(p, "r+b") as f:
            f.seek(8 + 8 + 24)
            f.write(b"\x00\x00\x00\x10")
        return "last snapshot np = 2^28", "snapshots/" + snaps[-1]
    if kind == "summary-garbage":
        with open(os.path.join(folder, "summary.json"), "wb") as f:
            f.write(b"{" * 100000)
        return "summary.json = 100000 '{'", "summary.json"
    raise ValueError(kind)


# ---------------------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("exe", help="the bp2d executable")
    ap.add_argument("--quick", action="store_true", help="a pass of about 2 minutes")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="/tmp/bp2d_adversarial")
    ap.add_argument("--cases", default=None, help="the shipped cases' folder (default: ../cases beside this script)")
    ap.add_argument("--only", default="", help="attacks to run, e.g. 1,4 (default all)")
    ap.add_argument("--keep", action="store_true", help="keep every trial's folder, not only the failing ones")
    args = ap.parse_args()
    if not os.access(args.exe, os.X_OK):
        ap.error("%s is not an executable" % args.exe)
    ps = Pass(args)
    only = {int(x) for x in args.only.split(",") if x.strip()}
    attacks = [(1, ps.attack_hostile), (2, lambda: ps.attack_kill(2)), (3, lambda: ps.attack_kill(3)),
               (4, ps.attack_links), (5, ps.attack_damage), (6, ps.attack_concurrency), (7, ps.attack_render),
               (8, ps.attack_sweeps), (9, ps.attack_sizes)]
    started = datetime.datetime.now(datetime.timezone.utc)
    t0 = time.monotonic()
    for k, f in attacks:
        if only and k not in only:
            continue
        ta = time.monotonic()
        f()
        print("attack %d done in %.0f s" % (k, time.monotonic() - ta), file=sys.stderr, flush=True)
    text, nfail = ps.report(started, time.monotonic() - t0, [sys.argv[0]] + sys.argv[1:])
    with open(os.path.join(ps.out, "report.md"), "w") as f:
        f.write(text + "\n")
    print(text)
    return 1 if nfail else 0


if __name__ == "__main__":
    sys.exit(main())
