# SPDX-License-Identifier: MIT
"""Tests for tools/python/bp2d: every reader against a real run of the bp2d binary ($BP2D_EXE or
build/bp2d), the run/sweep wrappers and the sweep plots.
    BP2D_EXE=build/bp2d PYTHONPATH=tools/python /usr/bin/python3 -m unittest discover -s tools/python/tests"""

import json
import os
import shutil
import struct
import tempfile
import unittest

import numpy as np

import bp2d

from common import TempCase  # the tests folder is on the path (unittest discover -s)

SMALL = {"name": "small", "specimen": {"width": 0.02, "height": 0.02},
         "loading": {"max_displacement": 2e-5}, "solver": {"dt": 1e-6}, "output": {"snapshots": 3}}
# a specimen that breaks: the cube's material, smaller
BREAKS = {"name": "breaks", "specimen": {"width": 0.03, "height": 0.03},
          "loading": {"max_displacement": 4e-4}, "output": {"snapshots": 4}}


class Base(TempCase):
    prefix = "bp2d_python_"


class ReadRun(Base):
    def test_every_file_of_a_run(self):
        r = bp2d.run(self.case(BREAKS), os.path.join(self.tmp, "run"), seed=3, loading__platen_friction=0.1)
        s = r.summary
        self.assertEqual(s["status"], "completed")
        self.assertEqual(r.case["seed"], 3)
        self.assertEqual(r.case["loading"]["platen_friction"], 0.1)
        self.assertGreater(s["broken_beams"], 0)

        c = r.curve
        self.assertEqual(list(c)[:4], ["step", "time_s", "displacement_m", "load_N"])
        self.assertEqual(c["step"].dtype, np.int64)
        self.assertAlmostEqual(float(c["load_N"].max()), s["peak_load_N"], delta=1e-9 * s["peak_load_N"])
        self.assertEqual(int(c["broken_beams"][-1]), s["broken_beams"])

        k = r.cracks
        self.assertEqual(len(k["beam"]), s["broken_beams"])
        self.assertTrue(set(k["mode"].tolist()) <= {"tension", "compression"})
        self.assertTrue(set(k["type"].tolist()) <= {"matrix", "reinforcing", "bond"})

        m = r.model
        self.assertEqual(m["np"], s["particles"])
        self.assertEqual(m["nb"], s["beams"])
        self.assertEqual(len(m["x0"]), m["np"])
        self.assertTrue(np.all(m["beam_i"] < m["beam_j"]))
        self.assertAlmostEqual(m["thickness"], r.case["specimen"]["thickness"])
        # a crack's (i, j) are the model's beam ends
        b = k["beam"][0]
        self.assertEqual((m["beam_i"][b], m["beam_j"][b]), (k["i"][0], k["j"][0]))

        idx = r.snapshots
        self.assertGreaterEqual(len(idx["file"]), 4)
        last = r.snapshot(-1)
        self.assertEqual(last["step"], int(idx["step"][-1]))
        self.assertEqual(len(last["ux"]), m["np"])
        self.assertEqual(len(last["beam_status"]), m["nb"])
        self.assertEqual(int(np.count_nonzero((last["beam_status"] == 1) | (last["beam_status"] == 2))),
                         int(idx["broken_beams"][-1]))
        self.assertAlmostEqual(last["displacement"], float(idx["displacement_m"][-1]))
        first = r.snapshot(0)
        self.assertLess(first["step"], last["step"])
        with self.assertRaises(IndexError):
            r.snapshot(len(idx["file"]))

        f = r.fractal
        self.assertEqual(f["stage"][-1], "peak")
        self.assertAlmostEqual(float(f["D"][-1]), s["fractal_dimension_at_peak"])
        self.assertIn("eps_m", r.fractal_boxes)

    def test_damaged_and_foreign_files_are_refused(self):
        r = bp2d.run(self.case(SMALL), os.path.join(self.tmp, "run"))
        model = r.path("model.bin")
        with open(model, "rb") as f:
            data = f.read()
        cut = os.path.join(self.tmp, "cut.bin")
        with open(cut, "wb") as f:
            f.write(data[:len(data) // 2])
        with self.assertRaisesRegex(ValueError, "cut short"):
            bp2d.read_model(cut)
        with self.assertRaisesRegex(ValueError, "not a bp2d BP2DSNP1"):
            bp2d.read_snapshot(model)
        with self.assertRaises(FileNotFoundError):
            bp2d.read_run(self.tmp)

    def test_model_layout_by_hand(self):
        # one particle, no beam, one void: the layout of docs/outputs.md written out here
        data = (b"BP2DMOD1" + struct.pack("<II", 1, 0) + struct.pack("<7d", 0.05, 0, 1, 0, 2, 1, 2) +
                struct.pack("<3d", 0.5, 0.6, 0.1) + bytes([1]) + struct.pack("<I", 1) + struct.pack("<3d", 0.2, 0.3, 0.05))
        path = os.path.join(self.tmp, "model.bin")
        with open(path, "wb") as f:
            f.write(data)
        m = bp2d.read_model(path)
        self.assertEqual((m["np"], m["nb"], m["top"], m["nominal_height"]), (1, 0, 2.0, 2.0))
        self.assertEqual((m["x0"][0], m["y0"][0], m["radius"][0], m["particle_type"][0]), (0.5, 0.6, 0.1, 1))
        self.assertEqual((m["void_x"][0], m["void_y"][0], m["void_r"][0]), (0.2, 0.3, 0.05))

    def test_failed_run_raises_with_its_exit_code(self):
        with self.assertRaises(bp2d.RunError) as e:
            bp2d.run(self.case(SMALL), os.path.join(self.tmp, "run"), **{"specimen.width": -1})
        self.assertEqual(e.exception.code, 2)
        self.assertIn("specimen.width", e.exception.stderr)

    def test_read_csv_types(self):
        path = os.path.join(self.tmp, "t.csv")
        with open(path, "w") as f:
            f.write("a,b,c\n1,2.5,x\n3,,y\n")
        t = bp2d.read_csv(path)
        self.assertEqual(t["a"].dtype, np.int64)
        self.assertTrue(np.isnan(t["b"][1]))
        self.assertEqual(t["c"].tolist(), ["x", "y"])
        self.assertEqual(bp2d.read_rows(path)[1], {"a": "3", "b": "", "c": "y"})


class Sweep(Base):
    def test_sweep_runs_collects_and_plots(self):
        self.case(SMALL, "small.json")
        sweep_file = self.case({"base": "small.json", "vary": {"loading.platen_friction": [0.1, 0.3]}, "seeds": 2,
                                "plots": [{"x": "loading.platen_friction", "y": "peak_stress_Pa"},
                                          {"x": "loading.platen_friction", "y": "peak_stress_Pa", "kind": "box"}]},
                               "sweep.json")
        out = os.path.join(self.tmp, "out")
        s = bp2d.sweep(sweep_file, out, jobs=2)
        self.assertEqual(len(s), 4)
        self.assertEqual(s.params, ["loading.platen_friction", "seed"])
        self.assertEqual(s.table["folder"].tolist(), ["0000", "0001", "0002", "0003"])
        self.assertTrue(s.completed().all())
        self.assertEqual(s.table["seed"].tolist(), [1, 2, 1, 2])
        self.assertEqual(s.table["loading.platen_friction"].tolist(), [0.1, 0.1, 0.3, 0.3])
        for i in range(4):
            self.assertEqual(s.table["peak_load_N"][i], s.run(i).summary["peak_load_N"])
        # bp2d sweep drew the sweep file's plots
        self.assertTrue(os.path.isfile(os.path.join(out, "plots", "peak_stress_Pa-vs-loading.platen_friction.png")))
        again = bp2d.collect(out)
        self.assertEqual(again.table["peak_load_N"].tolist(), s.table["peak_load_N"].tolist())
        path = bp2d.plot.plot(again, "seed", "broken_beams", kind="box", path=os.path.join(self.tmp, "b.png"))
        self.assertGreater(os.path.getsize(path), 1000)
        series = bp2d.plot.groups(again, "loading.platen_friction", "peak_load_N")[""]
        self.assertEqual([v for v, _ in series], [0.1, 0.3])
        self.assertEqual([len(ys) for _, ys in series], [2, 2])
        with self.assertRaises(KeyError):
            bp2d.plot.plot(again, "nope", "peak_load_N")


class SweepPlotLabels(Base):
    """bp2d.plot on a hand-written sweep folder: names and units on the axes, values scaled to
    them, no offset; the Figure returned."""

    def test_labels_units_and_figure(self):
        d = os.path.join(self.tmp, "sw")
        os.makedirs(d)
        with open(os.path.join(d, "sweep.json"), "w") as f:
            json.dump({"name": "sw", "columns": ["specimen.height", "seed"],
                       "members": [{"folder": "%04d" % i} for i in range(4)]}, f)
        rows = ["member,folder,status,specimen.height,seed,failure_peak_stress_Pa,peak_load_N"]
        for i, (h, seed) in enumerate([(0.06, 1), (0.06, 2), (0.12, 1), (0.12, 2)]):
            rows.append("%d,%04d,completed,%g,%d,%g,%g" % (i, i, h, seed, 30.1e6 + 1e4 * i, 8130 + i))
        with open(os.path.join(d, "sweep.csv"), "w") as f:
            f.write("\n".join(rows) + "\n")
        self.assertEqual(bp2d.plot.label("failure_peak_stress_Pa"), ("Failure peak stress [MPa]", 1e-6))
        self.assertEqual(bp2d.plot.label("materials.bond.E"), ("materials.bond.E [GPa]", 1e-9))
        self.assertEqual(bp2d.plot.label("lateral_stress_Pa")[0], "lateral stress [MPa]")
        fig = bp2d.plot.plot(d, "specimen.height", "failure_peak_stress_Pa", path=os.path.join(self.tmp, "p.png"))
        from matplotlib.figure import Figure
        self.assertIsInstance(fig, Figure)
        self.assertEqual(fig.path, os.path.join(self.tmp, "p.png"))
        self.assertGreater(os.path.getsize(fig), 1000)  # the figure is its PNG's path too
        ax = fig.axes[0]
        self.assertEqual(ax.get_xlabel(), "Specimen height [mm]")
        self.assertEqual(ax.get_ylabel(), "Failure peak stress [MPa]")
        # values in the axis' units: heights 60 and 120 mm, stresses about 30.1 MPa
        line = ax.get_lines()[0]
        self.assertEqual(list(line.get_xdata()), [60.0, 120.0])
        self.assertAlmostEqual(line.get_ydata()[0], 30.105, places=6)
        fig.canvas.draw()
        self.assertEqual(ax.yaxis.get_major_formatter().get_offset(), "")
        by = bp2d.plot.plot(d, "seed", "peak_load_N", by="specimen.height", path=os.path.join(self.tmp, "q.png"))
        self.assertEqual(by.axes[0].get_ylabel(), "Largest load [kN]")
        self.assertIn("Specimen height [mm] = 60", [t.get_text() for t in by.axes[0].get_legend().get_texts()])


if __name__ == "__main__":
    unittest.main()
