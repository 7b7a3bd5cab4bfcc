// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// gemmInt8Vnni (int8.hpp): the int8 GEMM on AVX512-VNNI. Compiled with -mavx512vnni on top of
// gemm_avx512.cpp's flags, chosen at run time (useVnniKernels).
//
// Shape: like the float32 micro-kernel, a block of output rows x vectors of 16 positions keeps its
// int32 sums in registers over the whole inner dimension; per group of 4 inner indices it loads
// each vector of the operand once (16 positions x 4 codes, 64 bytes, as packActivationsU8 lays
// them out) and, per row, broadcasts the row's 4 weights as one int32 for vpdpbusd. The epilogue
// removes the operand's +128 offset (128 x the row's weight sum), scales by both scales, adds the
// bias and activates, in float32.
#include "int8.hpp"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cstring>
#include <limits>

#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VNNI__)
#include "avx512_util.hpp"

#include <immintrin.h>

namespace cv { namespace tstdepth { namespace kernels {

bool vnniKernelsBuilt()
{
    return true;
}

namespace {

constexpr int kRows = 4;  // output rows per block: 4 x 4 vectors = 16 accumulators of 32 registers
constexpr int kVectors = 4;

inline int32_t fourWeights(const int8_t* q)
{
    int32_t v;
    std::memcpy(&v, q, sizeof(v));
    return v;
}

// Rows [o0, o0 + MR) of W x columns [n0, n0 + 16 kVectors) (cut at `columns`); bias, residual and
// out from row i0 = o0 - row0 on.
template <int MR>
void block(const Int8Weights& W, int o0, int i0, const uint8_t* X, int columns, int n0, float xScale,
           const float* bias, const float* residual, size_t residualStride, float* out, size_t ldo,
           Activation act)
{
    __mmask16 lanes[kVectors];
    for (int j = 0; j < kVectors; j++)
        lanes[j] = firstLanes(columns - n0 - 16 * j);
    __m512i acc[MR][kVectors];
#pragma GCC unroll 4
    for (int i = 0; i < MR; i++)
#pragma GCC unroll 4
        for (int j = 0; j < kVectors; j++)
            acc[i][j] = _mm512_setzero_si512();
    const int groups = W.K4 / 4;
    const int8_t* q = W.q.data() + (size_t)o0 * W.K4;
    for (int g = 0; g < groups; g++)
    {
        const uint8_t* x = X + ((size_t)g * columns + n0) * 4;
        __m512i in[kVectors];
#pragma GCC unroll 4
        for (int j = 0; j < kVectors; j++)
            in[j] = _mm512_maskz_loadu_epi32(lanes[j], x + 64 * j);
#pragma GCC unroll 4
        for (int i = 0; i < MR; i++)
        {
            const __m512i w = _mm512_set1_epi32(fourWeights(q + (size_t)i * W.K4 + 4 * g));
#pragma GCC unroll 4
            for (int j = 0; j < kVectors; j++)
                acc[i][j] = _mm512_dpbusd_epi32(acc[i][j], in[j], w);
        }
    }
#pragma GCC unroll 4
    for (int i = 0; i < MR; i++)
    {
        const int o = o0 + i;
        const __m512i offset = _mm512_set1_epi32(128 * W.rowSum[o]);
        const __m512 scale = _mm512_set1_ps(W.scale[o] * xScale),
                     b = _mm512_set1_ps(bias ? bias[i0 + i] : 0.f);
        const float* r = residual ? residual + (size_t)(i0 + i) * residualStride + n0 : nullptr;
#pragma GCC unroll 4
        for (int j = 0; j < kVectors; j++)
        {
            // (the maskz form: the plain one reads an undefined register that GCC 12 warns of)
            const __m512 v = _mm512_maskz_cvtepi32_ps(0xffff, _mm512_sub_epi32(acc[i][j], offset));
            __m512 y = _mm512_fmadd_ps(v, scale, b);
            if (r)
                y = _mm512_add_ps(y, _mm512_maskz_loadu_ps(lanes[j], r + 16 * j));
            _mm512_mask_storeu_ps(out + (size_t)(i0 + i) * ldo + n0 + 16 * j, lanes[j], activate(y, act));
        }
    }
}

using BlockFn = void (*)(const Int8Weights&, int, int, const uint8_t*, int, int, float, const float*,
                         const float*, size_t, float*, size_t, Activation);
const BlockFn kBlock[kRows + 1] = {nullptr, block<1>, block<2>, block<3>, block<4>};

}  // namespace

namespace {

// 16 codes of one row: clamp to +-127 in float (infinities and values past int32 would convert to
// INT_MIN), round to nearest even (the default MXCSR mode, as std::nearbyint) and add 128. max_ps
// returns its second operand for a NaN: -127, as in quantizeActivationU8.
inline __m512i codes16(const float* x, __mmask16 lanes, __m512 invScale)
{
    const __m512 v = _mm512_mul_ps(_mm512_maskz_loadu_ps(lanes, x), invScale);
    const __m512 c = _mm512_min_ps(_mm512_max_ps(v, _mm512_set1_ps(-127.f)), _mm512_set1_ps(127.f));
    return _mm512_add_epi32(_mm512_cvtps_epi32(c), _mm512_set1_epi32(128));
}

}  // namespace

void packActivationsU8Vnni(const float* X, size_t ldx, int K, int columns, float scale, uint8_t* packed)
{
    const __m512 invScale = _mm512_set1_ps(1.f / scale);
    const __m512i zeroCode = _mm512_set1_epi32(128);
    const int groups = (K + 3) / 4;
    for (int g = 0; g < groups; g++)
    {
        // Four rows' codes of a column become one int32 lane: row t in byte t (little-endian).
        const float* rows[4];
        for (int t = 0; t < 4; t++)
            rows[t] = 4 * g + t < K ? X + (size_t)(4 * g + t) * ldx : nullptr;
        uint8_t* d = packed + (size_t)g * columns * 4;
        for (int n = 0; n < columns; n += 16)
        {
            const __mmask16 lanes = firstLanes(columns - n);
            __m512i word = _mm512_setzero_si512();
            for (int t = 0; t < 4; t++)
            {
                const __m512i c = rows[t] ? codes16(rows[t] + n, lanes, invScale) : zeroCode;
                word = _mm512_or_si512(word, _mm512_slli_epi32(c, 8 * t));
            }
            _mm512_mask_storeu_epi32(d + (size_t)n * 4, lanes, word);
        }
    }
}

void gemmInt8Vnni(const Int8Weights& W, int row0, int rows, const uint8_t* packedX, int columns, float xScale,
                  const float* bias, const float* residual, size_t residualStride, float* out, size_t ldo,
                  Activation act)
{
    CV_Assert(W.K4 % 4 == 0 && row0 >= 0 && rows > 0 && row0 + rows <= W.rows && packedX && out &&
              columns > 0 && xScale > 0.f);
    for (int n0 = 0; n0 < columns; n0 += 16 * kVectors)
        for (int i0 = 0; i0 < rows; i0 += kRows)
            kBlock[std::min(kRows, rows - i0)](W, row0 + i0, i0, packedX, columns, n0, xScale, bias, residual,
                                               residualStride, out, ldo, act);
}

float maxAbsVnni(const float* X, size_t ldx, int K, int columns)
{
    // With the sign bit cleared, the bit patterns of floats order as integers do, and every NaN
    // (exponent all ones, mantissa non-zero) lies above +Inf: one integer max finds the largest
    // magnitude and any NaN at once. Four accumulators: a single max chain runs at the
    // instruction's latency, not at the loads' rate.
    // (_mm512_mask_max_epi32 with all lanes set and a scalar reduction: GCC 12 warns of the
    // undefined pass-through operand inside _mm512_max_epi32 and _mm512_reduce_max_epi32.)
    const __m512i magnitude = _mm512_set1_epi32(0x7fffffff);
    const __mmask16 all = 0xffff;
    auto maxAbs = [&](__m512i m, __m512i v) {
        return _mm512_mask_max_epi32(m, all, m, _mm512_and_si512(v, magnitude));
    };
    __m512i m0 = _mm512_setzero_si512(), m1 = m0, m2 = m0, m3 = m0;
    for (int k = 0; k < K; k++)
    {
        const int32_t* x = reinterpret_cast<const int32_t*>(X + (size_t)k * ldx);
        int n = 0;
        for (; n + 64 <= columns; n += 64)
        {
            m0 = maxAbs(m0, _mm512_loadu_si512(x + n));
            m1 = maxAbs(m1, _mm512_loadu_si512(x + n + 16));
            m2 = maxAbs(m2, _mm512_loadu_si512(x + n + 32));
            m3 = maxAbs(m3, _mm512_loadu_si512(x + n + 48));
        }
        for (; n < columns; n += 16)
            m0 = maxAbs(m0, _mm512_maskz_loadu_epi32(firstLanes(columns - n), x + n));
    }
    int32_t lanes[64];
    _mm512_storeu_si512(lanes, m0);
    _mm512_storeu_si512(lanes + 16, m1);
    _mm512_storeu_si512(lanes + 32, m2);
    _mm512_storeu_si512(lanes + 48, m3);
    const int32_t bits = *std::max_element(lanes, lanes + 64);
    if (bits > 0x7f800000)
        return std::numeric_limits<float>::quiet_NaN();
    float v;
    std::memcpy(&v, &bits, sizeof(v));
    return v;
}

}}}  // namespace cv::tstdepth::kernels

#else

namespace cv { namespace tstdepth { namespace kernels {

bool vnniKernelsBuilt()
{
    return false;
}

void packActivationsU8Vnni(const float*, size_t, int, int, float, uint8_t*)
{
    CV_Error(Error::StsNotImplemented, "packActivationsU8Vnni: this build has no AVX512-VNNI kernels");
}

float maxAbsVnni(const float*, size_t, int, int)
{
    CV_Error(Error::StsNotImplemented, "maxAbsVnni: this build has no AVX512-VNNI kernels");
}

void gemmInt8Vnni(const Int8Weights&, int, int, const uint8_t*, int, float, const float*, const float*,
                  size_t, float*, size_t, Activation)
{
    CV_Error(Error::StsNotImplemented, "gemmInt8Vnni: this build has no AVX512-VNNI kernels (the compiler "
                                       "lacks -mavx512vnni, or TSTDEPTH_CPU_BASELINE=NONE)");
}

}}}  // namespace cv::tstdepth::kernels

#endif
