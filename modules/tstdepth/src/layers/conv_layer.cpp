// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// A dense k x k convolution (zero padding k/2, stride 1 or 2) with its BatchNorm or bias and an
// activation, on the module's GEMM kernels. TST's stem (3x3 s2 + BN + ReLU) and the decoder's 1x1
// convs are the network's only convolutions outside the fused ops; OpenCV 4.6's blocked
// convolution handles cin = 3 poorly (perf/NOTES.md change 10).
// Contract: doc/custom_ops.md §8.
#include "../precomp.hpp"
#include "conv_bn.hpp"
#include "layer_checks.hpp"
#include "layer_cost.hpp"
#include "precision_switch.hpp"
#include "../kernels/conv_gemm.hpp"
#include "../kernels/depthwise_conv.hpp"

namespace cv { namespace tstdepth {

const char* const ConvLayer::kType = "tstdepth.Conv";

namespace {

using kernels::Activation;

static Activation parseActivation(const dnn::LayerParams& params, const std::string& label)
{
    const std::string name = params.get<String>("activation", "none");
    if (name == "none")
        return Activation::None;
    if (name == "relu")
        return Activation::ReLU;
    if (name == "relu6")
        return Activation::ReLU6;
    CV_Error(Error::StsBadArg, format("%s: attribute 'activation' must be \"none\", \"relu\" or "
                                      "\"relu6\", got \"%s\"",
                                      label.c_str(), name.c_str()));
}

class ConvLayerImpl CV_FINAL : public ConvLayer, public LayerCostReporter, public PrecisionSwitch
{
public:
    explicit ConvLayerImpl(const dnn::LayerParams& params)
    {
        setParamsFrom(params);
        const std::string label = layerLabel(*this, "Conv");
        const float eps = params.get<float>("eps", 1e-5f);
        stride_ = requiredStride(params, label);
        activation_ = parseActivation(params, label);
        if (blobs.size() != 5 && blobs.size() != 2)
            CV_Error(Error::StsBadArg, format("%s: expects 5 weight blobs (weight, BatchNorm gamma, "
                                              "beta, mean, var) or 2 (weight, bias), got %d",
                                              label.c_str(), (int)blobs.size()));
        const Mat& W = blobs[0];
        if (W.dims != 4 || W.size[2] != W.size[3] || W.size[2] % 2 != 1)
            CV_Error(Error::StsUnmatchedSizes, format("%s: weight (blob 0) must be Cout x Cin x k x k "
                                                      "with k odd, got %s",
                                                      label.c_str(), dnn::toString(dnn::shape(W)).c_str()));
        kernel_ = W.size[2];
        conv_ = readConv(blobs, 0, blobs.size() == 5, eps, kernel_ * kernel_, label + ": conv");
    }

    bool getMemoryShapes(const std::vector<dnn::MatShape>& inputs, const int,
                         std::vector<dnn::MatShape>& outputs, std::vector<dnn::MatShape>&) const CV_OVERRIDE
    {
        outputs.assign(1, outputShape(inputs));
        return false;
    }

    void finalize(InputArrayOfArrays inputs, OutputArrayOfArrays) CV_OVERRIDE
    {
        // the convolutions' plans for the input size cv::dnn allocated (forward re-plans if another comes)
        int h = 0, w = 0;
        if (finalizedInputSize(inputs, h, w))
        {
            if (kernel_ != 1 || stride_ != 1)
                conv_.planFor(h, w, kernel_, stride_);
        }
    }

    void forward(InputArrayOfArrays inputsArr, OutputArrayOfArrays outputsArr,
                 OutputArrayOfArrays) CV_OVERRIDE
    {
        std::vector<Mat> inputs, outputs;
        inputsArr.getMatVector(inputs);
        outputsArr.getMatVector(outputs);
        const Mat& x = inputs[0];
        CV_Assert(x.type() == CV_32F && x.isContinuous() && outputs[0].isContinuous());
        const int n = x.size[0], cin = x.size[1], h = x.size[2], w = x.size[3];
        const size_t plane = (size_t)h * w;
        std::vector<const float*> planes(cin);
        for (int b = 0; b < n; b++)
        {
            const float* in = x.ptr<float>(b);
            float* out = outputs[0].ptr<float>(b);
            if (kernel_ == 1 && stride_ == 1)
            {
                kernels::pointwiseConv(conv_.gemmWeights(), conv_.bias.ptr<float>(), in, nullptr, out,
                                       conv_.outChannels, cin, (int)plane, activation_);
                continue;
            }
            for (int c = 0; c < cin; c++)
                planes[c] = in + c * plane;
            kernels::convKxK(conv_.planFor(h, w, kernel_, stride_), planes.data(), cin, h, w, kernel_,
                             stride_, conv_.gemmWeights(), conv_.bias.ptr<float>(), conv_.outChannels, out,
                             activation_, conv_.winogradFilters());
        }
    }

    int64 getFLOPS(const std::vector<dnn::MatShape>& inputs,
                   const std::vector<dnn::MatShape>&) const CV_OVERRIDE
    {
        const dnn::MatShape out = outputShape(inputs);
        return (int64)(2.0 * (double)dnn::total(out) * conv_.inChannels * conv_.kernelArea);
    }

    LayerCost cost(const std::vector<dnn::MatShape>& inputs) const CV_OVERRIDE
    {
        const dnn::MatShape out = outputShape(inputs);
        LayerCost c;
        c.learnableParams = conv_.learnableParams();
        c.macs = conv_.macs((double)out[0] * out[2] * out[3]);
        return c;
    }

    void setPrecision(int precision) CV_OVERRIDE { conv_.setPrecision(precision); }

private:
    dnn::MatShape outputShape(const std::vector<dnn::MatShape>& inputs) const
    {
        const std::string label = layerLabel(*this, "Conv");
        checkInputs4D(inputs, 1, label);
        const dnn::MatShape& x = inputs[0];
        checkInputChannels(x, conv_.inChannels, label);
        return dnn::shape(x[0], conv_.outChannels, kernels::convOutputExtent(x[2], kernel_, stride_),
                          kernels::convOutputExtent(x[3], kernel_, stride_));
    }

    int stride_ = 1, kernel_ = 1;
    Activation activation_ = Activation::None;
    FoldedConv conv_;
};

}  // namespace

Ptr<ConvLayer> ConvLayer::create(const dnn::LayerParams& params)
{
    return makePtr<ConvLayerImpl>(params);
}

}}  // namespace cv::tstdepth
