# SPDX-License-Identifier: MIT
"""Tests for bp2d.Simulation, the engine in process (bp2d._core, python/bp2d_module.cpp), against
runs of this build's bp2d binary: the same folder byte for byte, the same state at a snapshot's
step, callbacks, errors with the command line's message, the arrays as views.
    BP2D_EXE=build/bp2d BP2D_CORE_DIR=build/python/bp2d PYTHONPATH=tools/python \\
        /usr/bin/python3 -m unittest discover -s tools/python/tests"""

import gc
import hashlib
import json
import os
import shutil
import subprocess
import tempfile
import threading
import time
import unittest

import numpy as np

import bp2d

from common import TempCase  # the tests folder is on the path (unittest discover -s)

# the fields of summary.json that cannot repeat (tools/same_outputs.py)
VOLATILE = {"wall_s", "estimated_wall_s", "stage_wall_s", "provenance"}
# a specimen that breaks, small: the cube's material
BREAKS = {"name": "breaks", "specimen": {"width": 0.03, "height": 0.03},
          "loading": {"max_displacement": 3e-4}, "output": {"snapshots": 4, "vtk": True}}
SMALL = {"name": "small", "specimen": {"width": 0.02, "height": 0.02},
         "loading": {"max_displacement": 2e-5}, "solver": {"dt": 1e-6}, "output": {"snapshots": 3}}

# the extension must be there when CMake built it (the CTest entry says so): never skipped then
REQUIRED = os.environ.get("BP2D_REQUIRE_CORE") == "1"


def digests(top):
    out = {}
    for d, _, files in os.walk(top):
        for f in files:
            p = os.path.join(d, f)
            if f == "summary.json":
                with open(p) as fh:
                    s = json.load(fh)
                for k in VOLATILE:
                    s.pop(k, None)
                data = json.dumps(s, sort_keys=True).encode()
            else:
                with open(p, "rb") as fh:
                    data = fh.read()
            out[os.path.relpath(p, top)] = hashlib.sha256(data).hexdigest()
    return out


def cli(*args):
    return subprocess.run([bp2d.bp2d_executable()] + [str(a) for a in args], stdout=subprocess.PIPE,
                          stderr=subprocess.PIPE, text=True)


@unittest.skipUnless(bp2d.core_available() or REQUIRED, "bp2d._core not built")
class Base(TempCase):
    prefix = "bp2d_sim_"

    def assertSameFolders(self, a, b):
        da, db = digests(a), digests(b)
        self.assertEqual(sorted(da), sorted(db), "the two folders hold other files")
        self.assertGreater(len(da), 8)
        differ = [k for k in da if da[k] != db[k]]
        self.assertEqual(differ, [], "files that differ between the CLI's run and Python's")


class SameFolderAsTheCli(Base):
    def test_a_case_file_run_from_python_writes_the_cli_folder(self):
        case = self.case(BREAKS)
        self.assertEqual(cli(case, "--out", os.path.join(self.tmp, "cli"), "--quiet").returncode, 0)
        r = bp2d.Simulation(case).run(out=os.path.join(self.tmp, "py"), quiet=True)
        self.assertIsInstance(r, bp2d.Run)
        self.assertEqual(r.status, "completed")
        self.assertGreater(r.summary["broken_beams"], 0)  # a run with cracks, snapshots and ParaView files
        self.assertTrue(os.path.isfile(os.path.join(self.tmp, "py", "vtk", "states.pvd")))
        self.assertSameFolders(os.path.join(self.tmp, "cli"), os.path.join(self.tmp, "py"))

    def test_a_dict_with_seed_and_overrides_equals_the_cli_with_set(self):
        body = dict(BREAKS, specimen={"width": 0.03, "height": 0.03, "packing": "random"})
        case = self.case(body)
        self.assertEqual(cli(case, "--out", os.path.join(self.tmp, "cli"), "--quiet", "--set", "seed=5",
                             "--set", "loading.platen_friction=0.2").returncode, 0)
        bp2d.Simulation(body, seed=5, overrides={"loading.platen_friction": 0.2}).run(
            out=os.path.join(self.tmp, "py"), quiet=True)
        self.assertSameFolders(os.path.join(self.tmp, "cli"), os.path.join(self.tmp, "py"))

    def test_images_too_when_the_case_asks(self):
        body = dict(SMALL, output={"snapshots": 3, "frames": 2, "image_width": 160})
        case = self.case(body)
        rc = cli(case, "--out", os.path.join(self.tmp, "cli"), "--quiet")
        self.assertEqual(rc.returncode, 0, rc.stderr)
        bp2d.Simulation(case).run(out=os.path.join(self.tmp, "py"), quiet=True)
        if not os.path.isdir(os.path.join(self.tmp, "cli", "frames")):
            self.skipTest("this bp2d was built without the renderer")
        self.assertTrue(os.path.isfile(os.path.join(self.tmp, "py", "crack_history.png")))
        self.assertSameFolders(os.path.join(self.tmp, "cli"), os.path.join(self.tmp, "py"))

    def test_the_folder_rules_are_the_cli_s(self):
        case = self.case(SMALL)
        out = os.path.join(self.tmp, "py")
        bp2d.Simulation(case).run(out=out, quiet=True)
        with self.assertRaises(bp2d.CaseError) as e:
            bp2d.Simulation(case).run(out=out, quiet=True)  # an earlier run: --overwrite needed
        self.assertIn("--overwrite", str(e.exception))
        bp2d.Simulation(case).run(out=out, overwrite=True, quiet=True)


class SteppingEqualsTheRun(Base):
    def test_the_state_after_n_steps_is_the_cli_snapshot_of_step_n(self):
        case = self.case(BREAKS)
        out = os.path.join(self.tmp, "cli")
        self.assertEqual(cli(case, "--out", out, "--quiet").returncode, 0)
        run = bp2d.read_run(out)
        steps = [int(s) for s in run.snapshots["step"]]
        k = next(i for i, s in enumerate(steps) if s > 100)  # a stage with beams broken or near it
        snap = run.snapshot(k)
        sim = bp2d.Simulation(case)
        sim.step(100)
        sim.step(snap["step"] - 100)
        self.assertEqual(sim.step_count, snap["step"])
        for key, arr in (("ux", sim.ux), ("uy", sim.uy), ("theta", sim.rotations), ("vx", sim.vx),
                         ("vy", sim.vy), ("omega", sim.angular_velocities)):
            np.testing.assert_array_equal(arr, snap[key], err_msg=key)
        np.testing.assert_array_equal(sim.beam_status, snap["beam_status"])
        self.assertEqual(sim.time, snap["time"])
        self.assertEqual(sim.load, snap["load"])
        self.assertEqual(sim.displacement, snap["displacement"])
        m = run.model
        np.testing.assert_array_equal(sim.positions, np.column_stack([m["x0"] + snap["ux"], m["y0"] + snap["uy"]]))
        np.testing.assert_array_equal(sim.velocities, np.column_stack([snap["vx"], snap["vy"]]))
        self.assertEqual(sim.broken_beams, int(np.count_nonzero((snap["beam_status"] == 1) | (snap["beam_status"] == 2))))
        np.testing.assert_array_equal(sim.radii, m["radius"])
        np.testing.assert_array_equal(sim.beams, np.column_stack([m["beam_i"], m["beam_j"]]))


class Callbacks(Base):
    def test_every_k_steps_in_step(self):
        sim = bp2d.Simulation(self.case(SMALL))
        seen, other = [], []
        sim.add_callback(10, lambda s: seen.append((s.step_count, s.load)))
        sim.add_callback(7, lambda s: other.append(s.step_count))
        sim.step(30)
        sim.step(70)
        self.assertEqual([s for s, _ in seen], list(range(10, 101, 10)))
        self.assertEqual(other, list(range(7, 101, 7)))
        self.assertEqual(seen[-1][1], sim.load)  # the callback saw the state of its step

    def test_every_k_steps_in_run_with_the_run_s_state(self):
        case = self.case(SMALL)
        sim = bp2d.Simulation(case)
        seen = []
        sim.add_callback(25, lambda s: seen.append((s.step_count, s.displacement, s.positions.copy(), s.rotations.flags.owndata)))
        r = sim.run(out=os.path.join(self.tmp, "py"), quiet=True)
        steps = r.summary["steps"]
        self.assertEqual([s for s, *_ in seen], list(range(25, steps + 1, 25)))
        self.assertTrue(all(own for *_, own in seen))  # copies inside run(): the run's state ends with it
        self.assertGreater(seen[-1][1], seen[0][1])     # the platen moved on between them
        # and the callbacks did not change the run: the CLI's folder
        self.assertEqual(cli(case, "--out", os.path.join(self.tmp, "cli"), "--quiet").returncode, 0)
        self.assertSameFolders(os.path.join(self.tmp, "cli"), os.path.join(self.tmp, "py"))

    def test_a_callback_that_raises_stops_the_run_resumable(self):
        sim = bp2d.Simulation(self.case(SMALL))

        def stop(s):
            if s.step_count >= 20:
                raise RuntimeError("enough")
        sim.add_callback(10, stop)
        out = os.path.join(self.tmp, "py")
        with self.assertRaisesRegex(RuntimeError, "enough"):
            sim.run(out=out, quiet=True)
        s = bp2d.read_summary(os.path.join(out, "summary.json"))
        self.assertEqual(s["status"], "interrupted")
        self.assertEqual(s["steps"], 20)
        rc = cli("--resume", out, "--quiet")  # the checkpoint continues it to the end
        self.assertEqual(rc.returncode, 0, rc.stderr)
        self.assertEqual(bp2d.read_summary(os.path.join(out, "summary.json"))["status"], "completed")

    def test_every_must_be_positive(self):
        sim = bp2d.Simulation(self.case(SMALL))
        with self.assertRaises(bp2d.CaseError):
            sim.add_callback(0, print)


class BadInput(Base):
    def cli_message(self, *args):
        p = cli(*args)
        self.assertEqual(p.returncode, 2, p.stderr)
        line = p.stderr.strip().splitlines()[-1]
        self.assertTrue(line.startswith("bp2d: error: "), line)
        return line[len("bp2d: error: "):]

    def test_the_cli_s_one_line_message(self):
        bad = dict(SMALL, specimen={"width": -0.02, "height": 0.02})
        path = self.case(bad)
        want = self.cli_message(path)
        self.assertIn("specimen.width", want)
        for given in (path, bad):
            with self.assertRaises(bp2d.CaseError) as e:
                bp2d.Simulation(given)
            self.assertIsInstance(e.exception, ValueError)
            self.assertEqual(str(e.exception), want)

    def test_overrides_unit_slips_and_json_as_the_cli(self):
        path = self.case(SMALL)
        want = self.cli_message(path, "--set", "loading.velocity=-1")
        with self.assertRaises(bp2d.CaseError) as e:
            bp2d.Simulation(path, overrides={"loading.velocity": -1})
        self.assertEqual(str(e.exception), want)
        with self.assertRaises(bp2d.CaseError) as e:
            bp2d.Simulation(path, overrides=["loading.velocity=-1"])
        self.assertEqual(str(e.exception), want)
        slip = self.cli_message(path, "--set", "material.E_matrix=30")  # GPa typed as Pa
        with self.assertRaises(bp2d.CaseError) as e:
            bp2d.Simulation(path, overrides={"material__E_matrix": 30})
        self.assertEqual(str(e.exception), slip)
        broken = os.path.join(self.tmp, "broken.json")
        with open(broken, "w") as f:
            f.write('{"name": "x",\n "specimen": {"width": 0.02,,}}')
        want = self.cli_message(broken)
        with self.assertRaises(bp2d.CaseError) as e:
            bp2d.Simulation(broken)
        self.assertEqual(str(e.exception), want)
        with self.assertRaises(bp2d.CaseError):
            bp2d.Simulation(os.path.join(self.tmp, "missing.json"))

    def test_misuse(self):
        sim = bp2d.Simulation(self.case(SMALL))
        with self.assertRaises(bp2d.CaseError):
            sim.step(-1)
        sim.step(3)
        with self.assertRaisesRegex(RuntimeError, "from its start"):
            sim.run(out=os.path.join(self.tmp, "a"), quiet=True)
        fresh = bp2d.Simulation(self.case(SMALL))
        fresh.run(out=os.path.join(self.tmp, "b"), quiet=True)
        with self.assertRaisesRegex(RuntimeError, "read_run"):
            fresh.step(1)
        static = bp2d.Simulation(self.case(dict(SMALL, solver={"type": "static"})))
        with self.assertRaisesRegex(bp2d.CaseError, "solver.type"):
            static.step(1)


# the tension test's grips as groups (tests/shapes_test.cpp): the top pulled up, x free
GROUPS = {"name": "pull", "specimen": {"width": 0.03, "height": 0.03},
          "groups": {"bottom": {"edge": "bottom"}, "top": {"edge": "top"}},
          "loading": {"max_displacement": 2e-5,
                      "groups": {"bottom": {"velocity": [0, 0], "rotation": "held"},
                                 "top": {"velocity": [None, 0.05], "rotation": "held"}}},
          "solver": {"dt": 1e-6}, "output": {"snapshots": 3}}


class Groups(Base):
    def test_a_group_s_velocity_changed_between_steps(self):
        sim = bp2d.Simulation(GROUPS)
        top = sim.group("top")
        self.assertEqual(top.velocity, (None, 0.05))
        y = sim.positions[top.particles, 1]
        self.assertGreater(len(y), 3)
        np.testing.assert_allclose(y, y.max(), atol=sim.radii.max())  # the top row
        sim.step(100)
        # the displacement of the last force pass: one step behind the motion
        d1 = top.displacement[1]
        self.assertAlmostEqual(d1, 99 * sim.dt * 0.05, delta=1e-9 * d1)
        self.assertGreater(top.reaction[1], 0)  # the lattice's pull on the grip (curve.csv's top_fy_N)
        self.assertEqual(top.reaction[1], sim.load)  # the control group's reaction is the load
        top.velocity = (None, 0.1)
        self.assertEqual(top.velocity, (None, 0.1))
        sim.step(100)
        self.assertAlmostEqual(top.displacement[1] - d1, sim.dt * (0.05 + 99 * 0.1), delta=1e-9 * d1)
        self.assertEqual(sim.group("bottom").velocity, (0.0, 0.0))
        with self.assertRaisesRegex(bp2d.CaseError, "free in the case"):
            top.velocity = (0, 0.1)
        with self.assertRaisesRegex(bp2d.CaseError, "prescribed by the case"):
            top.velocity = (None, None)
        with self.assertRaisesRegex(bp2d.CaseError, "no such group"):
            sim.group("left")
        with self.assertRaisesRegex(bp2d.CaseError, r"\.force: the y component is free"):
            top.force = (None, 1.0)

    def test_unchanged_groups_step_as_the_cli_runs(self):
        case = self.case(GROUPS)
        out = os.path.join(self.tmp, "cli")
        self.assertEqual(cli(case, "--out", out, "--quiet").returncode, 0)
        run = bp2d.read_run(out)
        snap = run.snapshot(-1)
        sim = bp2d.Simulation(case)
        sim.step(snap["step"])
        np.testing.assert_array_equal(sim.uy, snap["uy"])
        self.assertEqual(sim.load, snap["load"])


class Arrays(Base):
    def test_views_on_the_engine_state_kept_alive(self):
        sim = bp2d.Simulation(self.case(SMALL))
        views = {"ux": sim.ux, "uy": sim.uy, "vx": sim.vx, "vy": sim.vy, "rotations": sim.rotations,
                 "angular_velocities": sim.angular_velocities, "beam_status": sim.beam_status, "radii": sim.radii}
        for name, a in views.items():
            self.assertFalse(a.flags.owndata, name)
            self.assertFalse(a.flags.writeable, name)
            self.assertIs(a.base, sim, name)
            self.assertTrue(np.shares_memory(a, getattr(sim, name)), name)
        self.assertEqual(views["beam_status"].dtype, np.uint8)
        before = views["uy"].copy()
        sim.step(50)
        self.assertFalse(np.array_equal(views["uy"], before))  # the view shows the state after step()
        np.testing.assert_array_equal(views["uy"], sim.displacements[:, 1])
        with self.assertRaises(ValueError):
            views["ux"][0] = 1.0  # read-only
        # copies, said so: (n, 2) of two vectors
        for a in (sim.positions, sim.velocities, sim.displacements, sim.beams):
            self.assertTrue(a.flags.owndata)
            self.assertEqual(a.shape[1], 2)
        self.assertEqual(sim.positions.shape, (sim.particles, 2))
        uy = views["uy"]
        want = uy.copy()
        del sim, views
        gc.collect()
        np.testing.assert_array_equal(uy, want)  # the view keeps the simulation alive

    def test_stepping_releases_the_gil(self):
        sim = bp2d.Simulation(self.case(SMALL))
        sim.step(1)
        ticks, stop = [], threading.Event()

        def count():
            while not stop.is_set():
                ticks.append(time.perf_counter())
                time.sleep(0.001)
        t = threading.Thread(target=count)
        t.start()
        time.sleep(0.05)
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < 0.3:
            sim.step(200)
        t1 = time.perf_counter()
        stop.set()
        t.join()
        inside = [x for x in ticks if t0 < x < t1]
        self.assertGreater(len(inside), 10, "the other thread did not run while stepping")


if __name__ == "__main__":
    unittest.main()
