// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Winograd F(4x4, 3x3) in OpenCV's universal intrinsics, for CPUs without the AVX-512 kernels
// (AVX2, SSE2, NEON as built: universal_intrinsics.hpp). The same algorithm and layout as
// winograd_conv_avx512.cpp, whose header explains them; what differs is how vectors meet the
// edges and the tile phases, since universal intrinsics have neither lane masks nor two-source
// permutes:
// - a tile row's columns are split by phase (x mod 4, one tile per lane) with
//   v_load_deinterleave, and the output tiles' four columns merged back with v_store_interleave;
// - loads that straddle the image's edge go through loadInside (zeros outside), and the last
//   vector of a segment is stored in part through storeFirst;
// - the 36 point GEMMs run on gemmUniversal, the build of the same instruction set.
// One build per instruction set (kernel_dispatch.hpp).
#include "universal_intrinsics.hpp"
#include "universal_util.hpp"
#include "winograd_conv.hpp"
#include "winograd_tiles.hpp"
#include "kernel_dispatch.hpp"
#include "../runtime/runtime.hpp"

#include <opencv2/core/utility.hpp>
#include <algorithm>

namespace cv { namespace tstdepth { namespace kernels {
CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN

void convWinograd3x3Universal(const float* const* planes, int cin, int height, int width, const float* U,
                              const float* bias, int cout, float* out, Activation act);

// (gemm_universal.simd.hpp, built for the same instruction set)
void gemmUniversal(const float* W, const float* in, size_t inStride, float* out, size_t outStride, int cout,
                   int cin, int columns, const float* bias, const float* residual, size_t residualStride,
                   Activation act);

#ifndef CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY
#if CV_SIMD

namespace {

constexpr int L = kUniversalLanes;
constexpr size_t kPointPad = 16;  // floats after each point's slice (L1 sets; >= one vector)
constexpr int kRowStep = 4 * winograd::kMaxBlockTiles + 2 * L;  // floats per row of the vertical-pass buffer

// B^T of F(4x4, 3x3) applied to six values d[0..5] (rows or columns of a 6x6 patch).
inline void transformIn(const v_float32 d[6], v_float32 t[6])
{
    const v_float32 four = vx_setall_f32(4.f), minusFour = vx_setall_f32(-4.f);
    const v_float32 minusFive = vx_setall_f32(-5.f), two = vx_setall_f32(2.f);
    t[0] = v_fma(four, d[0], v_fma(minusFive, d[2], d[4]));
    t[1] = v_fma(minusFour, d[1] + d[2], d[3] + d[4]);
    t[2] = v_fma(four, d[1] - d[2], d[4] - d[3]);
    t[3] = v_fma(two, d[3] - d[1], d[4] - d[2]);
    t[4] = v_fma(two, d[1] - d[3], d[4] - d[2]);
    t[5] = v_fma(four, d[1], v_fma(minusFive, d[3], d[5]));
}

// A^T of F(4x4, 3x3) applied to six values m[0..5]: four outputs.
inline void transformOut(const v_float32 m[6], v_float32 o[4])
{
    const v_float32 a = m[1] + m[2], b = m[1] - m[2], c = m[3] + m[4], d = m[3] - m[4];
    o[0] = m[0] + a + c;
    o[1] = v_fma(vx_setall_f32(2.f), d, b);
    o[2] = v_fma(vx_setall_f32(4.f), c, a);
    o[3] = v_fma(vx_setall_f32(8.f), d, b) + m[5];
}

using winograd::forEachSegment;
using winograd::Segment;

// V[p][local..] for the tiles of one segment of plane `in` (V already at the channel's slice).
void transformInputSegment(const float* in, int height, int width, const Segment& s, float* rows, float* V,
                           size_t pointStride)
{
    // Vertical pass: rows[i][u] = sum_j B^T[i][j] in(4 ty - 1 + j, x0 + u), x0 = 4 tx0 - 1 (0
    // outside the image), over every column the horizontal pass's vectors read: 4 L columns per
    // group of L tiles and the 4 after the last group.
    const int x0 = 4 * s.tx0 - 1, groups = (s.count + L - 1) / L, columns = 4 * groups * L + L;
    for (int u = 0; u < columns; u += L)
    {
        v_float32 d[6], t[6];
        for (int j = 0; j < 6; j++)
        {
            const int y = 4 * s.ty - 1 + j;
            d[j] =
                (y >= 0 && y < height) ? loadInside(in + (size_t)y * width, x0 + u, width) : vx_setzero_f32();
        }
        transformIn(d, t);
        for (int i = 0; i < 6; i++)
            v_store(rows + i * kRowStep + u, t[i]);
    }
    // Horizontal pass, L tiles per vector: tile j of the group reads columns 4 j .. 4 j + 5, that is
    // phases 0-3 from column 4 j and phases 0-1 from column 4 j + 4.
    for (int j0 = 0; j0 < s.count; j0 += L)
    {
        const int n = s.count - j0;
        float* dst = V + s.local + j0;
        for (int i = 0; i < 6; i++)
        {
            const float* r = rows + i * kRowStep + 4 * j0;
            v_float32 d[6], t[6], unused0, unused1;
            v_load_deinterleave(r, d[0], d[1], d[2], d[3]);
            v_load_deinterleave(r + 4, d[4], d[5], unused0, unused1);
            transformIn(d, t);
            for (int k = 0; k < 6; k++)
                storeFirst(dst + (size_t)(i * 6 + k) * pointStride, t[k], n);
        }
    }
}

// Output channel o of one segment from M[p][local..] (M at the channel's slice): A^T m A + bias,
// activated, into plane `out`.
void transformOutputSegment(const float* M, size_t pointStride, int height, int width, const Segment& s,
                            float bias, Activation act, float* out)
{
    const v_float32 b = vx_setall_f32(bias);
    for (int j0 = 0; j0 < s.count; j0 += L)
    {
        // (a last partial group reads past the segment into the slice's next floats or its pad:
        // those lanes are never stored)
        const float* src = M + s.local + j0;
        v_float32 z[6][4];  // z[i][q]: A^T along x of patch row i
        for (int i = 0; i < 6; i++)
        {
            v_float32 m[6];
            for (int k = 0; k < 6; k++)
                m[k] = vx_load(src + (size_t)(i * 6 + k) * pointStride);
            transformOut(m, z[i]);
        }
        v_float32 y[4][4];  // y[r][q]: output row r, column q of each tile
        for (int q = 0; q < 4; q++)
        {
            const v_float32 col[6] = {z[0][q], z[1][q], z[2][q], z[3][q], z[4][q], z[5][q]};
            v_float32 o[4];
            transformOut(col, o);
            for (int r = 0; r < 4; r++)
                y[r][q] = activate(o[r] + b, act);
        }
        // columns 4 (tx0 + j0) + [0, 4 L) of each output row, cut at the image's and the segment's end
        const int x = 4 * (s.tx0 + j0);
        const int valid = std::min(width - x, 4 * (s.count - j0));
        for (int r = 0; r < 4; r++)
        {
            const int yy = 4 * s.ty + r;
            if (yy >= height)
                break;
            float* dst = out + (size_t)yy * width + x;
            if (valid >= 4 * L)
                v_store_interleave(dst, y[r][0], y[r][1], y[r][2], y[r][3]);
            else
            {
                float buf[4 * L];
                v_store_interleave(buf, y[r][0], y[r][1], y[r][2], y[r][3]);
                std::copy(buf, buf + valid, dst);
            }
        }
    }
}

}  // namespace

void convWinograd3x3Universal(const float* const* planes, int cin, int height, int width, const float* U,
                              const float* bias, int cout, float* out, Activation act)
{
    CV_Assert(cin > 0 && cout > 0 && height > 0 && width > 0);
    const int tilesX = (width + 3) / 4, tiles = tilesX * ((height + 3) / 4);
    const bool worthThreads = winograd::worthThreads(cin, cout, tiles, getNumThreads());
    const int block = winograd::blockTiles(tiles, worthThreads ? getNumThreads() : 1);
    const int blocks = (tiles + block - 1) / block;
    const size_t outPlane = (size_t)height * width;
    const size_t vPoint = (size_t)cin * block + kPointPad, mPoint = (size_t)cout * block + kPointPad;
    const size_t vFloats = kWinogradPoints * vPoint, mFloats = kWinogradPoints * mPoint;
    auto run = [&](const Range& r) {
        float* V = runtime::threadScratch(runtime::ScratchSlot::WinogradTiles,
                                          vFloats + mFloats + 6 * (size_t)kRowStep);
        float* M = V + vFloats;
        float* rows = M + mFloats;
        for (int bIdx = r.start; bIdx < r.end; bIdx++)
        {
            const int t0 = bIdx * block, t1 = std::min(tiles, t0 + block), n = t1 - t0;
            forEachSegment(t0, t1, tilesX, [&](const Segment& s) {
                for (int c = 0; c < cin; c++)
                    transformInputSegment(planes[c], height, width, s, rows, V + (size_t)c * block, vPoint);
            });
            for (int p = 0; p < kWinogradPoints; p++)
                CV_CPU_OPTIMIZATION_NAMESPACE::gemmUniversal(U + (size_t)p * cout * cin, V + p * vPoint,
                                                             block, M + p * mPoint, block, cout, cin, n,
                                                             nullptr, nullptr, 0, Activation::None);
            forEachSegment(t0, t1, tilesX, [&](const Segment& s) {
                for (int o = 0; o < cout; o++)
                    transformOutputSegment(M + (size_t)o * block, mPoint, height, width, s,
                                           bias ? bias[o] : 0.f, act, out + o * outPlane);
            });
        }
    };
    if (!worthThreads || blocks < 2)
        run(Range(0, blocks));
    else
        runtime::parallelFor(Range(0, blocks), run, blocks);
}

#else

void convWinograd3x3Universal(const float* const*, int, int, int, const float*, const float*, int, float*,
                              Activation)
{
    CV_Error(Error::StsInternal,
             "convWinograd3x3Universal: this build has no universal intrinsics (CV_SIMD)");
}

#endif  // CV_SIMD
#endif  // CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY

CV_CPU_OPTIMIZATION_NAMESPACE_END
}}}  // namespace cv::tstdepth::kernels
