# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Runs an ONNX file in ONNX Runtime (tools/ort/run_ort.js, onnxruntime-node) on a list of input
arrays from Python: the frames go through .npy files, `chunk` of them per session."""
import os
import subprocess
import tempfile

import numpy as np


def run_in_onnx_runtime(model_path, inputs, run_ort, node="node", chunk=40):
    """The model's first output for each array of `inputs` (float32, the model's one input), in
    order. Raises RuntimeError with ONNX Runtime's message when it fails."""
    outputs = []
    with tempfile.TemporaryDirectory() as tmp:
        for c in range(0, len(inputs), chunk):
            pairs = []
            for k, x in enumerate(inputs[c:c + chunk]):
                pairs += [os.path.join(tmp, "in%d.npy" % k), os.path.join(tmp, "out%d.npy" % k)]
                np.save(pairs[-2], np.ascontiguousarray(x, np.float32))
            r = subprocess.run([node, run_ort, model_path] + pairs, capture_output=True, text=True)
            if r.returncode != 0:
                raise RuntimeError("ONNX Runtime failed on %s: %s" % (model_path, r.stderr.strip()))
            outputs += [np.load(pairs[k]) for k in range(1, len(pairs), 2)]
    return outputs
