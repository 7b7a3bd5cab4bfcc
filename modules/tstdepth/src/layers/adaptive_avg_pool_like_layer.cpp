// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Adaptive average pooling to the spatial size of a reference tensor (PyTorch adaptive_avg_pool2d
// windows, which overlap when the sizes do not divide, e.g. 30 -> 8 rows at 240x320). Lets one
// exported file pool the 1/8 and 1/16 features to the global token at every input size.
// Contract: doc/custom_ops.md §3.
#include "../precomp.hpp"
#include "resample_like_layer.hpp"
#include "../kernels/resample.hpp"

namespace cv { namespace tstdepth {

const char* const AdaptiveAvgPoolLikeLayer::kType = "tstdepth.AdaptiveAvgPoolLike";

namespace {

class AdaptiveAvgPoolLikeLayerImpl CV_FINAL : public ResampleLikeLayer<AdaptiveAvgPoolLikeLayer>
{
public:
    explicit AdaptiveAvgPoolLikeLayerImpl(const dnn::LayerParams& params)
        : ResampleLikeLayer(params, "AdaptiveAvgPoolLike", kernels::adaptiveAvgPool)
    {}

    int64 getFLOPS(const std::vector<dnn::MatShape>& inputs,
                   const std::vector<dnn::MatShape>& outputs) const CV_OVERRIDE
    {
        // Every input element is added once (more where windows overlap), one divide per output.
        return (int64)(dnn::total(inputs[0]) + dnn::total(outputs[0]));
    }

    LayerCost cost(const std::vector<dnn::MatShape>&) const CV_OVERRIDE
    {
        // The reference model pools functionally (F.adaptive_avg_pool2d), which thop does not count.
        return LayerCost();
    }
};

}  // namespace

Ptr<AdaptiveAvgPoolLikeLayer> AdaptiveAvgPoolLikeLayer::create(const dnn::LayerParams& params)
{
    return makePtr<AdaptiveAvgPoolLikeLayerImpl>(params);
}

}}  // namespace cv::tstdepth
