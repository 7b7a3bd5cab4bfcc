# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
"""Reference PyTorch model of the Token-Sharing Transformer (TST / TST-S).

Implements shared/design/TST_SPEC.md section 4 (see doc/architecture.md for the choices made
for every ambiguity of section 7).

The same module tree can be run in three "forms" (``TST.set_form``):

* ``"torch"``    - plain PyTorch ops (reference; used for training, MAC counting and fixtures);
* ``"dnn"``      - the connection blocks, adaptive pooling and every bilinear resize are emitted as
                   the ``tstdepth`` custom ops of doc/custom_ops.md (one ONNX file for all sizes);
                   with ``fused=True`` (``set_form("dnn", fused=True)``) also the
                   encoder's inverted-residual blocks, the SFF blocks, the depth head and the
                   remaining convolutions (stem, decoder 1x1s), which cv::dnn 4.6 runs slowly as
                   plain ops (doc/custom_ops.md §5-8);
* ``"standard"`` - standard ONNX ops only, for a fixed input size (constant pooling matrices,
                   MatMul/Softmax attention, Resize with constant sizes).

The numerics of all three forms are the same function; only the traced graph differs.
"""

import math

import torch
import torch.nn as nn
import torch.nn.functional as F

from . import onnx_ops

# TopFormer TokenPyramidModule configurations: rows (kernel, expand ratio, out channels, stride).
TPM_CFGS = {
    "TST": [  # TopFormer-B
        (3, 1, 16, 1), (3, 4, 32, 2), (3, 3, 32, 1), (5, 3, 64, 2), (5, 3, 64, 1),
        (3, 3, 128, 2), (3, 3, 128, 1), (5, 6, 160, 2), (5, 6, 160, 1), (3, 6, 160, 1),
    ],
    "TST-S": [  # TopFormer-S
        (3, 1, 16, 1), (3, 4, 24, 2), (3, 3, 24, 1), (5, 3, 48, 2), (5, 3, 48, 1),
        (3, 3, 96, 2), (3, 3, 96, 1), (5, 6, 128, 2), (5, 6, 128, 1), (3, 6, 128, 1),
    ],
}
# Encoder rows whose outputs are used: 1/4 (size reference of the last decoder upsampling only),
# F1 (1/8), F2 (1/16), F3 = G (1/32).
TAP_QUARTER = 2
TAPS = (4, 6, 9)
NUM_HEADS = (2, 4, 5)
KEY_DIM = 16
VALUE_DIM = 32          # TopFormer attn_ratio 2
FFN_RATIO = 2           # TopFormer mlp_ratio 2
DECODER_WIDTH = 64
BN_EPS = 1e-5

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)
TRAIN_SIZE = (480, 640)

FORMS = ("torch", "dnn", "standard")
ATTENTIONS = ("cross", "self", "none")


# Pixel-scale calibration buffers of TST and their identity values (TST docstring).
CALIBRATION_DEFAULTS = {"output_gain": 1.0, "width_exponent": 0.0, "scale_reference_width": 320.0}


class _FormMixin:
    """Modules whose traced graph depends on the export form."""

    form = "torch"
    fused = False       # dnn form: emit the fused tstdepth ops (InvertedResidual, SFF, DepthHead, Conv)

    @property
    def dnn_fused(self):
        return self.form == "dnn" and self.fused


def relu6(x, form):
    if form == "torch":
        # hardtanh (F.relu6) has no bfloat16 backward on the CPU in torch 1.13; clamp is the same
        # function with the same gradient (bar the two break points) and has one
        return torch.clamp(x, 0.0, 6.0) if x.dtype == torch.bfloat16 else F.relu6(x)
    # relu(x) - relu(x - 6): ReLU6 without Clip (OpenCV 4.6 cannot import the 3-input Clip).
    return F.relu(x) - F.relu(x - 6.0)


class ConvBN(nn.Sequential):
    """TopFormer Conv2d_BN: convolution without bias followed by BatchNorm."""

    def __init__(self, cin, cout, k=1, stride=1, groups=1, bn_weight_init=1.0):
        super().__init__()
        self.add_module("conv", nn.Conv2d(cin, cout, k, stride, k // 2, groups=groups, bias=False))
        bn = nn.BatchNorm2d(cout, eps=BN_EPS)
        nn.init.constant_(bn.weight, bn_weight_init)
        nn.init.constant_(bn.bias, 0.0)
        self.add_module("bn", bn)

    def unfolded_blobs(self):
        """[W, gamma, beta, running mean, running var] in the order of doc/custom_ops.md."""
        return [self.conv.weight, self.bn.weight, self.bn.bias, self.bn.running_mean, self.bn.running_var]


class InvertedResidual(_FormMixin, nn.Module):
    def __init__(self, cin, cout, k, t, s):
        super().__init__()
        hidden = int(round(cin * t))
        layers = []
        if t != 1:
            layers += [ConvBN(cin, hidden, 1), nn.ReLU()]
        layers += [ConvBN(hidden, hidden, k, s, groups=hidden), nn.ReLU(), ConvBN(hidden, cout, 1)]
        self.conv = nn.Sequential(*layers)
        self.use_res = s == 1 and cin == cout
        self.stride = s

    def unfolded_blobs(self):
        """[expand W, BN..., ] depthwise W, BN..., project W, BN... (doc/custom_ops.md §5)."""
        return [b for m in self.conv if isinstance(m, ConvBN) for b in m.unfolded_blobs()]

    def forward(self, x):
        if self.dnn_fused:
            return onnx_ops.InvertedResidualFn.apply(x, self.stride, self.use_res, BN_EPS, *self.unfolded_blobs())
        y = self.conv(x)
        return x + y if self.use_res else y


def conv_act(form_module, conv, x, activation="none"):
    """``conv`` (a ConvBN or an nn.Conv2d with bias) then ``activation``; the fused dnn form emits
    one tstdepth.Conv node (doc/custom_ops.md §8) instead of Conv [+ BatchNormalization] [+ Relu]."""
    if activation not in ("none", "relu"):
        raise ValueError("conv_act: activation must be 'none' or 'relu', got %r" % (activation,))
    if form_module.dnn_fused:
        blobs = conv.unfolded_blobs() if isinstance(conv, ConvBN) else [conv.weight, conv.bias]
        stride = (conv.conv if isinstance(conv, ConvBN) else conv).stride[0]
        return onnx_ops.ConvFn.apply(x, stride, activation, BN_EPS, *blobs)
    y = conv(x)
    return torch.relu(y) if activation == "relu" else y


class TokenPyramidEncoder(_FormMixin, nn.Module):
    """TopFormer TokenPyramidModule (ReLU), all 10 rows. Returns (1/4, F1, F2, F3=G)."""

    def __init__(self, cfg):
        super().__init__()
        self.stem = nn.Sequential(ConvBN(3, 16, 3, 2), nn.ReLU())
        layers = []
        cin = 16
        for k, t, c, s in cfg:
            layers.append(InvertedResidual(cin, c, k, t, s))
            cin = c
        self.layers = nn.ModuleList(layers)
        self.channels = tuple(cfg[i][2] for i in TAPS)

    def forward(self, x):
        x = conv_act(self, self.stem[0], x, "relu")      # stem = ConvBN + ReLU
        taps = {}
        for i, layer in enumerate(self.layers):
            x = layer(x)
            taps[i] = x
        return taps[TAP_QUARTER], taps[TAPS[0]], taps[TAPS[1]], taps[TAPS[2]]


class AdaptiveAvgPoolLike(_FormMixin, nn.Module):
    """adaptive_avg_pool2d(x, ref.shape[-2:]). ``same_size`` marks a statically identical size."""

    def __init__(self, same_size=False):
        super().__init__()
        self.same_size = same_size

    def forward(self, x, ref):
        if self.same_size:
            return x
        if self.form == "dnn":
            return onnx_ops.AdaptiveAvgPoolLikeFn.apply(x, ref)
        size = (int(ref.shape[-2]), int(ref.shape[-1]))
        if self.form == "standard":
            pwt = torch.from_numpy(onnx_ops.adaptive_pool_matrix(int(x.shape[-1]), size[1]).T.copy()).to(x.dtype)
            pht = torch.from_numpy(onnx_ops.adaptive_pool_matrix(int(x.shape[-2]), size[0]).T.copy()).to(x.dtype)
            # constants only as the second MatMul operand (x Pw^T, then transposed rows)
            y = torch.matmul(x, pwt)
            return torch.matmul(y.transpose(2, 3), pht).transpose(2, 3)
        return F.adaptive_avg_pool2d(x, size)


class ResizeBilinearLike(_FormMixin, nn.Module):
    """interpolate(x, size=ref.shape[-2:], bilinear, align_corners=False).

    Counted by the MAC counter as 11 ops per output element (thop's nn.Upsample rule) unless
    ``counted`` is False (the final upsampling to the input size)."""

    def __init__(self, counted=True, same_size=False):
        super().__init__()
        self.counted = counted
        self.same_size = same_size

    def forward(self, x, ref, add_ref=False):
        """add_ref: ref + up(x) (the fused dnn form makes it one node, doc/custom_ops.md §4)."""
        if self.same_size:
            y = x
        elif self.dnn_fused and add_ref:
            return onnx_ops.ResizeBilinearLikeFn.apply(x, ref, True)
        elif self.form == "dnn":
            y = onnx_ops.ResizeBilinearLikeFn.apply(x, ref)
        else:
            size = (int(ref.shape[-2]), int(ref.shape[-1]))
            if self.form == "standard":
                y = onnx_ops.ResizeConstFn.apply(x, size)
            else:
                y = F.interpolate(x, size=size, mode="bilinear", align_corners=False)
        return ref + y if add_ref else y


class SharedTokenAttention(_FormMixin, nn.Module):
    """Multi-head cross-attention: q from the local token t, k/v from the shared global token g.

    out = t + proj(ReLU6(softmax(scale * q^T k) v)), TopFormer ``Attention`` with BN projections."""

    def __init__(self, dim, gdim, num_heads, key_dim=KEY_DIM, value_dim=VALUE_DIM, scale=1.0):
        super().__init__()
        self.num_heads, self.key_dim, self.value_dim = num_heads, key_dim, value_dim
        self.scale = float(scale)
        self.to_q = ConvBN(dim, num_heads * key_dim)
        self.to_k = ConvBN(gdim, num_heads * key_dim)
        self.to_v = ConvBN(gdim, num_heads * value_dim)
        self.proj = nn.Sequential(nn.ReLU6(), ConvBN(num_heads * value_dim, dim, bn_weight_init=0.0))

    def unfolded_blobs(self):
        return (self.to_q.unfolded_blobs() + self.to_k.unfolded_blobs()
                + self.to_v.unfolded_blobs() + self.proj[1].unfolded_blobs())

    def attention_macs(self, t, g):
        """MACs of the two attention matmuls (not counted by thop)."""
        n = t.shape[0]
        hw = t.shape[-2] * t.shape[-1]
        hw_g = g.shape[-2] * g.shape[-1]
        return n * self.num_heads * hw * hw_g * (self.key_dim + self.value_dim)

    def forward(self, t, g):
        if self.form == "dnn":
            return onnx_ops.SharedTokenAttentionFn.apply(
                t, g, self.num_heads, self.key_dim, self.value_dim, self.scale, BN_EPS,
                *self.unfolded_blobs())
        nh, kd, vd = self.num_heads, self.key_dim, self.value_dim
        h, w = int(t.shape[-2]), int(t.shape[-1])
        hw, hw_g = h * w, int(g.shape[-2]) * int(g.shape[-1])
        q = self.to_q(t)
        if self.scale != 1.0:
            q = q * self.scale      # scale q before the MatMul (exact for the product)
        k = self.to_k(g)
        v = self.to_v(g)
        q = q.reshape(-1, nh, kd, hw).transpose(2, 3)      # N, nh, hw, kd
        k = k.reshape(-1, nh, kd, hw_g)                    # N, nh, kd, hw'
        v = v.reshape(-1, nh, vd, hw_g).transpose(2, 3)    # N, nh, hw', vd
        a = torch.softmax(torch.matmul(q, k), dim=-1)      # N, nh, hw, hw'
        o = torch.matmul(a, v)                             # N, nh, hw, vd
        o = o.transpose(2, 3).reshape(-1, nh * vd, h, w)
        o = relu6(o, self.form)
        return t + self.proj[1](o)


class TokenFFN(_FormMixin, nn.Module):
    """TopFormer Mlp (Conv1x1-BN, DW3x3 with bias, ReLU6, Conv1x1-BN) with residual: t + mlp(t)."""

    def __init__(self, dim, hidden):
        super().__init__()
        self.fc1 = ConvBN(dim, hidden)
        self.dwconv = nn.Conv2d(hidden, hidden, 3, 1, 1, groups=hidden, bias=True)
        self.fc2 = ConvBN(hidden, dim)

    def unfolded_blobs(self):
        return self.fc1.unfolded_blobs() + [self.dwconv.weight, self.dwconv.bias] + self.fc2.unfolded_blobs()

    def forward(self, t):
        if self.form == "dnn":
            return onnx_ops.TokenFFNFn.apply(t, BN_EPS, *self.unfolded_blobs())
        a = self.dwconv(self.fc1(t))
        a = relu6(a, self.form)
        return t + self.fc2(a)


class ConnectionBlock(nn.Module):
    """One token-sharing block: F_n' = F_n + up(FFN(MHCA(pool(F_n), G)))."""

    def __init__(self, dim, gdim, num_heads, attention="cross", scale=1.0, same_size=False):
        super().__init__()
        self.attention = attention
        self.pool = AdaptiveAvgPoolLike(same_size=same_size)
        self.attn = SharedTokenAttention(dim, gdim if attention == "cross" else dim, num_heads, scale=scale)
        self.mlp = TokenFFN(dim, FFN_RATIO * dim)
        self.up = ResizeBilinearLike(same_size=same_size)

    def forward(self, f, g):
        t = self.pool(f, g)
        t = self.attn(t, g if self.attention == "cross" else t)
        t = self.mlp(t)
        return self.up(t, f, add_ref=True)


class SelectiveFeatureFusion(_FormMixin, nn.Module):
    """GLPDepth SelectiveFeatureFusion(c)."""

    def __init__(self, c=DECODER_WIDTH):
        super().__init__()
        self.conv1 = nn.Sequential(nn.Conv2d(2 * c, c, 3, 1, 1), nn.BatchNorm2d(c, eps=BN_EPS), nn.ReLU())
        self.conv2 = nn.Sequential(nn.Conv2d(c, c // 2, 3, 1, 1), nn.BatchNorm2d(c // 2, eps=BN_EPS), nn.ReLU())
        self.conv3 = nn.Conv2d(c // 2, 2, 3, 1, 1)
        self.sigmoid = nn.Sigmoid()
        self.c = c

    def unfolded_blobs(self):
        """conv1 W, b, BN (4); conv2 W, b, BN (4); conv3 W, b (doc/custom_ops.md §6)."""
        blobs = []
        for seq in (self.conv1, self.conv2):
            conv, bn = seq[0], seq[1]
            blobs += [conv.weight, conv.bias, bn.weight, bn.bias, bn.running_mean, bn.running_var]
        return blobs + [self.conv3.weight, self.conv3.bias]

    def forward(self, x_local, x_global):
        if self.dnn_fused:
            return onnx_ops.SelectiveFeatureFusionFn.apply(x_local, x_global, BN_EPS, *self.unfolded_blobs())
        x = torch.cat([x_local, x_global], dim=1)
        a = self.sigmoid(self.conv3(self.conv2(self.conv1(x))))
        a0, a1 = a[:, 0:1], a[:, 1:2]
        if self.form == "torch":
            return x_local * a0 + x_global * a1
        # Export: see onnx_ops.broadcast_channels (OpenCV 4.6 broadcast-multiply workaround).
        return x_local * onnx_ops.broadcast_channels(a0, self.c) + x_global * onnx_ops.broadcast_channels(a1, self.c)


class GLPDecoder(_FormMixin, nn.Module):
    """GLPDepth decoder (width 64) shifted one pyramid level down: fusions at 1/32, 1/16, 1/8."""

    def __init__(self, c1, c2, c3, cg, w=DECODER_WIDTH):
        super().__init__()
        self.bot_conv = nn.Conv2d(cg, w, 1)
        self.skip_conv1 = nn.Conv2d(c3, w, 1)
        self.skip_conv2 = nn.Conv2d(c2, w, 1)
        self.skip_conv3 = nn.Conv2d(c1, w, 1)
        self.fusion1 = SelectiveFeatureFusion(w)
        self.up1 = ResizeBilinearLike()
        self.fusion2 = SelectiveFeatureFusion(w)
        self.up2 = ResizeBilinearLike()
        self.fusion3 = SelectiveFeatureFusion(w)
        self.up3 = ResizeBilinearLike()

    def forward(self, quarter, f1, f2, f3, g):
        out = conv_act(self, self.bot_conv, g)
        out = self.fusion1(conv_act(self, self.skip_conv1, f3), out)
        s2 = conv_act(self, self.skip_conv2, f2)
        out = self.fusion2(s2, self.up1(out, s2))
        s3 = conv_act(self, self.skip_conv3, f1)
        out = self.fusion3(s3, self.up2(out, s3))
        return self.up3(out, quarter)      # to the 1/4 size of the encoder pyramid


class TST(nn.Module):
    """Token-Sharing Transformer for monocular depth.

    variant: "TST" (TopFormer-B encoder) or "TST-S" (TopFormer-S encoder).
    attention: "cross" (paper), "self" (ablation "TST w/ self-attn.": q, k, v from t_n) or
               "none" (ablation "TST w/o Trans.": F_n' = F_n).
    attn_scale: multiplier of q^T k; None -> 1.0 (TopFormer, no scaling); e.g. 16 ** -0.5.
    Input: N x 3 x H x W ImageNet-normalised RGB. Output: N x 1 x H x W depth in metres.

    Pixel-scale calibration (buffers, fitted after training by tools/calibrate_scale.py, not
    learned): the head's depth is multiplied by output_gain * (w / w_ref) ** width_exponent, w the
    head's input width (1/4 of the image) and w_ref = scale_reference_width / 4. A network that
    judges distance by apparent size answers at another metric scale when the same field of view
    comes at another pixel scale (doc/training.md §10); this one global factor per width corrects
    that. Defaults (1, 0, 320) leave the output unchanged; checkpoints without them load so."""

    def __init__(self, variant="TST", max_depth=10.0, attention="cross", attn_scale=None):
        super().__init__()
        if variant not in TPM_CFGS:
            raise ValueError("variant must be one of %s, got %r" % (sorted(TPM_CFGS), variant))
        if attention not in ATTENTIONS:
            raise ValueError("attention must be one of %s, got %r" % (ATTENTIONS, attention))
        self.variant = variant
        self.attention = attention
        self.max_depth = float(max_depth)
        self.attn_scale = 1.0 if attn_scale is None else float(attn_scale)
        self.encoder = TokenPyramidEncoder(TPM_CFGS[variant])
        c1, c2, c3 = self.encoder.channels
        cg = c3
        if attention == "none":
            self.connection = None
        else:
            self.connection = nn.ModuleList([
                ConnectionBlock(c, cg, h, attention, self.attn_scale, same_size=(i == 2))
                for i, (c, h) in enumerate(zip((c1, c2, c3), NUM_HEADS))])
        self.decoder = GLPDecoder(c1, c2, c3, cg)
        self.head = nn.Sequential(nn.Conv2d(DECODER_WIDTH, DECODER_WIDTH, 3, 1, 1), nn.ReLU(),
                                  nn.Conv2d(DECODER_WIDTH, 1, 3, 1, 1))
        self.head_act = nn.Sigmoid()
        self.final_up = ResizeBilinearLike(counted=False)
        for name, value in CALIBRATION_DEFAULTS.items():
            self.register_buffer(name, torch.tensor(value, dtype=torch.float32))

    def _load_from_state_dict(self, state_dict, prefix, *args, **kwargs):
        # checkpoints from before the pixel-scale calibration: the identity calibration
        for name, value in CALIBRATION_DEFAULTS.items():
            state_dict.setdefault(prefix + name, torch.tensor(value, dtype=torch.float32))
        super()._load_from_state_dict(state_dict, prefix, *args, **kwargs)

    def output_scale(self, head_width):
        """The head's sigmoid multiplier at head-input width ``head_width`` (a Python float)."""
        scale = self.max_depth * float(self.output_gain)
        exponent = float(self.width_exponent)
        if exponent == 0.0:  # the width is not read: traced graphs keep no size-dependent constant
            return scale
        return scale * (float(head_width) / (float(self.scale_reference_width) / 4.0)) ** exponent

    def set_form(self, form, fused=False):
        """fused: in the dnn form, also emit InvertedResidual / SelectiveFeatureFusion / DepthHead / Conv."""
        if form not in FORMS:
            raise ValueError("form must be one of %s" % (FORMS,))
        for m in self.modules():
            if isinstance(m, _FormMixin):
                m.form = form
                m.fused = bool(fused)
        self.head_fused = form == "dnn" and bool(fused)
        return self

    def forward(self, x):
        quarter, f1, f2, f3 = self.encoder(x)
        g = f3
        feats = [f1, f2, f3]
        if self.connection is not None:
            feats = [blk(f, g) for blk, f in zip(self.connection, feats)]
        out = self.decoder(quarter, feats[0], feats[1], feats[2], g)
        if getattr(self, "head_fused", False):
            d = onnx_ops.DepthHeadFn.apply(out, self.max_depth * float(self.output_gain),
                                           float(self.width_exponent),
                                           float(self.scale_reference_width) / 4.0,
                                           self.head[0].weight, self.head[0].bias,
                                           self.head[2].weight, self.head[2].bias)
        else:
            if (getattr(self.final_up, "form", "torch") == "dnn" and float(self.width_exponent) != 0.0):
                raise ValueError("a width-dependent output scale (width_exponent != 0) in the dnn form "
                                 "needs the fused DepthHead op: export with fused=True")
            d = self.head_act(self.head(out)) * self.output_scale(out.shape[-1])
        return self.final_up(d, x)


def count_params(model):
    """Learnable parameters (weights, biases, BN gamma/beta; not running statistics)."""
    return sum(p.numel() for p in model.parameters())
