# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""numpy implementations of the four ``tstdepth`` custom ops for OpenCV's Python dnn API.

Written from doc/custom_ops.md only (independently of the PyTorch model): data inputs arrive in
``forward(inputs)``, weights arrive as ``blobs`` in node order, attributes in ``params``. Used to
check that the dnn-form ONNX imports into OpenCV 4.6 and computes the PyTorch numbers before the
C++ layers exist. Call ``register()`` before ``cv2.dnn.readNetFromONNX``.
"""

import numpy as np

LAYER_TYPES = ("tstdepth.SharedTokenAttention", "tstdepth.TokenFFN",
               "tstdepth.AdaptiveAvgPoolLike", "tstdepth.ResizeBilinearLike")


def _param(params, name, default=None, cast=float):
    if name in params:
        v = params[name]
        if isinstance(v, (list, tuple, np.ndarray)):
            v = v[0]
        return cast(v)
    if default is None:
        raise ValueError("missing attribute %r" % name)
    return cast(default)


def _fold(blobs, i, eps):
    """(W[out, in], b[out]) of blobs[i:i+5] = W, gamma, beta, mean, var."""
    w, gamma, beta, mean, var = [np.asarray(b, dtype=np.float64) for b in blobs[i:i + 5]]
    w = w.reshape(w.shape[0], -1)
    inv = gamma.reshape(-1) / np.sqrt(var.reshape(-1) + eps)
    return w * inv[:, None], beta.reshape(-1) - mean.reshape(-1) * inv


def _conv1x1(x, w, b):
    # x: C x P
    return w @ x + b[:, None]


def _relu6(x):
    return np.minimum(np.maximum(x, 0.0), 6.0)


class SharedTokenAttentionLayer(object):
    def __init__(self, params, blobs):
        self.nh = _param(params, "num_heads", cast=int)
        self.kd = _param(params, "key_dim", cast=int)
        self.vd = _param(params, "value_dim", cast=int)
        self.scale = _param(params, "scale", 1.0)
        eps = _param(params, "eps", 1e-5)
        if len(blobs) == 20:
            self.q = _fold(blobs, 0, eps)
            self.k = _fold(blobs, 5, eps)
            self.v = _fold(blobs, 10, eps)
            self.p = _fold(blobs, 15, eps)
        elif len(blobs) == 8:
            f = [np.asarray(b, dtype=np.float64) for b in blobs]
            self.q, self.k, self.v, self.p = [(f[2 * i].reshape(f[2 * i].shape[0], -1), f[2 * i + 1].reshape(-1))
                                              for i in range(4)]
        else:
            raise ValueError("SharedTokenAttention: expected 20 or 8 blobs, got %d" % len(blobs))

    def getMemoryShapes(self, inputs):
        return [inputs[0]]

    def forward(self, inputs):
        t, g = inputs[0], inputs[1]
        n, c, h, w = t.shape
        out = np.empty(t.shape, dtype=np.float32)
        nh, kd, vd = self.nh, self.kd, self.vd
        for b in range(n):
            tb = t[b].reshape(c, -1).astype(np.float64)
            gb = g[b].reshape(g.shape[1], -1).astype(np.float64)
            q = _conv1x1(tb, *self.q)
            k = _conv1x1(gb, *self.k)
            v = _conv1x1(gb, *self.v)
            o = np.empty((nh * vd, h * w))
            for i in range(nh):
                qi = q[i * kd:(i + 1) * kd]                 # kd x P
                ki = k[i * kd:(i + 1) * kd]                 # kd x P'
                vi = v[i * vd:(i + 1) * vd]                 # vd x P'
                logits = self.scale * (qi.T @ ki)           # P x P'
                logits -= logits.max(axis=1, keepdims=True)
                a = np.exp(logits)
                a /= a.sum(axis=1, keepdims=True)
                o[i * vd:(i + 1) * vd] = vi @ a.T
            y = tb + _conv1x1(_relu6(o), *self.p)
            out[b] = y.reshape(c, h, w)
        return [out]


class TokenFFNLayer(object):
    def __init__(self, params, blobs):
        eps = _param(params, "eps", 1e-5)
        self.act_after_fc1 = _param(params, "act_after_fc1", 0, cast=int)
        if len(blobs) == 12:
            self.fc1 = _fold(blobs, 0, eps)
            self.wdw = np.asarray(blobs[5], dtype=np.float64)
            self.bdw = np.asarray(blobs[6], dtype=np.float64).reshape(-1)
            self.fc2 = _fold(blobs, 7, eps)
        elif len(blobs) == 6:
            f = [np.asarray(b, dtype=np.float64) for b in blobs]
            self.fc1 = (f[0].reshape(f[0].shape[0], -1), f[1].reshape(-1))
            self.wdw, self.bdw = f[2], f[3].reshape(-1)
            self.fc2 = (f[4].reshape(f[4].shape[0], -1), f[5].reshape(-1))
        else:
            raise ValueError("TokenFFN: expected 12 or 6 blobs, got %d" % len(blobs))

    def getMemoryShapes(self, inputs):
        return [inputs[0]]

    def forward(self, inputs):
        t = inputs[0]
        n, c, h, w = t.shape
        hid = self.fc1[0].shape[0]
        out = np.empty(t.shape, dtype=np.float32)
        kern = self.wdw.reshape(hid, 3, 3)
        for b in range(n):
            tb = t[b].reshape(c, -1).astype(np.float64)
            a = _conv1x1(tb, *self.fc1).reshape(hid, h, w)
            if self.act_after_fc1:
                a = _relu6(a)
            pad = np.zeros((hid, h + 2, w + 2))
            pad[:, 1:-1, 1:-1] = a
            d = np.zeros((hid, h, w)) + self.bdw[:, None, None]
            for dy in range(3):
                for dx in range(3):
                    d += kern[:, dy, dx][:, None, None] * pad[:, dy:dy + h, dx:dx + w]
            y = tb + _conv1x1(_relu6(d).reshape(hid, -1), *self.fc2)
            out[b] = y.reshape(c, h, w)
        return [out]


def pool_matrix(n_in, n_out):
    p = np.zeros((n_out, n_in))
    for i in range(n_out):
        s = (i * n_in) // n_out
        e = ((i + 1) * n_in + n_out - 1) // n_out
        p[i, s:e] = 1.0 / (e - s)
    return p


def bilinear_matrix(n_in, n_out):
    r = np.zeros((n_out, n_in))
    for d in range(n_out):
        s = (d + 0.5) * n_in / n_out - 0.5
        if s < 0:
            s = 0.0
        i0 = min(int(s), n_in - 1)
        i1 = i0 + 1 if i0 < n_in - 1 else i0
        lam = s - i0
        r[d, i0] += 1.0 - lam
        r[d, i1] += lam
    return r


class _SeparableLike(object):
    matrix = None

    def __init__(self, params, blobs):
        if len(blobs):
            raise ValueError("%s takes no blobs" % type(self).__name__)

    def getMemoryShapes(self, inputs):
        x, ref = inputs[0], inputs[1]
        return [[x[0], x[1], ref[2], ref[3]]]

    def forward(self, inputs):
        x, ref = inputs[0], inputs[1]
        mh = type(self).matrix(x.shape[2], ref.shape[2])
        mw = type(self).matrix(x.shape[3], ref.shape[3])
        y = np.matmul(np.matmul(mh, x.astype(np.float64)), mw.T)
        return [y.astype(np.float32)]


class AdaptiveAvgPoolLikeLayer(_SeparableLike):
    matrix = staticmethod(pool_matrix)


class ResizeBilinearLikeLayer(_SeparableLike):
    matrix = staticmethod(bilinear_matrix)


_REGISTERED = [False]


def register():
    import cv2
    if _REGISTERED[0]:
        return
    for name, cls in zip(LAYER_TYPES, (SharedTokenAttentionLayer, TokenFFNLayer,
                                       AdaptiveAvgPoolLikeLayer, ResizeBilinearLikeLayer)):
        cv2.dnn_registerLayer(name, cls)
    _REGISTERED[0] = True


def run_cv2(onnx_path, x):
    """Runs an ONNX file with cv2.dnn (default backend/target, CPU) on a NCHW float32 input."""
    import cv2
    register()
    net = cv2.dnn.readNetFromONNX(onnx_path)
    net.setInput(np.ascontiguousarray(x, dtype=np.float32))
    return net.forward()
