// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "pointwise_conv.hpp"
#include "gemm_avx512.hpp"

#include <opencv2/core/utility.hpp>
#include <Eigen/Core>
#include <algorithm>
#include <cstdlib>

namespace cv { namespace tstdepth { namespace kernels {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Stride = Eigen::OuterStride<>;

// AVX-512 for the GEMMs where the CPU has it (Zen 4/5, Skylake-SP and later): about 1.8x the AVX2
// build's throughput on this project's machine. TSTDEPTH_DISABLE_AVX512=1 turns it off.
static bool useAvx512()
{
    static const bool use = []
    {
        const char* off = std::getenv("TSTDEPTH_DISABLE_AVX512");
        if ((off && *off && *off != '0') || !gemmAvx512Available())
            return false;
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
        __builtin_cpu_init();
        return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
               __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw");
#else
        return false;
#endif
    }();
    return use;
}

void pointwiseConvBlock(const float* W, const float* bias, const float* in, size_t inStride,
                        const float* residual, size_t residualStride, float* out, size_t outStride,
                        int cout, int cin, int columns, Activation act)
{
    if (useAvx512())
        gemmAvx512(W, in, inStride, out, outStride, cout, cin, columns);
    else
    {
        Eigen::Map<const RowMajor> w(W, cout, cin);
        Eigen::Map<const RowMajor, 0, Stride> x(in, cin, columns, Stride((Eigen::Index)inStride));
        Eigen::Map<RowMajor, 0, Stride> y(out, cout, columns, Stride((Eigen::Index)outStride));
        y.noalias() = w * x;
    }
    // One pass over the result for bias, residual and activation (it is still in cache).
    for (int o = 0; o < cout; o++)
    {
        float* d = out + o * outStride;
        const float b = bias ? bias[o] : 0.f;
        const float* r = residual ? residual + o * residualStride : nullptr;
        if (r)
            for (int i = 0; i < columns; i++) d[i] += b + r[i];
        else
            for (int i = 0; i < columns; i++) d[i] += b;
        if (act == Activation::ReLU)
            for (int i = 0; i < columns; i++) d[i] = std::max(d[i], 0.f);
        else if (act == Activation::ReLU6)
            for (int i = 0; i < columns; i++) d[i] = std::min(std::max(d[i], 0.f), 6.f);
    }
}

void pointwiseConv(const float* W, const float* bias, const float* in, const float* residual,
                   float* out, int cout, int cin, int positions)
{
    auto block = [&](int p0, int p1)
    {
        pointwiseConvBlock(W, bias, in + p0, positions, residual ? residual + p0 : nullptr,
                           positions, out + p0, positions, cout, cin, p1 - p0);
    };

    // Below ~1 MMAC a second thread costs more than it saves (the tokens of TST are 300 positions).
    const double work = (double)cout * cin * positions;
    const int minColumns = 64;
    const int stripes = std::min(positions / minColumns, (int)(work / (1 << 20)));
    if (stripes < 2)
    {
        block(0, positions);
        return;
    }
    parallel_for_(Range(0, stripes), [&](const Range& r)
    {
        // Column boundaries rounded to 16 floats keep the blocks' rows vector-aligned.
        auto edge = [&](int s) { return s == stripes ? positions
                                                     : (int)((int64)positions * s / stripes) & ~15; };
        block(edge(r.start), edge(r.end));
    }, stripes);
}

}}} // namespace cv::tstdepth::kernels
