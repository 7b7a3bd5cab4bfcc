// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "precomp.hpp"
#include "image_preprocessing.hpp"

#include <opencv2/imgproc.hpp>

namespace cv { namespace tstdepth {

Mat toNetworkInput(const Mat& image, const Size& size, const Scalar& mean, const Scalar& std,
                   const std::string& what)
{
    if (image.empty())
        CV_Error(Error::StsBadArg, what + " is empty");
    if (image.dims != 2 || image.rows < 2 || image.cols < 2)
        CV_Error(Error::StsBadArg, format("%s must be a 2-D image of at least 2x2 pixels, got %dx%d "
                                          "(%d dims)", what.c_str(), image.cols, image.rows, image.dims));
    const int depth = image.depth(), cn = image.channels();
    if (cn != 1 && cn != 3 && cn != 4)
        CV_Error(Error::StsBadArg, format("%s has %d channels; use gray (1), BGR (3) or BGRA (4)",
                                          what.c_str(), cn));
    double scale;
    switch (depth)
    {
    case CV_8U: scale = 1.0 / 255; break;
    case CV_16U: scale = 1.0 / 65535; break;
    case CV_32F:
        if (!checkRange(image, /*quiet=*/true))
            CV_Error(Error::StsBadArg, what + " contains NaN or Inf values");
        scale = 1.0;
        break;
    default:
        CV_Error(Error::StsBadArg, format("%s has element type %s; use 8-bit, 16-bit unsigned or "
                                          "32-bit float (values in [0, 1]) pixels", what.c_str(),
                                          typeToString(image.type()).c_str()));
    }

    // Convert to float first: resizing 8-bit pixels would round them, and then 8-bit, 16-bit and
    // float versions of one picture would not give the same depth.
    Mat scaled, rgb;
    image.convertTo(scaled, CV_32F, scale);
    if (cn == 1) cvtColor(scaled, rgb, COLOR_GRAY2RGB);
    else if (cn == 3) cvtColor(scaled, rgb, COLOR_BGR2RGB);
    else cvtColor(scaled, rgb, COLOR_BGRA2RGB);

    // Shrinking averages (INTER_AREA) so small textures do not alias; enlarging interpolates.
    Mat out;
    const bool shrinking = size.width < rgb.cols || size.height < rgb.rows;
    resize(rgb, out, size, 0, 0, shrinking ? INTER_AREA : INTER_LINEAR);

    // `out` is RGB now, the order mean and std are given in.
    subtract(out, Scalar(mean[0], mean[1], mean[2]), out);
    divide(out, Scalar(std[0], std[1], std[2]), out);
    return out;
}

}} // namespace cv::tstdepth
