// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_WINOGRAD_CONV_HPP
#define OPENCV_TSTDEPTH_KERNELS_WINOGRAD_CONV_HPP

// CV_EXPORTS: the unit tests call these directly, and OpenCV's own build hides what is not exported
#include <opencv2/core/cvdef.h>

#include "pointwise_conv.hpp"

#include <vector>

namespace cv { namespace tstdepth { namespace kernels {

//! Points of the Winograd F(4x4, 3x3) transform: each 4x4 output tile is made from a 6x6 patch.
constexpr int kWinogradPoints = 36;

/** The filters of a 3x3 convolution (W: cout x cin x 3 x 3, row-major) in the Winograd F(4x4, 3x3)
 *  domain, U = G g G^T per filter, computed in double: kWinogradPoints matrices of cout x cin,
 *  point (i, j) of the 6x6 grid at index i * 6 + j. Made once when a layer is read. */
CV_EXPORTS std::vector<float> winogradFilters3x3(const float* W, int cout, int cin);

//! Whether this build and CPU have a Winograd kernel (AVX-512 or universal intrinsics): layers
//! transform their 3x3 filters only then.
CV_EXPORTS bool winogradAvailable();

/** Whether convWinograd3x3 is expected to beat the im2col GEMM for this 3x3 stride-1 convolution
 *  here (a vector kernel built: AVX-512 or universal intrinsics; enough channels and tiles;
 *  perf/NOTES.md changes 13 and 23). */
CV_EXPORTS bool winogradPays(int cin, int cout, int height, int width);

/** The 3x3 stride-1 convolution (zero padding 1) + bias + activation of one sample by Winograd
 *  F(4x4, 3x3): per block of 4x4 output tiles, the 6x6 input patches are transformed (B^T d B),
 *  multiplied by U point by point as 36 GEMMs over channels (cout x cin times cin x tiles), and
 *  transformed back (A^T m A). 4x fewer multiplications than the direct product; the rounding
 *  error is a few times float32's (see test_kernels.cpp). planes / bias / out as for convKxK; U
 *  from winogradFilters3x3. Runs the AVX-512 kernel where useAvx512Kernels(), else the
 *  universal-intrinsics one; a build with neither raises an error (winogradPays is false there). */
CV_EXPORTS void convWinograd3x3(const float* const* planes, int cin, int height, int width, const float* U,
                                const float* bias, int cout, float* out, Activation act);

}}}  // namespace cv::tstdepth::kernels

#endif
