// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "conv_gemm.hpp"
#include "depthwise_conv.hpp"
#include "cpu_dispatch.hpp"
#include "scratch.hpp"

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
        _mm256_storeu_ps(d + x, _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(evens),
                                                                       _MM_SHUFFLE(3, 1, 2, 0))));
    }
#endif
    for (; x < n; x++)
        d[x] = s[2 * x];
}

// Unfolds output rows [y0, y1) into col: row (c*k + ky)*k + kx, column (y - y0)*outW + x holds
// input(c, y*stride + ky - p, x*stride + kx - p), 0 outside the image.
static void im2colRows(const float* const* planes, int cin, int height, int width, int k, int stride,
                       int y0, int y1, int outW, float* col)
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

// Stride 1 on AVX-512 CPUs with few output channels: an implicit GEMM. The input is copied once
// into zero-padded planes (Hp x Wp); on that grid, row (c, ky, kx) of the unfolded matrix is
// channel c's padded plane shifted by ky * Wp + kx, so the GEMM reads it in place through a table
// of row offsets instead of an im2col buffer k*k times the input's size (for the head's 64 -> 1
// 3x3 at 120x160, a GEMV-like product bound by reading that buffer). Output rows are computed on
// the padded grid, so a band of rows is one contiguous run of columns; the 2p columns between
// rows are dropped when the band is copied out.
static void convKxKImplicitGemm(const float* const* planes, int cin, int height, int width, int k,
                                const float* W, const float* bias, int cout, float* out, Activation act)
{
    const int p = k / 2, Hp = height + 2 * p, Wp = width + 2 * p, K = cin * k * k;
    const size_t paddedPlane = (size_t)Hp * Wp, outPlane = (size_t)height * width;
    float* padded = threadScratch(ScratchSlot::ConvInput, (size_t)cin * paddedPlane);
    parallel_for_(Range(0, cin), [&](const Range& r)
    {
        for (int c = r.start; c < r.end; c++)
        {
            float* d = padded + c * paddedPlane;
            std::fill(d, d + (size_t)p * Wp, 0.f);
            for (int y = 0; y < height; y++)
            {
                float* row = d + (size_t)(y + p) * Wp;
                std::fill(row, row + p, 0.f);
                std::memcpy(row + p, planes[c] + (size_t)y * width, sizeof(float) * width);
                std::fill(row + p + width, row + Wp, 0.f);
            }
            std::fill(d + (size_t)(p + height) * Wp, d + paddedPlane, 0.f);
        }
    }, (double)cin * paddedPlane > 1e5 ? -1. : 1.);
    std::vector<ptrdiff_t> offsets(K);
    for (int c = 0; c < cin; c++)
        for (int ky = 0; ky < k; ky++)
            for (int kx = 0; kx < k; kx++)
                offsets[(c * k + ky) * k + kx] = (ptrdiff_t)(c * paddedPlane + (size_t)ky * Wp + kx);
    // Bands of rows whose output (cout x rows x Wp) stays within ~256 KB, and at least 4 per
    // thread of equal height (3 bands on 2 threads would leave one idle a third of the time).
    const int maxRows = std::max(1, (int)((256 << 10) / (sizeof(float) * cout * Wp)));
    const int bands = std::min(height, std::max((height + maxRows - 1) / maxRows, 4 * getNumThreads()));
    const int rowsPerBand = (height + bands - 1) / bands;
    auto run = [&](const Range& r)
    {
        float* band = threadScratch(ScratchSlot::ConvTile, (size_t)cout * rowsPerBand * Wp);
        for (int b = r.start; b < r.end; b++)
        {
            const int y0 = b * rowsPerBand, y1 = std::min(height, y0 + rowsPerBand);
            if (y0 >= y1)
                continue;
            // output (y, x) sits at padded-grid column (y - y0) * Wp + x; the last row ends at x = width
            const int n = (y1 - y0 - 1) * Wp + width;
            gemmAvx512Offsets(W, padded + (size_t)y0 * Wp, offsets.data(), band, n, cout, K, n,
                              bias, act);
            for (int o = 0; o < cout; o++)
                for (int y = y0; y < y1; y++)
                    std::memcpy(out + o * outPlane + (size_t)y * width, band + (size_t)o * n + (size_t)(y - y0) * Wp,
                                sizeof(float) * width);
        }
    };
    if ((double)cout * K * outPlane < 2e6 || bands < 2)
        run(Range(0, bands));
    else
        parallel_for_(Range(0, bands), run, bands);
}

void convKxK(const float* const* planes, int cin, int height, int width, int k, int stride,
             const float* W, const float* bias, int cout, float* out, Activation act)
{
    CV_Assert(k % 2 == 1 && (stride == 1 || stride == 2) && cin > 0 && cout > 0);
    // The implicit GEMM where there are few output channels: the product is then bound by reading
    // the unfolded rows, which it does not write first (64 -> 1 at 120x160: 1.37x im2col's speed,
    // 32 -> 2: 1.2x). With a full 8-row block im2col's aligned, contiguous panel is faster
    // (64 -> 64 at 120x160: 324 vs 301 GFLOP/s on 2 threads, 64 -> 32 at 60x80: 275 vs 223).
    if (stride == 1 && cout < 8 && useAvx512Kernels())
        return convKxKImplicitGemm(planes, cin, height, width, k, W, bias, cout, out, act);
    const int outH = convOutputExtent(height, k, stride), outW = convOutputExtent(width, k, stride);
    const int K = cin * k * k;
    const size_t outPlane = (size_t)outH * outW;
    // Tiles of whole output rows: at least ~256 GEMM columns, the unfolded tile within ~512 KB.
    const int budgetCols = std::max(outW, (int)((512 << 10) / (sizeof(float) * K)));
    const int rowsPerTile = std::max(1, std::min(outH, std::max((256 + outW - 1) / outW, budgetCols / outW)));
    const int tiles = (outH + rowsPerTile - 1) / rowsPerTile;
    auto run = [&](const Range& r)
    {
        float* col = threadScratch(ScratchSlot::ConvTile, (size_t)K * rowsPerTile * outW);
        for (int t = r.start; t < r.end; t++)
        {
            const int y0 = t * rowsPerTile, y1 = std::min(outH, y0 + rowsPerTile);
            const int cols = (y1 - y0) * outW;
            im2colRows(planes, cin, height, width, k, stride, y0, y1, outW, col);
            pointwiseConvBlock(W, bias, col, cols, nullptr, 0, out + (size_t)y0 * outW,
                               outPlane, cout, K, cols, act);
        }
    };
    if ((double)cout * K * outPlane < 2e6 || tiles < 2)
        run(Range(0, tiles));
    else
        parallel_for_(Range(0, tiles), run, tiles);
}

}}} // namespace cv::tstdepth::kernels
