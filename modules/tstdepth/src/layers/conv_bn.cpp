// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "../precomp.hpp"
#include "conv_bn.hpp"
#include "../kernels/bf16.hpp"
#include "../kernels/cpu_dispatch.hpp"
#include "../kernels/winograd_conv.hpp"

#include <cmath>

namespace cv { namespace tstdepth {

int64 FoldedConv::learnableParams() const
{
    return (int64)weights.total() + ((fromBatchNorm ? 2 : 1) + (convBias ? 1 : 0)) * (int64)outChannels;
}

double FoldedConv::macs(double positions) const
{
    const double outElems = positions * outChannels;
    return outElems * inChannels * kernelArea +
           ((fromBatchNorm ? 2.0 : 1.0) + (convBias ? 1.0 : 0.0)) * outElems;
}

static Mat vectorBlob(const std::vector<Mat>& blobs, size_t idx, int expected, const std::string& what,
                      const char* role)
{
    const Mat& m = blobs[idx];
    if (m.type() != CV_32F || (int)m.total() != expected)
        CV_Error(Error::StsUnmatchedSizes,
                 format("%s: %s (blob %d) must hold %d float32 values (one per output channel), "
                        "got %d values of type %d",
                        what.c_str(), role, (int)idx, expected, (int)m.total(), m.type()));
    return m.reshape(1, expected);
}

// W and b of `conv` (read from blobs[first]) absorb the BatchNorm in blobs[first + 1 .. + 4].
static void foldBatchNorm(const std::vector<Mat>& blobs, size_t first, float eps, const std::string& what,
                          FoldedConv& conv)
{
    const int cols = conv.weights.cols;
    const Mat gamma = vectorBlob(blobs, first + 1, conv.outChannels, what, "BatchNorm gamma");
    const Mat beta = vectorBlob(blobs, first + 2, conv.outChannels, what, "BatchNorm beta");
    const Mat mean = vectorBlob(blobs, first + 3, conv.outChannels, what, "BatchNorm mean");
    const Mat var = vectorBlob(blobs, first + 4, conv.outChannels, what, "BatchNorm variance");
    conv.bias.create(conv.outChannels, 1, CV_32F);
    for (int o = 0; o < conv.outChannels; o++)
    {
        const float v = var.at<float>(o);
        if (!(v >= 0.f) || !std::isfinite(v))
            CV_Error(Error::StsBadArg, format("%s: BatchNorm variance of channel %d is %g; it must "
                                              "be finite and >= 0",
                                              what.c_str(), o, v));
        // Fold in double: the variances of a trained net can be tiny, and the test references are
        // computed in double precision.
        const double s = gamma.at<float>(o) / std::sqrt((double)v + eps);
        float* w = conv.weights.ptr<float>(o);
        for (int c = 0; c < cols; c++)
            w[c] = (float)(w[c] * s);
        conv.bias.at<float>(o) = (float)(beta.at<float>(o) - mean.at<float>(o) * s);
    }
}

FoldedConv readConv(const std::vector<Mat>& blobs, size_t first, bool batchNorm, float eps, int kernelArea,
                    const std::string& what)
{
    const size_t need = batchNorm ? 5 : 2;
    if (blobs.size() < first + need)
        CV_Error(Error::StsBadArg, format("%s: expected %d weight blobs starting at blob %d, "
                                          "the layer has %d",
                                          what.c_str(), (int)need, (int)first, (int)blobs.size()));
    const Mat& W = blobs[first];
    // square kernels only: a 1x9 weight must not pass for 3x3
    const bool spatialOk = (W.dims == 4 && W.size[2] == W.size[3] && W.size[2] * W.size[3] == kernelArea) ||
                           (W.dims == 2 && kernelArea == 1);
    if (W.type() != CV_32F || !spatialOk)
        CV_Error(Error::StsUnmatchedSizes,
                 format("%s: weight (blob %d) must be float32 Cout x Cin x k x k with k*k = %d "
                        "(or Cout x Cin for 1x1), got %s of type %d",
                        what.c_str(), (int)first, kernelArea, dnn::toString(dnn::shape(W)).c_str(),
                        W.type()));

    FoldedConv conv;
    conv.outChannels = W.size[0];
    conv.inChannels = W.size[1];
    conv.kernelArea = kernelArea;
    conv.fromBatchNorm = batchNorm;
    const int cols = conv.inChannels * kernelArea;
    conv.weights = W.reshape(1, conv.outChannels).clone();
    CV_Assert(conv.weights.cols == cols);

    if (!batchNorm)
        conv.bias = vectorBlob(blobs, first + 1, conv.outChannels, what, "bias").clone();
    else
        foldBatchNorm(blobs, first, eps, what, conv);
    // After the fold: the transform is linear, so it is applied to the folded filters. Only where
    // the Winograd kernel can run (it holds 4x the filters' memory).
    if (kernelArea == 9 && conv.inChannels > 1 && kernels::winogradAvailable())
        conv.winograd =
            kernels::winogradFilters3x3(conv.weights.ptr<float>(), conv.outChannels, conv.inChannels);
    return conv;
}

FoldedConv readConvBiasBN(const std::vector<Mat>& blobs, size_t first, float eps, int kernelArea,
                          const std::string& what)
{
    if (blobs.size() < first + 6)
        CV_Error(Error::StsBadArg, format("%s: expected 6 weight blobs (weight, bias, BatchNorm "
                                          "gamma, beta, mean, var) starting at blob %d, the layer "
                                          "has %d",
                                          what.c_str(), (int)first, (int)blobs.size()));
    // Read W and the BatchNorm as a bias-free conv + BN, then add the conv bias through the fold.
    std::vector<Mat> convBN = {blobs[first], blobs[first + 2], blobs[first + 3], blobs[first + 4],
                               blobs[first + 5]};
    FoldedConv conv = readConv(convBN, 0, true, eps, kernelArea, what);
    const Mat b = vectorBlob(blobs, first + 1, conv.outChannels, what, "bias");
    const Mat gamma = blobs[first + 2].reshape(1, conv.outChannels);
    const Mat beta = blobs[first + 3].reshape(1, conv.outChannels);
    const Mat mean = blobs[first + 4].reshape(1, conv.outChannels);
    const Mat var = blobs[first + 5].reshape(1, conv.outChannels);
    for (int o = 0; o < conv.outChannels; o++)
    {
        const double s = gamma.at<float>(o) / std::sqrt((double)var.at<float>(o) + eps);
        conv.bias.at<float>(o) =
            (float)(beta.at<float>(o) + ((double)b.at<float>(o) - mean.at<float>(o)) * s);
    }
    conv.convBias = true;
    return conv;
}

// Which GEMMs run in int8 at PRECISION_INT8 (perf/NOTES.md changes 27 and 31): the 1x1 convs from
// 16 input channels on (the early expansions, 16 and 24 channels, at the largest maps), kxk convs
// from 32 inner terms on. The stem (3 x 3 x 3 = 27 terms on the normalised image) stays float32:
// in int8 it moved the bundled TST's whole depth map by ~2.4 % on a NYU frame.
static const int kMinInt8InnerSize1x1 = 16;
static const int kMinInt8InnerSizeKxK = 32;

void FoldedConv::setPrecision(int precision)
{
    weightsBf16.clear();
    weightsInt8.reset();
    CV_Assert(weights.isContinuous());
    if (precision == PRECISION_BF16)
    {
        CV_Assert(kernels::useBf16Kernels());
        weightsBf16 = kernels::packBf16Pairs(weights.ptr<float>(), weights.rows, weights.cols);
    }
    else if (precision == PRECISION_INT8 &&
             weights.cols >= (kernelArea == 1 ? kMinInt8InnerSize1x1 : kMinInt8InnerSizeKxK))
    {
        CV_Assert(kernels::useVnniKernels());
        weightsInt8 = std::make_shared<kernels::Int8Weights>(
            kernels::quantizeWeightsInt8(weights.ptr<float>(), weights.rows, weights.cols));
    }
}

void checkConvShape(const FoldedConv& conv, int outC, int inC, const std::string& what)
{
    if (conv.outChannels != outC || conv.inChannels != inC)
        CV_Error(Error::StsUnmatchedSizes,
                 format("%s: weight must be %d x %d (out x in channels), got %d x %d", what.c_str(), outC,
                        inC, conv.outChannels, conv.inChannels));
}

}}  // namespace cv::tstdepth
