// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_RUNTIME_RUNTIME_HPP
#define OPENCV_TSTDEPTH_RUNTIME_RUNTIME_HPP

// What the kernels and layers need of the machine, apart from the arithmetic: threads
// (parallelFor, thread_pool.cpp) and per-thread scratch memory (threadScratch, scratch.cpp).

#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>

namespace cv { namespace tstdepth { namespace runtime {

/** cv::parallel_for_ for the module's kernels and layers: `range` cut into `nstripes` stripes
 *  (all of its indices when nstripes <= 0), body called on each, on up to cv::getNumThreads()
 *  threads, returning when all are done. Same contract as cv::parallel_for_, different threads:
 *  the module's own pool (thread_pool.cpp says why). Thread t first takes the t-th share of the
 *  stripes, in order, so that consecutive layers split their maps the same way and each thread
 *  reads what it wrote; a thread done with its share takes the others' remaining stripes from
 *  their ends, so a thread slowed by another process does not hold the others up. Called from
 *  inside a body, or while another thread's call holds the pool, it runs the stripes serially on
 *  the calling thread; so it does when OpenCV's own threads are off (cv::setNumThreads(0), noticed
 *  within 100 ms) or when called inside one of OpenCV's parallel loops. TSTDEPTH_THREAD_POOL=0 in
 *  the environment hands every call to cv::parallel_for_ instead (A/B timing). */
CV_EXPORTS void parallelFor(const Range& range, const std::function<void(const Range&)>& body,
                            double nstripes = -1.);

/** rows(y0, y1) over bands of the rows [0, height), several bands per thread (rows that cost the
 *  same still run at different speeds on a shared machine), or all rows at once where `macs`, the
 *  work of all rows, is under ~2e6 and threads would not pay. */
template <class RowsFn>
inline void parallelRowBands(int height, double macs, RowsFn rows)
{
    const int bands = macs < 2e6 ? 1 : std::min(height, 4 * getNumThreads());
    parallelFor(
        Range(0, bands),
        [&](const Range& r) {
            rows((int)((int64_t)height * r.start / bands), (int)((int64_t)height * r.end / bands));
        },
        bands);
}

/** Where part s of `parts` starts when [0, n) is shared out in whole blocks of `block` items (the
 *  last block may be partial): boundaries on multiples of `block`, parts differing by at most one
 *  block; s = parts gives n. For splitting output channels by the GEMM's 8-row blocks. */
inline int blockBoundary(int n, int block, int s, int parts)
{
    const int64_t blocks = (n + block - 1) / block;
    return std::min(n, (int)(blocks * s / parts) * block);
}

//! The scratch buffers a thread can hold at the same time (one per use inside one call chain).
enum class ScratchSlot
{
    IRExpanded,
    IRExpandedMap,
    IRDepthwise,
    IRDepthwiseMap,
    IRPartialProjection,
    DepthwisePadding,
    ConvTile,
    WinogradTiles,
    WinogradRows,
    GemmPanel,
    GemmTail,
    Count
};

/** At least `floats` uninitialised floats for this thread and slot, valid until this thread asks
 *  for the same slot again. The buffers are kept (and only grow) for the thread's lifetime.
 *  Why: the fused layers need tile buffers of 0.5-30 MB in every forward. Allocated per call,
 *  glibc hands sizes above its mmap threshold to fresh mappings, and every page of them faults
 *  again in every forward: measured at 384x1280, TST's estimate() took 90 ms instead of 46 once a
 *  second network in the process had raised the heap (70,000 page faults for loading both and 6
 *  forwards, 31,000 with the estimator alone). */
CV_EXPORTS float* threadScratch(ScratchSlot slot, size_t floats);

}}}  // namespace cv::tstdepth::runtime

#endif
