// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Bilinear resize to the spatial size of a reference tensor (PyTorch align_corners=False). The
// decoder upsamples "to the skip's size" (8x10 -> 15x20 at 240x320, not a fixed x2) and the depth
// to the input size; this op does both without baking any size into the exported file. With
// `residual = 1` it also adds the reference (TST's F_n + up(t_n)), so the sum is made while each
// output row is in cache instead of in a separate Eltwise pass over the feature map.
// Contract: doc/custom_ops.md §4.
#include "../precomp.hpp"
#include "resample_like_layer.hpp"
#include "../kernels/resample.hpp"

namespace cv { namespace tstdepth {

const char* const ResizeBilinearLikeLayer::kType = "tstdepth.ResizeBilinearLike";

namespace {

static void resizePlanes(const float* in, float* out, int planes, int inH, int inW, int outH, int outW)
{
    kernels::resizeBilinear(in, out, planes, inH, inW, outH, outW);
}

class ResizeBilinearLikeLayerImpl CV_FINAL : public ResampleLikeLayer<ResizeBilinearLikeLayer>
{
public:
    explicit ResizeBilinearLikeLayerImpl(const dnn::LayerParams& params)
        : ResampleLikeLayer(params, "ResizeBilinearLike", resizePlanes)
    {
        residual_ = params.get<int>("residual", 0) != 0;
    }

    bool getMemoryShapes(const std::vector<dnn::MatShape>& inputs, const int requiredOutputs,
                         std::vector<dnn::MatShape>& outputs,
                         std::vector<dnn::MatShape>& internals) const CV_OVERRIDE
    {
        ResampleLikeLayer::getMemoryShapes(inputs, requiredOutputs, outputs, internals);
        if (residual_ && inputs[1] != outputs[0])
            CV_Error(Error::StsUnmatchedSizes,
                     format("%s: residual = 1 adds the reference to the "
                            "resized input, so the reference must be N x C x h x w with the input's N and C: "
                            "input %s, reference %s",
                            layerLabel(*this, "ResizeBilinearLike").c_str(), dnn::toString(inputs[0]).c_str(),
                            dnn::toString(inputs[1]).c_str()));
        return false;
    }

    void forward(InputArrayOfArrays inputsArr, OutputArrayOfArrays outputsArr,
                 OutputArrayOfArrays internalsArr) CV_OVERRIDE
    {
        if (!residual_)
            return ResampleLikeLayer::forward(inputsArr, outputsArr, internalsArr);
        std::vector<Mat> inputs, outputs;
        inputsArr.getMatVector(inputs);
        outputsArr.getMatVector(outputs);
        const Mat &x = inputs[0], &ref = inputs[1];
        Mat& y = outputs[0];
        CV_Assert(x.type() == CV_32F && ref.type() == CV_32F && x.isContinuous() && ref.isContinuous() &&
                  y.isContinuous());
        kernels::resizeBilinear(x.ptr<float>(), y.ptr<float>(), x.size[0] * x.size[1], x.size[2], x.size[3],
                                y.size[2], y.size[3], ref.ptr<float>());
    }

    int64 getFLOPS(const std::vector<dnn::MatShape>&,
                   const std::vector<dnn::MatShape>& outputs) const CV_OVERRIDE
    {
        // 3 lerps of 2 FLOPs per output element (+ the add)
        return (int64)((residual_ ? 7 : 6) * dnn::total(outputs[0]));
    }

    LayerCost cost(const std::vector<dnn::MatShape>& inputs) const CV_OVERRIDE
    {
        // thop <= 0.0.31 counts an nn.Upsample(bilinear) module as 11 ops per output element, the
        // tensor add as nothing.
        LayerCost c;
        c.macs = 11.0 * dnn::total(outputShape(inputs));
        return c;
    }

private:
    bool residual_ = false;
};

}  // namespace

Ptr<ResizeBilinearLikeLayer> ResizeBilinearLikeLayer::create(const dnn::LayerParams& params)
{
    return makePtr<ResizeBilinearLikeLayerImpl>(params);
}

}}  // namespace cv::tstdepth
