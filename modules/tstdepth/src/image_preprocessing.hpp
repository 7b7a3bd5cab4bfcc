// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_IMAGE_PREPROCESSING_HPP
#define OPENCV_TSTDEPTH_IMAGE_PREPROCESSING_HPP

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace cv { namespace tstdepth {

//! Largest image estimate() accepts: 2^27 pixels (134 MP, e.g. 11585 x 11585); see doc/reliability.md.
const size_t kMaxImagePixels = (size_t)1 << 27;
//! Float images must lie in [-tol, 1 + tol]: 0-255 values in a float Mat are a mistake, not an image.
const double kFloatRangeTolerance = 0.01;

//! Buffers of toNetworkInput, kept by the caller so that their memory is reused from frame to frame.
struct PreprocessingBuffers
{
    Mat work;  //!< the resized float image, when the size changes
    std::vector<Mat> picked;  //!< the R, G, B planes at the source's depth
};

/** Converts a user image to the network's input: 3 float planes R, G, B of `size` (3 x height x
 *  width floats at `planes`, the layout of one sample of an N x 3 x H x W blob), (x - mean) / std
 *  with x in [0, 1]. Accepts 8-bit (/255), 16-bit (/65535) and float ([0, 1]) images with 1 (gray), 3
 *  (BGR) or 4 (BGRA) channels, of at least 2x2 pixels. Empty images, other types, and float images
 *  holding NaN or Inf or values outside [0, 1] (+- kFloatRangeTolerance), and images of more than
 *  kMaxImagePixels get a cv::Exception whose message starts with `what` ("image 0"). Shrinking
 *  works in strips: the working memory is about rows x size.width floats, not a float copy of
 *  the whole image. `buffers` keep their memory when size and type match, so an estimator that
 *  holds them allocates nothing per frame (fresh multi-megabyte buffers cost a page fault per 4 KB
 *  in every call once glibc maps them). */
void toNetworkInput(const Mat& image, const Size& size, const Scalar& mean, const Scalar& std,
                    const std::string& what, PreprocessingBuffers& buffers, float* planes);

}}  // namespace cv::tstdepth

#endif
