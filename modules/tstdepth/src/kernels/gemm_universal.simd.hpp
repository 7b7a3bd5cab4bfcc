// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The GEMM of pointwiseConvBlock in OpenCV's universal intrinsics: out = act(W * in + bias +
// residual) with a register-blocked kernel at the width the file is built for (one build per
// instruction set: kernel_dispatch.hpp), for CPUs without the AVX-512 kernels
// (TSTDEPTH_GEMM=universal picks it over Eigen's GEMM: cpu_dispatch.hpp) and for the universal
// Winograd's point GEMMs.
//
// The shape follows gemm_avx512.cpp: a micro-kernel keeps kRows output channels x kVectors
// vectors of positions in registers, broadcasting one weight per row and loading kVectors
// vectors of `in` per step of the inner dimension, and applies bias / residual / activation
// before its only store. 3 rows x 4 vectors was the fastest of 3x4, 4x3, 4x2, 2x4, 5x2, 6x2 and
// 8x1 on AVX2 here (perf/NOTES.md). Columns go in blocks of 16 vectors and the inner dimension in
// chunks of kChunk; each such panel of `in` is packed into contiguous rows once and read by
// every row block. The last columns, fewer than one vector, run on a zero-padded copy.
#include "universal_intrinsics.hpp"
#include "universal_util.hpp"
#include "kernel_dispatch.hpp"
#include "../runtime/runtime.hpp"

#include <algorithm>

namespace cv { namespace tstdepth { namespace kernels {
CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN

void gemmUniversal(const float* W, const float* in, size_t inStride, float* out, size_t outStride, int cout,
                   int cin, int columns, const float* bias, const float* residual, size_t residualStride,
                   Activation act);

#ifndef CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

namespace {

constexpr int kRows = 3;
constexpr int kVectors = 4;
constexpr int kChunk = 256;

struct Epilogue
{
    const float* bias;
    const float* residual;
    size_t residualStride;
    Activation act;
};

#if CV_SIMD
constexpr int kLanes = kUniversalLanes;

// The operands of one micro-kernel call, already offset to its first row and column.
struct Block
{
    const float* W;  //!< row 0 of the block's weights (rows of ldw)
    int ldw;
    const float* X;  //!< row 0 of the right-hand operand at the block's first column
    size_t ldx;
    float* C;  //!< the block's first output
    size_t ldc;
    const float* bias;  //!< the block's first bias, or null
    const float* residual;  //!< the block's first residual, or null
    size_t ldr;
};

// C[0..MR) x [0, NV * kLanes) over `depth` inner indices (W's columns, X's rows k at X + k * ldx).
// first: start from the bias (or 0), else from what C holds; last: add the residual, activate.
template <int MR, int NV>
inline void microKernel(const Block& b, int depth, bool first, bool last, Activation act)
{
    // Every loop over MR / NV unrolled, so that the accumulators stay in registers.
    v_float32 acc[MR][NV];
#pragma GCC unroll 8
    for (int i = 0; i < MR; i++)
#pragma GCC unroll 8
        for (int j = 0; j < NV; j++)
            acc[i][j] = first ? vx_setall_f32(b.bias ? b.bias[i] : 0.f)
                              : vx_load(b.C + (size_t)i * b.ldc + j * kLanes);
    const float* w = b.W;
    const float* x = b.X;
    for (int k = 0; k < depth; k++, w++, x += b.ldx)
    {
        v_float32 in[NV];
#pragma GCC unroll 8
        for (int j = 0; j < NV; j++)
            in[j] = vx_load(x + j * kLanes);
#pragma GCC unroll 8
        for (int i = 0; i < MR; i++)
        {
            const v_float32 wi = vx_setall_f32(w[(size_t)i * b.ldw]);
#pragma GCC unroll 8
            for (int j = 0; j < NV; j++)
                acc[i][j] = v_fma(wi, in[j], acc[i][j]);
        }
    }
#pragma GCC unroll 8
    for (int i = 0; i < MR; i++)
#pragma GCC unroll 8
        for (int j = 0; j < NV; j++)
        {
            v_float32 v = acc[i][j];
            if (last)
            {
                if (b.residual)
                    v += vx_load(b.residual + (size_t)i * b.ldr + j * kLanes);
                v = activate(v, act);
            }
            v_store(b.C + (size_t)i * b.ldc + j * kLanes, v);
        }
}

// Vectors per micro-kernel call for a block of MR rows: kVectors, and more where there are fewer
// rows (the heads' 64 -> 1 and 64 -> 2 convolutions, the last rows of cout % 3), so that there
// are still >= 8 independent accumulators to hide the FMA latency.
constexpr int vectorsFor(int rows)
{
    return rows == 1 ? 8 : rows == 2 ? 4 : kVectors;
}

template <int MR, int NV>
inline void step(Block& b, int& columns, int depth, bool first, bool last, Activation act)
{
    microKernel<MR, NV>(b, depth, first, last, act);
    b.X += NV * kLanes;
    b.C += NV * kLanes;
    if (b.residual)
        b.residual += NV * kLanes;
    columns -= NV * kLanes;
}

// One row block over `columns` columns (whole vectors) from the block's start.
template <int MR>
void rowBlock(Block b, int columns, int depth, bool first, bool last, Activation act)
{
    constexpr int NV = vectorsFor(MR);
    while (columns >= NV * kLanes)
        step<MR, NV>(b, columns, depth, first, last, act);
    if (NV > 4 && columns >= 4 * kLanes)
        step<MR, 4>(b, columns, depth, first, last, act);
    const int rest = columns / kLanes;  // 0 .. 3 vectors
    if (rest == 3)
        step<MR, 3>(b, columns, depth, first, last, act);
    else if (rest == 2)
        step<MR, 2>(b, columns, depth, first, last, act);
    else if (rest == 1)
        step<MR, 1>(b, columns, depth, first, last, act);
}

using RowBlockFn = void (*)(Block, int, int, bool, bool, Activation);
const RowBlockFn kRowBlock[kRows + 1] = {nullptr, rowBlock<1>, rowBlock<2>, rowBlock<3>};

// C columns [c0, c1) (whole vectors) = epilogue(W (cout x K) * X), X row k at X + k * ldx.
void driver(const float* W, const float* X, size_t ldx, float* C, size_t ldc, int cout, int K, int c0, int c1,
            const Epilogue& ep)
{
    // Column blocks of 16 vectors; each chunk of their rows is copied into one contiguous panel
    // (kChunk x 16 vectors, 128 KB for AVX2, 64 KB for NEON) that every row block then reads
    // sequentially. In place, the strided rows of a tile of a larger plane ran the network ~10 %
    // slower than Eigen's packed GEMM (perf/NOTES.md).
    const int blockColumns = 16 * kLanes;
    const bool pack = cout > kRows;
    float* panel =
        pack ? runtime::threadScratch(runtime::ScratchSlot::GemmPanel, (size_t)kChunk * blockColumns)
             : nullptr;
    for (int b0 = c0; b0 < c1; b0 += blockColumns)
    {
        const int w = std::min(c1, b0 + blockColumns) - b0;
        for (int k0 = 0; k0 < K; k0 += kChunk)
        {
            const int k1 = std::min(K, k0 + kChunk);
            const float* x = X + (size_t)k0 * ldx + b0;
            size_t lx = ldx;
            if (pack && ldx != (size_t)w)  // (rows already w apart: the panel as it is)
            {
                for (int k = k0; k < k1; k++)
                    std::copy(X + (size_t)k * ldx + b0, X + (size_t)k * ldx + b0 + w,
                              panel + (size_t)(k - k0) * w);
                x = panel;
                lx = w;
            }
            for (int r0 = 0; r0 < cout; r0 += kRows)
            {
                const Block b{W + (size_t)r0 * K + k0,
                              K,
                              x,
                              lx,
                              C + (size_t)r0 * ldc + b0,
                              ldc,
                              ep.bias ? ep.bias + r0 : nullptr,
                              ep.residual ? ep.residual + (size_t)r0 * ep.residualStride + b0 : nullptr,
                              ep.residualStride};
                kRowBlock[std::min(kRows, cout - r0)](b, w, k1 - k0, k0 == 0, k1 == K, ep.act);
            }
        }
    }
}

// Columns [x0, columns), fewer than one vector: copied to one vector's width with zeros (and the
// residual likewise), multiplied on the vector path into a scratch result, the real columns
// copied out. A scalar loop there cost ~20 % of a 960 x 160 x 300 product.
void tailColumns(const float* W, const float* X, size_t ldx, float* C, size_t ldc, int cout, int K, int x0,
                 int columns, const Epilogue& ep)
{
    const int n = columns - x0;
    float* x = runtime::threadScratch(runtime::ScratchSlot::GemmTail, (size_t)(K + 2 * cout) * kLanes);
    float* c = x + (size_t)K * kLanes;
    float* r = c + (size_t)cout * kLanes;
    auto padded = [n](const float* src, float* dst) {
        std::copy(src, src + n, dst);
        std::fill(dst + n, dst + kLanes, 0.f);
    };
    for (int k = 0; k < K; k++)
        padded(X + (size_t)k * ldx + x0, x + (size_t)k * kLanes);
    Epilogue tailEp = ep;
    if (ep.residual)
    {
        for (int o = 0; o < cout; o++)
            padded(ep.residual + (size_t)o * ep.residualStride + x0, r + (size_t)o * kLanes);
        tailEp.residual = r;
        tailEp.residualStride = kLanes;
    }
    driver(W, x, kLanes, c, kLanes, cout, K, 0, kLanes, tailEp);
    for (int o = 0; o < cout; o++)
        std::copy(c + (size_t)o * kLanes, c + (size_t)o * kLanes + n, C + (size_t)o * ldc + x0);
}
#else
// No SIMD in this build: plain loops.
void tailColumns(const float* W, const float* X, size_t ldx, float* C, size_t ldc, int cout, int K, int x0,
                 int columns, const Epilogue& ep)
{
    for (int o = 0; o < cout; o++)
        for (int x = x0; x < columns; x++)
        {
            float s = ep.bias ? ep.bias[o] : 0.f;
            for (int k = 0; k < K; k++)
                s += W[(size_t)o * K + k] * X[(size_t)k * ldx + x];
            if (ep.residual)
                s += ep.residual[(size_t)o * ep.residualStride + x];
            C[(size_t)o * ldc + x] = activateScalar(s, ep.act);
        }
}
#endif

}  // namespace

void gemmUniversal(const float* W, const float* in, size_t inStride, float* out, size_t outStride, int cout,
                   int cin, int columns, const float* bias, const float* residual, size_t residualStride,
                   Activation act)
{
    const Epilogue ep{bias, residual, residualStride, act};
#if CV_SIMD
    const int vectorColumns = columns / kLanes * kLanes;
    driver(W, in, inStride, out, outStride, cout, cin, 0, vectorColumns, ep);
#else
    const int vectorColumns = 0;
#endif
    if (vectorColumns < columns)
        tailColumns(W, in, inStride, out, outStride, cout, cin, vectorColumns, columns, ep);
}

#endif  // CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

CV_CPU_OPTIMIZATION_NAMESPACE_END
}}}  // namespace cv::tstdepth::kernels
