// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_BF16_HPP
#define OPENCV_TSTDEPTH_KERNELS_BF16_HPP

// CV_EXPORTS: the unit tests call these directly, and OpenCV's own build hides what is not exported
#include <opencv2/core/cvdef.h>

#include <cstdint>
#include <vector>

namespace cv { namespace tstdepth { namespace kernels {

//! The bfloat16 nearest to v (round to nearest, ties to even; the upper 16 bits of a float32),
//! as the CPU's vcvtne2ps2bf16 rounds. NaN stays NaN.
CV_EXPORTS uint16_t roundToBf16(float v);

//! The float32 value of a bfloat16.
CV_EXPORTS float bf16ToFloat(uint16_t v);

/** A rows x K row-major matrix as the BF16 GEMM reads it (pointwise_conv.hpp GemmWeights): each
 *  row as (K + 1) / 2 pairs, pair p = bf16(row[2p]) | bf16(row[2p + 1]) << 16, the missing
 *  element of an odd K zero. */
CV_EXPORTS std::vector<uint32_t> packBf16Pairs(const float* W, int rows, int K);

}}}  // namespace cv::tstdepth::kernels

#endif
