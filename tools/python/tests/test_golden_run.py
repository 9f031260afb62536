# SPDX-License-Identifier: MIT
"""bp2d.read_model and bp2d.read_snapshot against the golden run committed in tests/data/golden_run
(the same bytes and expected values tests/run_format_test.cpp checks the renderer's reader with):
a change of the binary layout (engine/io/run_format.h) that the Python readers do not follow fails
here. No bp2d binary needed.
    PYTHONPATH=tools/python /usr/bin/python3 -m unittest discover -s tools/python/tests"""

import csv
import json
import os
import unittest

import numpy as np

import bp2d

GOLDEN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tests", "data", "golden_run")


def golden(*name):
    return os.path.join(GOLDEN, *name)


class GoldenRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        with open(golden("expected.json")) as f:
            cls.want = json.load(f)
        cls.model = bp2d.read_model(golden("model.bin"))
        cls.snap = bp2d.read_snapshot(golden("snapshots", "snap_0006.bin"))

    def expect_at(self, array, want, name):
        for k, v in want.items():
            self.assertEqual(float(array[int(k)]), v, "%s[%s]" % (name, k))

    def test_model(self):
        m, w = self.model, self.want["model"]
        self.assertEqual((m["np"], m["nb"], len(m["void_x"])), (w["np"], w["nb"], w["nvoids"]))
        for key in ("thickness", "left", "right", "bottom", "top", "nominal_width", "nominal_height"):
            self.assertEqual(m[key], w[key], key)
        for key in ("x0", "y0", "beam_i", "beam_j"):
            self.expect_at(m[key], w[key], key)
        self.assertTrue(np.all(m["radius"] == w["radius"]))
        self.assertEqual((m["void_x"][0], m["void_y"][0], m["void_r"][0]), (w["void_x"], w["void_y"], w["void_r"]))
        self.assertEqual(len(m["x0"]), m["np"])
        self.assertEqual(len(m["beam_type"]), m["nb"])

    def test_snapshot_against_the_text_files_of_the_same_run(self):
        s, w = self.snap, self.want["snapshot"]
        self.assertEqual((s["np"], s["nb"]), (self.model["np"], self.model["nb"]))
        with open(golden("snapshots", "index.csv"), newline="") as f:
            row = [r for r in csv.DictReader(f) if int(r["index"]) == w["index"]][0]
        self.assertEqual(s["step"], int(row["step"]))
        self.assertEqual(s["step"], w["step"])
        self.assertEqual(s["time"], float(row["time_s"]))
        self.assertEqual(s["displacement"], float(row["displacement_m"]))
        self.assertEqual(s["load"], float(row["load_N"]))
        for key in ("ux", "uy", "theta", "vx", "vy", "omega"):
            self.assertEqual(len(s[key]), s["np"], key)
            self.expect_at(s[key], w[key], key)
        counts = np.bincount(s["beam_status"], minlength=4).tolist()
        self.assertEqual(counts, w["beam_status_counts"])
        self.assertEqual(counts[1] + counts[2], int(row["broken_beams"]))
        with open(golden("cracks.csv"), newline="") as f:
            cracks = list(csv.DictReader(f))
        self.assertEqual(len(cracks), counts[1] + counts[2])
        for c in cracks:
            b = int(c["beam"])
            self.assertEqual((self.model["beam_i"][b], self.model["beam_j"][b]), (int(c["i"]), int(c["j"])))
            self.assertEqual(s["beam_status"][b], 1 if c["mode"] == "tension" else 2)


if __name__ == "__main__":
    unittest.main()
