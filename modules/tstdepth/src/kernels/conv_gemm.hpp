// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_CONV_GEMM_HPP
#define OPENCV_TSTDEPTH_KERNELS_CONV_GEMM_HPP

// CV_EXPORTS: the unit tests call these directly, and OpenCV's own build hides what is not exported
#include <opencv2/core/cvdef.h>

#include "pointwise_conv.hpp"

namespace cv { namespace tstdepth { namespace kernels {

/** Dense k x k convolution (k odd, zero padding k/2, stride 1 or 2) + bias + activation of one
 *  sample as a blocked GEMM: output row tiles are unfolded (im2col) into a cache-sized buffer and
 *  multiplied by W with pointwiseConvBlock, tiles spread over parallelFor (runtime/runtime.hpp). Stride 1 with
 *  cout < 8 on AVX-512 CPUs: a direct kernel that reads the input planes in place instead.
 *  3x3 stride 1 where winogradPays() and the caller passes `winograd` (winogradFilters3x3 of W):
 *  Winograd F(4x4, 3x3) (winograd_conv.hpp), always in float32: its transforms amplify rounding
 *  ~100x, which at bf16's 2^-9 gave errors of 5 % of the output (test_precision.cpp), so BF16
 *  weights (W.bf16) serve only the im2col GEMM.
 *  planes[c] is input channel c (height x width, contiguous): the input may be a concatenation
 *  of several tensors without copying them. W: cout x (cin*k*k) row-major (Cout x Cin x kh x kw);
 *  bias may be null. out: cout contiguous planes of outH x outW (convOutputExtent). */
CV_EXPORTS void convKxK(const float* const* planes, int cin, int height, int width, int k, int stride,
                        const GemmWeights& W, const float* bias, int cout, float* out, Activation act,
                        const float* winograd = nullptr);

}}}  // namespace cv::tstdepth::kernels

#endif
