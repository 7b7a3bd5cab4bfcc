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

/** Whether a convolution is worth more than one thread: from 1e6 multiply-adds of its 36 GEMMs.
 *  The smallest Winograd map of the decoder (64 -> 32 at 15x20, 1.5e6) ran 1.5x faster on two
 *  threads once each thread had tiles of its own (blockTiles); the limit was 4e6 before. */
inline bool worthThreads(int cin, int cout, int tiles, int threads)
{
    return threads > 1 && (double)cout * cin * tiles * 36 >= 1e6;
}

//! Tiles per block on large maps: V and M of 64 + 64 channels = 590 KB (L2 is 1 MB).
constexpr int kLargeMapBlock = 32;
//! The most tiles a block holds on small maps (blockTiles).
constexpr int kMaxBlockTiles = 48;

/** Tiles per block for a map of `tiles` tiles run on `threads` threads. Small maps (the 1/32 and
 *  1/16 fusions: 20 and 80 tiles at 480x640) would make one to three blocks of kLargeMapBlock: one
 *  thread's work, or an unbalanced split; they are cut into one block per thread instead (or two,
 *  ..., while a block would pass kMaxBlockTiles). Each thread then transforms, multiplies and
 *  transforms back tiles of its own: an earlier form that split one whole-map block's three steps
 *  across the threads (by input channel, by point, by output channel) moved V and M between the
 *  cores' caches and gained only 1.0-1.3x from the second thread (perf/NOTES.md, the small-map
 *  Winograd change). */
inline int blockTiles(int tiles, int threads)
{
    if (threads < 2 || tiles > 3 * kLargeMapBlock)
        return kLargeMapBlock;
    for (int blocks = threads;; blocks += threads)
        if ((tiles + blocks - 1) / blocks <= kMaxBlockTiles)
            return (tiles + blocks - 1) / blocks;
}

}}}}  // namespace cv::tstdepth::kernels::winograd

#endif
