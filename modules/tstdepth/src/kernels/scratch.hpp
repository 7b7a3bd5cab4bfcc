// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_SCRATCH_HPP
#define OPENCV_TSTDEPTH_KERNELS_SCRATCH_HPP

#include <cstddef>

namespace cv { namespace tstdepth { namespace kernels {

//! The scratch buffers a thread can hold at the same time (one per use inside one call chain).
enum class ScratchSlot
{
    IRExpanded,
    IRExpandedMap,
    IRDepthwise,
    IRDepthwiseMap,
    DepthwisePadding,
    ConvTile,
    WinogradTiles,
    WinogradRows,
    GemmPanel,
    Count
};

/** At least `floats` uninitialised floats for this thread and slot, valid until this thread asks
 *  for the same slot again. The buffers are kept (and only grow) for the thread's lifetime.
 *  Why: the fused layers need tile buffers of 0.5-30 MB in every forward. Allocated per call,
 *  glibc hands sizes above its mmap threshold to fresh mappings, and every page of them faults
 *  again in every forward: measured at 384x1280, TST's estimate() took 90 ms instead of 46 once a
 *  second network in the process had raised the heap (70,000 page faults for loading both and 6
 *  forwards, 31,000 with the estimator alone). */
float* threadScratch(ScratchSlot slot, size_t floats);

}}}  // namespace cv::tstdepth::kernels

#endif
