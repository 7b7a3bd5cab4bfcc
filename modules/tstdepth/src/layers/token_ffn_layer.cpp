// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The feed-forward network of a Token-Sharing Transformer block: TopFormer's Mlp with BatchNorm
// and ReLU6 (instead of LayerNorm and GELU) plus its residual. Contract: doc/custom_ops.md §2.
#include "../precomp.hpp"
#include "conv_bn.hpp"
#include "layer_checks.hpp"
#include "layer_cost.hpp"
#include "precision_switch.hpp"
#include "../kernels/depthwise_conv.hpp"
#include "../kernels/pointwise_conv.hpp"

#include <algorithm>

namespace cv { namespace tstdepth {

const char* const TokenFFNLayer::kType = "tstdepth.TokenFFN";

namespace {

class TokenFFNLayerImpl CV_FINAL : public TokenFFNLayer, public LayerCostReporter, public PrecisionSwitch
{
public:
    explicit TokenFFNLayerImpl(const dnn::LayerParams& params)
    {
        setParamsFrom(params);
        const std::string label = layerLabel(*this, "TokenFFN");
        const float eps = params.get<float>("eps", 1e-5f);
        actAfterFc1_ = params.get<int>("act_after_fc1", 0) != 0;

        bool batchNorm;
        if (blobs.size() == 12)
            batchNorm = true;
        else if (blobs.size() == 6)
            batchNorm = false;
        else
            CV_Error(Error::StsBadArg,
                     format("%s: expects 12 weight blobs (fc1 weight + BatchNorm "
                            "gamma, beta, mean, var; depthwise weight, bias; fc2 weight + BatchNorm) or 6 "
                            "(weight + bias each), got %d",
                            label.c_str(), (int)blobs.size()));
        const size_t step = batchNorm ? 5 : 2;
        fc1_ = readConv(blobs, 0, batchNorm, eps, 1, label + ": fc1");
        dw_ = readConv(blobs, step, false, eps, 9, label + ": 3x3 depthwise conv");
        fc2_ = readConv(blobs, step + 2, batchNorm, eps, 1, label + ": fc2");
        channels_ = fc1_.inChannels;
        hidden_ = fc1_.outChannels;
        checkConvShape(dw_, hidden_, 1, label + ": 3x3 depthwise conv (hidden x 1 x 3 x 3)");
        checkConvShape(fc2_, channels_, hidden_, label + ": fc2");
    }

    bool getMemoryShapes(const std::vector<dnn::MatShape>& inputs, const int,
                         std::vector<dnn::MatShape>& outputs,
                         std::vector<dnn::MatShape>& internals) const CV_OVERRIDE
    {
        const std::string label = layerLabel(*this, "TokenFFN");
        checkInputs4D(inputs, 1, label);
        checkInputChannels(inputs[0], channels_, label);
        const int positions = scratchPositions(inputs[0], hidden_, label);
        outputs.assign(1, inputs[0]);
        // Scratch for one sample at a time: fc1 output and depthwise output.
        internals.assign(2, dnn::shape(hidden_, positions));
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
        CV_Assert(t.type() == CV_32F && t.isContinuous());
        const int n = t.size[0], h = t.size[2], w = t.size[3], positions = h * w;
        float* a = internals[0].ptr<float>();
        float* d = internals[1].ptr<float>();
        for (int b = 0; b < n; b++)
        {
            kernels::pointwiseConv(fc1_.gemmWeights(), fc1_.bias.ptr<float>(), t.ptr<float>(b), nullptr, a,
                                   hidden_, channels_, positions,
                                   actAfterFc1_ ? kernels::Activation::ReLU6 : kernels::Activation::None);
            kernels::depthwiseConv3x3(a, dw_.weights.ptr<float>(), dw_.bias.ptr<float>(), d, hidden_, h, w,
                                      /*relu6=*/true);
            kernels::pointwiseConv(fc2_.gemmWeights(), fc2_.bias.ptr<float>(), d, t.ptr<float>(b),
                                   outputs[0].ptr<float>(b), channels_, hidden_, positions);
        }
    }

    int64 getFLOPS(const std::vector<dnn::MatShape>& inputs,
                   const std::vector<dnn::MatShape>&) const CV_OVERRIDE
    {
        // 2 FLOPs per MAC plus the residual add.
        const double elems = (double)dnn::total(inputs[0]);
        return (int64)(2.0 * cost(inputs).macs + elems);
    }

    LayerCost cost(const std::vector<dnn::MatShape>& inputs) const CV_OVERRIDE
    {
        const double positions = (double)inputs[0][0] * inputs[0][2] * inputs[0][3];
        LayerCost c;
        c.learnableParams = fc1_.learnableParams() + dw_.learnableParams() + fc2_.learnableParams();
        c.macs = fc1_.macs(positions) + dw_.macs(positions) + fc2_.macs(positions);
        return c;
    }

    void setPrecision(int precision) CV_OVERRIDE
    {
        fc1_.setPrecision(precision);
        fc2_.setPrecision(precision);
    }

private:
    bool actAfterFc1_ = false;
    int channels_ = 0, hidden_ = 0;
    FoldedConv fc1_, dw_, fc2_;
};

}  // namespace

Ptr<TokenFFNLayer> TokenFFNLayer::create(const dnn::LayerParams& params)
{
    return makePtr<TokenFFNLayerImpl>(params);
}

}}  // namespace cv::tstdepth
