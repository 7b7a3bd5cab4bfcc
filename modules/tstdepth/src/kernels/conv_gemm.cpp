// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "conv_gemm.hpp"
#include "depthwise_conv.hpp"
#include "cpu_dispatch.hpp"
#include "../runtime/runtime.hpp"
#include "winograd_conv.hpp"

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <algorithm>
#ifdef __AVX2__
#include <immintrin.h>
#endif
#include <cstring>
#include <vector>

namespace cv { namespace tstdepth { namespace kernels {

// d[x] = s[2x] for x in [0, n): the even elements, 8 at a time from two vector loads (a scalar
// gather ran TST's stem, 3 -> 16 channels 3x3 stride 2, at half its GEMM's speed). The vector
// loop stops one vector early so it never reads past s[2n - 2].
static void copyEven(const float* s, float* d, int n)
{
    int x = 0;
#ifdef __AVX2__
    for (; x + 9 <= n; x += 8)
    {
        const __m256 a = _mm256_loadu_ps(s + 2 * x), b = _mm256_loadu_ps(s + 2 * x + 8);
        const __m256 evens = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));  // a0 a2 b0 b2 | a4 a6 b4 b6
        _mm256_storeu_ps(d + x, _mm256_castpd_ps(
                                    _mm256_permute4x64_pd(_mm256_castps_pd(evens), _MM_SHUFFLE(3, 1, 2, 0))));
    }
#endif
    for (; x < n; x++)
        d[x] = s[2 * x];
}

// Unfolds output rows [y0, y1) into col: row (c*k + ky)*k + kx, column (y - y0)*outW + x holds
// input(c, y*stride + ky - p, x*stride + kx - p), 0 outside the image.
static void im2colRows(const float* const* planes, int cin, int height, int width, int k, int stride, int y0,
                       int y1, int outW, float* col)
{
    const int p = k / 2, cols = (y1 - y0) * outW;
    for (int c = 0; c < cin; c++)
        for (int ky = 0; ky < k; ky++)
            for (int kx = 0; kx < k; kx++)
            {
                float* d = col + (size_t)((c * k + ky) * k + kx) * cols;
                // output columns whose input column x*stride + kx - p lies in [0, width)
                const int off = kx - p;
                const int xa = std::max(0, (-off + stride - 1) / stride);
                const int xb = width - 1 - off < 0 ? 0 : std::min(outW, (width - 1 - off) / stride + 1);
                for (int y = y0; y < y1; y++, d += outW)
                {
                    const int sy = y * stride + ky - p;
                    if (sy < 0 || sy >= height || xb <= xa)
                    {
                        std::fill(d, d + outW, 0.f);
                        continue;
                    }
                    const float* s = planes[c] + (size_t)sy * width + off;
                    std::fill(d, d + xa, 0.f);
                    if (stride == 1)
                        std::memcpy(d + xa, s + xa, sizeof(float) * (xb - xa));
                    else
                        copyEven(s + 2 * xa, d + xa, xb - xa);
                    std::fill(d + xb, d + outW, 0.f);
                }
            }
}

ConvPlan planConvKxK(int cin, int height, int width, int k, int stride, int cout, bool haveWinogradFilters)
{
    CV_Assert(k % 2 == 1 && (stride == 1 || stride == 2) && cin > 0 && cout > 0 && height > 0 && width > 0);
    ConvPlan plan;
    plan.height = height;
    plan.width = width;
    if (haveWinogradFilters && k == 3 && stride == 1 && winogradPays(cin, cout, height, width))
        plan.algorithm = ConvAlgorithm::Winograd;
    // Few output channels: the product is bound by reading its operand, so the direct kernel that
    // reads the input in place (perf/NOTES.md change 13; before, an implicit GEMM over a padded
    // copy, change 6). With a full 8-row block im2col's aligned, contiguous panel is faster.
    else if (convFewOutputsApplies(k, stride, cout) && vectorConvKernelsRun())
        plan.algorithm = ConvAlgorithm::DirectFewOutputs;
    const int outH = convOutputExtent(height, k, stride), outW = convOutputExtent(width, k, stride);
    const int K = cin * k * k;
    // Tiles of whole output rows: at least ~256 GEMM columns, the unfolded tile within ~512 KB.
    const int budgetCols = std::max(outW, (int)((512 << 10) / (sizeof(float) * K)));
    plan.rowsPerTile = std::max(1, std::min(outH, std::max((256 + outW - 1) / outW, budgetCols / outW)));
    return plan;
}

void convKxK(const float* const* planes, int cin, int height, int width, int k, int stride,
             const GemmWeights& W, const float* bias, int cout, float* out, Activation act,
             const float* winograd)
{
    convKxK(planConvKxK(cin, height, width, k, stride, cout, winograd != nullptr), planes, cin, height, width,
            k, stride, W, bias, cout, out, act, winograd);
}

void convKxK(const ConvPlan& plan, const float* const* planes, int cin, int height, int width, int k,
             int stride, const GemmWeights& W, const float* bias, int cout, float* out, Activation act,
             const float* winograd)
{
    CV_Assert(k % 2 == 1 && (stride == 1 || stride == 2) && cin > 0 && cout > 0);
    CV_Assert(plan.height == height && plan.width == width && "the plan was made for another input size");
    if (plan.algorithm == ConvAlgorithm::Winograd)
    {
        CV_Assert(winograd && "a Winograd plan needs the transformed filters");
        return convWinograd3x3(planes, cin, height, width, winograd, bias, cout, out, act);
    }
    // (float32 only: the direct kernels ignore bf16 weights)
    if (plan.algorithm == ConvAlgorithm::DirectFewOutputs && useAvx512Kernels())
        return convFewOutputsAvx512(planes, cin, height, width, k, W.f32, bias, cout, out, act);
    if (plan.algorithm == ConvAlgorithm::DirectFewOutputs)
        return convFewOutputsUniversal(planes, cin, height, width, k, W.f32, bias, cout, out, act);
    const int outH = convOutputExtent(height, k, stride), outW = convOutputExtent(width, k, stride);
    const int K = cin * k * k;
    const size_t outPlane = (size_t)outH * outW;
    const int rowsPerTile = plan.rowsPerTile;
    const int tiles = (outH + rowsPerTile - 1) / rowsPerTile;
    auto run = [&](const Range& r) {
        float* col = runtime::threadScratch(runtime::ScratchSlot::ConvTile, (size_t)K * rowsPerTile * outW);
        for (int t = r.start; t < r.end; t++)
        {
            const int y0 = t * rowsPerTile, y1 = std::min(outH, y0 + rowsPerTile);
            const int cols = (y1 - y0) * outW;
            im2colRows(planes, cin, height, width, k, stride, y0, y1, outW, col);
            pointwiseConvBlock(W, bias, col, cols, nullptr, 0, out + (size_t)y0 * outW, outPlane, cout, K,
                               cols, act);
        }
    };
    if ((double)cout * K * outPlane < 2e6 || tiles < 2)
        run(Range(0, tiles));
    else
        runtime::parallelFor(Range(0, tiles), run, tiles);
}

}}}  // namespace cv::tstdepth::kernels
