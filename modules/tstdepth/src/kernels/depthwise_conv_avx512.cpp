// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// depthwiseConvRows with 16-float vectors: this file alone gets -mavx512f -mavx512bw -mavx512vl
// -mavx512dq from CMake; depthwise_conv.cpp calls it when useAvx512Kernels() (cpuid).
#include "cpu_dispatch.hpp"
#include "depthwise_conv.hpp"

#include <algorithm>
#include <cstring>

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#include <immintrin.h>

namespace cv { namespace tstdepth { namespace kernels {

namespace {
typedef float VF __attribute__((vector_size(64)));

inline void deinterleave(const float* s, float* even, float* odd)
{
    const __m512 a = _mm512_loadu_ps(s), b = _mm512_loadu_ps(s + 16);
    const __m512i evenIdx = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    const __m512i oddIdx = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
    _mm512_storeu_ps(even, _mm512_permutex2var_ps(a, evenIdx, b));
    _mm512_storeu_ps(odd, _mm512_permutex2var_ps(a, oddIdx, b));
}

#include "depthwise_rows_impl.hpp"
} // namespace

void depthwiseConvRowsAvx512(const float* src, size_t srcChannelStride, int srcRow0, int height,
                             int width, const float* W, const float* bias, int k, int stride,
                             int channels, int y0, int y1, float* dst, size_t dstChannelStride,
                             Activation act, float* scratch, int step)
{
    depthwiseRowsDispatch(src, srcChannelStride, srcRow0, height, width, W, bias, k, stride, channels,
                          y0, y1, dst, dstChannelStride, act, scratch, step);
}

}}} // namespace cv::tstdepth::kernels

#else

#include <opencv2/core.hpp>

namespace cv { namespace tstdepth { namespace kernels {

void depthwiseConvRowsAvx512(const float*, size_t, int, int, int, const float*, const float*, int, int,
                             int, int, int, float*, size_t, Activation, float*, int)
{
    CV_Error(Error::StsInternal, "depthwiseConvRowsAvx512: this build has no AVX-512 kernels");
}

}}} // namespace cv::tstdepth::kernels

#endif
