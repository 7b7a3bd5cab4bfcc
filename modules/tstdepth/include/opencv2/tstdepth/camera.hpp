// This file is part of the cv::tstdepth module (Token-Sharing Transformer monocular depth).
// It is subject to the license terms in the LICENSE file found in the top-level directory.
#ifndef OPENCV_TSTDEPTH_CAMERA_HPP
#define OPENCV_TSTDEPTH_CAMERA_HPP

#include <opencv2/core.hpp>

namespace cv { namespace tstdepth {

//! @addtogroup tstdepth
//! @{

/** @brief Reads a camera's intrinsics from an OpenCV FileStorage file (YAML, XML or JSON), in the
layout OpenCV's calibration sample writes after calibrateCamera(): a 3x3 `camera_matrix`
[fx s cx; 0 fy cy; 0 0 1] and, if present, `image_width` and `image_height` (the size of the
images the matrix belongs to).

Give DepthEstimator::Params::fx = cameraMatrix(0, 0) and fy = cameraMatrix(1, 1) for images of
that size (scale both by the same factor as the images if they are resized).
@param path the file.
@param cameraMatrix the matrix, in double.
@param imageSize the calibrated image size, Size() when the file does not say.
Throws cv::Exception naming the file and what is wrong: unreadable, no camera_matrix, not 3x3,
not numbers, focal lengths not finite and > 0, a principal point not finite, a last row other
than (0, 0, 1), a non-positive or half-given image size.
*/
CV_EXPORTS_W void readCameraIntrinsics(const String& path, CV_OUT Matx33d& cameraMatrix,
                                       CV_OUT Size& imageSize);

//! @}

}}  // namespace cv::tstdepth

#endif
