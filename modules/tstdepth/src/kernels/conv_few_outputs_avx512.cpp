// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Dense k x k stride-1 convolutions with few (1-7) output channels, directly on the input planes:
// the head's 64 -> 1 3x3 at 1/4 resolution and the fusions' 32 -> 2. As a GEMM these are
// matrix-vector products bound by memory: im2col writes a buffer k*k times the input, and the
// implicit GEMM that replaced it (perf/NOTES.md change 6) still copied the input once into
// zero-padded planes, most of the head's time. Here each block of output positions keeps its
// accumulators in registers over all input channels and taps and reads the input rows where they
// are (image edges by load masks). Accumulating a band of rows in memory channel by channel
// instead was slower (perf/NOTES.md, "Measurements behind code choices").
// Compiled with AVX-512 like gemm_avx512.cpp, chosen at run time (conv_gemm.cpp); the
// universal-intrinsics version for other CPUs is conv_few_outputs_universal.simd.hpp.
#include "cpu_dispatch.hpp"

#include <opencv2/core.hpp>

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#include "avx512_util.hpp"
#include "../runtime/runtime.hpp"

#include <opencv2/core/utility.hpp>
#include <immintrin.h>
#include <algorithm>

namespace cv { namespace tstdepth { namespace kernels {

namespace {

// Output rows [y0, y1) of all CO channels in blocks of 16 NV positions whose accumulators stay
// in registers over all input channels and taps.
template <int CO, int NV>
void convRowBlocks(const float* const* planes, int cin, int height, int width, int k, const float* W,
                   const float* bias, float* out, Activation act, int y0, int y1)
{
    const int p = k / 2, K = cin * k * k;
    const size_t outPlane = (size_t)height * width;
    for (int y = y0; y < y1; y++)
        for (int x0 = 0; x0 < width; x0 += 16 * NV)
        {
            __mmask16 load[kFewOutputsMaxK][NV], store[NV];
            for (int j = 0; j < NV; j++)
            {
                store[j] = lanesInside(x0 + 16 * j, width);
                for (int kx = 0; kx < k; kx++)
                    load[kx][j] = lanesInside(x0 + 16 * j + kx - p, width) & store[j];
            }
            __m512 acc[CO][NV];
#pragma GCC unroll 8
            for (int o = 0; o < CO; o++)
#pragma GCC unroll 8
                for (int j = 0; j < NV; j++)
                    acc[o][j] = _mm512_set1_ps(bias ? bias[o] : 0.f);
            for (int c = 0; c < cin; c++)
                for (int ky = 0; ky < k; ky++)
                {
                    const int sy = y + ky - p;
                    if (sy < 0 || sy >= height)
                        continue;
                    // masked-off lanes are not read: x = -1 at the left edge is never touched
                    const float* row = planes[c] + (size_t)sy * width + x0 - p;
                    const float* w = W + (size_t)(c * k + ky) * k;
                    for (int kx = 0; kx < k; kx++)
                    {
                        __m512 in[NV];
#pragma GCC unroll 8
                        for (int j = 0; j < NV; j++)
                            in[j] = _mm512_maskz_loadu_ps(load[kx][j], row + kx + 16 * j);
#pragma GCC unroll 8
                        for (int o = 0; o < CO; o++)
                        {
                            const __m512 wo = _mm512_set1_ps(w[(size_t)o * K + kx]);
#pragma GCC unroll 8
                            for (int j = 0; j < NV; j++)
                                acc[o][j] = _mm512_fmadd_ps(wo, in[j], acc[o][j]);
                        }
                    }
                }
#pragma GCC unroll 8
            for (int o = 0; o < CO; o++)
#pragma GCC unroll 8
                for (int j = 0; j < NV; j++)
                    _mm512_mask_storeu_ps(out + o * outPlane + (size_t)y * width + x0 + 16 * j, store[j],
                                          activate(acc[o][j], act));
        }
}

// 8 vectors for one output channel, 4 for more: >= 8 independent FMA chains either way (the
// vector counts compared: perf/NOTES.md, "Measurements behind code choices").
template <int CO>
void convRows(const float* const* planes, int cin, int height, int width, int k, const float* W,
              const float* bias, float* out, Activation act, int y0, int y1)
{
    convRowBlocks<CO, CO == 1 ? 8 : 4>(planes, cin, height, width, k, W, bias, out, act, y0, y1);
}

using ConvRowsFn = void (*)(const float* const*, int, int, int, int, const float*, const float*, float*,
                            Activation, int, int);
const ConvRowsFn kConvRows[8] = {nullptr,     convRows<1>, convRows<2>, convRows<3>,
                                 convRows<4>, convRows<5>, convRows<6>, convRows<7>};

}  // namespace

void convFewOutputsAvx512(const float* const* planes, int cin, int height, int width, int k, const float* W,
                          const float* bias, int cout, float* out, Activation act)
{
    CV_Assert(convFewOutputsApplies(k, 1, cout));
    const ConvRowsFn rows = kConvRows[cout];
    runtime::parallelRowBands(height, (double)cout * cin * k * k * height * width, [&](int y0, int y1) {
        rows(planes, cin, height, width, k, W, bias, out, act, y0, y1);
    });
}

}}}  // namespace cv::tstdepth::kernels

#else

namespace cv { namespace tstdepth { namespace kernels {

void convFewOutputsAvx512(const float* const*, int, int, int, int, const float*, const float*, int, float*,
                          Activation)
{
    CV_Error(Error::StsInternal, "convFewOutputsAvx512: this build has no AVX-512 kernels");
}

}}}  // namespace cv::tstdepth::kernels

#endif
