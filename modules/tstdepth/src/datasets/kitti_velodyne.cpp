// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// KITTI ground truth from raw Velodyne scans (doc/evaluation.md §4.3), as the Eigen-split
// evaluation builds it (Monodepth's generate_depth_map, after the KITTI devkit's MATLAB code).
#include "../precomp.hpp"
#include "opencv2/tstdepth/datasets.hpp"
#include "../file_utils.hpp"

#include <cfloat>
#include <climits>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace cv { namespace tstdepth {

namespace {

typedef std::map<std::string, std::vector<double>> CalibEntries;

// "KEY: v v v ..." lines; lines whose values are not all numbers (calib_time) are skipped.
CalibEntries readCalibFile(const std::string& path)
{
    std::ifstream f(path);
    if (!f)
        CV_Error(Error::StsObjectNotFound, "KITTI calibration file not found: '" + path + "'");
    CalibEntries entries;
    std::string line;
    while (std::getline(f, line))
    {
        const size_t colon = line.find(':');
        if (colon == std::string::npos)
            continue;
        std::stringstream ss(line.substr(colon + 1));
        std::vector<double> values;
        std::string tok;
        bool numeric = true;
        while (ss >> tok)
        {
            char* end = nullptr;
            const double v = std::strtod(tok.c_str(), &end);
            if (end == tok.c_str() || *end)
            {
                numeric = false;
                break;
            }
            values.push_back(v);
        }
        if (numeric && !values.empty())
            entries[line.substr(0, colon)] = values;
    }
    return entries;
}

Mat entryAsMat(const CalibEntries& e, const std::string& key, int rows, int cols, const std::string& path)
{
    auto it = e.find(key);
    if (it == e.end() || (int)it->second.size() != rows * cols)
        CV_Error(Error::StsParseError, format("KITTI calibration '%s' has no %d-value '%s' entry",
                                              path.c_str(), rows * cols, key.c_str()));
    for (double v : it->second)
        if (!std::isfinite(v))
            CV_Error(Error::StsParseError,
                     format("KITTI calibration '%s': '%s' holds a NaN or Inf", path.c_str(), key.c_str()));
    return Mat(rows, cols, CV_64F, (void*)it->second.data()).clone();
}

}  // namespace

KittiCalibration readKittiCalibration(const String& path, int camera)
{
    if (camera != 2 && camera != 3)
        CV_Error(Error::StsOutOfRange,
                 format("KITTI camera must be 2 (image_02) or 3 (image_03), got %d", camera));
    KittiCalibration c;
    if (detail::directoryExists(path))
    {
        // Raw recordings: <date>/calib_cam_to_cam.txt and <date>/calib_velo_to_cam.txt.
        const std::string camFile = detail::joinPath(path, "calib_cam_to_cam.txt");
        const std::string veloFile = detail::joinPath(path, "calib_velo_to_cam.txt");
        const CalibEntries cam = readCalibFile(camFile), velo = readCalibFile(veloFile);
        c.P = entryAsMat(cam, format("P_rect_0%d", camera), 3, 4, camFile);
        c.R_rect = entryAsMat(cam, "R_rect_00", 3, 3, camFile);
        Mat R = entryAsMat(velo, "R", 3, 3, veloFile), T = entryAsMat(velo, "T", 3, 1, veloFile);
        hconcat(R, T, c.Tr_velo_to_cam);
    }
    else
    {
        // Object benchmark: one file per frame.
        const CalibEntries e = readCalibFile(path);
        c.P = entryAsMat(e, format("P%d", camera), 3, 4, path);
        c.R_rect = entryAsMat(e, "R0_rect", 3, 3, path);
        c.Tr_velo_to_cam = entryAsMat(e, "Tr_velo_to_cam", 3, 4, path);
    }
    return c;
}

Mat readVelodyneScan(const String& path)
{
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    if (!f)
        CV_Error(Error::StsObjectNotFound, "Velodyne scan not found: '" + path + "'");
    const std::streamoff bytes = f.tellg();
    if (bytes <= 0 || bytes % 16 || bytes / 16 > INT_MAX)
        CV_Error(Error::StsParseError, format("'%s' is %lld bytes, not a whole number of (x, y, z, "
                                              "reflectance) float32 points",
                                              path.c_str(), (long long)bytes));
    Mat pts((int)(bytes / 16), 4, CV_32F);
    f.seekg(0);
    f.read((char*)pts.data, bytes);
    if (!f)
        CV_Error(Error::StsError, "Reading '" + path + "' failed");
    return pts;
}

void projectVelodyne(InputArray _points, const KittiCalibration& calib, Size imageSize, OutputArray _depth)
{
    Mat points = _points.getMat();
    if (points.channels() != 1 || points.dims != 2 || (points.cols != 3 && points.cols != 4) ||
        (points.depth() != CV_32F && points.depth() != CV_64F))
        CV_Error(Error::StsBadArg, "projectVelodyne: points must be N x 3 or N x 4 float (x, y, z[, r])");
    CV_Assert(calib.P.size() == Size(4, 3) && calib.R_rect.size() == Size(3, 3) &&
              calib.Tr_velo_to_cam.size() == Size(4, 3));
    CV_Assert(imageSize.width > 0 && imageSize.height > 0);
    Mat P, R, T;
    calib.P.convertTo(P, CV_64F);
    calib.R_rect.convertTo(R, CV_64F);
    calib.Tr_velo_to_cam.convertTo(T, CV_64F);
    Mat R4 = Mat::eye(4, 4, CV_64F), T4 = Mat::eye(4, 4, CV_64F);
    R.copyTo(R4(Rect(0, 0, 3, 3)));
    T.copyTo(T4(Rect(0, 0, 4, 3)));
    const Mat M = P * R4 * T4;  // 3x4: Velodyne -> homogeneous pixel
    const double* m = M.ptr<double>();
    Mat pts;
    points.convertTo(pts, CV_64F);

    // NaN marks "no point yet"; the minimum over every point on a pixel is kept, negative ones
    // included, and negatives become 0 at the end, exactly as the reference does.
    Mat depthD(imageSize, CV_64F, Scalar::all(std::numeric_limits<double>::quiet_NaN()));
    for (int i = 0; i < pts.rows; i++)
    {
        const double* p = pts.ptr<double>(i);
        if (p[0] < 0)  // behind the scanner: never in the front cameras' view
            continue;
        const double u = m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3];
        const double v = m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7];
        const double z = m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11];
        // np.round (half to even, what nearbyint does in the default rounding mode), minus one to
        // match the KITTI MATLAB code the reference evaluation reproduces.
        const double x = std::nearbyint(u / z) - 1, y = std::nearbyint(v / z) - 1;
        if (!(x >= 0 && y >= 0 && x < imageSize.width && y < imageSize.height))
            continue;
        double& d = depthD.at<double>((int)y, (int)x);
        if (std::isnan(d) || z < d)
            d = z;
    }
    _depth.create(imageSize, CV_32F);
    Mat depth = _depth.getMat();
    for (int y = 0; y < depth.rows; y++)
    {
        const double* s = depthD.ptr<double>(y);
        float* o = depth.ptr<float>(y);
        for (int x = 0; x < depth.cols; x++)
            o[x] =
                (std::isnan(s[x]) || s[x] < 0 || s[x] > FLT_MAX) ? 0.f : (float)s[x];  // no float: no point
    }
}

Mat readKittiVelodyneDepth(const String& binPath, const String& calibPath, Size imageSize, int camera)
{
    Mat depth;
    projectVelodyne(readVelodyneScan(binPath), readKittiCalibration(calibPath, camera), imageSize, depth);
    return depth;
}

}}  // namespace cv::tstdepth
