// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "precomp.hpp"
#include "image_preprocessing.hpp"

#include <opencv2/imgproc.hpp>

namespace cv { namespace tstdepth {

namespace {

// Rows of float pixels converted at a time on the shrinking path (~16 MB of CV_32FC3/4).
const size_t kStripFloats = (size_t)4 << 20;

/** Shrinks `image` (no axis enlarged) to `size` by area averaging, in float, without a full-size
 *  float copy: strips of rows are converted to float and area-averaged horizontally into a
 *  rows x size.width buffer, which is then area-averaged vertically. Area averaging is separable
 *  (OpenCV's INTER_AREA weights are products of a row and a column weight), so this is
 *  INTER_AREA on the float image up to float rounding. */
Mat shrinkByArea(const Mat& image, const Size& size, double scale)
{
    const int cn = image.channels();
    Mat horizontal(image.rows, size.width, CV_32FC(cn));
    const int stripRows = (int)std::max<size_t>(1, kStripFloats / ((size_t)image.cols * cn));
    Mat strip;
    for (int y0 = 0; y0 < image.rows; y0 += stripRows)
    {
        const int y1 = std::min(image.rows, y0 + stripRows);
        image.rowRange(y0, y1).convertTo(strip, CV_32F, scale);
        Mat dst = horizontal.rowRange(y0, y1);  // resize() writes into this view (same size/type)
        resize(strip, dst, Size(size.width, y1 - y0), 0, 0, INTER_AREA);
        CV_Assert(dst.data == horizontal.ptr(y0));
    }
    strip.release();
    Mat out;
    resize(horizontal, out, size, 0, 0, INTER_AREA);
    return out;
}

// The R, G, B planes of `src` (gray, BGR or BGRA, any depth) times `scale`, normalised, into
// `planes`. Two passes (channel picking at the source's depth, then one convertTo per plane with
// the scale and the normalisation folded into its alpha and beta) instead of five (float
// conversion, colour conversion, subtract, divide, blobFromImages' channel split; what that cost:
// perf/NOTES.md change 14).
void toNormalisedPlanes(const Mat& src, double scale, const Scalar& mean, const Scalar& std,
                        std::vector<Mat>& picked, float* planes)
{
    const int cn = src.channels();
    picked.resize(3);
    for (Mat& p : picked)
        p.create(src.size(), src.depth());
    // source channel -> plane: R <- 2 (or gray 0), G <- 1 (or 0), B <- 0
    const int fromTo[6] = {cn == 1 ? 0 : 2, 0, cn == 1 ? 0 : 1, 1, 0, 2};
    mixChannels(&src, 1, picked.data(), 3, fromTo, 3);
    for (int c = 0; c < 3; c++)
    {
        Mat dst(src.size(), CV_32F, planes + (size_t)c * src.total());
        picked[c].convertTo(dst, CV_32F, scale / std[c], -mean[c] / std[c]);
        CV_Assert(dst.data == (uchar*)(planes + (size_t)c * src.total()));  // written in place
    }
}

}  // namespace

void toNetworkInput(const Mat& image, const Size& size, const Scalar& mean, const Scalar& std,
                    const std::string& what, PreprocessingBuffers& buffers, float* planes)
{
    if (image.empty())
        CV_Error(Error::StsBadArg, what + " is empty");
    if (image.dims != 2 || image.rows < 2 || image.cols < 2)
        CV_Error(Error::StsBadArg, format("%s must be a 2-D image of at least 2x2 pixels, got %dx%d "
                                          "(%d dims)",
                                          what.c_str(), image.cols, image.rows, image.dims));
    if ((double)image.rows * image.cols > (double)kMaxImagePixels)
        CV_Error(Error::StsOutOfRange,
                 format("%s is %dx%d = %.0f pixels, more than the limit of %.0f "
                        "(2^27, 134 megapixels); downscale it first: the network sees %dx%d anyway",
                        what.c_str(), image.cols, image.rows, (double)image.rows * image.cols,
                        (double)kMaxImagePixels, size.width, size.height));
    const int depth = image.depth(), cn = image.channels();
    if (cn != 1 && cn != 3 && cn != 4)
        CV_Error(Error::StsBadArg,
                 format("%s has %d channels; use gray (1), BGR (3) or BGRA (4)", what.c_str(), cn));
    double scale;
    switch (depth)
    {
    case CV_8U: scale = 1.0 / 255; break;
    case CV_16U: scale = 1.0 / 65535; break;
    case CV_32F: {
        if (!checkRange(image, /*quiet=*/true))
            CV_Error(Error::StsBadArg, what + " contains NaN or Inf values");
        double lo, hi;
        minMaxLoc(image.reshape(1), &lo, &hi);
        if (lo < -kFloatRangeTolerance || hi > 1 + kFloatRangeTolerance)
            CV_Error(Error::StsOutOfRange, format("%s is float with values in [%g, %g]; float "
                                                  "images must be in [0, 1] (divide 0-255 values by 255)",
                                                  what.c_str(), lo, hi));
        scale = 1.0;
        break;
    }
    default:
        CV_Error(Error::StsBadArg, format("%s has element type %s; use 8-bit, 16-bit unsigned or "
                                          "32-bit float (values in [0, 1]) pixels",
                                          what.c_str(), typeToString(image.type()).c_str()));
    }

    // Resize in float: resizing 8-bit pixels would round them, and then 8-bit, 16-bit and float
    // versions of one picture would not give the same depth. Shrinking averages (INTER_AREA) so
    // small textures do not alias; enlarging interpolates. Channels are resampled independently,
    // so the colour conversion comes after the resize, at the network size.
    const bool shrinkAny = size.width < image.cols || size.height < image.rows;
    const bool enlargeAny = size.width > image.cols || size.height > image.rows;
    if (!shrinkAny && !enlargeAny)
        return toNormalisedPlanes(image, scale, mean, std, buffers.picked, planes);  // the network's size
    if (shrinkAny && !enlargeAny)
        buffers.work = shrinkByArea(image, size, scale);  // bounded memory for huge images
    else
    {
        Mat scaled;
        image.convertTo(scaled, CV_32F, scale);
        resize(scaled, buffers.work, size, 0, 0, shrinkAny ? INTER_AREA : INTER_LINEAR);
    }
    toNormalisedPlanes(buffers.work, 1.0, mean, std, buffers.picked, planes);
}

}}  // namespace cv::tstdepth
