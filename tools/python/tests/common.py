# SPDX-License-Identifier: MIT
"""What the Python tests share: a temporary folder per test and case files written into it."""
import json
import os
import shutil
import tempfile
import unittest


class TempCase(unittest.TestCase):
    prefix = "bp2d_test_"

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix=self.prefix)

    def tearDown(self):
        if not os.environ.get("BP2D_KEEP_TEST_DIRS"):
            shutil.rmtree(self.tmp, ignore_errors=True)

    def case(self, body, name="case.json"):
        path = os.path.join(self.tmp, name)
        with open(path, "w") as f:
            json.dump(body, f)
        return path
