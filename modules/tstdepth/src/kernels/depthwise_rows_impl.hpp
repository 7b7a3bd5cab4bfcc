// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The body of depthwiseConvRows (depthwise_conv.hpp) for one SIMD width. Included, inside an
// anonymous namespace, by depthwise_conv.cpp (8 floats, AVX2 build) and depthwise_conv_avx512.cpp
// (16 and 8 floats, built with -mavx512f): internal linkage keeps the instantiations apart, so the
// linker cannot hand the AVX-512 code to a CPU without it. The includer defines
// TSTDEPTH_DW_FLOATS (8 or 16) and includes <immintrin.h> first where the ISA has it, and
// OpenCV's intrin.hpp (the 8-float stride-2 split uses universal intrinsics without AVX2).
//
// Why it is shaped like this (perf/NOTES.md): a depthwise output costs k*k FMAs on data
// already in cache, so the limits are the FMA latency chain and the loads. Each block of outputs
// works on blocks of 4 output rows x 2 vectors (each input vector loaded once for all the rows it
// reaches; 8 independent accumulators), the kernel size and stride are template parameters so
// every tap loop unrolls, and the stride-2 column split runs on vector shuffles instead of a
// scalar gather.

#if TSTDEPTH_DW_FLOATS == 16
typedef float VF __attribute__((vector_size(64)));

// 2V consecutive floats -> their V even and V odd ones
inline void deinterleave(const float* s, float* even, float* odd)
{
    const __m512 a = _mm512_loadu_ps(s), b = _mm512_loadu_ps(s + 16);
    const __m512i evenIdx = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    const __m512i oddIdx = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
    _mm512_storeu_ps(even, _mm512_permutex2var_ps(a, evenIdx, b));
    _mm512_storeu_ps(odd, _mm512_permutex2var_ps(a, oddIdx, b));
}
#elif TSTDEPTH_DW_FLOATS == 8
// GCC/Clang vector extension: AVX with the AVX2 baseline, 2 x SSE without
typedef float VF __attribute__((vector_size(32)));

inline void deinterleave(const float* s, float* even, float* odd)
{
#ifdef __AVX2__
    const __m256 a = _mm256_loadu_ps(s), b = _mm256_loadu_ps(s + 8);
    // per 128-bit lane: a0 a2 b0 b2 | a4 a6 b4 b6, then the 64-bit pairs reordered
    const __m256 e = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0));
    const __m256 o = _mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1));
    _mm256_storeu_ps(even,
                     _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(e), _MM_SHUFFLE(3, 1, 2, 0))));
    _mm256_storeu_ps(odd,
                     _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(o), _MM_SHUFFLE(3, 1, 2, 0))));
#elif CV_SIMD128
    // SSE2 or NEON (universal intrinsics: vld2q on ARM), two 4-float halves
    for (int h = 0; h < 8; h += 4)
    {
        v_float32x4 e, o;
        v_load_deinterleave(s + 2 * h, e, o);
        v_store(even + h, e);
        v_store(odd + h, o);
    }
#else
    for (int i = 0; i < 8; i++)
    {
        even[i] = s[2 * i];
        odd[i] = s[2 * i + 1];
    }
#endif
}
#else
#error "define TSTDEPTH_DW_FLOATS (8 or 16) before including depthwise_rows_impl.hpp"
#endif

constexpr int V = (int)(sizeof(VF) / sizeof(float));

inline VF loadV(const float* p)
{
    VF v;
    std::memcpy(&v, p, sizeof(v));
    return v;
}
inline void storeV(float* p, VF v)
{
    std::memcpy(p, &v, sizeof(v));
}
inline VF splat(float x)
{
    return VF{} + x;
}

inline VF activate(VF v, Activation act)
{
    if (act == Activation::None)
        return v;
    const VF zero = VF{};
    v = v > zero ? v : zero;
    if (act == Activation::ReLU6)
    {
        const VF six = splat(6.f);
        v = v < six ? v : six;
    }
    return v;
}

// Outputs [x0, x0 + NV * V) of R consecutive output rows (row j at d + j * outW) from the padded
// rows starting at `base` ((R - 1) * S + K rows of `step` floats; stride 2: even columns in the
// first `half` floats, odd ones after). Each input vector is loaded once and used by every output
// row it reaches: R = 4 output rows of k = 5 load 8 x 5 vectors for 100 FMAs, where row by row it
// would be 100 loads, and loads (most of them unaligned, crossing cache lines) were the limit.
// R = 1 keeps one accumulator per kernel row instead, so the FMAs still form k independent chains.
template <int K, int S, int R, int NV>
inline void depthwiseBlock(const float* base, int step, int half, const float* w, float b, float* d, int outW,
                           int x0, Activation act)
{
    constexpr int A = R == 1 ? K : R;  // accumulator sets: kernel rows (R = 1) or output rows
    VF acc[A][NV];
    for (int a = 0; a < A; a++)
        for (int j = 0; j < NV; j++)
            acc[a][j] = (R > 1 || a == 0) ? splat(b) : VF{};
#pragma GCC unroll 16
    for (int ri = 0; ri < (R - 1) * S + K; ri++)
    {
        const float* pr = base + (size_t)ri * step;
#pragma GCC unroll 8
        for (int kx = 0; kx < K; kx++)
        {
            // stride 1: padded column x + kx; stride 2: padded column 2x + kx
            const float* q = (S == 1 ? pr + kx : pr + (kx & 1) * half + (kx >> 1)) + x0;
            VF in[NV];
            for (int j = 0; j < NV; j++)
                in[j] = loadV(q + j * V);
#pragma GCC unroll 8
            for (int r = 0; r < R; r++)
            {
                const int ky = ri - r * S;  // the kernel row that joins input row ri to output row r
                if (ky < 0 || ky >= K)
                    continue;
                const VF wv = splat(w[ky * K + kx]);
                VF* sum = acc[R == 1 ? ky : r];
                for (int j = 0; j < NV; j++)
                    sum[j] += wv * in[j];
            }
        }
    }
    for (int r = 0; r < R; r++)
        for (int j = 0; j < NV; j++)
        {
            VF s = acc[r][j];
            if (R == 1)
                for (int a = 1; a < A; a++)
                    s += acc[a][j];
            storeV(d + (size_t)r * outW + x0 + j * V, activate(s, act));
        }
}

// Outputs [x0, outW) of one row one at a time (rows narrower than a vector; kernel sizes without
// a vector instantiation).
inline void depthwiseScalar(const float* base, int step, int half, const float* w, float b, float* d, int k,
                            int stride, int x0, int outW, Activation act)
{
    for (int x = x0; x < outW; x++)
    {
        float s = b;
        for (int ky = 0; ky < k; ky++)
        {
            const float* pr = base + (size_t)ky * step;
            for (int kx = 0; kx < k; kx++)
                s += w[ky * k + kx] * (stride == 1 ? pr[x + kx] : pr[(kx & 1) * half + (kx >> 1) + x]);
        }
        if (act != Activation::None)
            s = std::max(s, 0.f);
        if (act == Activation::ReLU6)
            s = std::min(s, 6.f);
        d[x] = s;
    }
}

// R whole output rows (outW >= V): blocks of 2 vectors, then 1, then the last vector moved back
// to end at outW (it recomputes a few outputs instead of a scalar remainder).
template <int K, int S, int R>
inline void depthwiseRows(const float* base, int step, int half, const float* w, float b, float* d, int outW,
                          Activation act)
{
    int x0 = 0;
    for (; x0 + 2 * V <= outW; x0 += 2 * V)
        depthwiseBlock<K, S, R, 2>(base, step, half, w, b, d, outW, x0, act);
    for (; x0 + V <= outW; x0 += V)
        depthwiseBlock<K, S, R, 1>(base, step, half, w, b, d, outW, x0, act);
    if (x0 < outW)
        depthwiseBlock<K, S, R, 1>(base, step, half, w, b, d, outW, outW - V, act);
}

// Padded row of one channel. Stride 1: k/2 zeros, the row, k/2 zeros. Stride 2: the padded row
// split into even columns (d[0, half)) and odd columns (d[half, 2 half)).
inline void padRow(const float* row, int width, int p, int stride, int step, float* d)
{
    const int wp = width + 2 * p;
    if (stride == 1)
    {
        std::fill(d, d + p, 0.f);
        std::memcpy(d + p, row, sizeof(float) * width);
        std::fill(d + p + width, d + wp, 0.f);
        return;
    }
    const int half = step / 2;
    // padded column j = row[j - p]; even j = 2i -> d[i], odd j = 2i + 1 -> d[half + i].
    // Columns j < 2p and j >= wp - 2p - 1 touch the padding: done one by one; in between, 2V
    // consecutive row values split into V even and V odd columns per step.
    float* even = d;
    float* odd = d + half;
    auto column = [&](int j) { return (j < p || j >= p + width) ? 0.f : row[j - p]; };
    int i = 0;
    const int iHead = p;  // first i whose 2i - p >= 0 and 2i + 1 - p >= 0
    for (; i < std::min(iHead, half); i++)
    {
        even[i] = column(2 * i);
        odd[i] = column(2 * i + 1);
    }
    // vector steps while 2i + 1 - p + 2V - 1 < width, i.e. all 2V values inside the row
    for (; i + V <= half && 2 * i - p + 2 * V <= width; i += V)
        deinterleave(row + 2 * i - p, even + i, odd + i);
    for (; i < half; i++)
    {
        even[i] = column(2 * i);
        odd[i] = column(2 * i + 1);
    }
}

// The padded rows [firstRow, firstRow + rows) of one channel (image row y at
// src + (y - srcRow0) * width), zero rows outside [0, height).
inline void padRows(const float* src, int srcRow0, int height, int width, int p, int stride, int step,
                    int firstRow, int rows, float* padded)
{
    for (int r = 0; r < rows; r++)
    {
        float* d = padded + (size_t)r * step;
        const int y = firstRow + r;
        if (y < 0 || y >= height)
            std::fill(d, d + step, 0.f);
        else
            padRow(src + (ptrdiff_t)(y - srcRow0) * width, width, p, stride, step, d);
    }
}

// K = S = 0: a kernel size without a vector instantiation (TST has 3 and 5 only), k and stride at
// run time, one output at a time.
template <int K, int S>
void depthwiseRowsT(const float* src, size_t srcChannelStride, int srcRow0, int height, int width,
                    const float* W, const float* bias, int k, int stride, int channels, int y0, int y1,
                    float* dst, size_t dstChannelStride, Activation act, float* padded, int step)
{
    constexpr bool generic = K == 0;
    if constexpr (!generic)
    {
        k = K;
        stride = S;
    }
    const int p = k / 2, outW = convOutputExtent(width, k, stride);
    const int rows = (y1 - y0 - 1) * stride + k, firstRow = y0 * stride - p;
    const int half = step / 2;
    for (int c = 0; c < channels; c++)
    {
        padRows(src + c * srcChannelStride, srcRow0, height, width, p, stride, step, firstRow, rows, padded);
        const float* w = W + (size_t)c * k * k;
        const float b = bias ? bias[c] : 0.f;
        float* out = dst + c * dstChannelStride;
        auto base = [&](int y) { return padded + (size_t)(y - y0) * stride * step; };
        auto row = [&](int y) { return out + (size_t)(y - y0) * outW; };
        int y = y0;
        if (generic || outW < V)
            for (; y < y1; y++)
                depthwiseScalar(base(y), step, half, w, b, row(y), k, stride, 0, outW, act);
        if constexpr (!generic)
        {
            for (; y + 4 <= y1; y += 4)
                depthwiseRows<K, S, 4>(base(y), step, half, w, b, row(y), outW, act);
            for (; y + 2 <= y1; y += 2)
                depthwiseRows<K, S, 2>(base(y), step, half, w, b, row(y), outW, act);
            for (; y < y1; y++)
                depthwiseRows<K, S, 1>(base(y), step, half, w, b, row(y), outW, act);
        }
    }
}

inline void depthwiseRowsDispatch(const float* src, size_t srcChannelStride, int srcRow0, int height,
                                  int width, const float* W, const float* bias, int k, int stride,
                                  int channels, int y0, int y1, float* dst, size_t dstChannelStride,
                                  Activation act, float* padded, int step)
{
#define TSTDEPTH_DW_CASE(K, S)                                                                               \
    if (k == K && stride == S)                                                                               \
        return depthwiseRowsT<K, S>(src, srcChannelStride, srcRow0, height, width, W, bias, k, stride,       \
                                    channels, y0, y1, dst, dstChannelStride, act, padded, step);
    TSTDEPTH_DW_CASE(3, 1)
    TSTDEPTH_DW_CASE(3, 2)
    TSTDEPTH_DW_CASE(5, 1)
    TSTDEPTH_DW_CASE(5, 2)
#undef TSTDEPTH_DW_CASE
    depthwiseRowsT<0, 0>(src, srcChannelStride, srcRow0, height, width, W, bias, k, stride, channels, y0, y1,
                         dst, dstChannelStride, act, padded, step);
}
