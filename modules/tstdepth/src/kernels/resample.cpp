// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "resample.hpp"
#include "../runtime/runtime.hpp"

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <algorithm>
#include <vector>

namespace cv { namespace tstdepth { namespace kernels {

template <typename PlaneFn>
static void forEachPlane(int planes, double workPerPlane, PlaneFn fn)
{
    auto run = [&](const Range& r) {
        for (int p = r.start; p < r.end; p++)
            fn(p);
    };
    if (planes * workPerPlane < 1e5)
        run(Range(0, planes));
    else
        runtime::parallelFor(Range(0, planes), run);
}

void adaptiveAvgPool(const float* in, float* out, int planes, int inH, int inW, int outH, int outW)
{
    // Integer window bounds, exactly as PyTorch computes them (no floating-point rounding).
    std::vector<int> y0(outH), y1(outH), x0(outW), x1(outW);
    for (int i = 0; i < outH; i++)
    {
        y0[i] = (int)((int64)i * inH / outH);
        y1[i] = (int)(((int64)(i + 1) * inH + outH - 1) / outH);
    }
    for (int j = 0; j < outW; j++)
    {
        x0[j] = (int)((int64)j * inW / outW);
        x1[j] = (int)(((int64)(j + 1) * inW + outW - 1) / outW);
    }
    forEachPlane(planes, (double)inH * inW, [&](int p) {
        const float* src = in + (size_t)p * inH * inW;
        float* dst = out + (size_t)p * outH * outW;
        for (int i = 0; i < outH; i++)
            for (int j = 0; j < outW; j++)
            {
                double sum = 0;
                for (int y = y0[i]; y < y1[i]; y++)
                    for (int x = x0[j]; x < x1[j]; x++)
                        sum += src[(size_t)y * inW + x];
                dst[i * outW + j] = (float)(sum / ((y1[i] - y0[i]) * (x1[j] - x0[j])));
            }
    });
}

namespace {
struct Tap
{
    int i0, i1;
    float w1;
};  // value = (1 - w1) * src[i0] + w1 * src[i1]

std::vector<Tap> bilinearTaps(int in, int out)
{
    std::vector<Tap> taps(out);
    const double scale = (double)in / out;
    for (int d = 0; d < out; d++)
    {
        // float arithmetic as in PyTorch's CPU kernel (area_pixel_compute_source_index).
        float s = (float)((d + 0.5) * scale - 0.5);
        if (s < 0.f)
            s = 0.f;
        const int i0 = std::min((int)s, in - 1);
        const int i1 = std::min(i0 + 1, in - 1);
        taps[d] = Tap{i0, i1, s - (float)i0};
    }
    return taps;
}
}  // namespace

void resizeBilinear(const float* in, float* out, int planes, int inH, int inW, int outH, int outW,
                    const float* addend)
{
    const std::vector<Tap> ty = bilinearTaps(inH, outH), tx = bilinearTaps(inW, outW);
    // Work units of (plane, band of output rows): the final depth upsampling is one plane, which
    // whole planes per thread would leave to a single core.
    const int threads = std::max(1, getNumThreads());
    const int rowBands = planes >= 2 * threads ? 1 : std::min(outH, (2 * threads + planes - 1) / planes);
    forEachPlane(planes * rowBands, 4.0 * outH * outW / rowBands, [&](int unit) {
        const int p = unit / rowBands, band = unit % rowBands;
        const int i0 = (int)((int64)band * outH / rowBands), i1 = (int)((int64)(band + 1) * outH / rowBands);
        const float* src = in + (size_t)p * inH * inW;
        float* dst = out + (size_t)p * outH * outW;
        // Separable: each input row is interpolated horizontally once (an upsampling by 2 uses it
        // for two output rows) into one of two row buffers, then output rows blend two buffers
        // in a loop that vectorises. Same arithmetic, in the same order, as blending per pixel.
        AutoBuffer<float> buffers(2 * (size_t)outW);
        float* rows[2] = {buffers.data(), buffers.data() + outW};
        int held[2] = {-1, -1};  // input row in each buffer
        // input row y, interpolated; the buffer holding `keep` (the output row's other input row)
        // is not overwritten
        auto horizontal = [&](int y, int keep) -> const float* {
            for (int b = 0; b < 2; b++)
                if (held[b] == y)
                    return rows[b];
            const int b = held[0] != keep ? 0 : 1;
            const float* r = src + (size_t)y * inW;
            float* h = rows[b];
            for (int j = 0; j < outW; j++)
            {
                const Tap& t = tx[j];
                h[j] = r[t.i0] + t.w1 * (r[t.i1] - r[t.i0]);
            }
            held[b] = y;
            return h;
        };
        for (int i = i0; i < i1; i++)
        {
            const float* top = horizontal(ty[i].i0, ty[i].i1);
            const float* bottom = horizontal(ty[i].i1, ty[i].i0);
            const float wy = ty[i].w1;
            float* d = dst + (size_t)i * outW;
            if (addend)
            {
                const float* a = addend + ((size_t)p * outH + i) * outW;
                for (int j = 0; j < outW; j++)
                    d[j] = a[j] + (top[j] + wy * (bottom[j] - top[j]));
            }
            else
                for (int j = 0; j < outW; j++)
                    d[j] = top[j] + wy * (bottom[j] - top[j]);
        }
    });
}

}}}  // namespace cv::tstdepth::kernels
