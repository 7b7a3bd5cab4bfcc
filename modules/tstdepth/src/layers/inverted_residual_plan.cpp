// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "../precomp.hpp"
#include "inverted_residual_plan.hpp"
#include "../kernels/depthwise_conv.hpp"

#include <algorithm>

namespace cv { namespace tstdepth {

InvertedResidualPlan planInvertedResidual(const InvertedResidualShape& s, int threads)
{
    using namespace inverted_residual_limits;
    CV_Assert(s.hidden > 0 && s.kernel > 0 && s.stride > 0 && s.height > 0 && s.width > 0 && threads > 0);
    InvertedResidualPlan plan;
    const int k = s.kernel, st = s.stride, h = s.height, w = s.width;
    plan.outHeight = kernels::convOutputExtent(h, k, st);
    plan.outWidth = kernels::convOutputExtent(w, k, st);
    const int outH = plan.outHeight, outW = plan.outWidth;
    const size_t outPlane = (size_t)outH * outW, inPlane = (size_t)h * w;
    const int maxBands = kBandsPerThread * threads;
    if (s.expand && outPlane <= kChannelSplitPositions)
    {
        plan.byChannels = true;
        // one part of whole 8-row blocks (the GEMM's) per thread
        plan.groups = std::max(1, std::min((s.hidden + 7) / 8, threads));
        return plan;
    }
    const size_t budget = kTileBytes / sizeof(float);
    const int capRows = std::max(k, (int)(budget / ((size_t)s.hidden * w)));
    plan.tileRows =
        std::max(1, std::min({outH, (capRows - k) / st + 1, (int)(budget / ((size_t)s.hidden * outW))}));
    plan.expandedRows = (plan.tileRows - 1) * st + k;
    // Each band recomputes its first k - s expanded rows.
    const double macs = (double)s.hidden * (s.inChannels + s.outChannels + k * k) * outPlane;
    plan.bands = std::max(1, std::min({outH / plan.tileRows, maxBands, (int)(macs / kMinBandMacs)}));
    plan.expandOnce = s.expand && plan.bands > 1 && plan.bands * (k - st) > h / kHaloDivisor &&
                      (size_t)s.hidden * inPlane <= kExpandOnceMaxBytes / sizeof(float);
    if (plan.expandOnce)
    {
        // No halo to recompute: as many bands as the rows and the work allow, in tiles of at least
        // kMinTilePositions positions.
        int bands = std::max(1, std::min({outH, maxBands, (int)(macs / kMinBandMacs)}));
        int tileRows = std::max((outH + bands - 1) / bands, (kMinTilePositions + outW - 1) / outW);
        tileRows = std::max(1, std::min({outH, tileRows, (int)(budget / ((size_t)s.hidden * outW))}));
        plan.bands = std::min(bands, (outH + tileRows - 1) / tileRows);
        plan.tileRows = tileRows;
    }
    return plan;
}

}}  // namespace cv::tstdepth
