// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_WINOGRAD_TILES_HPP
#define OPENCV_TSTDEPTH_KERNELS_WINOGRAD_TILES_HPP

// How both Winograd F(4x4, 3x3) kernels (winograd_conv_avx512.cpp, winograd_conv_universal.simd.hpp)
// walk their tiles: 4x4 output tiles numbered in raster order, processed in blocks of
// consecutive tiles that may span several tile rows, each block as segments (runs of tiles in
// one tile row).
#include <algorithm>

namespace cv { namespace tstdepth { namespace kernels { namespace winograd {

//! A run of tiles [tx0, tx0 + count) in tile row ty; `local` is the first one's index in the block.
struct Segment
{
    int ty, tx0, count, local;
};

//! f(segment) for the segments of tiles [t0, t1), `tilesX` tiles per tile row.
template <class F>
inline void forEachSegment(int t0, int t1, int tilesX, F f)
{
    for (int t = t0; t < t1;)
    {
        const int ty = t / tilesX, tx = t % tilesX, end = std::min(t1, (ty + 1) * tilesX);
        f(Segment{ty, tx, end - t, t - t0});
        t = end;
    }
}

}}}}  // namespace cv::tstdepth::kernels::winograd

#endif
