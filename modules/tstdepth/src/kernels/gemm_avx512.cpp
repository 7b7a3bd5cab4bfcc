// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The GEMM of pointwiseConvBlock for AVX-512 CPUs: out = act(W * in + bias + residual), this
// file (and the other *_avx512.cpp) compiled with -mavx512f -mavx512bw -mavx512vl -mavx512dq,
// picked at run time by cpuid (cpu_dispatch.cpp); avx512KernelsBuilt() answers for all of them.
//
// Why hand-written (perf/NOTES.md): the network's GEMMs are 1x1 convolutions with few
// rows and a small inner dimension (cin 16..960; im2col'd 3x3s up to 1152) on channel-major
// planes. Eigen packs both operands for every call and stores the raw product, and a second
// pass added bias / residual / activation. Here the planes are used in place: a micro-kernel of
// 8 output channels x 32 positions keeps 16 accumulators in registers, reads one 32-float row of
// `in` (two vector loads) and broadcasts 8 weights per step of the inner dimension, and applies
// the epilogue on the accumulators before the only store. The inner dimension goes in chunks of
// kChunk so the in-panel being reused by all output-channel blocks stays in L1.
#include "cpu_dispatch.hpp"

#include <algorithm>

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#include "gemm_avx512_common.hpp"

#include <immintrin.h>

namespace cv { namespace tstdepth { namespace kernels {

bool avx512KernelsBuilt()
{
    return true;
}

namespace {

using gemm::Epilogue;
using gemm::kRows;
using gemm::vectorsPerBlock;

constexpr int kChunk = 256;  // inner-dimension chunk: 256 x 32 floats of `in` = 32 KB (L1 is 48 KB)

// The right-hand operand: row k starts at base + k * stride.
struct StridedRows
{
    const float* base;
    size_t stride;
    const float* operator()(int k) const { return base + (size_t)k * stride; }
};

// C[0..MR) x [x0, x0 + min(n, 16 NV)) over inner indices [k0, k1) (vectors past n masked off).
// first: start from bias (or 0), else from what C holds; last: add residual, activate.
template <int MR, int NV>
inline void microKernel(const float* W, int ldw, const StridedRows& X, float* C, size_t ldc, int k0, int k1,
                        int x0, int n, bool first, bool last, const Epilogue& ep, int row0)
{
    // Every loop over MR / NV is unrolled so that the accumulators live in registers (with one
    // loop left rolled GCC keeps the array on the stack and stores it back on every k step).
    __m512 acc[MR][NV];
    __mmask16 lanes[NV];
#pragma GCC unroll 8
    for (int j = 0; j < NV; j++)
        lanes[j] = firstLanes(n - 16 * j);
#pragma GCC unroll 8
    for (int i = 0; i < MR; i++)
#pragma GCC unroll 8
        for (int j = 0; j < NV; j++)
            acc[i][j] = gemm::startValue(first, ep, row0 + i, C + (size_t)i * ldc + x0 + 16 * j, lanes[j]);
    const float* w = W + k0;
    for (int k = k0; k < k1; k++, w++)
    {
        const float* x = X(k) + x0;
        __m512 in[NV];
#pragma GCC unroll 8
        for (int j = 0; j < NV; j++)
            in[j] = _mm512_maskz_loadu_ps(lanes[j], x + 16 * j);
#pragma GCC unroll 8
        for (int i = 0; i < MR; i++)
        {
            const __m512 wi = _mm512_set1_ps(w[(size_t)i * ldw]);
#pragma GCC unroll 8
            for (int j = 0; j < NV; j++)
                acc[i][j] = _mm512_fmadd_ps(wi, in[j], acc[i][j]);
        }
    }
#pragma GCC unroll 8
    for (int i = 0; i < MR; i++)
#pragma GCC unroll 8
        for (int j = 0; j < NV; j++)
            gemm::storeResult(acc[i][j], last, ep, row0 + i, x0 + 16 * j, C + (size_t)i * ldc + x0 + 16 * j,
                              lanes[j]);
}

template <int MR>
inline void rowBlock(const float* W, int ldw, const StridedRows& X, float* C, size_t ldc, int k0, int k1,
                     int x0, int columns, bool first, bool last, const Epilogue& ep, int row0)
{
    constexpr int NV = vectorsPerBlock(MR);  // 2, 4 or 8: a tail of <= half of it takes NV / 2
    const int n = columns - x0;
    if (n > 16 * (NV / 2))
        microKernel<MR, NV>(W, ldw, X, C, ldc, k0, k1, x0, n, first, last, ep, row0);
    else
        microKernel<MR, NV / 2>(W, ldw, X, C, ldc, k0, k1, x0, n, first, last, ep, row0);
}

using RowBlockFn = void (*)(const float*, int, const StridedRows&, float*, size_t, int, int, int, int, bool,
                            bool, const Epilogue&, int);
const RowBlockFn kRowBlock[kRows + 1] = {nullptr,     rowBlock<1>, rowBlock<2>, rowBlock<3>, rowBlock<4>,
                                         rowBlock<5>, rowBlock<6>, rowBlock<7>, rowBlock<8>};

// out (cout x columns, row stride outStride) = epilogue(W (cout x K) * rows).
void gemmDriver(const float* W, const StridedRows& rows, float* out, size_t outStride, int cout, int K,
                int columns, const Epilogue& ep)
{
    // Column blocks as wide as the narrowest row block needs (all row blocks share the block's
    // in-panel, which stays in L1 across them).
    const int blockColumns = 16 * vectorsPerBlock(cout);
    for (int c0 = 0; c0 < columns; c0 += blockColumns)
    {
        const int c1 = std::min(columns, c0 + blockColumns);
        for (int k0 = 0; k0 < K; k0 += kChunk)
        {
            const int k1 = std::min(K, k0 + kChunk);
            const bool first = k0 == 0, last = k1 == K;
            for (int r0 = 0; r0 < cout; r0 += kRows)
            {
                const int mr = std::min(kRows, cout - r0);
                // a row block narrower than the column block (cout % 8 < 4) steps through it
                const int step = 16 * vectorsPerBlock(mr);
                for (int x0 = c0; x0 < c1; x0 += step)
                    kRowBlock[mr](W + (size_t)r0 * K, K, rows, out + (size_t)r0 * outStride, outStride, k0,
                                  k1, x0, c1, first, last, ep, r0);
            }
        }
    }
}

}  // namespace

void gemmAvx512(const float* W, const float* in, size_t inStride, float* out, size_t outStride, int cout,
                int cin, int columns, const float* bias, const float* residual, size_t residualStride,
                Activation act)
{
    gemmDriver(W, StridedRows{in, inStride}, out, outStride, cout, cin, columns,
               Epilogue{bias, residual, residualStride, act});
}

}}}  // namespace cv::tstdepth::kernels

#else

#include <opencv2/core.hpp>

namespace cv { namespace tstdepth { namespace kernels {

bool avx512KernelsBuilt()
{
    return false;
}

void gemmAvx512(const float*, const float*, size_t, float*, size_t, int, int, int, const float*, const float*,
                size_t, Activation)
{
    CV_Error(Error::StsInternal, "gemmAvx512: this build has no AVX-512 kernels");
}

}}}  // namespace cv::tstdepth::kernels

#endif
