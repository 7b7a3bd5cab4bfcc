// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// GLPDepth's SelectiveFeatureFusion in one layer: a = sigmoid(Conv3x3(CBR3x3(CBR3x3(cat(l, g))))),
// out = l * a[0] + g * a[1]. The concatenation is never built (the first conv's im2col reads both
// inputs), the convs run as blocked GEMMs with BatchNorm folded, and the 1-channel attention maps
// are applied in the same pass that writes the output (OpenCV 4.6's importer turns the broadcast
// Mul of the plain graph into one Identity copy per channel plus a Concat).
// Contract: doc/custom_ops.md §6.
#include "../precomp.hpp"
#include "conv_bn.hpp"
#include "layer_checks.hpp"
#include "layer_cost.hpp"
#include "precision_switch.hpp"
#include "../kernels/conv_gemm.hpp"
#include "../runtime/runtime.hpp"

#include <cmath>

namespace cv { namespace tstdepth {

const char* const SelectiveFeatureFusionLayer::kType = "tstdepth.SelectiveFeatureFusion";

namespace {

using kernels::Activation;

class SelectiveFeatureFusionLayerImpl CV_FINAL : public SelectiveFeatureFusionLayer,
                                                 public LayerCostReporter,
                                                 public PrecisionSwitch
{
public:
    explicit SelectiveFeatureFusionLayerImpl(const dnn::LayerParams& params)
    {
        setParamsFrom(params);
        const std::string label = layerLabel(*this, "SelectiveFeatureFusion");
        const float eps = params.get<float>("eps", 1e-5f);
        if (blobs.size() != 14)
            CV_Error(Error::StsBadArg,
                     format("%s: expects 14 weight blobs (conv1, conv2: weight, "
                            "bias, BatchNorm gamma, beta, mean, var; conv3: weight, bias), got %d",
                            label.c_str(), (int)blobs.size()));
        conv1_ = readConvBiasBN(blobs, 0, eps, 9, label + ": conv1 (3x3)");
        conv2_ = readConvBiasBN(blobs, 6, eps, 9, label + ": conv2 (3x3)");
        conv3_ = readConv(blobs, 12, false, eps, 9, label + ": conv3 (3x3)");
        channels_ = conv1_.outChannels;
        checkConvShape(conv1_, channels_, 2 * channels_, label + ": conv1 (C x 2C x 3 x 3)");
        checkConvShape(conv3_, 2, conv2_.outChannels, label + ": conv3 (2 x C/2 x 3 x 3)");
        checkConvShape(conv2_, conv2_.outChannels, channels_, label + ": conv2");
    }

    bool getMemoryShapes(const std::vector<dnn::MatShape>& inputs, const int,
                         std::vector<dnn::MatShape>& outputs,
                         std::vector<dnn::MatShape>& internals) const CV_OVERRIDE
    {
        const std::string label = layerLabel(*this, "SelectiveFeatureFusion");
        checkInputs4D(inputs, 2, label);
        if (inputs[0] != inputs[1])
            CV_Error(Error::StsUnmatchedSizes, format("%s: local and global features must have the "
                                                      "same shape, got %s and %s",
                                                      label.c_str(), dnn::toString(inputs[0]).c_str(),
                                                      dnn::toString(inputs[1]).c_str()));
        if (inputs[0][1] != channels_)
            CV_Error(Error::StsUnmatchedSizes, format("%s: the weights expect %d channels per "
                                                      "input, the inputs have %d",
                                                      label.c_str(), channels_, inputs[0][1]));
        outputs.assign(1, inputs[0]);
        const int rows = channels_ + conv2_.outChannels + 2;
        internals.assign(1, dnn::shape(rows, scratchPositions(inputs[0], rows, label)));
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
            conv3_.planFor(h, w, 3, 1);
        }
    }

    void forward(InputArrayOfArrays inputsArr, OutputArrayOfArrays outputsArr,
                 OutputArrayOfArrays internalsArr) CV_OVERRIDE
    {
        std::vector<Mat> inputs, outputs, internals;
        inputsArr.getMatVector(inputs);
        outputsArr.getMatVector(outputs);
        internalsArr.getMatVector(internals);
        const Mat &l = inputs[0], &g = inputs[1];
        CV_Assert(l.type() == CV_32F && g.type() == CV_32F && l.isContinuous() && g.isContinuous());
        const int n = l.size[0], h = l.size[2], w = l.size[3];
        const size_t plane = (size_t)h * w;
        const int c2 = conv2_.outChannels;
        float* x1 = internals[0].ptr<float>();
        float* x2 = x1 + channels_ * plane;
        float* a = x2 + c2 * plane;
        std::vector<const float*> planes(2 * channels_);
        for (int b = 0; b < n; b++)
        {
            const float* lp = l.ptr<float>(b);
            const float* gp = g.ptr<float>(b);
            for (int c = 0; c < channels_; c++)
            {
                planes[c] = lp + c * plane;
                planes[channels_ + c] = gp + c * plane;
            }
            kernels::convKxK(conv1_.planFor(h, w, 3, 1), planes.data(), 2 * channels_, h, w, 3, 1,
                             conv1_.gemmWeights(), conv1_.bias.ptr<float>(), channels_, x1, Activation::ReLU,
                             conv1_.winogradFilters());
            for (int c = 0; c < channels_; c++)
                planes[c] = x1 + c * plane;
            kernels::convKxK(conv2_.planFor(h, w, 3, 1), planes.data(), channels_, h, w, 3, 1,
                             conv2_.gemmWeights(), conv2_.bias.ptr<float>(), c2, x2, Activation::ReLU,
                             conv2_.winogradFilters());
            for (int c = 0; c < c2; c++)
                planes[c] = x2 + c * plane;
            kernels::convKxK(conv3_.planFor(h, w, 3, 1), planes.data(), c2, h, w, 3, 1, conv3_.gemmWeights(),
                             conv3_.bias.ptr<float>(), 2, a, Activation::None, conv3_.winogradFilters());
            float* out = outputs[0].ptr<float>(b);
            float* a0 = a;
            float* a1 = a + plane;
            // The attention's sigmoid and the weighted sum in one pass over stripes of positions
            // (before, the sigmoid ran on one core and the sum in stripes of channels).
            const int stripes =
                std::max(1, (double)plane * channels_ > 3e4 ? std::min((int)(plane / 16), 4 * getNumThreads())
                                                            : 1);
            runtime::parallelFor(
                Range(0, stripes),
                [&](const Range& r) {
                    // boundaries on multiples of 16 positions: whole vectors per stripe
                    auto edge = [&](int s) {
                        return s == stripes ? plane : (plane * s / stripes) & ~(size_t)15;
                    };
                    const size_t i0 = edge(r.start), i1 = edge(r.end);
                    for (size_t i = i0; i < i1; i++)
                    {
                        a0[i] = 1.f / (1.f + std::exp(-a0[i]));
                        a1[i] = 1.f / (1.f + std::exp(-a1[i]));
                    }
                    for (int c = 0; c < channels_; c++)
                    {
                        const float* lc = lp + c * plane;
                        const float* gc = gp + c * plane;
                        float* oc = out + c * plane;
                        for (size_t i = i0; i < i1; i++)
                            oc[i] = lc[i] * a0[i] + gc[i] * a1[i];
                    }
                },
                stripes);
        }
    }

    int64 getFLOPS(const std::vector<dnn::MatShape>& inputs,
                   const std::vector<dnn::MatShape>&) const CV_OVERRIDE
    {
        // 2 FLOPs per MAC, plus the sigmoid (~4) and the weighted sum (3 per output element).
        const double positions = (double)inputs[0][0] * inputs[0][2] * inputs[0][3];
        return (int64)(2.0 * cost(inputs).macs + 8.0 * positions + 3.0 * positions * channels_);
    }

    LayerCost cost(const std::vector<dnn::MatShape>& inputs) const CV_OVERRIDE
    {
        // thop: conv MACs incl. bias, BatchNorm 2 per element; concat, sigmoid, mul, add: 0.
        const double positions = (double)inputs[0][0] * inputs[0][2] * inputs[0][3];
        LayerCost c;
        c.learnableParams = conv1_.learnableParams() + conv2_.learnableParams() + conv3_.learnableParams();
        c.macs = conv1_.macs(positions) + conv2_.macs(positions) + conv3_.macs(positions);
        return c;
    }

    void setPrecision(int precision) CV_OVERRIDE
    {
        // conv3 (-> 2) runs on the float32 direct kernel for few outputs wherever BF16 or int8 can run
        // (AVX-512): lower-precision weights for it would never be read
        conv1_.setPrecision(precision);
        conv2_.setPrecision(precision);
    }

private:
    int channels_ = 0;
    FoldedConv conv1_, conv2_, conv3_;
};

}  // namespace

Ptr<SelectiveFeatureFusionLayer> SelectiveFeatureFusionLayer::create(const dnn::LayerParams& params)
{
    return makePtr<SelectiveFeatureFusionLayerImpl>(params);
}

}}  // namespace cv::tstdepth
