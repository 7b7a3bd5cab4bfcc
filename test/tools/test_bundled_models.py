# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""The files in models/ belong together: for each variant the state_dict (.pt), the cv::dnn form
(.onnx) and the standard-op form (_standard_480x640.onnx) hold the same trained weights, and the
standard form run by ONNX Runtime gives PyTorch's depth on a real photo. (The cv::dnn form's
behaviour is pinned by the C++ Tstdepth_BundledModels tests.)

  /usr/bin/python3 -m unittest discover -s test/tools -p 'test_bundled_models.py'
"""
import os
import sys
import unittest
import warnings

warnings.filterwarnings("ignore")
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TOOLS = os.path.join(ROOT, "tools")
sys.path.insert(0, TOOLS)

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import onnx  # noqa: E402
import onnx.numpy_helper  # noqa: E402
import torch  # noqa: E402

from tstdepth.model import IMAGENET_MEAN, IMAGENET_STD, TST  # noqa: E402
from tstdepth.ort_runner import INSTALL_HINT, onnx_runtime_available, run_in_onnx_runtime  # noqa: E402

MODELS = os.path.join(ROOT, "models")
# stem: (variant, max depth, the dnn form's default input, the standard form's size)
BUNDLED = {"tst": ("TST", 10.0, "240x320", (480, 640)), "tst-s": ("TST-S", 10.0, "240x320", (480, 640)),
           "tst_kitti": ("TST", 80.0, "384x1280", (384, 1280)), "tst-s_kitti": ("TST-S", 80.0, "192x640", (192, 640))}


def photo(h, w):
    """samples/data/nyu_119.png as the network input: RGB, /255, ImageNet mean / std, 1x3xHxW."""
    bgr = cv2.resize(cv2.imread(os.path.join(ROOT, "samples", "data", "nyu_119.png")), (w, h),
                     interpolation=cv2.INTER_AREA)
    x = (bgr[:, :, ::-1].astype(np.float32) / 255 - np.array(IMAGENET_MEAN, np.float32)) / np.array(IMAGENET_STD, np.float32)
    return np.ascontiguousarray(x.transpose(2, 0, 1)[None])


class TestBundledModels(unittest.TestCase):
    def load_pt(self, stem):
        variant, max_depth = BUNDLED[stem][:2]
        m = TST(variant, max_depth=max_depth)
        m.load_state_dict(torch.load(os.path.join(MODELS, stem + ".pt"), map_location="cpu"))
        return m.eval()

    def test_dnn_form_holds_the_state_dict(self):
        for stem, (variant, max_depth, default_size, _) in BUNDLED.items():
            sd = self.load_pt(stem).state_dict()
            m = onnx.load(os.path.join(MODELS, stem + ".onnx"))
            meta = {p.key: p.value for p in m.metadata_props}
            self.assertEqual((meta["tstdepth.variant"], meta["tstdepth.form"], meta["tstdepth.fused_ops"],
                              meta["tstdepth.input_size"], float(meta["tstdepth.max_depth"])),
                             (variant, "dnn", "1", default_size, max_depth))
            inits = {i.name: onnx.numpy_helper.to_array(i) for i in m.graph.initializer}
            shared = [k for k in sd if k in inits]
            self.assertGreater(len(shared), 100, "initializers no longer carry the state_dict's names")
            for k in shared:
                np.testing.assert_array_equal(inits[k], sd[k].numpy(), err_msg="%s %s" % (stem, k))

    @unittest.skipUnless(onnx_runtime_available(), "node / onnxruntime-node missing (%s)" % INSTALL_HINT)
    def test_standard_form_in_onnx_runtime_matches_pytorch(self):
        torch.set_num_threads(2)
        for stem, (_, _, _, (h, w)) in BUNDLED.items():
            x = photo(h, w)
            with torch.no_grad():
                ref = self.load_pt(stem)(torch.from_numpy(x)).numpy()
            y = run_in_onnx_runtime(os.path.join(MODELS, "%s_standard_%dx%d.onnx" % (stem, h, w)), [x], threads=2)[0]
            self.assertEqual(y.shape, ref.shape)
            self.assertLess(float(np.abs(y - ref).max()), 1e-4 * BUNDLED[stem][1], stem)   # 1e-4 of the range
            # a trained model on a real room: depth varies across the picture (an untrained
            # one is nearly flat)
            self.assertGreater(float(ref.max() - ref.min()), 1.0, stem)


if __name__ == "__main__":
    unittest.main()
