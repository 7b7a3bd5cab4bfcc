// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// depthwiseConvRows with AVX-512 (16- and 8-float vectors): this file alone gets -mavx512f -mavx512bw -mavx512vl
// -mavx512dq from CMake; depthwise_conv.cpp calls it when useAvx512Kernels() (OpenCV's CPU detection).
#include "cpu_dispatch.hpp"
#include "depthwise_conv.hpp"

#include <algorithm>
#include <cstring>

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#include <immintrin.h>

namespace cv { namespace tstdepth { namespace kernels {

// 16-float vectors where the output rows have at least 16 values; 8-float (AVX-512VL on ymm)
// ones for narrower rows (TST's last encoder rows at 240x320 are 10 wide), which the 16-float
// code could only do one value at a time.
namespace {
namespace wide {
#define TSTDEPTH_DW_FLOATS 16
#include "depthwise_rows_impl.hpp"
#undef TSTDEPTH_DW_FLOATS
}
namespace narrow {
#define TSTDEPTH_DW_FLOATS 8
#include "depthwise_rows_impl.hpp"
#undef TSTDEPTH_DW_FLOATS
}
}  // namespace

void depthwiseConvRowsAvx512(const float* src, size_t srcChannelStride, int srcRow0, int height, int width,
                             const float* W, const float* bias, int k, int stride, int channels, int y0,
                             int y1, float* dst, size_t dstChannelStride, Activation act, float* scratch,
                             int step)
{
    if (convOutputExtent(width, k, stride) >= 16)
        wide::depthwiseRowsDispatch(src, srcChannelStride, srcRow0, height, width, W, bias, k, stride,
                                    channels, y0, y1, dst, dstChannelStride, act, scratch, step);
    else
        narrow::depthwiseRowsDispatch(src, srcChannelStride, srcRow0, height, width, W, bias, k, stride,
                                      channels, y0, y1, dst, dstChannelStride, act, scratch, step);
}

}}}  // namespace cv::tstdepth::kernels

#else

#include <opencv2/core.hpp>

namespace cv { namespace tstdepth { namespace kernels {

void depthwiseConvRowsAvx512(const float*, size_t, int, int, int, const float*, const float*, int, int, int,
                             int, int, float*, size_t, Activation, float*, int)
{
    CV_Error(Error::StsInternal, "depthwiseConvRowsAvx512: this build has no AVX-512 kernels");
}

}}}  // namespace cv::tstdepth::kernels

#endif
