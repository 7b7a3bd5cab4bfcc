// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_DEPTHWISE_CONV_HPP
#define OPENCV_TSTDEPTH_KERNELS_DEPTHWISE_CONV_HPP

namespace cv { namespace tstdepth { namespace kernels {

/** Depthwise 3x3 convolution, stride 1, zero padding 1, with bias, optionally followed by ReLU6,
 *  over `channels` planes of height x width. W: channels x 9 (row-major 3x3 per channel). */
void depthwiseConv3x3(const float* in, const float* W, const float* bias, float* out,
                      int channels, int height, int width, bool relu6);

}}} // namespace cv::tstdepth::kernels

#endif
