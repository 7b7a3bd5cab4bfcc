// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_DEPTHWISE_CONV_HPP
#define OPENCV_TSTDEPTH_KERNELS_DEPTHWISE_CONV_HPP

// CV_EXPORTS: the unit tests call these directly, and OpenCV's own build hides what is not exported
#include <opencv2/core/cvdef.h>

#include "pointwise_conv.hpp"

#include <cstddef>

namespace cv { namespace tstdepth { namespace kernels {

/** Depthwise 3x3 convolution, stride 1, zero padding 1, with bias, optionally followed by ReLU6,
 *  over `channels` planes of height x width. W: channels x 9 (row-major 3x3 per channel).
 *  depthwiseConvRows over whole planes, channels spread over parallelFor (runtime/runtime.hpp). */
void depthwiseConv3x3(const float* in, const float* W, const float* bias, float* out, int channels,
                      int height, int width, bool relu6);

//! Output extent of a k x k convolution with zero padding k/2 and the given stride (k odd).
inline int convOutputExtent(int extent, int k, int stride)
{
    return (extent + 2 * (k / 2) - k) / stride + 1;
}

/** Depthwise k x k convolution (k odd, zero padding k/2, stride 1 or 2) + bias + activation, for
 *  output rows [y0, y1) of `channels` planes of an image of height x width; single-threaded.
 *  Input: image row y of channel c is at src + c * srcChannelStride + (y - srcRow0) * width; only
 *  the rows the output rows read and that lie inside [0, height) are read (the others are the
 *  zero padding). Output row y of channel c goes to dst + c * dstChannelStride + (y - y0) * outW,
 *  outW = convOutputExtent(width, k, stride). W: channels x k*k row-major; bias may be null.
 *  `scratch` holds at least depthwiseScratchSize(...) floats. */
CV_EXPORTS void depthwiseConvRows(const float* src, size_t srcChannelStride, int srcRow0, int height,
                                  int width, const float* W, const float* bias, int k, int stride,
                                  int channels, int y0, int y1, float* dst, size_t dstChannelStride,
                                  Activation act, float* scratch);

//! Floats of scratch depthwiseConvRows needs for output rows [y0, y1).
CV_EXPORTS size_t depthwiseScratchSize(int width, int k, int stride, int y0, int y1);

}}}  // namespace cv::tstdepth::kernels

#endif
