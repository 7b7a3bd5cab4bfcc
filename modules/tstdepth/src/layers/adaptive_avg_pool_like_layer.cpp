// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Adaptive average pooling to the spatial size of a reference tensor (PyTorch adaptive_avg_pool2d
// windows, which overlap when the sizes do not divide, e.g. 30 -> 8 rows at 240x320). Lets one
// exported file pool the 1/8 and 1/16 features to the global token at every input size.
// Contract: doc/custom_ops.md §3.
#include "../precomp.hpp"
#include "layer_checks.hpp"
#include "layer_cost.hpp"
#include "../kernels/resample.hpp"

namespace cv { namespace tstdepth {

const char* const AdaptiveAvgPoolLikeLayer::kType = "tstdepth.AdaptiveAvgPoolLike";

namespace {

class AdaptiveAvgPoolLikeLayerImpl CV_FINAL : public AdaptiveAvgPoolLikeLayer, public LayerCostReporter
{
public:
    explicit AdaptiveAvgPoolLikeLayerImpl(const dnn::LayerParams& params) { setParamsFrom(params); }

    bool getMemoryShapes(const std::vector<dnn::MatShape>& inputs, const int,
                         std::vector<dnn::MatShape>& outputs,
                         std::vector<dnn::MatShape>&) const CV_OVERRIDE
    {
        outputs.assign(1, shapeLikeReference(inputs, layerLabel(*this, "AdaptiveAvgPoolLike")));
        return false;
    }

    void forward(InputArrayOfArrays inputsArr, OutputArrayOfArrays outputsArr,
                 OutputArrayOfArrays) CV_OVERRIDE
    {
        std::vector<Mat> inputs, outputs;
        inputsArr.getMatVector(inputs);
        outputsArr.getMatVector(outputs);
        const Mat& x = inputs[0];
        Mat& y = outputs[0];
        CV_Assert(x.type() == CV_32F && x.isContinuous() && y.isContinuous());
        kernels::adaptiveAvgPool(x.ptr<float>(), y.ptr<float>(), x.size[0] * x.size[1],
                                 x.size[2], x.size[3], y.size[2], y.size[3]);
    }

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

} // namespace

Ptr<AdaptiveAvgPoolLikeLayer> AdaptiveAvgPoolLikeLayer::create(const dnn::LayerParams& params)
{
    return makePtr<AdaptiveAvgPoolLikeLayerImpl>(params);
}

}} // namespace cv::tstdepth
