// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "bf16.hpp"

#include <cstring>

namespace cv { namespace tstdepth { namespace kernels {

uint16_t roundToBf16(float v)
{
    uint32_t u;
    std::memcpy(&u, &v, sizeof(u));
    if ((u & 0x7fffffffu) > 0x7f800000u)
        return (uint16_t)((u >> 16) | 0x40u);  // NaN: keep it a (quiet) NaN
    u += 0x7fffu + ((u >> 16) & 1u);
    return (uint16_t)(u >> 16);
}

float bf16ToFloat(uint16_t v)
{
    const uint32_t u = (uint32_t)v << 16;
    float f;
    std::memcpy(&f, &u, sizeof(f));
    return f;
}

std::vector<uint32_t> packBf16Pairs(const float* W, int rows, int K)
{
    const int pairs = (K + 1) / 2;
    std::vector<uint32_t> packed((size_t)rows * pairs);
    for (int r = 0; r < rows; r++)
        for (int p = 0; p < pairs; p++)
        {
            const float* w = W + (size_t)r * K + 2 * p;
            const uint32_t hi = 2 * p + 1 < K ? roundToBf16(w[1]) : 0u;
            packed[(size_t)r * pairs + p] = roundToBf16(w[0]) | (hi << 16);
        }
    return packed;
}

}}}  // namespace cv::tstdepth::kernels
