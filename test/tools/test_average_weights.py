# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""tools/average_weights.py: the element-wise mean of checkpoints, against hand-computed values,
and its refusals (other architectures, unreadable files) with exit status 2.

  /usr/bin/python3 -m unittest discover -s test/tools
"""

import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
TOOLS = os.path.join(os.path.dirname(os.path.dirname(HERE)), "tools")
sys.path.insert(0, TOOLS)

import torch  # noqa: E402

import average_weights as AW  # noqa: E402
from tstdepth import model as tst_model  # noqa: E402

SCRIPT = os.path.join(TOOLS, "average_weights.py")


def run(*args):
    return subprocess.run([sys.executable, SCRIPT] + list(args), capture_output=True, text=True)


class TestAverage(unittest.TestCase):
    def test_hand_computed_mean(self):
        a = {"w": torch.tensor([1.0, 2.0]), "h": torch.tensor([1.0], dtype=torch.float16),
             "n": torch.tensor(7)}
        b = {"w": torch.tensor([3.0, 6.0]), "h": torch.tensor([2.0], dtype=torch.float16),
             "n": torch.tensor(7)}
        c = {"w": torch.tensor([2.0, 1.0]), "h": torch.tensor([4.0], dtype=torch.float16),
             "n": torch.tensor(7)}
        m = AW.average([a, b, c])
        torch.testing.assert_close(m["w"], torch.tensor([2.0, 3.0]))
        self.assertEqual(m["h"].dtype, torch.float16)  # the input's precision is kept
        torch.testing.assert_close(m["h"], torch.tensor([7.0 / 3.0], dtype=torch.float16))
        self.assertEqual(int(m["n"]), 7)

    def test_other_keys_shapes_or_counters_are_refused(self):
        a = {"w": torch.zeros(2), "n": torch.tensor(1)}
        with self.assertRaisesRegex(ValueError, "other tensors"):
            AW.average([a, {"w": torch.zeros(2), "m": torch.tensor(1)}])
        with self.assertRaisesRegex(ValueError, "shape"):
            AW.average([a, {"w": torch.zeros(3), "n": torch.tensor(1)}])
        with self.assertRaisesRegex(ValueError, "integer tensor 'n' differs"):
            AW.average([a, {"w": torch.zeros(2), "n": torch.tensor(2)}])
        with self.assertRaisesRegex(ValueError, "nothing"):
            AW.average([])


class TestCommandLine(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def test_mean_of_two_tst_checkpoints_loads_into_tst(self):
        torch.manual_seed(1)
        a = tst_model.TST("TST-S").state_dict()
        b = {k: v + 1.0 if v.is_floating_point() else v for k, v in a.items()}
        # one as a training checkpoint of a DDP-wrapped model, one as a bare state_dict
        torch.save({"model": {"module." + k: v for k, v in a.items()}, "epoch": 3}, self.path("a.pt"))
        torch.save(b, self.path("b.pt"))
        r = run("--output", self.path("soup.pt"), self.path("a.pt"), self.path("b.pt"))
        self.assertEqual(r.returncode, 0, r.stderr)
        soup = torch.load(self.path("soup.pt"))
        tst_model.TST("TST-S").load_state_dict(soup)  # every key and shape of the architecture
        for k, v in a.items():
            if v.is_floating_point():
                torch.testing.assert_close(soup[k], v + 0.5)
            else:
                self.assertTrue(torch.equal(soup[k], v), k)

    def test_bad_inputs_exit_2_with_a_message(self):
        torch.save(tst_model.TST("TST-S").state_dict(), self.path("s.pt"))
        torch.save(tst_model.TST("TST").state_dict(), self.path("t.pt"))
        with open(self.path("junk.pt"), "wb") as f:
            f.write(b"not a checkpoint")
        torch.save({"model": "text"}, self.path("nodict.pt"))
        cases = [([self.path("s.pt")], "at least two"),
                 ([self.path("s.pt"), self.path("t.pt")], "not the same architecture|shape"),
                 ([self.path("s.pt"), self.path("junk.pt")], "cannot read checkpoint"),
                 ([self.path("s.pt"), self.path("missing.pt")], "cannot read checkpoint"),
                 ([self.path("s.pt"), self.path("nodict.pt")], "no state_dict")]
        for inputs, message in cases:
            r = run("--output", self.path("out.pt"), *inputs)
            self.assertEqual(r.returncode, 2, (inputs, r.stderr))
            self.assertRegex(r.stderr, message)
            self.assertNotIn("Traceback", r.stderr)
            self.assertFalse(os.path.exists(self.path("out.pt")))


if __name__ == "__main__":
    unittest.main()
