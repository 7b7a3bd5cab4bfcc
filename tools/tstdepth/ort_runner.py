# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Runs an ONNX file in ONNX Runtime (tools/ort/run_ort.js, onnxruntime-node) on a list of input
arrays from Python: the frames go through .npy files, `chunk` of them per session. The one way
the tools and tests reach ONNX Runtime."""
import os
import shutil
import subprocess
import tempfile

import numpy as np

ORT_DIR = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "ort")
RUN_ORT = os.path.join(ORT_DIR, "run_ort.js")
INSTALL_HINT = "cd tools/ort && ONNXRUNTIME_NODE_INSTALL=skip npm ci"


def onnx_runtime_available():
    """Whether node and tools/ort's onnxruntime-node are here (else callers skip, with INSTALL_HINT)."""
    return shutil.which("node") is not None and os.path.isdir(os.path.join(ORT_DIR, "node_modules",
                                                                           "onnxruntime-node"))


def run_in_onnx_runtime(model_path, inputs, chunk=40, threads=None):
    """The model's first output for each array of `inputs` (float32, the model's one input), in
    order; `threads`: ONNX Runtime's intra-op threads (its default when None). Raises
    RuntimeError with ONNX Runtime's message when it fails."""
    outputs = []
    extra = ["--threads", str(threads)] if threads else []
    with tempfile.TemporaryDirectory() as tmp:
        for c in range(0, len(inputs), chunk):
            pairs = []
            for k, x in enumerate(inputs[c:c + chunk]):
                pairs += [os.path.join(tmp, "in%d.npy" % k), os.path.join(tmp, "out%d.npy" % k)]
                np.save(pairs[-2], np.ascontiguousarray(x, np.float32))
            r = subprocess.run(["node", RUN_ORT, model_path] + pairs + extra, capture_output=True, text=True)
            if r.returncode != 0:
                raise RuntimeError("ONNX Runtime failed on %s: %s" % (model_path, r.stderr.strip()))
            outputs += [np.load(pairs[k]) for k in range(1, len(pairs), 2)]
    return outputs
