// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The int8 quantisation gemmInt8Vnni reads (int8.hpp), in plain C++: the weights' (once per
// layer) and the activations' reference, whose rounding the AVX-512 packing
// (packActivationsU8Vnni, gemm_int8_vnni.cpp) must reproduce bit for bit.
#include "int8.hpp"
#include "cpu_dispatch.hpp"

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cmath>

namespace cv { namespace tstdepth { namespace kernels {

bool vnniKernelsBuilt();  // gemm_int8_vnni.cpp

Int8Weights quantizeWeightsInt8(const float* W, int rows, int K)
{
    CV_Assert(W && rows > 0 && K > 0);
    Int8Weights q;
    q.rows = rows;
    q.K = K;
    q.K4 = (K + 3) / 4 * 4;
    q.q.assign((size_t)rows * q.K4, 0);
    q.scale.resize(rows);
    q.rowSum.resize(rows);
    for (int r = 0; r < rows; r++)
    {
        const float* w = W + (size_t)r * K;
        float maxAbs = 0.f;
        for (int k = 0; k < K; k++)
            maxAbs = std::max(maxAbs, std::fabs(w[k]));
        CV_Assert(std::isfinite(maxAbs) && "quantizeWeightsInt8: the weights must be finite");
        const float scale = maxAbs > 0.f ? maxAbs / 127.f : 1.f;
        int32_t sum = 0;
        for (int k = 0; k < K; k++)
        {
            const int v = std::min(127, std::max(-127, (int)std::nearbyint(w[k] / scale)));
            q.q[(size_t)r * q.K4 + k] = (int8_t)v;
            sum += v;
        }
        q.scale[r] = scale;
        q.rowSum[r] = sum;
    }
    return q;
}

uint8_t quantizeActivationU8(float x, float invScale)
{
    const float v = std::nearbyint(x * invScale);  // NaN compares false below: clamped to -127
    return (uint8_t)(128 + (int)(v >= 127.f ? 127.f : v >= -127.f ? v : -127.f));
}

void packActivationsU8(const float* X, size_t ldx, int K, int columns, float scale, uint8_t* packed)
{
    CV_Assert(X && packed && K > 0 && columns > 0 && scale > 0.f);
    if (useVnniKernels())
        return packActivationsU8Vnni(X, ldx, K, columns, scale, packed);
    packActivationsU8Reference(X, ldx, K, columns, scale, packed);
}

void packActivationsU8Reference(const float* X, size_t ldx, int K, int columns, float scale, uint8_t* packed)
{
    CV_Assert(X && packed && K > 0 && columns > 0 && scale > 0.f);
    const float invScale = 1.f / scale;
    const int groups = (K + 3) / 4;
    for (int g = 0; g < groups; g++)
        for (int t = 0; t < 4; t++)
        {
            const int k = 4 * g + t;
            uint8_t* d = packed + (size_t)g * columns * 4 + t;
            if (k >= K)
            {
                for (int n = 0; n < columns; n++)
                    d[4 * n] = 128;
                continue;
            }
            const float* x = X + (size_t)k * ldx;
            for (int n = 0; n < columns; n++)
                d[4 * n] = quantizeActivationU8(x[n], invScale);
        }
}

bool useVnniKernels()
{
    static const bool use =
        useAvx512Kernels() && vnniKernelsBuilt() && cv::checkHardwareSupport(CV_CPU_AVX_512VNNI);
    return use;
}

}}}  // namespace cv::tstdepth::kernels
