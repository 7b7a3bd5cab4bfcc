// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// A camera's intrinsics from the calibration file OpenCV's tools write, checked before use.
#include "precomp.hpp"
#include "opencv2/tstdepth/camera.hpp"

#include <cmath>

namespace cv { namespace tstdepth {

static void parseCameraFile(const String& path, Matx33d& cameraMatrix, Size& imageSize)
{
    FileStorage fs;
    try
    {
        fs.open(path, FileStorage::READ);
    }
    catch (const cv::Exception& e)
    {
        CV_Error(Error::StsParseError, "camera file '" + path + "' is not a readable OpenCV YAML / XML / JSON "
                                       "file: " + e.msg);
    }
    if (!fs.isOpened())
        CV_Error(Error::StsError, "cannot open camera file '" + path + "' (missing, or not YAML / XML / JSON)");
    const FileNode node = fs["camera_matrix"];
    if (node.empty())
        CV_Error(Error::StsParseError, "camera file '" + path + "' has no camera_matrix (the 3x3 intrinsics "
                                       "calibrateCamera() returns)");
    // Read the nine numbers from the node itself: `node >> Mat` would allocate rows x cols before
    // looking at the data, so a file declaring a huge matrix could exhaust the memory.
    FileNode data = node;
    if (node.isMap())
    {
        const FileNode rows = node["rows"], cols = node["cols"];
        if (!rows.isInt() || !cols.isInt() || (int)rows != 3 || (int)cols != 3)
            CV_Error(Error::StsParseError, "camera file '" + path + "': camera_matrix must be a 3x3 matrix "
                                           "(rows: 3, cols: 3)");
        data = node["data"];
    }
    if (!data.isSeq() || data.size() != 9)
        CV_Error(Error::StsParseError, "camera file '" + path + "': camera_matrix must be a 3x3 matrix of numbers "
                                       "(an opencv-matrix, or a list of 9 numbers)");
    Matx33d M;
    for (int i = 0; i < 9; i++)
    {
        const FileNode v = data[i];
        if (!v.isReal() && !v.isInt())
            CV_Error(Error::StsParseError, "camera file '" + path + "': camera_matrix must be a 3x3 matrix of numbers");
        M.val[i] = (double)v;
    }
    for (int i = 0; i < 9; i++)
        if (!std::isfinite(M.val[i]))
            CV_Error(Error::StsParseError, "camera file '" + path + "': camera_matrix holds a NaN or Inf");
    if (!(M(0, 0) > 0) || !(M(1, 1) > 0))
        CV_Error(Error::StsParseError, format("camera file '%s': the focal lengths fx = %g, fy = %g must be > 0 "
                 "(pixels)", path.c_str(), M(0, 0), M(1, 1)));
    if (M(1, 0) != 0 || M(2, 0) != 0 || M(2, 1) != 0 || M(2, 2) != 1)
        CV_Error(Error::StsParseError, "camera file '" + path + "': camera_matrix is not an intrinsics matrix "
                                       "[fx s cx; 0 fy cy; 0 0 1]");
    const FileNode w = fs["image_width"], h = fs["image_height"];
    Size size;
    if (!w.empty() || !h.empty())
    {
        if (w.empty() || h.empty() || !w.isInt() || !h.isInt())
            CV_Error(Error::StsParseError, "camera file '" + path + "': image_width and image_height must both be "
                                           "integers, or both absent");
        size = Size((int)w, (int)h);
        if (size.width < 1 || size.height < 1)
            CV_Error(Error::StsParseError, format("camera file '%s': image size %dx%d (WxH) must be positive",
                     path.c_str(), size.width, size.height));
    }
    cameraMatrix = M;
    imageSize = size;
}

void readCameraIntrinsics(const String& path, Matx33d& cameraMatrix, Size& imageSize)
{
    try
    {
        parseCameraFile(path, cameraMatrix, imageSize);
    }
    catch (const cv::Exception&)
    {
        throw;
    }
    catch (const std::exception& e)  // OpenCV 4.6's parsers let std::length_error out of malformed files
    {
        CV_Error(Error::StsParseError, "camera file '" + path + "' is not a readable OpenCV YAML / XML / JSON "
                                       "file (" + e.what() + ")");
    }
}

}} // namespace cv::tstdepth
