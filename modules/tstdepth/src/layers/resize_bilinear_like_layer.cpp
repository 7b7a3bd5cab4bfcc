// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Bilinear resize to the spatial size of a reference tensor (PyTorch align_corners=False). The
// decoder upsamples "to the skip's size" (8x10 -> 15x20 at 240x320, not a fixed x2) and the depth
// to the input size; this op does both without baking any size into the exported file.
// Contract: doc/custom_ops.md §4.
#include "../precomp.hpp"
#include "resample_like_layer.hpp"
#include "../kernels/resample.hpp"

namespace cv { namespace tstdepth {

const char* const ResizeBilinearLikeLayer::kType = "tstdepth.ResizeBilinearLike";

namespace {

class ResizeBilinearLikeLayerImpl CV_FINAL : public ResampleLikeLayer<ResizeBilinearLikeLayer>
{
public:
    explicit ResizeBilinearLikeLayerImpl(const dnn::LayerParams& params)
        : ResampleLikeLayer(params, "ResizeBilinearLike", kernels::resizeBilinear) {}

    int64 getFLOPS(const std::vector<dnn::MatShape>&,
                   const std::vector<dnn::MatShape>& outputs) const CV_OVERRIDE
    {
        return (int64)(6 * dnn::total(outputs[0]));  // 3 lerps of 2 FLOPs per output element
    }

    LayerCost cost(const std::vector<dnn::MatShape>& inputs) const CV_OVERRIDE
    {
        // thop <= 0.0.31 counts an nn.Upsample(bilinear) module as 11 ops per output element.
        LayerCost c;
        c.macs = 11.0 * dnn::total(outputShape(inputs));
        return c;
    }
};

} // namespace

Ptr<ResizeBilinearLikeLayer> ResizeBilinearLikeLayer::create(const dnn::LayerParams& params)
{
    return makePtr<ResizeBilinearLikeLayerImpl>(params);
}

}} // namespace cv::tstdepth
