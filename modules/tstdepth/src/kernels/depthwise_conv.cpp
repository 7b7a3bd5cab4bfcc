// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "depthwise_conv.hpp"

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <algorithm>
#include <cstring>

namespace cv { namespace tstdepth { namespace kernels {

static void depthwisePlane(const float* src, const float* k, float b, float* dst,
                           int height, int width, bool relu6)
{
    for (int y = 0; y < height; y++)
    {
        float* d = dst + (size_t)y * width;
        std::fill(d, d + width, b);
        for (int dy = -1; dy <= 1; dy++)
        {
            const int sy = y + dy;
            if (sy < 0 || sy >= height)
                continue;
            const float* s = src + (size_t)sy * width;
            const float k0 = k[(dy + 1) * 3 + 0], k1 = k[(dy + 1) * 3 + 1], k2 = k[(dy + 1) * 3 + 2];
            // Borders first, then a branch-free interior the compiler vectorises.
            d[0] += k1 * s[0] + (width > 1 ? k2 * s[1] : 0.f);
            if (width > 1)
                d[width - 1] += k0 * s[width - 2] + k1 * s[width - 1];
            for (int x = 1; x < width - 1; x++)
                d[x] += k0 * s[x - 1] + k1 * s[x] + k2 * s[x + 1];
        }
        if (relu6)
            for (int x = 0; x < width; x++)
                d[x] = std::min(std::max(d[x], 0.f), 6.f);
    }
}

void depthwiseConv3x3(const float* in, const float* W, const float* bias, float* out,
                      int channels, int height, int width, bool relu6)
{
    const size_t plane = (size_t)height * width;
    auto run = [&](const Range& r)
    {
        for (int c = r.start; c < r.end; c++)
            depthwisePlane(in + c * plane, W + c * 9, bias ? bias[c] : 0.f, out + c * plane,
                           height, width, relu6);
    };
    if ((double)channels * plane < 1e5)
        run(Range(0, channels));
    else
        parallel_for_(Range(0, channels), run);
}

// 8 floats in one AVX register (GCC/Clang vector extension; the element-wise operators compile to
// vector instructions, 2 x SSE without AVX); loads and stores through memcpy are unaligned.
typedef float v8f __attribute__((vector_size(32)));
static inline v8f load8(const float* p) { v8f v; std::memcpy(&v, p, sizeof(v)); return v; }
static inline void store8(float* p, v8f v) { std::memcpy(p, &v, sizeof(v)); }

// The padded rows of one channel: (rows) x (rowStep) floats. Stride 1: the row with k/2 zeros on
// both sides. Stride 2: the padded row split into its even and odd columns, so that both taps
// of a pair read consecutive floats (the loops below then vectorise like the stride-1 ones).
static inline int paddedWidth(int width, int k) { return width + 2 * (k / 2); }
static inline int rowStep(int width, int k, int stride)
{
    const int wp = paddedWidth(width, k);
    return stride == 1 ? wp : 2 * ((wp + 1) / 2);
}

size_t depthwiseScratchSize(int width, int k, int stride, int y0, int y1)
{
    const int rows = (y1 - y0 - 1) * stride + k;
    return (size_t)rows * rowStep(width, k, stride) + (size_t)convOutputExtent(width, k, stride);
}

void depthwiseConvRows(const float* src, size_t srcChannelStride, int srcRow0, int height, int width,
                       const float* W, const float* bias, int k, int stride, int channels,
                       int y0, int y1, float* dst, size_t dstChannelStride, Activation act,
                       float* scratch)
{
    CV_Assert(k % 2 == 1 && (stride == 1 || stride == 2) && y1 > y0);
    const int p = k / 2, wp = paddedWidth(width, k), step = rowStep(width, k, stride);
    const int outW = convOutputExtent(width, k, stride);
    const int rows = (y1 - y0 - 1) * stride + k, firstRow = y0 * stride - p;
    const int half = step / 2;
    float* padded = scratch;
    float* acc = scratch + (size_t)rows * step;
    for (int c = 0; c < channels; c++)
    {
        const float* s = src + c * srcChannelStride;
        for (int r = 0; r < rows; r++)
        {
            float* d = padded + (size_t)r * step;
            const int y = firstRow + r;
            if (y < 0 || y >= height)
            {
                std::fill(d, d + step, 0.f);
                continue;
            }
            const float* row = s + (ptrdiff_t)(y - srcRow0) * width;
            if (stride == 1)
            {
                std::fill(d, d + p, 0.f);
                std::memcpy(d + p, row, sizeof(float) * width);
                std::fill(d + p + width, d + wp, 0.f);
            }
            else
            {
                // padded column j = row[j - p] (0 outside): even j to d[j / 2], odd j to d[half + j / 2]
                // even padded columns 2i read row[2i - p], odd ones row[2i + 1 - p]
                for (int parity = 0; parity < 2; parity++)
                {
                    float* e = d + parity * half;
                    const int off = parity - p;  // x = 2i + off
                    const int ia = std::min(half, std::max(0, (-off + 1) / 2));
                    const int ib = std::max(ia, std::min(half, (width - off + 1) / 2));
                    std::fill(e, e + ia, 0.f);
                    const float* r = row + off;
                    for (int i = ia; i < ib; i++)
                        e[i] = r[2 * i];
                    std::fill(e + ib, e + half, 0.f);
                }
            }
        }
        const float* w = W + (size_t)c * k * k;
        const float b = bias ? bias[c] : 0.f;
        for (int y = y0; y < y1; y++)
        {
            const float* base = padded + (size_t)(y - y0) * stride * step;
            // Blocks of 16 outputs accumulate all k*k taps in registers (the fixed-length inner
            // loops vectorise), then are stored once; the remainder goes through `acc`.
            float* d = dst + c * dstChannelStride + (size_t)(y - y0) * outW;
            // Rows of >= 16 outputs: blocks of 16, the last one moved back to end at outW
            // (it recomputes a few outputs instead of a scalar remainder).
            int x0 = 0;
            for (int next = 0; outW >= 16 && next < outW; next += 16)
            {
                x0 = std::min(next, outW - 16);
                v8f s0 = v8f{} + b, s1 = v8f{} + b;
                for (int ky = 0; ky < k; ky++)
                {
                    const float* pr = base + (size_t)ky * step;
                    for (int kx = 0; kx < k; kx++)
                    {
                        const float wv = w[ky * k + kx];
                        const float* q = (stride == 1 ? pr + kx : pr + (kx & 1) * half + (kx >> 1)) + x0;
                        s0 += wv * load8(q);
                        s1 += wv * load8(q + 8);
                    }
                }
                if (act != Activation::None)
                {
                    const v8f zero = v8f{}, six = v8f{} + 6.f;
                    s0 = s0 > zero ? s0 : zero;
                    s1 = s1 > zero ? s1 : zero;
                    if (act == Activation::ReLU6)
                    {
                        s0 = s0 < six ? s0 : six;
                        s1 = s1 < six ? s1 : six;
                    }
                }
                store8(d + x0, s0);
                store8(d + x0 + 8, s1);
                x0 = outW;
            }
            if (x0 == outW)
                continue;
            const int rest = outW - x0;
            std::fill(acc, acc + rest, b);
            for (int ky = 0; ky < k; ky++)
            {
                const float* pr = base + (size_t)ky * step;
                for (int kx = 0; kx < k; kx++)
                {
                    const float wv = w[ky * k + kx];
                    // stride 1: padded[x + kx]; stride 2: padded column 2x + kx
                    const float* q = (stride == 1 ? pr + kx : pr + (kx & 1) * half + (kx >> 1)) + x0;
                    for (int x = 0; x < rest; x++)
                        acc[x] += wv * q[x];
                }
            }
            if (act == Activation::ReLU)
                for (int x = 0; x < rest; x++) d[x0 + x] = std::max(acc[x], 0.f);
            else if (act == Activation::ReLU6)
                for (int x = 0; x < rest; x++) d[x0 + x] = std::min(std::max(acc[x], 0.f), 6.f);
            else
                std::memcpy(d + x0, acc, sizeof(float) * rest);
        }
    }
}

}}} // namespace cv::tstdepth::kernels
