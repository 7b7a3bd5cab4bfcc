// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Dense k x k stride-1 convolutions with few (1-7) output channels, directly on the input planes,
// in OpenCV's universal intrinsics: the kernel of conv_few_outputs_avx512.cpp (whose header says
// why a direct kernel beats im2col here) for CPUs without the AVX-512 kernels. Each block of
// output positions keeps its accumulators in registers over all input channels and taps. Where
// AVX-512 masks its loads at the image's edges, a block that reaches past an edge here reads its
// input row from a zero-padded copy of the span it needs (made once per channel and row, read by
// the k taps), and its last vector is stored in part.
// One build per instruction set (kernel_dispatch.hpp).
#include "universal_intrinsics.hpp"
#include "universal_util.hpp"
#include "kernel_dispatch.hpp"
#include "../runtime/runtime.hpp"

#include <opencv2/core/utility.hpp>
#include <algorithm>

namespace cv { namespace tstdepth { namespace kernels {
CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN

void convFewOutputsUniversal(const float* const* planes, int cin, int height, int width, int k,
                             const float* W, const float* bias, int cout, float* out, Activation act);

#ifndef CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY
#if CV_SIMD

namespace {

constexpr int L = kUniversalLanes;

struct Problem
{
    const float* const* planes;
    int cin, height, width, k;
    const float* W;
    const float* bias;
    float* out;
    Activation act;
};

// Output row y, positions [x0, x0 + NV L) (cut at the width) of all CO channels.
template <int CO, int NV>
void convBlock(const Problem& q, int y, int x0)
{
    const int k = q.k, p = k / 2, K = q.cin * k * k, span = NV * L + 2 * p;
    const int lo = x0 - p, hi = lo + span;  // the input columns the block reads
    const bool inside = lo >= 0 && hi <= q.width;
    float padded[NV * L + 2 * kFewOutputsMaxK];
    v_float32 acc[CO][NV];
#pragma GCC unroll 8
    for (int o = 0; o < CO; o++)
#pragma GCC unroll 8
        for (int j = 0; j < NV; j++)
            acc[o][j] = vx_setall_f32(q.bias ? q.bias[o] : 0.f);
    for (int c = 0; c < q.cin; c++)
        for (int ky = 0; ky < k; ky++)
        {
            const int sy = y + ky - p;
            if (sy < 0 || sy >= q.height)
                continue;
            const float* src = q.planes[c] + (size_t)sy * q.width;
            const float* row = padded;
            if (inside)
                row = src + lo;
            else
            {
                const int a = std::max(lo, 0), b = std::min(hi, q.width);
                std::fill(padded, padded + (a - lo), 0.f);
                std::copy(src + a, src + b, padded + (a - lo));
                std::fill(padded + (b - lo), padded + span, 0.f);
            }
            const float* w = q.W + (size_t)(c * k + ky) * k;
            for (int kx = 0; kx < k; kx++)
            {
                v_float32 wo[CO];
#pragma GCC unroll 8
                for (int o = 0; o < CO; o++)
                    wo[o] = vx_setall_f32(w[(size_t)o * K + kx]);
#pragma GCC unroll 8
                for (int j = 0; j < NV; j++)
                {
                    const v_float32 in = vx_load(row + kx + j * L);
#pragma GCC unroll 8
                    for (int o = 0; o < CO; o++)
                        acc[o][j] = v_fma(wo[o], in, acc[o][j]);
                }
            }
        }
    const size_t outPlane = (size_t)q.height * q.width;
#pragma GCC unroll 8
    for (int o = 0; o < CO; o++)
#pragma GCC unroll 8
        for (int j = 0; j < NV; j++)
        {
            const int x = x0 + j * L;
            storeFirst(q.out + o * outPlane + (size_t)y * q.width + x, activate(acc[o][j], q.act),
                       q.width - x);
        }
}

// Vectors per block: >= 8 independent FMA chains where the registers allow (16 on AVX2 and SSE2:
// CO weights + CO x NV accumulators + 1 input must fit), fewer for more output channels.
constexpr int vectorsFor(int co)
{
    return co == 1 ? 8 : co <= 3 ? 4 : co == 4 ? 2 : 1;
}

// Rows [y0, y1): blocks of NV vectors, then one of NV / 2 and single vectors for the rest of a row,
// so that a row's end wastes less than a vector of work.
template <int CO>
void convRows(const Problem& q, int y0, int y1)
{
    constexpr int NV = vectorsFor(CO), half = NV / 2 > 0 ? NV / 2 : 1;
    for (int y = y0; y < y1; y++)
    {
        int x0 = 0;
        for (; x0 + NV * L <= q.width; x0 += NV * L)
            convBlock<CO, NV>(q, y, x0);
        if (NV > 1 && x0 + half * L <= q.width)
        {
            convBlock<CO, half>(q, y, x0);
            x0 += half * L;
        }
        for (; x0 < q.width; x0 += L)
            convBlock<CO, 1>(q, y, x0);
    }
}

using ConvRowsFn = void (*)(const Problem&, int, int);
const ConvRowsFn kConvRows[8] = {nullptr,     convRows<1>, convRows<2>, convRows<3>,
                                 convRows<4>, convRows<5>, convRows<6>, convRows<7>};

}  // namespace

void convFewOutputsUniversal(const float* const* planes, int cin, int height, int width, int k,
                             const float* W, const float* bias, int cout, float* out, Activation act)
{
    CV_Assert(convFewOutputsApplies(k, 1, cout) && cin > 0 && height > 0 && width > 0);
    const Problem q{planes, cin, height, width, k, W, bias, out, act};
    const ConvRowsFn rows = kConvRows[cout];
    runtime::parallelRowBands(height, (double)cout * cin * k * k * height * width,
                              [&](int y0, int y1) { rows(q, y0, y1); });
}

#else

void convFewOutputsUniversal(const float* const*, int, int, int, int, const float*, const float*, int, float*,
                             Activation)
{
    CV_Error(Error::StsInternal, "convFewOutputsUniversal: this build has no universal intrinsics (CV_SIMD)");
}

#endif  // CV_SIMD
#endif  // CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

CV_CPU_OPTIMIZATION_NAMESPACE_END
}}}  // namespace cv::tstdepth::kernels
