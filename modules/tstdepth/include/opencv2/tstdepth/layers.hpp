// This file is part of the cv::tstdepth module (Token-Sharing Transformer monocular depth).
// It is subject to the license terms in the LICENSE file found in the top-level directory.
#ifndef OPENCV_TSTDEPTH_LAYERS_HPP
#define OPENCV_TSTDEPTH_LAYERS_HPP

#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>

namespace cv { namespace tstdepth {

//! @addtogroup tstdepth
//! @{

/** @brief Registers the module's custom layers in cv::dnn's LayerFactory.

The layers are registered under the type names `tstdepth.<Op>` that OpenCV's ONNX importer looks
up for a node of op type `<Op>` in the custom domain `tstdepth`, so call this (or just link the
library: it also registers them when loaded) before cv::dnn::readNetFromONNX(). Calling it more
than once is harmless. The op contract is documented in doc/custom_ops.md.
*/
CV_EXPORTS_W void registerLayers();

//! The arithmetic of the module's layers in a network (setPrecision).
enum Precision
{
    //! float32 throughout (the default).
    PRECISION_FP32 = 0,
    /** The convolutions' and projections' GEMMs (1x1, im2col and Winograd 3x3) with weights and
        activations rounded to bfloat16 and float32 sums; depthwise convolutions, attention
        scores, softmax, BatchNorm-folded biases and activations stay float32. Needs a CPU with
        AVX512-BF16 (isPrecisionSupported). Accuracy and speed measured: doc/custom_ops.md. */
    PRECISION_BF16 = 1,
    /** The GEMMs of the 1x1 and im2col convolutions and projections in int8: weights quantised
        symmetrically per output channel, activations per GEMM block at that block's own scale
        (max |x| / 127, so nothing clips and no calibration is needed), int32 sums on AVX512-VNNI
        (vpdpbusd), a float32 epilogue. Winograd 3x3 and depthwise convolutions, attention scores,
        softmax and the head's last convolution stay float32; a block holding NaN or Inf runs in
        float32. Results can differ in the last digits between thread counts (the blocks follow
        the threads). Needs a CPU with AVX512-VNNI (isPrecisionSupported). Accuracy and speed
        measured: doc/custom_ops.md. */
    PRECISION_INT8 = 2
};

//! Whether setPrecision(net, precision) can run here (PRECISION_BF16: an AVX512-BF16 CPU and
//! build; PRECISION_INT8: AVX512-VNNI).
CV_EXPORTS_W bool isPrecisionSupported(int precision);

/** @brief Switches every custom layer of a loaded network to `precision` (a Precision value);
cv::dnn's own layers are not affected. Call it after loading and before, or between, forwards:
never while the network runs a forward. Switching back to PRECISION_FP32 restores float32
results exactly. Throws cv::Exception for an unknown value or a precision this CPU cannot run.
*/
CV_EXPORTS_W void setPrecision(dnn::Net& net, int precision);

//! The ONNX domain of the module's custom ops.
static const char* const kOnnxDomain = "tstdepth";

/** @brief Multi-head cross-attention of a local token with the shared global token (TST's MHCA).

Inputs: local token t (N x Cn x h x w) and global token g (N x Cg x h' x w'). Output
`t + BN(Conv1x1(ReLU6(softmax(scale * q^T k) v)))` with q = BN(Conv1x1(t)), k, v = BN(Conv1x1(g)).
Parameters: `num_heads`, `key_dim`, `value_dim` (per head), `scale` (default 1), `eps` (default 1e-5);
blobs Wq,q.gamma,q.beta,q.mean,q.var, Wk,..., Wv,..., Wp,... (20, BatchNorm unfolded) or
Wq,bq,Wk,bk,Wv,bv,Wp,bp (8, folded).
*/
class CV_EXPORTS SharedTokenAttentionLayer : public dnn::Layer
{
public:
    static const char* const kType;  //!< "tstdepth.SharedTokenAttention"
    static Ptr<SharedTokenAttentionLayer> create(const dnn::LayerParams& params);
};

/** @brief Feed-forward network with BatchNorm and ReLU6 and a residual (TopFormer's Mlp).

Input t (N x C x h x w); output `t + BN2(Conv1x1(ReLU6(DW3x3(BN1(Conv1x1(t))))))`.
Parameters: `eps` (default 1e-5), `act_after_fc1` (default 0). Blobs W1,1.gamma,1.beta,1.mean,
1.var, Wdw, bdw, W2, 2.gamma, 2.beta, 2.mean, 2.var (12) or W1,b1,Wdw,bdw,W2,b2 (6).
*/
class CV_EXPORTS TokenFFNLayer : public dnn::Layer
{
public:
    static const char* const kType;  //!< "tstdepth.TokenFFN"
    static Ptr<TokenFFNLayer> create(const dnn::LayerParams& params);
};

/** @brief Adaptive average pooling of input 0 to the spatial size of input 1 (PyTorch semantics:
windows [floor(i*H/h), ceil((i+1)*H/h)) ).
*/
class CV_EXPORTS AdaptiveAvgPoolLikeLayer : public dnn::Layer
{
public:
    static const char* const kType;  //!< "tstdepth.AdaptiveAvgPoolLike"
    static Ptr<AdaptiveAvgPoolLikeLayer> create(const dnn::LayerParams& params);
};

/** @brief Bilinear resize of input 0 to the spatial size of input 1, matching PyTorch
`interpolate(mode="bilinear", align_corners=False)`.
Parameters: `residual` (0/1, default 0): output `input1 + resize(input0)` (input 1 then must have
input 0's N and C).
*/
class CV_EXPORTS ResizeBilinearLikeLayer : public dnn::Layer
{
public:
    static const char* const kType;  //!< "tstdepth.ResizeBilinearLike"
    static Ptr<ResizeBilinearLikeLayer> create(const dnn::LayerParams& params);
};

/** @brief One inverted-residual (MobileNetV2) block of the encoder, computed in cache-sized row
tiles: `[x +] BN3(Conv1x1(ReLU(BN2(DWConvKxK_s(ReLU(BN1(Conv1x1(x))))))))`.
Parameters: `stride` (1 or 2, required), `residual` (0/1, default 0), `eps` (default 1e-5).
Blobs: expand W,gamma,beta,mean,var (omitted when the block has no expansion), depthwise
W (hidden x 1 x k x k),gamma,beta,mean,var, project W,gamma,beta,mean,var (15 or 10).
*/
class CV_EXPORTS InvertedResidualLayer : public dnn::Layer
{
public:
    static const char* const kType;  //!< "tstdepth.InvertedResidual"
    static Ptr<InvertedResidualLayer> create(const dnn::LayerParams& params);
};

/** @brief GLPDepth's selective feature fusion of a local and a global feature map (same shape):
`a = sigmoid(Conv3x3(CBR3x3(CBR3x3(cat(l, g)))))`, output `l * a[0] + g * a[1]`.
Parameters: `eps` (default 1e-5). Blobs: conv1 W,b,gamma,beta,mean,var; conv2 W,b,gamma,beta,
mean,var; conv3 W,b (14).
*/
class CV_EXPORTS SelectiveFeatureFusionLayer : public dnn::Layer
{
public:
    static const char* const kType;  //!< "tstdepth.SelectiveFeatureFusion"
    static Ptr<SelectiveFeatureFusionLayer> create(const dnn::LayerParams& params);
};

/** @brief The depth head: `sigmoid(Conv3x3(C->1)(ReLU(Conv3x3(C->C)(x)))) * max_depth`.
Parameters: `max_depth` (required, > 0). Blobs: W1, b1, W2, b2.
*/
class CV_EXPORTS DepthHeadLayer : public dnn::Layer
{
public:
    static const char* const kType;  //!< "tstdepth.DepthHead"
    static Ptr<DepthHeadLayer> create(const dnn::LayerParams& params);
};

/** @brief A dense k x k convolution (k odd, zero padding k/2, stride 1 or 2) with BatchNorm or
bias and an activation: TST's stem and the decoder's 1x1 convs.
Parameters: `stride` (required, 1 or 2), `activation` ("none" (default), "relu", "relu6"), `eps`
(default 1e-5). Blobs: W, gamma, beta, mean, var (5) or W, b (2).
*/
class CV_EXPORTS ConvLayer : public dnn::Layer
{
public:
    static const char* const kType;  //!< "tstdepth.Conv"
    static Ptr<ConvLayer> create(const dnn::LayerParams& params);
};

//! @}

}}  // namespace cv::tstdepth

#endif
