// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The GLPDepth depth head of TST at 1/4 resolution in one layer:
// d = sigmoid(Conv3x3(C -> 1)(ReLU(Conv3x3(C -> C)(x)))) * max_depth * (W / reference_width) ^
// width_exponent, the last factor the model's pixel-scale calibration (1 without the optional
// attributes), read off the input width so one file serves every size. Both convs run as blocked
// GEMMs (kernels/conv_gemm.cpp); the second conv, the sigmoid and the scaling share one pass.
// Contract: doc/custom_ops.md §7.
#include "../precomp.hpp"
#include "conv_bn.hpp"
#include "layer_checks.hpp"
#include "layer_cost.hpp"
#include "precision_switch.hpp"
#include "../kernels/conv_gemm.hpp"

#include <cmath>

namespace cv { namespace tstdepth {

const char* const DepthHeadLayer::kType = "tstdepth.DepthHead";

namespace {

using kernels::Activation;

class DepthHeadLayerImpl CV_FINAL : public DepthHeadLayer, public LayerCostReporter, public PrecisionSwitch
{
public:
    explicit DepthHeadLayerImpl(const dnn::LayerParams& params)
    {
        setParamsFrom(params);
        const std::string label = layerLabel(*this, "DepthHead");
        if (!params.has("max_depth"))
            CV_Error(Error::StsBadArg,
                     format("%s: required attribute 'max_depth' is missing", label.c_str()));
        maxDepth_ = params.get<float>("max_depth");
        if (!(maxDepth_ > 0.f) || !std::isfinite(maxDepth_))
            CV_Error(Error::StsBadArg, format("%s: attribute 'max_depth' must be finite and > 0, "
                                              "got %g",
                                              label.c_str(), maxDepth_));
        widthExponent_ = params.get<float>("width_exponent", 0.f);
        referenceWidth_ = params.get<float>("reference_width", 1.f);
        if (!std::isfinite(widthExponent_) || std::abs(widthExponent_) > 4.f)
            CV_Error(Error::StsBadArg, format("%s: attribute 'width_exponent' must be finite and within "
                                              "[-4, 4], got %g",
                                              label.c_str(), widthExponent_));
        if (widthExponent_ != 0.f && !params.has("reference_width"))
            CV_Error(Error::StsBadArg,
                     format("%s: attribute 'width_exponent' needs 'reference_width' (the input width "
                            "at which the scale is max_depth)",
                            label.c_str()));
        if (!(referenceWidth_ > 0.f) || !std::isfinite(referenceWidth_))
            CV_Error(Error::StsBadArg, format("%s: attribute 'reference_width' must be finite and > 0, "
                                              "got %g",
                                              label.c_str(), referenceWidth_));
        if (blobs.size() != 4)
            CV_Error(Error::StsBadArg, format("%s: expects 4 weight blobs (conv1 weight, bias; conv2 "
                                              "weight, bias), got %d",
                                              label.c_str(), (int)blobs.size()));
        conv1_ = readConv(blobs, 0, false, 1e-5f, 9, label + ": conv1 (3x3)");
        conv2_ = readConv(blobs, 2, false, 1e-5f, 9, label + ": conv2 (3x3)");
        channels_ = conv1_.inChannels;
        checkConvShape(conv2_, 1, conv1_.outChannels, label + ": conv2 (1 x hidden x 3 x 3)");
    }

    bool getMemoryShapes(const std::vector<dnn::MatShape>& inputs, const int,
                         std::vector<dnn::MatShape>& outputs,
                         std::vector<dnn::MatShape>& internals) const CV_OVERRIDE
    {
        const std::string label = layerLabel(*this, "DepthHead");
        checkInputs4D(inputs, 1, label);
        checkInputChannels(inputs[0], channels_, label);
        outputs.assign(1, dnn::shape(inputs[0][0], 1, inputs[0][2], inputs[0][3]));
        internals.assign(1, dnn::shape(conv1_.outChannels,
                                       scratchPositions(inputs[0], conv1_.outChannels, label)));
        return false;
    }

    void finalize(InputArrayOfArrays inputs, OutputArrayOfArrays) CV_OVERRIDE
    {
        // the convolutions' plans for the input size cv::dnn allocated (forward re-plans if another comes)
        int h = 0, w = 0;
        if (finalizedInputSize(inputs, h, w))
        {
            conv1_.planFor(h, w, 3, 1);
            conv2_.planFor(h, w, 3, 1);
        }
    }

    void forward(InputArrayOfArrays inputsArr, OutputArrayOfArrays outputsArr,
                 OutputArrayOfArrays internalsArr) CV_OVERRIDE
    {
        std::vector<Mat> inputs, outputs, internals;
        inputsArr.getMatVector(inputs);
        outputsArr.getMatVector(outputs);
        internalsArr.getMatVector(internals);
        const Mat& x = inputs[0];
        CV_Assert(x.type() == CV_32F && x.isContinuous());
        const int n = x.size[0], h = x.size[2], w = x.size[3];
        const size_t plane = (size_t)h * w;
        const int hidden = conv1_.outChannels;
        float* y1 = internals[0].ptr<float>();
        const float scale =
            (float)(maxDepth_ * std::pow((double)w / referenceWidth_, (double)widthExponent_));
        std::vector<const float*> planes(std::max(channels_, hidden));
        for (int b = 0; b < n; b++)
        {
            for (int c = 0; c < channels_; c++)
                planes[c] = x.ptr<float>(b) + c * plane;
            kernels::convKxK(conv1_.planFor(h, w, 3, 1), planes.data(), channels_, h, w, 3, 1,
                             conv1_.gemmWeights(), conv1_.bias.ptr<float>(), hidden, y1, Activation::ReLU,
                             conv1_.winogradFilters());
            for (int c = 0; c < hidden; c++)
                planes[c] = y1 + c * plane;
            float* d = outputs[0].ptr<float>(b);
            kernels::convKxK(conv2_.planFor(h, w, 3, 1), planes.data(), hidden, h, w, 3, 1,
                             conv2_.gemmWeights(), conv2_.bias.ptr<float>(), 1, d, Activation::None,
                             conv2_.winogradFilters());
            for (size_t i = 0; i < plane; i++)
                d[i] = scale / (1.f + std::exp(-d[i]));
        }
    }

    int64 getFLOPS(const std::vector<dnn::MatShape>& inputs,
                   const std::vector<dnn::MatShape>&) const CV_OVERRIDE
    {
        const double positions = (double)inputs[0][0] * inputs[0][2] * inputs[0][3];
        return (int64)(2.0 * cost(inputs).macs + 5.0 * positions);
    }

    LayerCost cost(const std::vector<dnn::MatShape>& inputs) const CV_OVERRIDE
    {
        // thop: conv MACs incl. bias; ReLU, sigmoid and the scaling: 0.
        const double positions = (double)inputs[0][0] * inputs[0][2] * inputs[0][3];
        LayerCost c;
        c.learnableParams = conv1_.learnableParams() + conv2_.learnableParams();
        c.macs = conv1_.macs(positions) + conv2_.macs(positions);
        return c;
    }

    void setPrecision(int precision) CV_OVERRIDE
    {
        // conv2 (C -> 1) runs on the float32 direct kernel for few outputs wherever BF16 or int8 can run
        // (AVX-512): lower-precision weights for it would never be read
        conv1_.setPrecision(precision);
    }

private:
    float maxDepth_ = 10.f;
    float widthExponent_ = 0.f, referenceWidth_ = 1.f;
    int channels_ = 0;
    FoldedConv conv1_, conv2_;
};

}  // namespace

Ptr<DepthHeadLayer> DepthHeadLayer::create(const dnn::LayerParams& params)
{
    return makePtr<DepthHeadLayerImpl>(params);
}

}}  // namespace cv::tstdepth
