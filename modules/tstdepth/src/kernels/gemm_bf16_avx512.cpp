// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The BF16 form of pointwiseConvBlock's GEMM (precision PRECISION_BF16, layers.hpp): weights and
// the right-hand operand rounded to bfloat16, products and sums in float32 (vdpbf16ps), bias,
// residual and activation in float32. Compiled with -mavx512bf16 on top of gemm_avx512.cpp's
// flags, chosen at run time (useBf16Kernels, cpu_dispatch.cpp).
//
// Why: the GEMMs run at the FMA units' peak in float32 (perf/NOTES.md); vdpbf16ps does two
// multiply-adds per float32 lane, so the same throughput does twice the work (1.8-2x on the
// encoder's shapes from cin 64 up; the network 1.1-1.24x, NOTES change 20). Shape of the kernel: like gemm_avx512.cpp (8 output channels x
// 32 positions in 16 accumulators), except that the operand is first converted, per block of
// columns and chunk of the inner dimension, into a panel of bf16 pairs (rows 2p and 2p+1 of a
// column side by side, what vdpbf16ps multiplies with one 32-bit weight pair) that stays in L1
// while every output-channel block reads it.
#include "cpu_dispatch.hpp"

#include <algorithm>
#include <cstdint>

#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512BF16__)
#include "gemm_avx512_common.hpp"
#include "../runtime/runtime.hpp"

#include <immintrin.h>

namespace cv { namespace tstdepth { namespace kernels {

bool bf16KernelsBuilt()
{
    return true;
}

namespace {

using gemm::Epilogue;
using gemm::kRows;
using gemm::vectorsPerBlock;

constexpr int kPanelBytes = 32 << 10;  // a panel chunk fills ~2/3 of the 48 KB L1

// panel[(p - p0) * 32 * vectors + 32 * j + 2 * l + t] = bf16(in row 2p + t, column x0 + 16 j + l) for
// the pairs p of rows [k0, k1) (a missing odd row and columns past n are zeros).
void packPanel(const float* in, size_t inStride, int k0, int k1, int x0, int n, int vectors, uint16_t* panel)
{
    // the two rows' lanes interleaved: l0 r0 l1 r1 ... for lanes 0-7 (lo) and 8-15 (hi)
    const __m512i lo = _mm512_setr_epi32(0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23);
    const __m512i hi = _mm512_setr_epi32(8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31);
    for (int k = k0; k < k1; k += 2, panel += 32 * vectors)
    {
        const float* r0 = in + (size_t)k * inStride + x0;
        const float* r1 = r0 + inStride;
        const bool pair = k + 1 < k1;
        for (int j = 0; j < vectors; j++)
        {
            const __mmask16 m = firstLanes(n - 16 * j);
            const __m512 a = _mm512_maskz_loadu_ps(m, r0 + 16 * j);
            const __m512 b = pair ? _mm512_maskz_loadu_ps(m, r1 + 16 * j) : _mm512_setzero_ps();
            const __m512 i0 = _mm512_permutex2var_ps(a, lo, b), i1 = _mm512_permutex2var_ps(a, hi, b);
            // cvtne2ps_pbh(x, y): y's 16 values in the low half, x's in the high half
            _mm512_storeu_si512(panel + 32 * j, (__m512i)_mm512_cvtne2ps_pbh(i1, i0));
        }
    }
}

// C[0..MR) x [x0, x0 + min(n, 16 NV)) += Wp rows (pairs [p0, p1)) * panel columns [v0, v0 + NV)
// of a panel NVB vectors wide. first / last: as gemm_avx512.cpp's microKernel.
template <int MR, int NV>
inline void microKernel(const uint32_t* Wp, int ldp, const uint16_t* panel, int NVB, int v0, float* C,
                        size_t ldc, int p0, int p1, int x0, int n, bool first, bool last, const Epilogue& ep,
                        int row0)
{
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
    const uint16_t* b = panel + 32 * v0;
    for (int p = p0; p < p1; p++, b += 32 * NVB)
    {
        __m512bh in[NV];
#pragma GCC unroll 8
        for (int j = 0; j < NV; j++)
            in[j] = (__m512bh)_mm512_loadu_si512(b + 32 * j);
#pragma GCC unroll 8
        for (int i = 0; i < MR; i++)
        {
            const __m512bh wi = (__m512bh)_mm512_set1_epi32((int)Wp[(size_t)i * ldp + p]);
#pragma GCC unroll 8
            for (int j = 0; j < NV; j++)
                acc[i][j] = _mm512_dpbf16_ps(acc[i][j], wi, in[j]);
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
inline void rowBlock(const uint32_t* Wp, int ldp, const uint16_t* panel, int NVB, float* C, size_t ldc,
                     int p0, int p1, int c0, int x0, int columns, bool first, bool last, const Epilogue& ep,
                     int row0)
{
    constexpr int NV = vectorsPerBlock(MR);
    const int n = columns - x0, v0 = (x0 - c0) / 16;
    if (NV > NVB)
    {
        // A last block of 1-3 rows under a panel made for >= 4 (2 vectors wide): the panel's
        // width, not this block's wider one, which would read past the panel's pairs.
        if (n > 16)
            microKernel<MR, 2>(Wp, ldp, panel, NVB, v0, C, ldc, p0, p1, x0, n, first, last, ep, row0);
        else
            microKernel<MR, 1>(Wp, ldp, panel, NVB, v0, C, ldc, p0, p1, x0, n, first, last, ep, row0);
        return;
    }
    if (n > 16 * (NV / 2))
        microKernel<MR, NV>(Wp, ldp, panel, NVB, v0, C, ldc, p0, p1, x0, n, first, last, ep, row0);
    else
        microKernel<MR, NV / 2>(Wp, ldp, panel, NVB, v0, C, ldc, p0, p1, x0, n, first, last, ep, row0);
}

using RowBlockFn = void (*)(const uint32_t*, int, const uint16_t*, int, float*, size_t, int, int, int, int,
                            int, bool, bool, const Epilogue&, int);
const RowBlockFn kRowBlock[kRows + 1] = {nullptr,     rowBlock<1>, rowBlock<2>, rowBlock<3>, rowBlock<4>,
                                         rowBlock<5>, rowBlock<6>, rowBlock<7>, rowBlock<8>};

}  // namespace

void gemmBf16Avx512(const uint32_t* Wp, const float* in, size_t inStride, float* out, size_t outStride,
                    int cout, int cin, int columns, const float* bias, const float* residual,
                    size_t residualStride, Activation act)
{
    const Epilogue ep{bias, residual, residualStride, act};
    const int ldp = (cin + 1) / 2;
    const int vectors = vectorsPerBlock(cout), blockColumns = 16 * vectors;
    // inner-dimension chunk (even) whose panel fits kPanelBytes
    const int chunk = std::max(2, (kPanelBytes / (int)sizeof(uint16_t) / blockColumns) & ~1);
    uint16_t* panel = reinterpret_cast<uint16_t*>(
        runtime::threadScratch(runtime::ScratchSlot::GemmPanel,
                               (size_t)std::min(chunk, cin + 1) * blockColumns / 2 + 16));
    for (int c0 = 0; c0 < columns; c0 += blockColumns)
    {
        const int c1 = std::min(columns, c0 + blockColumns);
        for (int k0 = 0; k0 < cin; k0 += chunk)
        {
            const int k1 = std::min(cin, k0 + chunk);
            packPanel(in, inStride, k0, k1, c0, c1 - c0, vectors, panel);
            const bool first = k0 == 0, last = k1 == cin;
            const int p0 = k0 / 2, p1 = (k1 + 1) / 2;
            for (int r0 = 0; r0 < cout; r0 += kRows)
            {
                const int mr = std::min(kRows, cout - r0);
                const int step = 16 * std::min(vectors, vectorsPerBlock(mr));
                for (int x0 = c0; x0 < c1; x0 += step)
                    kRowBlock[mr](Wp + (size_t)r0 * ldp + p0, ldp, panel, vectors,
                                  out + (size_t)r0 * outStride, outStride, 0, p1 - p0, c0, x0, c1, first,
                                  last, ep, r0);
            }
        }
    }
}

}}}  // namespace cv::tstdepth::kernels

#else

#include <opencv2/core.hpp>

namespace cv { namespace tstdepth { namespace kernels {

bool bf16KernelsBuilt()
{
    return false;
}

void gemmBf16Avx512(const uint32_t*, const float*, size_t, float*, size_t, int, int, int, const float*,
                    const float*, size_t, Activation)
{
    CV_Error(Error::StsInternal, "gemmBf16Avx512: this build has no AVX512-BF16 kernels");
}

}}}  // namespace cv::tstdepth::kernels

#endif
