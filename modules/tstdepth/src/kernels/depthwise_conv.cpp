// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "universal_intrinsics.hpp"  // first: the build's full vector width
#include "depthwise_conv.hpp"
#include "cpu_dispatch.hpp"
#include "../runtime/runtime.hpp"

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <algorithm>
#include <cstring>
#ifdef __AVX2__
#include <immintrin.h>
#endif

namespace cv { namespace tstdepth { namespace kernels {

void depthwiseConv3x3(const float* in, const float* W, const float* bias, float* out, int channels,
                      int height, int width, bool relu6)
{
    const size_t plane = (size_t)height * width;
    const Activation act = relu6 ? Activation::ReLU6 : Activation::None;
    auto run = [&](const Range& r) {
        float* scratch = runtime::threadScratch(runtime::ScratchSlot::DepthwisePadding,
                                                depthwiseScratchSize(width, 3, 1, 0, height));
        depthwiseConvRows(in + r.start * plane, plane, 0, height, width, W + (size_t)r.start * 9,
                          bias ? bias + r.start : nullptr, 3, 1, r.end - r.start, 0, height,
                          out + r.start * plane, plane, act, scratch);
    };
    // TST's token FFNs: 128-320 channels of 15x20 at 480x640 (8x10 at 240x320); a few
    // microseconds of work per channel, so groups of channels, and none below ~3e4 outputs.
    if ((double)channels * plane < 3e4)
        run(Range(0, channels));
    else
        runtime::parallelFor(Range(0, channels), run, std::min(channels, 4 * getNumThreads()));
}

// The padded rows of one channel: (rows) x (rowStep) floats. Stride 1: the row with k/2 zeros on
// both sides. Stride 2: the padded row split into its even and odd columns, so that both taps
// of a pair read consecutive floats (the loops then vectorise like the stride-1 ones).
static inline int paddedWidth(int width, int k)
{
    return width + 2 * (k / 2);
}
static inline int rowStep(int width, int k, int stride)
{
    const int wp = paddedWidth(width, k);
    return stride == 1 ? wp : 2 * ((wp + 1) / 2);
}

size_t depthwiseScratchSize(int width, int k, int stride, int y0, int y1)
{
    const int rows = (y1 - y0 - 1) * stride + k;
    return (size_t)rows * rowStep(width, k, stride);
}

namespace {
#define TSTDEPTH_DW_FLOATS 8
#include "depthwise_rows_impl.hpp"
#undef TSTDEPTH_DW_FLOATS
}  // namespace

void depthwiseConvRows(const float* src, size_t srcChannelStride, int srcRow0, int height, int width,
                       const float* W, const float* bias, int k, int stride, int channels, int y0, int y1,
                       float* dst, size_t dstChannelStride, Activation act, float* scratch)
{
    CV_Assert(k % 2 == 1 && (stride == 1 || stride == 2) && y1 > y0);
    const int step = rowStep(width, k, stride);
    if (useAvx512Kernels())
        depthwiseConvRowsAvx512(src, srcChannelStride, srcRow0, height, width, W, bias, k, stride, channels,
                                y0, y1, dst, dstChannelStride, act, scratch, step);
    else
        depthwiseRowsDispatch(src, srcChannelStride, srcRow0, height, width, W, bias, k, stride, channels, y0,
                              y1, dst, dstChannelStride, act, scratch, step);
}

}}}  // namespace cv::tstdepth::kernels
