// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Winograd F(4x4, 3x3) for the 3x3 stride-1 convolutions of the decoder (the head's 64 -> 64 and
// the last fusion's convs: 43 % of TST's FLOPs, already at the FP32 FMA peak as im2col GEMMs).
// Compiled with AVX-512 like gemm_avx512.cpp, chosen at run time (winograd_conv.cpp); the
// universal-intrinsics version for other CPUs is winograd_conv_universal.simd.hpp.
//
// Layout. Tiles (4x4 outputs) are numbered in raster order and processed in blocks of
// consecutive tiles (winograd::blockTiles); a block may span several tile rows, so it is walked
// as segments (runs of tiles in one tile row) and each segment in groups of 16 tiles, one tile
// per vector lane.
// For channel c and a segment, the 6 input rows it reads are first combined vertically (B^T
// along y, on contiguous columns), then each row of that result is split by column phase
// (x mod 4) with permutes so that lane j holds tile j's six columns, and B^T is applied along
// x. The 36 transformed values of each tile go to V (36 x cin x block, point-major, each point's
// slice padded by kPointPad), so that every point is a plain GEMM M_p = U_p V_p on the
// micro-kernel. The inverse transform reads M_p for 16 tiles per vector, applies A^T both ways,
// adds the bias, activates, and interleaves the four columns of each tile back into output rows.
#include "winograd_conv.hpp"
#include "cpu_dispatch.hpp"
#include "winograd_tiles.hpp"

#include <opencv2/core.hpp>

#if defined(__AVX512F__) && defined(__AVX512DQ__) && defined(__AVX512VL__) && defined(__AVX512BW__)
#include "avx512_util.hpp"
#include "../runtime/runtime.hpp"

#include <opencv2/core/utility.hpp>
#include <immintrin.h>
#include <algorithm>

namespace cv { namespace tstdepth { namespace kernels {

namespace {

// Floats added to each point's slice of V and M. Unpadded, a slice is cin x block floats, 8 KB for
// 64 channels: the 36 stores of one tile's points (and the inverse transform's 36 loads) then fall
// in one L1 set and evict each other.
constexpr size_t kPointPad = 16;

inline __m512 set1(float v)
{
    return _mm512_set1_ps(v);
}

// B^T of F(4x4, 3x3) applied to six values d[0..5] (rows or columns of a 6x6 patch).
inline void transformIn(const __m512 d[6], __m512 t[6])
{
    const __m512 four = set1(4.f), five = set1(5.f), two = set1(2.f);
    t[0] = _mm512_fmadd_ps(four, d[0], _mm512_fnmadd_ps(five, d[2], d[4]));
    t[1] = _mm512_fnmadd_ps(four, _mm512_add_ps(d[1], d[2]), _mm512_add_ps(d[3], d[4]));
    t[2] = _mm512_fmadd_ps(four, _mm512_sub_ps(d[1], d[2]), _mm512_sub_ps(d[4], d[3]));
    t[3] = _mm512_fmadd_ps(two, _mm512_sub_ps(d[3], d[1]), _mm512_sub_ps(d[4], d[2]));
    t[4] = _mm512_fmadd_ps(two, _mm512_sub_ps(d[1], d[3]), _mm512_sub_ps(d[4], d[2]));
    t[5] = _mm512_fmadd_ps(four, d[1], _mm512_fnmadd_ps(five, d[3], d[5]));
}

// A^T of F(4x4, 3x3) applied to six values m[0..5]: four outputs.
inline void transformOut(const __m512 m[6], __m512 o[4])
{
    const __m512 a = _mm512_add_ps(m[1], m[2]), b = _mm512_sub_ps(m[1], m[2]);
    const __m512 c = _mm512_add_ps(m[3], m[4]), d = _mm512_sub_ps(m[3], m[4]);
    o[0] = _mm512_add_ps(_mm512_add_ps(m[0], a), c);
    o[1] = _mm512_fmadd_ps(set1(2.f), d, b);
    o[2] = _mm512_fmadd_ps(set1(4.f), c, a);
    o[3] = _mm512_add_ps(_mm512_fmadd_ps(set1(8.f), d, b), m[5]);
}

inline __m512i indices(const int (&v)[16])
{
    return _mm512_loadu_si512(v);
}

// p[k][j] = s[4j + k] for k < count (2 or 4), j < 16: the 64 floats at s split by phase.
template <int count>
inline void splitPhases(const float* s, __m512 p[count])
{
    static const int q01[16] = {0, 4, 8, 12, 16, 20, 24, 28, 1, 5, 9, 13, 17, 21, 25, 29};
    static const int q23[16] = {2, 6, 10, 14, 18, 22, 26, 30, 3, 7, 11, 15, 19, 23, 27, 31};
    static const int lo[16] = {0, 1, 2, 3, 4, 5, 6, 7, 16, 17, 18, 19, 20, 21, 22, 23};
    static const int hi[16] = {8, 9, 10, 11, 12, 13, 14, 15, 24, 25, 26, 27, 28, 29, 30, 31};
    const __m512 a0 = _mm512_loadu_ps(s), a1 = _mm512_loadu_ps(s + 16);
    const __m512 a2 = _mm512_loadu_ps(s + 32), a3 = _mm512_loadu_ps(s + 48);
    // phases 0 and 1 (or 2 and 3) of the first and of the second 32 floats, 8 + 8 per vector
    const __m512 f01 = _mm512_permutex2var_ps(a0, indices(q01), a1);
    const __m512 s01 = _mm512_permutex2var_ps(a2, indices(q01), a3);
    p[0] = _mm512_permutex2var_ps(f01, indices(lo), s01);
    p[1] = _mm512_permutex2var_ps(f01, indices(hi), s01);
    if constexpr (count == 4)
    {
        const __m512 f23 = _mm512_permutex2var_ps(a0, indices(q23), a1);
        const __m512 s23 = _mm512_permutex2var_ps(a2, indices(q23), a3);
        p[2] = _mm512_permutex2var_ps(f23, indices(lo), s23);
        p[3] = _mm512_permutex2var_ps(f23, indices(hi), s23);
    }
}

// The inverse of splitPhases<4>: d[4j + k] = y[k][j], 64 floats written under the 4 masks.
inline void mergePhases(const __m512 y[4], float* d, const __mmask16 m[4])
{
    static const int lo[16] = {0, 16, 1, 17, 2, 18, 3, 19, 4, 20, 5, 21, 6, 22, 7, 23};
    static const int hi[16] = {8, 24, 9, 25, 10, 26, 11, 27, 12, 28, 13, 29, 14, 30, 15, 31};
    static const int pairsLo[16] = {0, 1, 16, 17, 2, 3, 18, 19, 4, 5, 20, 21, 6, 7, 22, 23};
    static const int pairsHi[16] = {8, 9, 24, 25, 10, 11, 26, 27, 12, 13, 28, 29, 14, 15, 30, 31};
    const __m512 y01lo = _mm512_permutex2var_ps(y[0], indices(lo), y[1]);  // y0[j] y1[j], j < 8
    const __m512 y01hi = _mm512_permutex2var_ps(y[0], indices(hi), y[1]);
    const __m512 y23lo = _mm512_permutex2var_ps(y[2], indices(lo), y[3]);
    const __m512 y23hi = _mm512_permutex2var_ps(y[2], indices(hi), y[3]);
    _mm512_mask_storeu_ps(d, m[0], _mm512_permutex2var_ps(y01lo, indices(pairsLo), y23lo));
    _mm512_mask_storeu_ps(d + 16, m[1], _mm512_permutex2var_ps(y01lo, indices(pairsHi), y23lo));
    _mm512_mask_storeu_ps(d + 32, m[2], _mm512_permutex2var_ps(y01hi, indices(pairsLo), y23hi));
    _mm512_mask_storeu_ps(d + 48, m[3], _mm512_permutex2var_ps(y01hi, indices(pairsHi), y23hi));
}

using winograd::forEachSegment;
using winograd::Segment;

struct Geometry
{
    int height, width, tilesX;
    int rowStep;  // floats per row of the vertical-pass buffer
};

// The input rows one segment reads from plane `in`, requested into L1 ahead of use.
void prefetchSegment(const float* in, const Geometry& g, const Segment& s)
{
    const int x0 = std::max(0, 4 * s.tx0 - 1), x1 = std::min(g.width, 4 * (s.tx0 + s.count) + 1);
    for (int j = 0; j < 6; j++)
    {
        const int y = 4 * s.ty - 1 + j;
        if (y < 0 || y >= g.height)
            continue;
        const float* row = in + (size_t)y * g.width;
        for (int x = x0; x < x1; x += 16)
            _mm_prefetch((const char*)(row + x), _MM_HINT_T0);
        _mm_prefetch((const char*)(row + x1 - 1), _MM_HINT_T0);
    }
}

// V[p][c][local..] for the tiles of one segment and channel c (input plane `in`).
void transformInputSegment(const float* in, const Geometry& g, const Segment& s, float* rows, float* V,
                           size_t pointStride)
{
    // Vertical pass: rows[i][u] = sum_j B^T[i][j] in(4 ty - 1 + j, x0 + u), x0 = 4 tx0 - 1, for the
    // 4 count + 2 columns the segment reads (0 outside the image).
    const int x0 = 4 * s.tx0 - 1, columns = 4 * s.count + 2;
    const __m512 zero = _mm512_setzero_ps();
    for (int u = 0; u < columns; u += 16)
    {
        const int x = x0 + u;
        const __mmask16 m = lanesInside(x, g.width);
        __m512 d[6], t[6];
        for (int j = 0; j < 6; j++)
        {
            const int y = 4 * s.ty - 1 + j;
            // masked lanes are not read, so x + l = -1 at the left edge is never touched
            d[j] = (y >= 0 && y < g.height) ? _mm512_maskz_loadu_ps(m, in + (size_t)y * g.width + x) : zero;
        }
        transformIn(d, t);
        for (int i = 0; i < 6; i++)
            _mm512_storeu_ps(rows + i * g.rowStep + u, t[i]);
    }
    // Horizontal pass, 16 tiles per vector: tile j of the group reads columns 4 j .. 4 j + 5.
    for (int j0 = 0; j0 < s.count; j0 += 16)
    {
        const __mmask16 lanes = firstLanes(s.count - j0);
        float* dst = V + s.local + j0;
        for (int i = 0; i < 6; i++)
        {
            const float* r = rows + i * g.rowStep + 4 * j0;
            __m512 d[6], t[6];
            splitPhases<4>(r, d);
            splitPhases<2>(r + 4, d + 4);
            transformIn(d, t);
            for (int k = 0; k < 6; k++)
                _mm512_mask_storeu_ps(dst + (size_t)(i * 6 + k) * pointStride, lanes, t[k]);
        }
    }
}

// Output channel o of one segment from M[p][o][local..]: A^T m A + bias, activated, into `out`.
void transformOutputSegment(const float* M, size_t pointStride, const Geometry& g, const Segment& s,
                            float bias, Activation act, float* out)
{
    const __m512 b = set1(bias);
    for (int j0 = 0; j0 < s.count; j0 += 16)
    {
        const __mmask16 lanes = firstLanes(s.count - j0);
        const float* src = M + s.local + j0;
        __m512 z[6][4];  // z[i][q]: A^T along x of patch row i
        for (int i = 0; i < 6; i++)
        {
            __m512 m[6];
            for (int k = 0; k < 6; k++)
                m[k] = _mm512_maskz_loadu_ps(lanes, src + (size_t)(i * 6 + k) * pointStride);
            transformOut(m, z[i]);
        }
        __m512 y[4][4];  // y[r][q]: output row r, column q of each tile
        for (int q = 0; q < 4; q++)
        {
            const __m512 col[6] = {z[0][q], z[1][q], z[2][q], z[3][q], z[4][q], z[5][q]};
            __m512 o[4];
            transformOut(col, o);
            for (int r = 0; r < 4; r++)
                y[r][q] = activate(_mm512_add_ps(o[r], b), act);
        }
        // columns 4 (tx0 + j0) + [0, 64) of each output row, cut at the image's and the group's end
        const int x = 4 * (s.tx0 + j0);
        const int valid = std::min(g.width - x, 4 * (s.count - j0));
        const __mmask16 m[4] = {firstLanes(valid), firstLanes(valid - 16), firstLanes(valid - 32),
                                firstLanes(valid - 48)};
        for (int r = 0; r < 4; r++)
        {
            const int yy = 4 * s.ty + r;
            if (yy < g.height)
                mergePhases(y[r], out + (size_t)yy * g.width + x, m);
        }
    }
}

}  // namespace

void convWinograd3x3Avx512(const float* const* planes, int cin, int height, int width, const float* U,
                           const float* bias, int cout, float* out, Activation act)
{
    CV_Assert(cin > 0 && cout > 0 && height > 0 && width > 0);
    const int tilesX = (width + 3) / 4, tilesY = (height + 3) / 4, tiles = tilesX * tilesY;
    const bool worthThreads = winograd::worthThreads(cin, cout, tiles, getNumThreads());
    const int block = winograd::blockTiles(tiles, worthThreads ? getNumThreads() : 1);
    const int blocks = (tiles + block - 1) / block;
    // room for the segment's 4 * block + 2 columns plus the 64-float reads of the last group
    const Geometry g{height, width, tilesX, 4 * block + 80};
    const size_t outPlane = (size_t)height * width;
    const size_t vPoint = (size_t)cin * block + kPointPad, mPoint = (size_t)cout * block + kPointPad;
    const size_t vFloats = kWinogradPoints * vPoint, mFloats = kWinogradPoints * mPoint;
    auto run = [&](const Range& r) {
        float* V = runtime::threadScratch(runtime::ScratchSlot::WinogradTiles,
                                          vFloats + mFloats + 6 * (size_t)g.rowStep);
        float* M = V + vFloats;
        float* rows = M + mFloats;
        for (int bIdx = r.start; bIdx < r.end; bIdx++)
        {
            const int t0 = bIdx * block, t1 = std::min(tiles, t0 + block), n = t1 - t0;
            forEachSegment(t0, t1, tilesX, [&](const Segment& s) {
                // The planes are far apart and each segment reads only a few rows of each: the
                // loads missed cache (perf: a third of the kernel's time was the input transform,
                // mostly waiting on them), so the rows of the channel after next are requested
                // while this one is transformed.
                for (int c = 0; c < cin; c++)
                {
                    if (c + 2 < cin)
                        prefetchSegment(planes[c + 2], g, s);
                    transformInputSegment(planes[c], g, s, rows, V + (size_t)c * block, vPoint);
                }
            });
            for (int p = 0; p < kWinogradPoints; p++)
                gemmAvx512(U + (size_t)p * cout * cin, V + p * vPoint, block, M + p * mPoint, block, cout,
                           cin, n, nullptr, nullptr, 0, Activation::None);
            forEachSegment(t0, t1, tilesX, [&](const Segment& s) {
                for (int o = 0; o < cout; o++)
                    transformOutputSegment(M + (size_t)o * block, mPoint, g, s, bias ? bias[o] : 0.f, act,
                                           out + o * outPlane);
            });
        }
    };
    if (!worthThreads || blocks < 2)
        run(Range(0, blocks));
    else
        runtime::parallelFor(Range(0, blocks), run, blocks);
}

}}}  // namespace cv::tstdepth::kernels

#else

namespace cv { namespace tstdepth { namespace kernels {

void convWinograd3x3Avx512(const float* const*, int, int, int, const float*, const float*, int, float*,
                           Activation)
{
    CV_Error(Error::StsInternal, "convWinograd3x3Avx512: this build has no AVX-512 kernels");
}

}}}  // namespace cv::tstdepth::kernels

#endif
