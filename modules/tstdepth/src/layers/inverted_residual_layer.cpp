// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// One MobileNetV2 inverted-residual block of TopFormer's TokenPyramidModule (the TST encoder rows):
// expand 1x1 + BN + ReLU -> depthwise k x k stride s + BN + ReLU -> project 1x1 + BN (+ input).
// It is computed in bands of output rows, each band in cache-sized tiles: the expanded rows a tile
// needs are made by one GEMM (rows shared with the previous tile are kept, not recomputed), the
// depthwise conv reads them from cache, and the projection GEMM writes the output rows. No
// full-size depthwise tensor exists, and no full-size expanded one except on small maps, where
// the rows each band would recompute cost more than making the map once. finalize() makes the
// plan (inverted_residual_plan.hpp: bands, tiles, by channels or expand-once) for the input size,
// and forward() walks it.
// Contract: doc/custom_ops.md §5.
#include "../precomp.hpp"
#include "conv_bn.hpp"
#include "inverted_residual_plan.hpp"
#include "layer_checks.hpp"
#include "layer_cost.hpp"
#include "precision_switch.hpp"
#include "../kernels/depthwise_conv.hpp"
#include "../kernels/pointwise_conv.hpp"
#include "../runtime/runtime.hpp"

#include <algorithm>
#include <cstring>

namespace cv { namespace tstdepth {

const char* const InvertedResidualLayer::kType = "tstdepth.InvertedResidual";

namespace {

using kernels::Activation;

class InvertedResidualLayerImpl CV_FINAL : public InvertedResidualLayer,
                                           public LayerCostReporter,
                                           public PrecisionSwitch
{
public:
    explicit InvertedResidualLayerImpl(const dnn::LayerParams& params)
    {
        setParamsFrom(params);
        const std::string label = layerLabel(*this, "InvertedResidual");
        const float eps = params.get<float>("eps", 1e-5f);
        stride_ = requiredStride(params, label);
        residual_ = params.get<int>("residual", 0) != 0;
        if (blobs.size() == 15)
            expand_ = true;
        else if (blobs.size() == 10)
            expand_ = false;
        else
            CV_Error(
                Error::StsBadArg,
                format("%s: expects 15 weight blobs (expand, depthwise, "
                       "project: conv weight + BatchNorm gamma, beta, mean, var) or 10 (no expand conv), "
                       "got %d",
                       label.c_str(), (int)blobs.size()));
        size_t next = 0;
        if (expand_)
        {
            expandConv_ = readConv(blobs, 0, true, eps, 1, label + ": expand conv");
            next = 5;
        }
        const Mat& Wdw = blobs[next];
        if (Wdw.dims != 4 || Wdw.size[1] != 1 || Wdw.size[2] != Wdw.size[3] || Wdw.size[2] % 2 != 1)
            CV_Error(Error::StsUnmatchedSizes,
                     format("%s: depthwise weight (blob %d) must be "
                            "hidden x 1 x k x k with k odd, got %s",
                            label.c_str(), (int)next, dnn::toString(dnn::shape(Wdw)).c_str()));
        kernel_ = Wdw.size[2];
        dwConv_ = readConv(blobs, next, true, eps, kernel_ * kernel_, label + ": depthwise conv");
        projectConv_ = readConv(blobs, next + 5, true, eps, 1, label + ": project conv");
        hidden_ = dwConv_.outChannels;
        inChannels_ = expand_ ? expandConv_.inChannels : hidden_;
        outChannels_ = projectConv_.outChannels;
        if (expand_)
            checkConvShape(expandConv_, hidden_, inChannels_,
                           label + ": expand conv (hidden = depthwise channels)");
        checkConvShape(projectConv_, outChannels_, hidden_, label + ": project conv");
        if (residual_ && (stride_ != 1 || inChannels_ != outChannels_))
            CV_Error(Error::StsBadArg, format("%s: residual = 1 needs stride 1 and as many output "
                                              "as input channels, got stride %d, %d -> %d channels",
                                              label.c_str(), stride_, inChannels_, outChannels_));
    }

    bool getMemoryShapes(const std::vector<dnn::MatShape>& inputs, const int,
                         std::vector<dnn::MatShape>& outputs, std::vector<dnn::MatShape>&) const CV_OVERRIDE
    {
        const std::string label = layerLabel(*this, "InvertedResidual");
        checkInputs4D(inputs, 1, label);
        checkInputChannels(inputs[0], inChannels_, label);
        outputs.assign(1, outputShape(inputs[0]));
        return false;
    }

    void finalize(InputArrayOfArrays inputs, OutputArrayOfArrays) CV_OVERRIDE
    {
        int h = 0, w = 0;
        if (finalizedInputSize(inputs, h, w))
            plan(h, w);
    }

    void forward(InputArrayOfArrays inputsArr, OutputArrayOfArrays outputsArr,
                 OutputArrayOfArrays) CV_OVERRIDE
    {
        std::vector<Mat> inputs, outputs;
        inputsArr.getMatVector(inputs);
        outputsArr.getMatVector(outputs);
        const Mat& x = inputs[0];
        CV_Assert(x.type() == CV_32F && x.isContinuous());
        const int n = x.size[0], h = x.size[2], w = x.size[3];
        // finalize() planned for this size; plan again if the size or the thread count changed since
        if (h != plannedHeight_ || w != plannedWidth_ || getNumThreads() != plannedThreads_)
            plan(h, w);
        for (int b = 0; b < n; b++)
            forwardSample(x.ptr<float>(b), outputs[0].ptr<float>(b), h, w);
    }

    int64 getFLOPS(const std::vector<dnn::MatShape>& inputs,
                   const std::vector<dnn::MatShape>&) const CV_OVERRIDE
    {
        return (int64)(2.0 * cost(inputs).macs);
    }

    LayerCost cost(const std::vector<dnn::MatShape>& inputs) const CV_OVERRIDE
    {
        const dnn::MatShape out = outputShape(inputs[0]);
        const double inPositions = (double)inputs[0][0] * inputs[0][2] * inputs[0][3];
        const double outPositions = (double)out[0] * out[2] * out[3];
        LayerCost c;
        c.learnableParams = dwConv_.learnableParams() + projectConv_.learnableParams();
        c.macs = dwConv_.macs(outPositions) + projectConv_.macs(outPositions);
        if (expand_)
        {
            c.learnableParams += expandConv_.learnableParams();
            c.macs += expandConv_.macs(inPositions);
        }
        return c;
    }

    void setPrecision(int precision) CV_OVERRIDE
    {
        // the two 1x1 GEMMs (and the projection's parts); the depthwise conv stays float32
        if (expand_)
            expandConv_.setPrecision(precision);
        projectConv_.setPrecision(precision);
        for (FoldedConv& part : projectParts_)
            part.setPrecision(precision);
        precision_ = precision;
    }

private:
    dnn::MatShape outputShape(const dnn::MatShape& in) const
    {
        // 0 = an extent not known yet (the importer's shape pass over dynamic axes): keep it 0.
        auto extent = [&](int e) { return e == 0 ? 0 : kernels::convOutputExtent(e, kernel_, stride_); };
        return dnn::shape(in[0], outChannels_, extent(in[2]), extent(in[3]));
    }

    void plan(int h, int w)
    {
        const InvertedResidualShape shape = {inChannels_, hidden_, outChannels_, kernel_, stride_, expand_,
                                             h,           w};
        plannedThreads_ = getNumThreads();
        plan_ = planInvertedResidual(shape, std::max(1, plannedThreads_));
        if (plan_.byChannels)
            splitProjection(plan_.groups);
        plannedHeight_ = h;
        plannedWidth_ = w;
    }

    // Small maps (TST's 1/32 rows: 80 output positions at 240x320, 300 at 480x640) have too few
    // rows for bands that keep both threads busy (at 240x320 the 1/32 rows ran on one core: 8
    // rows, bands of >= 64 positions), but hundreds of hidden channels. There the hidden
    // channels are split into one part per thread: each thread expands and depthwise-convolves
    // its part over the whole map and projects it (the projection's sum over its own hidden
    // channels), and the parts' projections are added at the end. Nothing but the small partial
    // outputs crosses cores: when the projection split its outputs instead, every thread read all
    // the depthwise map, half of it from the other core's cache (perf/NOTES.md, the split
    // projection change).
    void forwardByChannels(const float* x, float* y, int h, int w) const
    {
        const int outH = plan_.outHeight, outW = plan_.outWidth;
        const size_t inPlane = (size_t)h * w, outPlane = (size_t)outH * outW;
        const size_t outFloats = (size_t)outChannels_ * outPlane;
        const int parts = (int)projectParts_.size();
        // The calling thread's slots: the parts below never ask for them, so they stay valid.
        float* expanded =
            runtime::threadScratch(runtime::ScratchSlot::IRExpandedMap, (size_t)hidden_ * inPlane);
        float* dw = runtime::threadScratch(runtime::ScratchSlot::IRDepthwiseMap, (size_t)hidden_ * outPlane);
        float* partials =
            runtime::threadScratch(runtime::ScratchSlot::IRPartialProjection, (parts - 1) * outFloats);
        runtime::parallelFor(
            Range(0, parts),
            [&](const Range& r) {
                float* scratch =
                    runtime::threadScratch(runtime::ScratchSlot::DepthwisePadding,
                                           kernels::depthwiseScratchSize(w, kernel_, stride_, 0, outH));
                for (int part = r.start; part < r.end; part++)
                {
                    const int c0 = partBoundary(part, parts), c1 = partBoundary(part + 1, parts);
                    kernels::pointwiseConvBlock(expandConv_.gemmWeights(c0),
                                                expandConv_.bias.ptr<float>() + c0, x, inPlane, nullptr, 0,
                                                expanded + c0 * inPlane, inPlane, c1 - c0, inChannels_,
                                                (int)inPlane, Activation::ReLU);
                    kernels::depthwiseConvRows(expanded + c0 * inPlane, inPlane, 0, h, w,
                                               dwConv_.weights.ptr<float>(c0), dwConv_.bias.ptr<float>() + c0,
                                               kernel_, stride_, c1 - c0, 0, outH, dw + c0 * outPlane,
                                               outPlane, Activation::ReLU, scratch);
                    // part 0 writes the output with the bias and the residual, the others a partial sum
                    const bool first = part == 0;
                    kernels::pointwiseConvBlock(projectParts_[part].gemmWeights(),
                                                first ? projectConv_.bias.ptr<float>() : nullptr,
                                                dw + c0 * outPlane, outPlane,
                                                first && residual_ ? x : nullptr, inPlane,
                                                first ? y : partials + (part - 1) * outFloats, outPlane,
                                                outChannels_, c1 - c0, (int)outPlane);
                }
            },
            parts);
        for (int part = 1; part < parts; part++)
        {
            const float* src = partials + (part - 1) * outFloats;
            for (size_t i = 0; i < outFloats; i++)
                y[i] += src[i];
        }
    }

    // Where part `part` of forwardByChannels' hidden channels starts (whole 8-row blocks, the
    // GEMM's); part = parts gives hidden_.
    int partBoundary(int part, int parts) const { return runtime::blockBoundary(hidden_, 8, part, parts); }

    // The projection's weights cut by columns into the parts of forwardByChannels (one part per
    // thread), at the layer's precision.
    void splitProjection(int parts)
    {
        projectParts_.clear();
        for (int part = 0; part < parts; part++)
        {
            const int c0 = partBoundary(part, parts), c1 = partBoundary(part + 1, parts);
            FoldedConv slice;
            slice.weights = projectConv_.weights.colRange(c0, c1).clone();
            slice.outChannels = outChannels_;
            slice.inChannels = c1 - c0;
            slice.setPrecision(precision_);
            projectParts_.push_back(slice);
        }
    }

    void forwardSample(const float* x, float* y, int h, int w) const
    {
        if (plan_.byChannels)
            return forwardByChannels(x, y, h, w);
        const int k = kernel_, s = stride_, p = k / 2;
        const int outH = plan_.outHeight, outW = plan_.outWidth;
        const size_t inPlane = (size_t)h * w, outPlane = (size_t)outH * outW;
        const int tileRows = plan_.tileRows, bands = plan_.bands, cap = plan_.expandedRows;
        const bool expandOnce = plan_.expandOnce;
        const float* expandedMap = nullptr;
        if (expandOnce)
        {
            // The calling thread's slot: the bands below never ask for it, so it stays valid.
            float* map =
                runtime::threadScratch(runtime::ScratchSlot::IRExpandedMap, (size_t)hidden_ * inPlane);
            kernels::pointwiseConv(expandConv_.gemmWeights(), expandConv_.bias.ptr<float>(), x, nullptr, map,
                                   hidden_, inChannels_, (int)inPlane, Activation::ReLU);
            expandedMap = map;
        }
        const bool tiledExpand = expand_ && !expandOnce;
        auto run = [&](const Range& r) {
            // Per-thread buffers kept between forwards (runtime/runtime.hpp), uninitialised: every
            // float is written before it is read.
            float* expanded = runtime::threadScratch(runtime::ScratchSlot::IRExpanded,
                                                     tiledExpand ? (size_t)hidden_ * cap * w : 0);
            float* dw =
                runtime::threadScratch(runtime::ScratchSlot::IRDepthwise, (size_t)hidden_ * tileRows * outW);
            float* scratch = runtime::threadScratch(runtime::ScratchSlot::DepthwisePadding,
                                                    kernels::depthwiseScratchSize(w, k, s, 0, tileRows));
            for (int band = r.start; band < r.end; band++)
            {
                const int oy0 = (int)((int64)band * outH / bands),
                          oy1 = (int)((int64)(band + 1) * outH / bands);
                int e0 = 0, e1 = 0;  // image rows [e0, e1) held in `expanded`
                for (int ty0 = oy0; ty0 < oy1; ty0 += tileRows)
                {
                    const int ty1 = std::min(oy1, ty0 + tileRows);
                    const int r0 = std::max(0, ty0 * s - p), r1 = std::min(h, (ty1 - 1) * s - p + k);
                    const float* src = expandOnce ? expandedMap : x;
                    size_t srcStride = inPlane;
                    int srcRow0 = 0;
                    if (tiledExpand)
                    {
                        int from = r0;
                        if (e1 > r0 && e0 <= r0)
                        {
                            // keep rows [r0, e1) from the previous tile: move them to the front
                            const size_t keep = (size_t)(e1 - r0) * w;
                            if (r0 > e0)
                                for (int c = 0; c < hidden_; c++)
                                {
                                    float* base = expanded + (size_t)c * cap * w;
                                    std::memmove(base, base + (size_t)(r0 - e0) * w, sizeof(float) * keep);
                                }
                            from = e1;
                        }
                        if (r1 > from)
                            kernels::pointwiseConvBlock(expandConv_.gemmWeights(),
                                                        expandConv_.bias.ptr<float>(), x + (size_t)from * w,
                                                        inPlane, nullptr, 0,
                                                        expanded + (size_t)(from - r0) * w, (size_t)cap * w,
                                                        hidden_, inChannels_, (r1 - from) * w,
                                                        Activation::ReLU);
                        e0 = r0;
                        e1 = r1;
                        src = expanded;
                        srcStride = (size_t)cap * w;
                        srcRow0 = r0;
                    }
                    const size_t dwStride = (size_t)(ty1 - ty0) * outW;
                    kernels::depthwiseConvRows(src, srcStride, srcRow0, h, w, dwConv_.weights.ptr<float>(),
                                               dwConv_.bias.ptr<float>(), k, s, hidden_, ty0, ty1, dw,
                                               dwStride, Activation::ReLU, scratch);
                    kernels::pointwiseConvBlock(projectConv_.gemmWeights(), projectConv_.bias.ptr<float>(),
                                                dw, dwStride, residual_ ? x + (size_t)ty0 * outW : nullptr,
                                                inPlane, y + (size_t)ty0 * outW, outPlane, outChannels_,
                                                hidden_, (int)dwStride);
                }
            }
        };
        if (bands < 2)
            run(Range(0, 1));
        else
            runtime::parallelFor(Range(0, bands), run, bands);
    }

    bool expand_ = false, residual_ = false;
    int stride_ = 1, kernel_ = 3, inChannels_ = 0, hidden_ = 0, outChannels_ = 0;
    FoldedConv expandConv_, dwConv_, projectConv_;
    InvertedResidualPlan plan_;
    std::vector<FoldedConv> projectParts_;  // forwardByChannels' columns of the projection
    int precision_ = PRECISION_FP32;
    int plannedHeight_ = -1, plannedWidth_ = -1, plannedThreads_ = -1;
};

}  // namespace

Ptr<InvertedResidualLayer> InvertedResidualLayer::create(const dnn::LayerParams& params)
{
    return makePtr<InvertedResidualLayerImpl>(params);
}

}}  // namespace cv::tstdepth
