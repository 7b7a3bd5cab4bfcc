// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_IMAGE_PREPROCESSING_HPP
#define OPENCV_TSTDEPTH_IMAGE_PREPROCESSING_HPP

#include <opencv2/core.hpp>
#include <string>

namespace cv { namespace tstdepth {

/** Converts a user image to the network's input: CV_32FC3 RGB of `size`, (x - mean) / std with x
 *  in [0, 1]. Accepts 8-bit (/255), 16-bit (/65535) and float ([0, 1]) images with 1 (gray), 3
 *  (BGR) or 4 (BGRA) channels, of at least 2x2 pixels. Empty images, other types, and float images
 *  holding NaN or Inf get a cv::Exception whose message starts with `what` ("image 0"). */
Mat toNetworkInput(const Mat& image, const Size& size, const Scalar& mean, const Scalar& std,
                   const std::string& what);

}} // namespace cv::tstdepth

#endif
