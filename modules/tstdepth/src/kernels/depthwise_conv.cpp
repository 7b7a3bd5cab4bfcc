// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "depthwise_conv.hpp"

#include <opencv2/core/utility.hpp>
#include <algorithm>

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

}}} // namespace cv::tstdepth::kernels
