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
 *  cout < 8: a direct kernel that reads the input planes in place instead.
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

//! The ways convKxK computes a convolution.
enum class ConvAlgorithm
{
    Im2col,  //!< output row tiles unfolded and multiplied on the GEMM
    Winograd,  //!< F(4x4, 3x3), with the caller's transformed filters
    DirectFewOutputs  //!< the direct kernel for cout < 8 (AVX-512 or universal intrinsics)
};

//! How convKxK computes one convolution of a height x width input (planConvKxK).
struct ConvPlan
{
    ConvAlgorithm algorithm = ConvAlgorithm::Im2col;
    int rowsPerTile = 1;  //!< Im2col: output rows per unfolded tile
    int height = 0, width = 0;  //!< the input size it was made for
};

/** The plan convKxK follows for this convolution on this CPU: Winograd where the caller has the
 *  transformed filters and winogradPays(), the direct kernel where it applies and a vector build
 *  of it runs, else im2col in tiles of whole output rows (at least ~256 GEMM columns, the
 *  unfolded tile within ~512 KB). Layers make it once per input size, in finalize(). */
CV_EXPORTS ConvPlan planConvKxK(int cin, int height, int width, int k, int stride, int cout,
                                bool haveWinogradFilters);

//! convKxK following `plan` (made by planConvKxK for this convolution and input size).
CV_EXPORTS void convKxK(const ConvPlan& plan, const float* const* planes, int cin, int height, int width,
                        int k, int stride, const GemmWeights& W, const float* bias, int cout, float* out,
                        Activation act, const float* winograd = nullptr);

}}}  // namespace cv::tstdepth::kernels

#endif
