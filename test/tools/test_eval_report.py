# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""tools/eval_report.py on a one-frame evaluation folder as scripts/evaluate_models.sh lays it out:
the tables carry the measured numbers, the figure is drawn for the model that was measured, and a
figure model that was not measured is refused.

  /usr/bin/python3 -m unittest discover -s test/tools -p test_eval_report.py
"""

import json
import os
import subprocess
import tempfile
import unittest

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPORT = os.path.join(os.path.dirname(os.path.dirname(HERE)), "tools", "eval_report.py")


def metrics(d1, scale=1.0):
    return {"images": 1, "delta1": d1, "absRel": 0.2, "rmse": 0.8, "meanScale": scale}


def fake_evaluation(out, model, sets_line="tum none 240x320\n"):
    """One real set (TUM at 240x320) and the synthetic split, measured for ``model`` alone."""
    lists = os.path.join(out, "real_lists")
    os.makedirs(os.path.join(lists, "tum", "data"))
    with open(os.path.join(lists, "sets.txt"), "w") as f:
        f.write(sets_line)
    with open(os.path.join(lists, "tum", "list.txt"), "w") as f:
        f.write("data/rgb.png data/depth.png\n")
    cv2.imwrite(os.path.join(lists, "tum", "data", "rgb.png"), np.full((24, 32, 3), 128, np.uint8))
    depth = np.linspace(1.0, 4.0, 24 * 32, dtype=np.float32).reshape(24, 32)
    for folder, value in ((os.path.join(out, model, "pred_tum", "data"), depth / 2),
                          (os.path.join(out, "gt_tum", "data"), depth)):
        os.makedirs(folder)
        np.save(os.path.join(folder, "rgb.npy"), value)
    files = {"synth_240x320": metrics(0.611), "synth_480x640": metrics(0.622),
             "real_tum": metrics(0.333), "real_tum_median": metrics(0.444, 2.0)}
    for name, value in files.items():
        with open(os.path.join(out, model, name + ".json"), "w") as f:
            json.dump(value, f)


def run_report(out, *args):
    p = subprocess.run(["/usr/bin/python3", REPORT, out] + list(args), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, universal_newlines=True, timeout=60)
    return p.returncode, p.stdout


class TestEvalReport(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.out = self.tmp.name

    def test_tst_s_alone_gets_its_tables_and_figure(self):
        fake_evaluation(self.out, "tst-s")
        code, text = run_report(self.out, "--models", "tst-s")
        self.assertEqual(code, 0, text)
        report = open(os.path.join(self.out, "report.md")).read()
        self.assertIn("| TST-S | 240x320 | 1 | 0.611 |", report)
        self.assertIn("| TST-S | 1x (e.g. 240x320) | 0.333 | 0.444 | 2.00-2.00 |", report)
        figure = cv2.imread(os.path.join(self.out, "real_frames.png"))
        self.assertIsNotNone(figure)
        self.assertGreaterEqual(figure.shape[1], 4 * 240)  # input, prediction, x median scale, ground truth

    def test_a_set_run_with_its_camera_says_so(self):
        # sets.txt's fourth field: the --fx / --fy scripts/evaluate_models.sh gave tstdepth_eval
        fake_evaluation(self.out, "tst", "tum none 240x320 fx=198.93,fy=265.81\n")
        code, text = run_report(self.out, "--models", "tst")
        self.assertEqual(code, 0, text)
        report = open(os.path.join(self.out, "report.md")).read()
        self.assertIn("| TUM RGB-D (Open3D) (1) | none | 240x320, told fx 198.93, fy 265.81 px | TST | 0.333 |", report)
        self.assertIn("focal lengths (as a user with that camera would): TUM RGB-D (Open3D) (240x320, told fx "
                      "198.93, fy 265.81 px).", report)

    def test_sets_without_a_camera_say_nothing_of_one(self):
        fake_evaluation(self.out, "tst")
        code, text = run_report(self.out, "--models", "tst")
        self.assertEqual(code, 0, text)
        report = open(os.path.join(self.out, "report.md")).read()
        self.assertIn("| TUM RGB-D (Open3D) (1) | none | 240x320 | TST | 0.333 |", report)
        self.assertNotIn("told", report)

    def test_figure_model_must_be_measured(self):
        fake_evaluation(self.out, "tst-s")
        code, text = run_report(self.out, "--models", "tst-s", "--figure-model", "tst")
        self.assertEqual(code, 2, text)
        self.assertIn("--figure-model tst is not one of --models (tst-s)", text)
        self.assertFalse(os.path.exists(os.path.join(self.out, "report.md")))


if __name__ == "__main__":
    unittest.main()
