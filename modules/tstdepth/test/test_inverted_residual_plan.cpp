// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The InvertedResidual layer's execution plan (layers/inverted_residual_plan.hpp) for TST-like
// shapes, each decision computed by hand from the limits there (tiles of <= 512 KB of expanded
// rows, <= 4 bands per thread, >= 1e6 MACs per band, by channels up to 300 output positions in a
// part per thread, expand-once when the halo passes 1/5 of the rows). The layer's results for every plan are
// checked against the double reference in test_fused_layers.cpp.
#include "test_precomp.hpp"

#include "../src/layers/inverted_residual_plan.hpp"

namespace opencv_test { namespace {

using cv::tstdepth::InvertedResidualPlan;
using cv::tstdepth::InvertedResidualShape;
using cv::tstdepth::planInvertedResidual;

TEST(InvertedResidualPlan, a_small_map_is_split_by_hidden_channels)
{
    // 8 x 10 = 80 output positions (TST's 1/32 rows at 240x320), 96 hidden = 12 GEMM blocks
    const InvertedResidualShape s = {16, 96, 24, 3, 1, true, 8, 10};
    const InvertedResidualPlan two = planInvertedResidual(s, 2);
    EXPECT_TRUE(two.byChannels);
    EXPECT_EQ(two.groups, 2);  // a part per thread (12 blocks to share)
    EXPECT_EQ(planInvertedResidual(s, 1).groups, 1);
    EXPECT_EQ(planInvertedResidual(s, 16).groups, 12) << "no more parts than 8-channel blocks";
    EXPECT_EQ(planInvertedResidual({16, 8, 24, 3, 1, true, 8, 10}, 2).groups, 1) << "one block: one part";
    EXPECT_EQ(two.outHeight, 8);
    EXPECT_EQ(two.outWidth, 10);
}

TEST(InvertedResidualPlan, a_large_map_runs_in_bands_of_cache_sized_tiles)
{
    // 120 x 160 (1/4 of 480x640), 64 hidden: 12 expanded rows of 160 fit 512 KB, so tiles of 10
    // output rows (+ 2 halo rows); 50 MMACs allow 50 bands, the threads 8
    const InvertedResidualPlan p = planInvertedResidual({16, 64, 16, 3, 1, true, 120, 160}, 2);
    EXPECT_FALSE(p.byChannels);
    EXPECT_FALSE(p.expandOnce);  // halo 8 x 2 rows <= 120 / 5
    EXPECT_EQ(p.tileRows, 10);
    EXPECT_EQ(p.expandedRows, 12);
    EXPECT_EQ(p.bands, 8);
}

TEST(InvertedResidualPlan, stride_two_tiles_count_input_rows_twice)
{
    // 240 x 320 -> 120 x 160: 6 expanded input rows of 320 fit, i.e. tiles of 2 output rows
    const InvertedResidualPlan p = planInvertedResidual({16, 64, 24, 3, 2, true, 240, 320}, 2);
    EXPECT_EQ(p.outHeight, 120);
    EXPECT_EQ(p.outWidth, 160);
    EXPECT_EQ(p.tileRows, 2);
    EXPECT_EQ(p.expandedRows, 5);
    EXPECT_EQ(p.bands, 8);
    EXPECT_FALSE(p.expandOnce);
}

TEST(InvertedResidualPlan, a_large_halo_expands_the_map_once)
{
    // 30 x 40 (1/16 at 480x640), 5x5, 576 hidden: one output row per tile, so 8 bands would
    // recompute 8 x 4 halo rows of 30; the map (2.6 MB) is expanded once instead, and the bands
    // take ceil(30 / 8) = 4 rows each (>= 64 positions: 2 rows of 40)
    const InvertedResidualPlan p = planInvertedResidual({96, 576, 96, 5, 1, true, 30, 40}, 2);
    EXPECT_FALSE(p.byChannels);
    EXPECT_TRUE(p.expandOnce);
    EXPECT_EQ(p.bands, 8);
    EXPECT_EQ(p.tileRows, 4);
}

TEST(InvertedResidualPlan, a_block_without_expand_conv_is_never_split_by_channels)
{
    // 8 x 10, 16 channels: 52 KMACs, too little for a second band
    const InvertedResidualPlan p = planInvertedResidual({16, 16, 16, 3, 1, false, 8, 10}, 2);
    EXPECT_FALSE(p.byChannels);
    EXPECT_FALSE(p.expandOnce);
    EXPECT_EQ(p.bands, 1);
    EXPECT_EQ(p.tileRows, 8);
}

TEST(InvertedResidualPlan, bad_shapes_are_exceptions)
{
    EXPECT_THROW(planInvertedResidual({16, 0, 16, 3, 1, true, 8, 10}, 2), cv::Exception);
    EXPECT_THROW(planInvertedResidual({16, 16, 16, 3, 1, true, 0, 10}, 2), cv::Exception);
    EXPECT_THROW(planInvertedResidual({16, 16, 16, 3, 1, true, 8, 10}, 0), cv::Exception);
}

}}  // namespace
