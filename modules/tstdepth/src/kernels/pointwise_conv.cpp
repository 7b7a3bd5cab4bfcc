// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "pointwise_conv.hpp"
#include "cpu_dispatch.hpp"
#include "int8.hpp"
#include "../runtime/runtime.hpp"

#include <opencv2/core/utility.hpp>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace cv { namespace tstdepth { namespace kernels {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Stride = Eigen::OuterStride<>;

bool useUniversalGemm()
{
    // Eigen's GEMM unless TSTDEPTH_GEMM=universal: on this project's AVX2 machine Eigen's packed
    // GEMM ran TST's forward ~10 % faster than the universal-intrinsics kernel (perf/NOTES.md).
    static const bool use = [] {
        const char* choice = std::getenv("TSTDEPTH_GEMM");
        return choice && std::strcmp(choice, "universal") == 0;
    }();
    return use;
}

// Eigen's product, then one pass over the result (still in cache) for bias, residual and
// activation.
static void gemmEigen(const float* W, const float* in, size_t inStride, float* out, size_t outStride,
                      int cout, int cin, int columns, const float* bias, const float* residual,
                      size_t residualStride, Activation act)
{
    Eigen::Map<const RowMajor> w(W, cout, cin);
    Eigen::Map<const RowMajor, 0, Stride> x(in, cin, columns, Stride((Eigen::Index)inStride));
    Eigen::Map<RowMajor, 0, Stride> y(out, cout, columns, Stride((Eigen::Index)outStride));
    y.noalias() = w * x;
    for (int o = 0; o < cout; o++)
    {
        float* d = out + o * outStride;
        const float b = bias ? bias[o] : 0.f;
        const float* r = residual ? residual + o * residualStride : nullptr;
        if (r)
            for (int i = 0; i < columns; i++)
                d[i] += b + r[i];
        else
            for (int i = 0; i < columns; i++)
                d[i] += b;
        if (act == Activation::ReLU)
            for (int i = 0; i < columns; i++)
                d[i] = std::max(d[i], 0.f);
        else if (act == Activation::ReLU6)
            for (int i = 0; i < columns; i++)
                d[i] = std::min(std::max(d[i], 0.f), 6.f);
    }
}

// The int8 product at the block's own activation scale (max |x| / 127: nothing clips); false
// (the caller runs float32) when the block holds a NaN or an infinity, so that they propagate as
// in float32 instead of turning into codes.
static bool gemmInt8(const GemmWeights& weights, const float* bias, const float* in, size_t inStride,
                     const float* residual, size_t residualStride, float* out, size_t outStride, int cout,
                     int cin, int columns, Activation act)
{
    CV_Assert(useVnniKernels() && weights.int8->K == cin);  // layers quantise only where VNNI runs
    const float maxAbs = maxAbsVnni(in, inStride, cin, columns);
    if (!std::isfinite(maxAbs))
        return false;
    const float scale = maxAbs > 0.f ? maxAbs / 127.f : 1.f;
    thread_local std::vector<uint8_t> packed;  // the codes, per thread, kept between calls
    const size_t bytes = (size_t)weights.int8->K4 * columns;
    if (packed.size() < bytes)
        packed.resize(bytes);
    packActivationsU8Vnni(in, inStride, cin, columns, scale, packed.data());
    gemmInt8Vnni(*weights.int8, weights.int8Row, cout, packed.data(), columns, scale, bias, residual,
                 residualStride, out, outStride, act);
    return true;
}

void pointwiseConvBlock(const GemmWeights& weights, const float* bias, const float* in, size_t inStride,
                        const float* residual, size_t residualStride, float* out, size_t outStride, int cout,
                        int cin, int columns, Activation act)
{
    if (weights.int8 && gemmInt8(weights, bias, in, inStride, residual, residualStride, out, outStride, cout,
                                 cin, columns, act))
        return;
    if (weights.bf16)
    {
        CV_Assert(useBf16Kernels());  // layers pack bf16 weights only where the CPU runs them
        return gemmBf16Avx512(weights.bf16, in, inStride, out, outStride, cout, cin, columns, bias, residual,
                              residualStride, act);
    }
    const float* W = weights.f32;
    if (useAvx512Kernels())
        return gemmAvx512(W, in, inStride, out, outStride, cout, cin, columns, bias, residual, residualStride,
                          act);
    (useUniversalGemm() ? gemmUniversal : gemmEigen)(W, in, inStride, out, outStride, cout, cin, columns,
                                                     bias, residual, residualStride, act);
}

void pointwiseConv(const GemmWeights& W, const float* bias, const float* in, const float* residual,
                   float* out, int cout, int cin, int positions, Activation act)
{
    auto block = [&](int p0, int p1) {
        pointwiseConvBlock(W, bias, in + p0, positions, residual ? residual + p0 : nullptr, positions,
                           out + p0, positions, cout, cin, p1 - p0, act);
    };

    // Below ~1 MMAC a second thread costs more than it saves (the tokens of TST are 300 positions).
    const double work = (double)cout * cin * positions;
    const int byWork = (int)(work / (1 << 20));
    const int minColumns = 64;
    const int columnStripes = std::min(positions / minColumns, byWork);
    // Few positions (TST's 1/32 and token maps: 80-300 at 240x320) give too few column stripes
    // for the threads; there the output channels are split instead, in blocks of the GEMM's 8 rows.
    const int rowStripes = std::min((cout + 7) / 8, byWork);
    if (columnStripes < 2 * getNumThreads() && rowStripes > columnStripes)
    {
        runtime::parallelFor(
            Range(0, rowStripes),
            [&](const Range& r) {
                const int o0 = runtime::blockBoundary(cout, 8, r.start, rowStripes);
                const int o1 = runtime::blockBoundary(cout, 8, r.end, rowStripes);
                if (o1 > o0)
                    pointwiseConvBlock(W.fromRow(o0, cin), bias ? bias + o0 : nullptr, in, positions,
                                       residual ? residual + (size_t)o0 * positions : nullptr, positions,
                                       out + (size_t)o0 * positions, positions, o1 - o0, cin, positions, act);
            },
            rowStripes);
        return;
    }
    const int stripes = columnStripes;
    if (stripes < 2)
    {
        block(0, positions);
        return;
    }
    runtime::parallelFor(
        Range(0, stripes),
        [&](const Range& r) {
            // Column boundaries rounded to 16 floats keep the blocks' rows vector-aligned.
            auto edge = [&](int s) {
                return s == stripes ? positions : (int)((int64)positions * s / stripes) & ~15;
            };
            block(edge(r.start), edge(r.end));
        },
        stripes);
}

}}}  // namespace cv::tstdepth::kernels
