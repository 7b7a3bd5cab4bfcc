// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_KERNELS_SOFTMAX_HPP
#define OPENCV_TSTDEPTH_KERNELS_SOFTMAX_HPP

// CV_EXPORTS: the unit tests call these directly, and OpenCV's own build hides what is not exported
#include <opencv2/core/cvdef.h>

namespace cv { namespace tstdepth { namespace kernels {

/** Softmax down the columns of a rows x cols row-major matrix, in place: every column becomes
 *  exp(x - max) / sum(exp(x - max)) over its rows (the max subtracted, so no exp overflows).
 *  Column-wise because the attention keeps its scores transposed (global x local): the softmax over
 *  the global positions then reads consecutive floats. `work` holds 2 x cols floats. */
CV_EXPORTS void softmaxColumns(float* m, int rows, int cols, float* work);

}}}  // namespace cv::tstdepth::kernels

#endif
