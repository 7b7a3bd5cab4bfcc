// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// What a user does with a depth map next: look at it, or turn it into 3-D points.
#include "precomp.hpp"

#include <opencv2/imgproc.hpp>
#include <algorithm>
#include <cmath>
#include <fstream>

namespace cv { namespace tstdepth {

static bool validDepth(float d)
{
    return std::isfinite(d) && d > 0.f;
}

static void checkDepthMap(const Mat& depth, const char* fn)
{
    if (depth.empty() || depth.type() != CV_32FC1)
        CV_Error(Error::StsBadArg,
                 format("%s: depth must be a non-empty CV_32FC1 map in metres, got "
                        "%s",
                        fn, depth.empty() ? "an empty Mat" : typeToString(depth.type()).c_str()));
}

void colorizeDepth(InputArray depth_, OutputArray bgr, double minDepth, double maxDepth, int colormap)
{
    const Mat depth = depth_.getMat();
    checkDepthMap(depth, "colorizeDepth");
    if (minDepth == 0 || maxDepth == 0)
    {
        std::vector<float> valid;
        for (int y = 0; y < depth.rows; y++)
            for (int x = 0; x < depth.cols; x++)
                if (validDepth(depth.at<float>(y, x)))
                    valid.push_back(depth.at<float>(y, x));
        if (!valid.empty())
        {
            // Percentiles rather than min/max: one stray pixel should not wash out the picture.
            auto percentile = [&](double q) {
                const size_t k = std::min(valid.size() - 1, (size_t)(q * (valid.size() - 1) + 0.5));
                std::nth_element(valid.begin(), valid.begin() + k, valid.end());
                return (double)valid[k];
            };
            if (minDepth == 0)
                minDepth = percentile(0.02);
            if (maxDepth == 0)
                maxDepth = percentile(0.98);
        }
    }
    if (!(maxDepth > minDepth))
        maxDepth = minDepth + 1e-3;

    // Near is warm: map maxDepth -> 0 and minDepth -> 255 of the colormap.
    Mat gray(depth.size(), CV_8U), valid(depth.size(), CV_8U);
    const double scale = 255.0 / (maxDepth - minDepth);
    for (int y = 0; y < depth.rows; y++)
        for (int x = 0; x < depth.cols; x++)
        {
            const float d = depth.at<float>(y, x);
            valid.at<uchar>(y, x) = validDepth(d) ? 255 : 0;
            gray.at<uchar>(y, x) = saturate_cast<uchar>((maxDepth - d) * scale);
        }
    Mat colored;
    applyColorMap(gray, colored, colormap);
    bgr.create(depth.size(), CV_8UC3);
    Mat out = bgr.getMat();
    out.setTo(Scalar::all(0));
    colored.copyTo(out, valid);
}

void depthToPointCloud(InputArray depth_, InputArray cameraMatrix_, OutputArray xyz_)
{
    const Mat depth = depth_.getMat();
    checkDepthMap(depth, "depthToPointCloud");
    Mat K;
    cameraMatrix_.getMat().convertTo(K, CV_64F);
    if (K.rows != 3 || K.cols != 3)
        CV_Error(Error::StsBadArg, "depthToPointCloud: cameraMatrix must be 3x3 [fx 0 cx; 0 fy cy; 0 0 1]");
    const double fx = K.at<double>(0, 0), fy = K.at<double>(1, 1);
    const double cx = K.at<double>(0, 2), cy = K.at<double>(1, 2);
    if (!(fx > 0) || !(fy > 0))
        CV_Error(Error::StsBadArg,
                 format("depthToPointCloud: focal lengths must be > 0, got fx=%g fy=%g", fx, fy));

    xyz_.create(depth.size(), CV_32FC3);
    Mat xyz = xyz_.getMat();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int v = 0; v < depth.rows; v++)
        for (int u = 0; u < depth.cols; u++)
        {
            const float z = depth.at<float>(v, u);
            xyz.at<Vec3f>(v, u) = validDepth(z)
                                      ? Vec3f((float)((u - cx) * z / fx), (float)((v - cy) * z / fy), z)
                                      : Vec3f(nan, nan, nan);
        }
}

void writePointCloudPLY(const String& path, InputArray xyz_, InputArray bgr_)
{
    const Mat xyz = xyz_.getMat();
    if (xyz.empty() || xyz.type() != CV_32FC3)
        CV_Error(Error::StsBadArg,
                 "writePointCloudPLY: xyz must be a non-empty CV_32FC3 map (see depthToPointCloud)");
    const Mat bgr = bgr_.getMat();
    if (!bgr.empty() && (bgr.type() != CV_8UC3 || bgr.size() != xyz.size()))
        CV_Error(Error::StsBadArg, "writePointCloudPLY: bgr must be a CV_8UC3 image of the xyz map's size");

    size_t count = 0;
    for (int y = 0; y < xyz.rows; y++)
        for (int x = 0; x < xyz.cols; x++)
            count += std::isfinite(xyz.at<Vec3f>(y, x)[2]) ? 1 : 0;

    std::ofstream out(path);
    if (!out)
        CV_Error(Error::StsError, format("writePointCloudPLY: cannot write '%s' (does the folder exist "
                                         "and is it writable?)",
                                         path.c_str()));
    out << "ply\nformat ascii 1.0\nelement vertex " << count
        << "\nproperty float x\nproperty float y\nproperty float z\n";
    if (!bgr.empty())
        out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    out << "end_header\n";
    for (int y = 0; y < xyz.rows; y++)
        for (int x = 0; x < xyz.cols; x++)
        {
            const Vec3f p = xyz.at<Vec3f>(y, x);
            if (!std::isfinite(p[2]))
                continue;
            out << p[0] << ' ' << p[1] << ' ' << p[2];
            if (!bgr.empty())
            {
                const Vec3b c = bgr.at<Vec3b>(y, x);
                out << ' ' << (int)c[2] << ' ' << (int)c[1] << ' ' << (int)c[0];
            }
            out << '\n';
        }
    out.flush();
    if (!out)
        CV_Error(Error::StsError,
                 format("writePointCloudPLY: writing '%s' failed (disk full?)", path.c_str()));
}

}}  // namespace cv::tstdepth
