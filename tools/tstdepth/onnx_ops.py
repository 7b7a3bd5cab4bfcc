# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Reference maths and ONNX symbolics of the ``tstdepth`` custom ops (doc/custom_ops.md).

The ``*_ref`` functions are written directly from the contract (unfolded BatchNorm blobs in the
contract's order) and work for float32 and float64; the autograd Functions use them as forward and
emit the custom node (domain ``tstdepth``) as symbolic, so the weights become initializers that
follow the data inputs in the node's input list.
"""

import numpy as np
import torch
import torch.nn.functional as F

DOMAIN = "tstdepth"

# How the SFF multiplies a 64-channel map by a 1-channel attention map in the exported forms:
# "conv"      - expand the 1-channel map to C channels with a constant all-ones 1x1 Conv (exact),
#               then an elementwise Mul of equal shapes;
# "broadcast" - plain broadcasting Mul (N,C,H,W)*(N,1,H,W).
SFF_BROADCAST = "broadcast"


def broadcast_channels(a, c):
    if SFF_BROADCAST == "broadcast":
        return a
    ones = torch.ones(c, 1, 1, 1, dtype=a.dtype)
    return F.conv2d(a, ones)


# --------------------------------------------------------------------------------------------
# Reference maths (contract)
# --------------------------------------------------------------------------------------------

def _batch_norm(y, gamma, beta, mean, var, eps):
    """Inference BatchNorm of an N x C x H x W tensor from the contract's unfolded blobs."""
    inv = gamma / torch.sqrt(var + eps)
    return y * inv.view(1, -1, 1, 1) + (beta - mean * inv).view(1, -1, 1, 1)


def _conv_bn(x, w, gamma, beta, mean, var, eps):
    return _batch_norm(F.conv2d(x, w), gamma, beta, mean, var, eps)


def _relu6(x):
    return torch.clamp(x, 0.0, 6.0)


def attention_ref(t, g, num_heads, key_dim, value_dim, scale, eps, *blobs):
    if len(blobs) != 20:
        raise ValueError("SharedTokenAttention expects 20 unfolded blobs, got %d" % len(blobs))
    n, _, h, w = t.shape
    hw, hw_g = h * w, g.shape[2] * g.shape[3]
    q = _conv_bn(t, *blobs[0:5], eps).reshape(n, num_heads, key_dim, hw)
    k = _conv_bn(g, *blobs[5:10], eps).reshape(n, num_heads, key_dim, hw_g)
    v = _conv_bn(g, *blobs[10:15], eps).reshape(n, num_heads, value_dim, hw_g)
    logits = scale * torch.einsum("nhcp,nhcq->nhpq", q, k)     # p: local, q: global positions
    a = torch.softmax(logits, dim=-1)
    o = torch.einsum("nhcq,nhpq->nhcp", v, a).reshape(n, num_heads * value_dim, h, w)
    return t + _conv_bn(_relu6(o), *blobs[15:20], eps)


def ffn_ref(t, eps, *blobs):
    if len(blobs) != 12:
        raise ValueError("TokenFFN expects 12 unfolded blobs, got %d" % len(blobs))
    a = _conv_bn(t, *blobs[0:5], eps)
    wdw, bdw = blobs[5], blobs[6]
    a = F.conv2d(a, wdw, bdw, padding=1, groups=wdw.shape[0])
    return t + _conv_bn(_relu6(a), *blobs[7:12], eps)


def adaptive_pool_matrix(n_in, n_out):
    """P (n_out x n_in) with (P @ x) == adaptive average pooling of x along that axis (PyTorch rule)."""
    p = np.zeros((n_out, n_in), dtype=np.float64)
    for i in range(n_out):
        start = (i * n_in) // n_out
        end = -((-(i + 1) * n_in) // n_out)     # ceil((i+1)*n_in/n_out)
        p[i, start:end] = 1.0 / (end - start)
    return p


def resize_matrix(n_in, n_out):
    """R (n_out x n_in): 1-D bilinear (linear) resize, align_corners=False, PyTorch rule."""
    r = np.zeros((n_out, n_in), dtype=np.float64)
    ratio = n_in / n_out
    for d in range(n_out):
        s = max((d + 0.5) * ratio - 0.5, 0.0)
        i0 = min(int(np.floor(s)), n_in - 1)
        i1 = min(i0 + 1, n_in - 1)
        l1 = s - i0
        r[d, i0] += 1.0 - l1
        r[d, i1] += l1
    return r


def adaptive_pool_ref(x, ref):
    ph = torch.from_numpy(adaptive_pool_matrix(x.shape[2], ref.shape[2])).to(x.dtype)
    pw = torch.from_numpy(adaptive_pool_matrix(x.shape[3], ref.shape[3])).to(x.dtype)
    return torch.einsum("ih,nchw,jw->ncij", ph, x, pw)


def resize_ref(x, ref):
    rh = torch.from_numpy(resize_matrix(x.shape[2], ref.shape[2])).to(x.dtype)
    rw = torch.from_numpy(resize_matrix(x.shape[3], ref.shape[3])).to(x.dtype)
    return torch.einsum("ih,nchw,jw->ncij", rh, x, rw)


def inverted_residual_ref(x, stride, residual, eps, *blobs):
    """tstdepth.InvertedResidual: [x +] BN(1x1(ReLU(BN(DWkxk_s(ReLU(BN(1x1(x)))))))); 15 blobs, or
    10 without the expand conv (TopFormer rows with expand ratio 1)."""
    if len(blobs) not in (10, 15):
        raise ValueError("InvertedResidual expects 15 or 10 unfolded blobs, got %d" % len(blobs))
    y = x
    if len(blobs) == 15:
        y = torch.relu(_conv_bn(y, *blobs[0:5], eps))
        blobs = blobs[5:]
    wdw = blobs[0]
    k = int(wdw.shape[-1])
    y = F.conv2d(y, wdw, stride=int(stride), padding=k // 2, groups=int(wdw.shape[0]))
    y = torch.relu(_batch_norm(y, *blobs[1:5], eps))
    y = _conv_bn(y, *blobs[5:10], eps)
    return x + y if residual else y


def _conv_bias_bn(x, w, b, gamma, beta, mean, var, eps):
    return _batch_norm(F.conv2d(x, w, b, padding=int(w.shape[-1]) // 2), gamma, beta, mean, var, eps)


def sff_ref(x_local, x_global, eps, *blobs):
    """tstdepth.SelectiveFeatureFusion (GLPDepth): 14 blobs (conv1, conv2: W, b, BN; conv3: W, b)."""
    if len(blobs) != 14:
        raise ValueError("SelectiveFeatureFusion expects 14 blobs, got %d" % len(blobs))
    x = torch.cat([x_local, x_global], dim=1)
    x = torch.relu(_conv_bias_bn(x, *blobs[0:6], eps))
    x = torch.relu(_conv_bias_bn(x, *blobs[6:12], eps))
    a = torch.sigmoid(F.conv2d(x, blobs[12], blobs[13], padding=1))
    return x_local * a[:, 0:1] + x_global * a[:, 1:2]


ACTIVATIONS = {"none": lambda y: y, "relu": torch.relu, "relu6": _relu6}


def conv_ref(x, stride, activation, eps, *blobs):
    """tstdepth.Conv: act(BN(Conv_kxk_s(x))) with 5 blobs (W, gamma, beta, mean, var), or
    act(Conv_kxk_s(x) + b) with 2 (W, b); zero padding k/2."""
    if len(blobs) not in (2, 5):
        raise ValueError("Conv expects 5 (weight + BatchNorm) or 2 (weight, bias) blobs, got %d" % len(blobs))
    w = blobs[0]
    pad = int(w.shape[-1]) // 2
    if len(blobs) == 5:
        y = _batch_norm(F.conv2d(x, w, stride=int(stride), padding=pad), *blobs[1:5], eps)
    else:
        y = F.conv2d(x, w, blobs[1], stride=int(stride), padding=pad)
    return ACTIVATIONS[activation](y)


def depth_head_ref(x, max_depth, width_exponent, reference_width, w1, b1, w2, b2):
    """tstdepth.DepthHead: sigmoid(Conv3x3(ReLU(Conv3x3(x)))) * max_depth * (W / reference_width)
    ** width_exponent, W the width of x."""
    y = torch.relu(F.conv2d(x, w1, b1, padding=1))
    scale = max_depth * (float(x.shape[-1]) / reference_width) ** width_exponent
    return torch.sigmoid(F.conv2d(y, w2, b2, padding=1)) * scale


# --------------------------------------------------------------------------------------------
# Autograd Functions with ONNX symbolics (the "dnn" export form)
# --------------------------------------------------------------------------------------------

class SharedTokenAttentionFn(torch.autograd.Function):
    @staticmethod
    def forward(ctx, t, g, num_heads, key_dim, value_dim, scale, eps, *blobs):
        return attention_ref(t, g, num_heads, key_dim, value_dim, scale, eps, *blobs)

    @staticmethod
    def symbolic(gr, t, g, num_heads, key_dim, value_dim, scale, eps, *blobs):
        out = gr.op(DOMAIN + "::SharedTokenAttention", t, g, *blobs,
                    num_heads_i=int(num_heads), key_dim_i=int(key_dim), value_dim_i=int(value_dim),
                    scale_f=float(scale), eps_f=float(eps))
        out.setType(t.type())
        return out


class TokenFFNFn(torch.autograd.Function):
    @staticmethod
    def forward(ctx, t, eps, *blobs):
        return ffn_ref(t, eps, *blobs)

    @staticmethod
    def symbolic(gr, t, eps, *blobs):
        out = gr.op(DOMAIN + "::TokenFFN", t, *blobs, eps_f=float(eps), act_after_fc1_i=0)
        out.setType(t.type())
        return out


class AdaptiveAvgPoolLikeFn(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, ref):
        return F.adaptive_avg_pool2d(x, (int(ref.shape[2]), int(ref.shape[3])))

    @staticmethod
    def symbolic(gr, x, ref):
        return gr.op(DOMAIN + "::AdaptiveAvgPoolLike", x, ref)


class ResizeBilinearLikeFn(torch.autograd.Function):
    """residual=True: ref + resize(x) in one node (attribute residual = 1)."""

    @staticmethod
    def forward(ctx, x, ref, residual=False):
        y = F.interpolate(x, size=(int(ref.shape[2]), int(ref.shape[3])), mode="bilinear",
                          align_corners=False)
        return ref + y if residual else y

    @staticmethod
    def symbolic(gr, x, ref, residual=False):
        if residual:
            return gr.op(DOMAIN + "::ResizeBilinearLike", x, ref, residual_i=1)
        return gr.op(DOMAIN + "::ResizeBilinearLike", x, ref)


class InvertedResidualFn(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, stride, residual, eps, *blobs):
        return inverted_residual_ref(x, stride, residual, eps, *blobs)

    @staticmethod
    def symbolic(gr, x, stride, residual, eps, *blobs):
        return gr.op(DOMAIN + "::InvertedResidual", x, *blobs, stride_i=int(stride),
                     residual_i=int(bool(residual)), eps_f=float(eps))


class SelectiveFeatureFusionFn(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x_local, x_global, eps, *blobs):
        return sff_ref(x_local, x_global, eps, *blobs)

    @staticmethod
    def symbolic(gr, x_local, x_global, eps, *blobs):
        out = gr.op(DOMAIN + "::SelectiveFeatureFusion", x_local, x_global, *blobs, eps_f=float(eps))
        out.setType(x_local.type())
        return out


class DepthHeadFn(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, max_depth, width_exponent, reference_width, w1, b1, w2, b2):
        return depth_head_ref(x, max_depth, width_exponent, reference_width, w1, b1, w2, b2)

    @staticmethod
    def symbolic(gr, x, max_depth, width_exponent, reference_width, w1, b1, w2, b2):
        # the identity calibration keeps the op as before (the two attributes are optional)
        extra = {}
        if float(width_exponent) != 0.0:
            extra = {"width_exponent_f": float(width_exponent), "reference_width_f": float(reference_width)}
        return gr.op(DOMAIN + "::DepthHead", x, w1, b1, w2, b2, max_depth_f=float(max_depth), **extra)


class ConvFn(torch.autograd.Function):
    @staticmethod
    def forward(ctx, x, stride, activation, eps, *blobs):
        return conv_ref(x, stride, activation, eps, *blobs)

    @staticmethod
    def symbolic(gr, x, stride, activation, eps, *blobs):
        return gr.op(DOMAIN + "::Conv", x, *blobs, stride_i=int(stride), activation_s=str(activation),
                     eps_f=float(eps))


class ResizeConstFn(torch.autograd.Function):
    """Standard-form bilinear resize: ONNX Resize with constant output sizes (fixed input size)."""

    @staticmethod
    def forward(ctx, x, size):
        return F.interpolate(x, size=tuple(size), mode="bilinear", align_corners=False)

    @staticmethod
    def symbolic(gr, x, size):
        n, c = x.type().sizes()[:2]
        roi = gr.op("Constant", value_t=torch.tensor([], dtype=torch.float32))
        scales = gr.op("Constant", value_t=torch.tensor([], dtype=torch.float32))
        sizes = gr.op("Constant", value_t=torch.tensor([n, c, size[0], size[1]], dtype=torch.int64))
        return gr.op("Resize", x, roi, scales, sizes, mode_s="linear",
                     coordinate_transformation_mode_s="pytorch_half_pixel",
                     nearest_mode_s="floor", cubic_coeff_a_f=-0.75)
