// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Command-line helpers shared by the sample binaries.
#ifndef OPENCV_TSTDEPTH_SAMPLE_UTILS_HPP
#define OPENCV_TSTDEPTH_SAMPLE_UTILS_HPP

#include <opencv2/core.hpp>
#include <opencv2/tstdepth/camera.hpp>
#include <opencv2/tstdepth/layers.hpp>
#include <cstdio>
#include <iostream>
#include <string>

namespace tstdepth_samples {

/** Parses "HxW" (height first, as the paper writes sizes: 480x640) into cv::Size(W, H).
 *  Throws a cv::Exception that names the option for anything else. */
inline cv::Size parseSizeHxW(const std::string& text, const char* option = "--size")
{
    int h = 0, w = 0;
    char x = 0, rest = 0;
    if (std::sscanf(text.c_str(), "%d%c%d%c", &h, &x, &w, &rest) != 3 || (x != 'x' && x != 'X') || h <= 0 ||
        w <= 0)
        CV_Error(cv::Error::StsBadArg, std::string(option) +
                                           ": expected HxW with positive integers "
                                           "(e.g. 480x640), got '" +
                                           text + "'");
    return cv::Size(w, h);
}

//! --precision: "fp32", "bf16" or "int8" -> cv::tstdepth::Precision (a clear error otherwise).
inline int parsePrecision(const std::string& text, const char* option = "--precision")
{
    if (text == "fp32")
        return cv::tstdepth::PRECISION_FP32;
    if (text == "bf16")
        return cv::tstdepth::PRECISION_BF16;
    if (text == "int8")
        return cv::tstdepth::PRECISION_INT8;
    CV_Error(cv::Error::StsBadArg, std::string(option) + ": expected fp32, bf16 or int8, got '" + text + "'");
}

/** The camera of the input images, as --camera=FILE (OpenCV's calibration file) or --fx / --fy
 *  give it to a tool. fx is 0 when neither is given: the images are then taken to come from the
 *  model's training camera. */
struct CameraOption
{
    double fx = 0, fy = 0;  //!< focal lengths in pixels (fy 0: the same as fx)
    double cx = -1, cy = -1;  //!< principal point (-1: not given)
    cv::Size size;  //!< the image size a camera file is calibrated for (Size(): any)
    std::string path;  //!< the camera file, if one was given

    /** Throws unless an image of this size may use these intrinsics (a camera file's are for its
     *  own image size only; --fx / --fy are taken as given for every image). */
    void checkImageSize(cv::Size image, const std::string& label) const
    {
        if (size != cv::Size() && image != size)
            CV_Error(cv::Error::StsBadArg,
                     cv::format("%s is %dx%d (WxH) but the camera file '%s' is for %dx%d images: "
                                "give images of the calibrated size, or scale the intrinsics",
                                label.c_str(), image.width, image.height, path.c_str(), size.width,
                                size.height));
    }
};

/** --camera, --fx, --fy, --cx, --cy as a tool received them -> the checked camera (a clear
 *  cv::Exception for a camera file and focal lengths together, a bad file, or focal lengths <= 0). */
inline CameraOption readCameraOption(const std::string& cameraPath, double fx, double fy, double cx = -1,
                                     double cy = -1)
{
    CameraOption camera;
    camera.cx = cx;
    camera.cy = cy;
    if (!cameraPath.empty())
    {
        if (fx > 0 || fy > 0)
            CV_Error(cv::Error::StsBadArg, "give either --camera or --fx/--fy, not both");
        cv::Matx33d K;
        cv::tstdepth::readCameraIntrinsics(cameraPath, K, camera.size);
        camera.path = cameraPath;
        fx = K(0, 0);
        fy = K(1, 1);
        if (camera.cx < 0)
            camera.cx = K(0, 2);
        if (camera.cy < 0)
            camera.cy = K(1, 2);
    }
    if (fx < 0 || fy < 0 || (fy > 0 && !(fx > 0)))
        CV_Error(cv::Error::StsBadArg,
                 "--fx and --fy are focal lengths in pixels: > 0 (give --fx; --fy defaults to it)");
    camera.fx = fx;
    camera.fy = fy;
    return camera;
}

/** cv::CommandLineParser reads an option's value only after '=': "--list FILE" sets --list to
 *  "true" and leaves FILE as an unnamed argument, so the tool would later fail on a file named
 *  "true". None of these tools takes unnamed arguments: print what to write instead for the first
 *  such word and return true (the caller exits with 2). */
inline bool reportSpaceSeparatedValue(int argc, const char* const* argv, const char* tool)
{
    for (int i = 1; i < argc; ++i)
    {
        const std::string word = argv[i];
        if (!word.empty() && word[0] == '-')
            continue;
        const std::string option = i > 1 ? argv[i - 1] : "";
        std::cerr << tool << ": unexpected argument '" << word << "': options take their value after '='";
        if (option.size() > 1 && option[0] == '-' && option.find('=') == std::string::npos)
            std::cerr << " (write " << option << "=" << word << ", not " << option << " " << word << ")";
        std::cerr << "; see --help\n";
        return true;
    }
    return false;
}

}  // namespace tstdepth_samples

#endif
