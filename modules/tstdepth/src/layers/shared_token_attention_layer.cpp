// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Multi-head cross-attention of a local token with the shared global token: the MHCA of one
// Token-Sharing Transformer block (TST_SPEC §4.2, TopFormer's Attention with q from the local
// token and k, v from the global token). Contract: doc/custom_ops.md §1.
#include "../precomp.hpp"
#include "conv_bn.hpp"
#include "layer_checks.hpp"
#include "layer_cost.hpp"
#include "precision_switch.hpp"
#include "../kernels/pointwise_conv.hpp"
#include "../kernels/softmax.hpp"
#include "../runtime/runtime.hpp"

#include <algorithm>
#include <climits>

namespace cv { namespace tstdepth {

const char* const SharedTokenAttentionLayer::kType = "tstdepth.SharedTokenAttention";

namespace {

class SharedTokenAttentionLayerImpl CV_FINAL : public SharedTokenAttentionLayer,
                                               public LayerCostReporter,
                                               public PrecisionSwitch
{
public:
    explicit SharedTokenAttentionLayerImpl(const dnn::LayerParams& params)
    {
        setParamsFrom(params);
        const std::string label = layerLabel(*this, "SharedTokenAttention");
        numHeads_ = requiredPositiveInt(params, "num_heads", label);
        keyDim_ = requiredPositiveInt(params, "key_dim", label);
        valueDim_ = requiredPositiveInt(params, "value_dim", label);
        scale_ = params.get<float>("scale", 1.f);
        const float eps = params.get<float>("eps", 1e-5f);

        bool batchNorm;
        if (blobs.size() == 20)
            batchNorm = true;
        else if (blobs.size() == 8)
            batchNorm = false;
        else
            CV_Error(
                Error::StsBadArg,
                format("%s: expects 20 weight blobs (q, k, v, proj: conv "
                       "weight + BatchNorm gamma, beta, mean, var) or 8 (conv weight + bias each), got %d",
                       label.c_str(), (int)blobs.size()));
        const size_t step = batchNorm ? 5 : 2;
        q_ = readConv(blobs, 0 * step, batchNorm, eps, 1, label + ": q projection");
        k_ = readConv(blobs, 1 * step, batchNorm, eps, 1, label + ": k projection");
        v_ = readConv(blobs, 2 * step, batchNorm, eps, 1, label + ": v projection");
        proj_ = readConv(blobs, 3 * step, batchNorm, eps, 1, label + ": output projection");

        if (q_.outChannels % numHeads_ != 0 || v_.outChannels % numHeads_ != 0)
            CV_Error(Error::StsBadArg, format("%s: num_heads = %d does not divide the q (%d) and "
                                              "v (%d) projection channels",
                                              label.c_str(), numHeads_, q_.outChannels, v_.outChannels));
        localChannels_ = q_.inChannels;
        globalChannels_ = k_.inChannels;
        checkConvShape(q_, numHeads_ * keyDim_, localChannels_,
                       label + ": q projection (num_heads * key_dim)");
        checkConvShape(k_, numHeads_ * keyDim_, globalChannels_,
                       label + ": k projection (num_heads * key_dim)");
        checkConvShape(v_, numHeads_ * valueDim_, globalChannels_,
                       label + ": v projection (num_heads * value_dim)");
        checkConvShape(proj_, localChannels_, numHeads_ * valueDim_, label + ": output projection");
    }

    bool getMemoryShapes(const std::vector<dnn::MatShape>& inputs, const int,
                         std::vector<dnn::MatShape>& outputs,
                         std::vector<dnn::MatShape>& internals) const CV_OVERRIDE
    {
        const std::string label = layerLabel(*this, "SharedTokenAttention");
        checkInputs4D(inputs, 2, label);
        const dnn::MatShape& t = inputs[0];
        const dnn::MatShape& g = inputs[1];
        if (t[1] != localChannels_ || g[1] != globalChannels_)
            CV_Error(Error::StsUnmatchedSizes,
                     format("%s: the weights expect %d local-token "
                            "channels and %d global-token channels, the inputs have %d and %d",
                            label.c_str(), localChannels_, globalChannels_, t[1], g[1]));
        if (t[0] != g[0])
            CV_Error(Error::StsUnmatchedSizes, format("%s: local and global tokens must have the "
                                                      "same batch size, got %d and %d",
                                                      label.c_str(), t[0], g[0]));
        // cv::dnn sizes blobs with int: refuse token grids for which any blob below would overflow
        // it. The products in double: a token grid of a corrupt model may overflow even int64. A 0
        // extent (a dynamic axis at import time) counts as 1 here, so that it cannot hide a huge
        // extent beside it: forward() then sees the real sizes.
        const auto atLeast1 = [](int extent) { return std::max(1.0, (double)extent); };
        const double batch = atLeast1(t[0]);
        const double localTokens = atLeast1(t[2]) * atLeast1(t[3]);
        const double globalTokens = atLeast1(g[2]) * atLeast1(g[3]);
        const double widestProjection = (double)numHeads_ * std::max(keyDim_, valueDim_);
        const double largestBlob =
            batch * std::max({numHeads_ * localTokens * globalTokens, widestProjection * localTokens,
                              widestProjection * globalTokens});
        if (largestBlob > INT_MAX)
            CV_Error(Error::StsOutOfRange,
                     format("%s: %d x %d local and %d x %d global token grids need a blob of %.3g "
                            "values (attention weights or projections), beyond cv::dnn's blob size "
                            "limit; use a smaller input size",
                            label.c_str(), t[2], t[3], g[2], g[3], largestBlob));
        const int n = t[0], local = t[2] * t[3], global = g[2] * g[3];
        outputs.assign(1, t);
        internals.clear();
        internals.push_back(dnn::shape(n, numHeads_ * keyDim_, local));  // q
        internals.push_back(dnn::shape(n, numHeads_ * keyDim_, global));  // k
        internals.push_back(dnn::shape(n, numHeads_ * valueDim_, global));  // v
        internals.push_back(dnn::shape(n, numHeads_ * valueDim_, local));  // o = attention output
        internals.push_back(dnn::shape(n * numHeads_, global, local));  // attention weights, transposed
        return false;
    }

    void forward(InputArrayOfArrays inputsArr, OutputArrayOfArrays outputsArr,
                 OutputArrayOfArrays internalsArr) CV_OVERRIDE
    {
        std::vector<Mat> inputs, outputs, internals;
        inputsArr.getMatVector(inputs);
        outputsArr.getMatVector(outputs);
        internalsArr.getMatVector(internals);
        const Mat& t = inputs[0];
        const Mat& g = inputs[1];
        Mat& out = outputs[0];
        CV_Assert(t.type() == CV_32F && g.type() == CV_32F && t.isContinuous() && g.isContinuous());

        const int n = t.size[0], local = t.size[2] * t.size[3], global = g.size[2] * g.size[3];
        const int qkC = numHeads_ * keyDim_, vC = numHeads_ * valueDim_;
        float* q = internals[0].ptr<float>();
        float* k = internals[1].ptr<float>();
        float* v = internals[2].ptr<float>();
        float* o = internals[3].ptr<float>();
        float* a = internals[4].ptr<float>();

        for (int b = 0; b < n; b++)
        {
            const float* tb = t.ptr<float>(b);
            const float* gb = g.ptr<float>(b);
            kernels::pointwiseConv(q_.gemmWeights(), q_.bias.ptr<float>(), tb, nullptr,
                                   q + (size_t)b * qkC * local, qkC, localChannels_, local);
            kernels::pointwiseConv(k_.gemmWeights(), k_.bias.ptr<float>(), gb, nullptr,
                                   k + (size_t)b * qkC * global, qkC, globalChannels_, global);
            kernels::pointwiseConv(v_.gemmWeights(), v_.bias.ptr<float>(), gb, nullptr,
                                   v + (size_t)b * vC * global, vC, globalChannels_, global);
        }

        // One task per (sample, head): its scores are independent of the others. They are kept
        // transposed (global x local), so that both products are GEMMs of the 1x1-conv kernel
        // on channel-major operands (scores^T = (scale k)^T q, o = ReLU6(v scores^T)) and the
        // softmax over the global positions runs down columns, across consecutive floats.
        runtime::parallelFor(Range(0, n * numHeads_), [&](const Range& r) {
            AutoBuffer<float> keysT((size_t)global * keyDim_), softmaxWork(2 * (size_t)local);
            for (int task = r.start; task < r.end; task++)
            {
                const int b = task / numHeads_, h = task % numHeads_;
                const float* qh = q + ((size_t)b * qkC + h * keyDim_) * local;
                const float* kh = k + ((size_t)b * qkC + h * keyDim_) * global;
                const float* vh = v + ((size_t)b * vC + h * valueDim_) * global;
                float* oh = o + ((size_t)b * vC + h * valueDim_) * local;
                float* scoresT = a + (size_t)task * local * global;
                for (int c = 0; c < keyDim_; c++)
                    for (int j = 0; j < global; j++)
                        keysT[(size_t)j * keyDim_ + c] = scale_ * kh[(size_t)c * global + j];
                kernels::pointwiseConvBlock(keysT.data(), nullptr, qh, local, nullptr, 0, scoresT, local,
                                            global, keyDim_, local);
                // softmax over the global positions (the rows), for every local position
                kernels::softmaxColumns(scoresT, global, local, softmaxWork.data());
                // ReLU6 before the projection (TopFormer)
                kernels::pointwiseConvBlock(vh, nullptr, scoresT, local, nullptr, 0, oh, local, valueDim_,
                                            global, local, kernels::Activation::ReLU6);
            }
        });

        for (int b = 0; b < n; b++)  // out = t + BN(Conv1x1(ReLU6(o)))
            kernels::pointwiseConv(proj_.gemmWeights(), proj_.bias.ptr<float>(), o + (size_t)b * vC * local,
                                   t.ptr<float>(b), out.ptr<float>(b), localChannels_, vC, local);
    }

    int64 getFLOPS(const std::vector<dnn::MatShape>& inputs,
                   const std::vector<dnn::MatShape>&) const CV_OVERRIDE
    {
        // Real floating-point operations (2 per MAC, the bias/BN/residual adds, ~5 per softmax
        // element for max, subtract, exp, sum, scale), not the paper's convention.
        const LayerCost c = cost(inputs);
        const double n = inputs[0][0], local = (double)inputs[0][2] * inputs[0][3];
        const double global = (double)inputs[1][2] * inputs[1][3];
        const double softmax = 5.0 * n * numHeads_ * local * global;
        return (int64)(2.0 * (c.macs + c.attentionMacs) + softmax + n * localChannels_ * local);
    }

    LayerCost cost(const std::vector<dnn::MatShape>& inputs) const CV_OVERRIDE
    {
        const double n = inputs[0][0], local = (double)inputs[0][2] * inputs[0][3];
        const double global = (double)inputs[1][2] * inputs[1][3];
        LayerCost c;
        c.learnableParams =
            q_.learnableParams() + k_.learnableParams() + v_.learnableParams() + proj_.learnableParams();
        c.macs = q_.macs(n * local) + k_.macs(n * global) + v_.macs(n * global) + proj_.macs(n * local);
        c.attentionMacs = n * numHeads_ * local * global * (double)(keyDim_ + valueDim_);
        return c;
    }

    void setPrecision(int precision) CV_OVERRIDE
    {
        q_.setPrecision(precision);
        k_.setPrecision(precision);
        v_.setPrecision(precision);
        proj_.setPrecision(precision);
    }

private:
    int numHeads_ = 0, keyDim_ = 0, valueDim_ = 0;
    float scale_ = 1.f;
    int localChannels_ = 0, globalChannels_ = 0;
    FoldedConv q_, k_, v_, proj_;
};

}  // namespace

Ptr<SharedTokenAttentionLayer> SharedTokenAttentionLayer::create(const dnn::LayerParams& params)
{
    return makePtr<SharedTokenAttentionLayerImpl>(params);
}

}}  // namespace cv::tstdepth
