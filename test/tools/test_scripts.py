# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Bad input to the data, training and evaluation scripts in scripts/: a clear message and exit
status 2 before any work starts; and how render_synth_v2.sh combines its training list.

  /usr/bin/python3 -m unittest discover -s test/tools -p test_scripts.py
"""

import os
import stat
import subprocess
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(os.path.dirname(os.path.dirname(HERE)), "scripts")


def run_script(name, args, env=None, cwd=None):
    """Runs scripts/NAME with bash; returns (exit status, stderr + stdout)."""
    p = subprocess.run(["bash", os.path.join(SCRIPTS, name)] + list(args), stdout=subprocess.PIPE,
                       stderr=subprocess.STDOUT, universal_newlines=True, timeout=60,
                       env=dict(os.environ, **(env or {})), cwd=cwd)
    return p.returncode, p.stdout


class TestBadInput(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.build = os.path.join(self.tmp.name, "build")  # an empty build folder: nothing may run
        os.makedirs(self.build)

    def assert_refused(self, name, args, says, env=None):
        code, out = run_script(name, args, env)
        self.assertEqual(code, 2, out)
        self.assertIn(says, out)

    def test_evaluate_checkpoint(self):
        ckpt = os.path.join(self.tmp.name, "epoch_0001.pt")
        with open(ckpt, "wb") as f:
            f.write(b"not read: the arguments are refused first")
        out = os.path.join(self.tmp.name, "out")
        self.assert_refused("evaluate_checkpoint.sh", [], "usage: bash scripts/evaluate_checkpoint.sh")
        self.assert_refused("evaluate_checkpoint.sh", ["TST"], "usage:")
        self.assert_refused("evaluate_checkpoint.sh", ["TSTX", ckpt, out, self.build],
                            "VARIANT must be TST or TST-S, not 'TSTX'")
        self.assert_refused("evaluate_checkpoint.sh", ["TST", ckpt + ".missing", out, self.build],
                            "no checkpoint file")
        self.assertFalse(os.path.exists(out), "nothing is written for refused arguments")

    def test_evaluate_models_appearance(self):
        self.assert_refused("evaluate_models.sh", [self.build, os.path.join(self.tmp.name, "e")],
                            "TEST_APPEARANCE must be 2, 3 or 4, not '5'", env={"TEST_APPEARANCE": "5"})

    def test_render_appearance(self):
        self.assert_refused("render_synth_v2.sh", [self.build, os.path.join(self.tmp.name, "d")],
                            "APPEARANCE must be 2, 3 or 4, not 'v3'", env={"APPEARANCE": "v3"})
        self.assertFalse(os.path.exists(os.path.join(self.tmp.name, "d")))

    def test_train_augmentation_options(self):
        listed = os.path.join(self.tmp.name, "list.txt")
        open(listed, "w").close()
        out = os.path.join(self.tmp.name, "run")
        self.assert_refused("train_v2.sh", ["TST", listed, out], "expected a probability in [0, 1]",
                            env={"RAND_CONV": "1.5"})
        self.assert_refused("train_v2.sh", ["TST", listed, out], "expected a probability in [0, 1]",
                            env={"REGISTRATION": "2"})
        self.assert_refused("train_v2.sh", ["TST", listed, out], "expected LO,HI in stops",
                            env={"EXPOSURE": "dark"})
        self.assert_refused("train_v2.sh", ["TST", listed, out], "expected a whole number >= 0, not '-1'",
                            env={"SEED": "-1"})
        self.assertFalse(os.path.exists(out), "nothing is written for refused arguments")


# Stands in for tstdepth_synth: writes COUNT 'rgb depth' lines into --output's list.txt.
FAKE_SYNTH = """#!/bin/sh
for a in "$@"; do
  case $a in --output=*) out=${a#--output=} ;; --count=*) count=${a#--count=} ;; esac
done
mkdir -p "$out"; : > "$out/list.txt"
i=0; while [ $i -lt $count ]; do echo "rgb_$i.jpg depth_$i.png" >> "$out/list.txt"; i=$((i+1)); done
"""


class TestRenderTrainingList(unittest.TestCase):
    """train.txt lists the seed folders of every completed run into the folder, each once."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.build = os.path.join(self.tmp.name, "build")
        os.makedirs(os.path.join(self.build, "bin"))
        synth = os.path.join(self.build, "bin", "tstdepth_synth")
        with open(synth, "w") as f:
            f.write(FAKE_SYNTH)
        os.chmod(synth, os.stat(synth).st_mode | stat.S_IXUSR)
        self.out = os.path.join(self.tmp.name, "synth")

    def render(self, seeds):
        code, log = run_script("render_synth_v2.sh", [self.build, self.out],
                               env={"SEEDS": seeds, "COUNT": "2", "VAL_COUNT": "1", "APPEARANCE": "3"})
        self.assertEqual(code, 0, log)
        return log

    def listed(self):
        with open(os.path.join(self.out, "train.txt")) as f:
            return f.read().splitlines()

    def test_one_more_seed_adds_its_frames(self):
        self.render("301 302")
        self.render("305")
        self.assertEqual(self.listed(), ["train%d/rgb_%d.jpg train%d/depth_%d.png" % (s, i, s, i)
                                         for s in (301, 302, 305) for i in range(2)])

    def test_a_seed_rendered_again_is_listed_once(self):
        self.render("301")
        self.render("301 302")
        self.assertEqual(len(self.listed()), 4)
        self.assertEqual(sorted(set(line.split("/")[0] for line in self.listed())), ["train301", "train302"])

    def test_a_deleted_seed_folder_is_dropped_and_said(self):
        self.render("301 302")
        os.remove(os.path.join(self.out, "train301", "list.txt"))
        log = self.render("305")
        self.assertIn("train301/list.txt is gone", log)
        self.assertEqual(sorted(set(line.split("/")[0] for line in self.listed())), ["train302", "train305"])


if __name__ == "__main__":
    unittest.main()
