// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_LAYERS_INVERTED_RESIDUAL_PLAN_HPP
#define OPENCV_TSTDEPTH_LAYERS_INVERTED_RESIDUAL_PLAN_HPP

// CV_EXPORTS: the unit tests call these directly, and OpenCV's own build hides what is not exported
#include <opencv2/core/cvdef.h>

#include <cstddef>

namespace cv { namespace tstdepth {

//! What an InvertedResidual forward's plan depends on: the block and one sample's input size.
struct InvertedResidualShape
{
    int inChannels, hidden, outChannels, kernel, stride;
    bool expand;  //!< an expand 1x1 conv (false: the input is the hidden map)
    int height, width;  //!< input rows and columns
};

/** How one sample is computed (inverted_residual_layer.cpp walks it). Either by channels: `groups`
 *  parts of the hidden channels (one per thread), each expanded, depthwise-convolved and projected
 *  over the whole map, the parts' projections then added. Or by bands: `bands` bands of output
 *  rows in parallel, each in tiles of `tileRows` output rows, the expanded rows a tile needs made by one GEMM per tile (`expandedRows` rows
 *  buffered, the rows shared with the previous tile kept), or read from a map expanded once
 *  (`expandOnce`). */
struct InvertedResidualPlan
{
    int outHeight = 0, outWidth = 0;
    bool byChannels = false;
    int groups = 0;
    bool expandOnce = false;
    int bands = 1, tileRows = 1, expandedRows = 0;
};

/** The plan for `shape` on `threads` threads. Its limits, each set by a measurement on this
 *  project's 2-core Zen 5 machine (perf/NOTES.md, "Measurements behind code choices" and the
 *  changes it names), are the constants below: the one place to change them. */
CV_EXPORTS InvertedResidualPlan planInvertedResidual(const InvertedResidualShape& shape, int threads);

namespace inverted_residual_limits {
//! A tile's expanded rows (hidden x rows x width), and its depthwise output, stay within this (L2).
constexpr size_t kTileBytes = 512 << 10;
//! Maps of up to this many output positions are split by channels, not rows (change 17: 300
//! beat 1200, where the 1/16 rows joined and 480x640 got slower than bands).
constexpr size_t kChannelSplitPositions = 300;
//! Bands per thread at most, so that a core slowed by another process does not hold the rest up.
constexpr int kBandsPerThread = 4;
//! MACs a band must have at least, to pay for handing it to a thread.
constexpr double kMinBandMacs = 1e6;
//! Expand the whole map once when the bands' recomputed halo rows (bands x (k - s)) pass this
//! fraction of the input rows (1/kHaloDivisor; TST's 15-row 1/32 maps at 480x640 recomputed 2.6x
//! the expand GEMM's rows in layers.8) ...
constexpr int kHaloDivisor = 5;
//! ... and the expanded map fits in this many bytes.
constexpr size_t kExpandOnceMaxBytes = (size_t)16 << 20;
//! Tiles over a map expanded once hold at least this many positions (the projection GEMM's
//! columns: 10-column tiles at TST-S's 8 x 10 rows made layers.7 1.2x slower than recomputing).
constexpr int kMinTilePositions = 64;
}  // namespace inverted_residual_limits

}}  // namespace cv::tstdepth

#endif
