// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Depth file encodings -> metres (doc/evaluation.md §4). Every path returns CV_32FC1 with 0 where
// the sensor measured nothing, which is what the evaluation treats as invalid.
#include "../precomp.hpp"
#include "opencv2/tstdepth/datasets.hpp"
#include "../file_utils.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <climits>
#include <cmath>
#include <fstream>

namespace cv { namespace tstdepth {

namespace {

const char* encodingName(int encoding)
{
    switch (encoding)
    {
    case DEPTH_AUTO: return "DEPTH_AUTO";
    case DEPTH_MILLIMETRES: return "DEPTH_MILLIMETRES";
    case DEPTH_KITTI_PNG: return "DEPTH_KITTI_PNG";
    case DEPTH_TUM: return "DEPTH_TUM";
    case DEPTH_SUN_RGBD: return "DEPTH_SUN_RGBD";
    case DEPTH_TENTH_MILLIMETRES: return "DEPTH_TENTH_MILLIMETRES";
    case DEPTH_NYU_RAW_DISPARITY: return "DEPTH_NYU_RAW_DISPARITY";
    case DEPTH_METRES: return "DEPTH_METRES";
    case DEPTH_KITTI_VELODYNE: return "DEPTH_KITTI_VELODYNE";
    default: return "unknown";
    }
}

// value / unitsPerMetre in double, rounded once to float: the exact metres of the stored integer
// (convertTo's float scale factor would add a rounding of its own).
Mat scaled16(const Mat& raw, double unitsPerMetre)
{
    Mat d(raw.size(), CV_32F);
    for (int y = 0; y < raw.rows; y++)
    {
        const ushort* s = raw.ptr<ushort>(y);
        float* o = d.ptr<float>(y);
        for (int x = 0; x < raw.cols; x++)
            o[x] = (float)(s[x] / unitsPerMetre);  // 0 stays 0 = invalid
    }
    return d;
}

// Open3D's / the NYU toolbox's conversion of Kinect v1 disparity to metres.
Mat nyuDisparityToMetres(const Mat& disparity)
{
    Mat d(disparity.size(), CV_32F);
    for (int y = 0; y < d.rows; y++)
    {
        const ushort* s = disparity.ptr<ushort>(y);
        float* o = d.ptr<float>(y);
        for (int x = 0; x < d.cols; x++)
        {
            // 2047 is the Kinect's "no return"; values at or past 1092.5 would give z <= 0.
            const double v = s[x];
            o[x] = (s[x] >= 2047 || v >= 1092.5) ? 0.f : (float)(351.3 / (1092.5 - v));
        }
    }
    return d;
}

// NYU's raw .pgm frames store little-endian samples in a big-endian-by-spec format, so OpenCV's
// decoder would return byte-swapped values; parse the header and read the payload ourselves.
Mat readLittleEndianPgm(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f)
        CV_Error(Error::StsObjectNotFound, "Depth file not found: '" + path + "'");
    std::string magic;
    f >> magic;
    auto nextInt = [&]() {
        // PGM allows '#' comments between header fields.
        f >> std::ws;
        while (f.peek() == '#')
        {
            std::string line;
            std::getline(f, line);
            f >> std::ws;
        }
        long v = -1;
        f >> v;
        return v;
    };
    const long w = nextInt(), h = nextInt(), maxval = nextInt();
    if (magic != "P5" || w <= 0 || h <= 0 || maxval < 256 || maxval > 65535 || !f)
        CV_Error(Error::StsParseError, "'" + path +
                                           "' is not a 16-bit binary PGM (P5, maxval > 255) as "
                                           "NYU's raw depth frames are");
    f.get();  // the single whitespace byte after maxval
    if (!f)
        CV_Error(Error::StsParseError, "'" + path + "': truncated PGM payload");
    // Check the declared size against the bytes the file holds before allocating it.
    const long long available = detail::bytesLeft(f);
    if (w > INT_MAX || h > INT_MAX ||
        (unsigned long long)w * (unsigned long long)h > (unsigned long long)available / 2)
        CV_Error(Error::StsParseError,
                 format("'%s': truncated PGM payload (%ld x %ld samples declared, %lld bytes "
                        "present)",
                        path.c_str(), w, h, (long long)available));
    Mat raw((int)h, (int)w, CV_16U);
    f.read((char*)raw.data, (std::streamsize)(raw.total() * 2));
    if ((size_t)f.gcount() != raw.total() * 2)
        CV_Error(Error::StsParseError, "'" + path + "': truncated PGM payload");
    // The host is little-endian, so the bytes are already the values.
    return raw;
}

Mat require16U(const Mat& raw, int encoding)
{
    if (raw.type() != CV_16UC1)
        CV_Error(
            Error::StsUnsupportedFormat,
            format("%s expects a single-channel 16-bit depth image, got type %s: check the depth encoding "
                   "(--depth-encoding) or the file",
                   encodingName(encoding), typeToString(raw.type()).c_str()));
    return raw;
}

}  // namespace

Mat decodeDepth(InputArray _raw, int encoding)
{
    const Mat raw = _raw.getMat();
    if (raw.empty())
        CV_Error(Error::StsBadArg, "decodeDepth: empty depth image");
    switch (encoding)
    {
    case DEPTH_MILLIMETRES: return scaled16(require16U(raw, encoding), 1000.0);
    case DEPTH_KITTI_PNG: return scaled16(require16U(raw, encoding), 256.0);
    case DEPTH_TUM: return scaled16(require16U(raw, encoding), 5000.0);
    case DEPTH_TENTH_MILLIMETRES: return scaled16(require16U(raw, encoding), 10000.0);
    case DEPTH_SUN_RGBD: {
        // SUN RGB-D stores the 13-bit-shifted value rotated by 3 bits.
        Mat r = require16U(raw, encoding).clone();
        for (int y = 0; y < r.rows; y++)
        {
            ushort* p = r.ptr<ushort>(y);
            for (int x = 0; x < r.cols; x++)
                p[x] = (ushort)((p[x] >> 3) | (p[x] << 13));
        }
        return scaled16(r, 1000.0);
    }
    case DEPTH_NYU_RAW_DISPARITY: return nyuDisparityToMetres(require16U(raw, encoding));
    case DEPTH_METRES: {
        if (raw.channels() != 1 || (raw.depth() != CV_32F && raw.depth() != CV_64F))
            CV_Error(Error::StsUnsupportedFormat,
                     format("DEPTH_METRES expects a single-channel float depth map, got type %s",
                            typeToString(raw.type()).c_str()));
        Mat d;
        raw.convertTo(d, CV_32F);
        for (int y = 0; y < d.rows; y++)
        {
            float* p = d.ptr<float>(y);
            for (int x = 0; x < d.cols; x++)
                if (!std::isfinite(p[x]) || p[x] < 0)
                    p[x] = 0.f;
        }
        return d;
    }
    default:
        CV_Error(Error::StsBadArg, format("decodeDepth: encoding %s (%d) cannot decode an in-memory "
                                          "image; name the file's encoding",
                                          encodingName(encoding), encoding));
    }
}

Mat readDepth(const String& path, int encoding)
{
    detail::requireFile(path, "Depth file");
    const std::string ext = detail::lowerExtension(path);
    if (encoding == DEPTH_KITTI_VELODYNE || (encoding == DEPTH_AUTO && ext == ".bin"))
        CV_Error(Error::StsBadArg, "'" + path +
                                       "' is a Velodyne scan: it needs the image size and "
                                       "calibration, use readKittiVelodyneDepth() or readDepthSample()");
    if (encoding == DEPTH_NYU_RAW_DISPARITY)
        return decodeDepth(readLittleEndianPgm(path), encoding);

    Mat raw;
    if (ext == ".npy")
        raw = loadNpy(path);
    else
        raw = imread(path, IMREAD_UNCHANGED | IMREAD_ANYDEPTH);
    if (raw.empty())
        CV_Error(Error::StsError, "Cannot decode depth file '" + path +
                                      "' (not an image OpenCV can "
                                      "read, or a corrupt file)");
    if (encoding == DEPTH_AUTO)
    {
        if (raw.channels() == 1 && (raw.depth() == CV_32F || raw.depth() == CV_64F))
            encoding = DEPTH_METRES;
        else if (raw.type() == CV_16UC1)
            encoding = DEPTH_MILLIMETRES;
        else
            CV_Error(Error::StsUnsupportedFormat,
                     format("Depth file '%s' has type %s: DEPTH_AUTO reads 16-bit single-channel images as "
                            "millimetres and float maps as metres; an 8-bit or colour image is not depth",
                            path.c_str(), typeToString(raw.type()).c_str()));
    }
    try
    {
        return decodeDepth(raw, encoding);
    }
    catch (const cv::Exception& e)
    {
        CV_Error(e.code, "'" + path + "': " + e.err);
    }
}

Mat readColorImage(const String& path)
{
    detail::requireFile(path, "Image file");
    Mat img;
    if (detail::lowerExtension(path) == ".npy")
    {
        Mat rgb = loadNpy(path);
        // uint8 RGB, or float RGB in [0, 1] as image pipelines often save it (FastDepth's rgb.npy).
        if (rgb.type() == CV_32FC3 || rgb.type() == CV_64FC3)
            rgb.convertTo(rgb, CV_8U, 255.0);
        if (rgb.type() != CV_8UC3)
            CV_Error(Error::StsUnsupportedFormat, format("Image '%s': a .npy image must be h x w x 3 "
                                                         "RGB, uint8 or float in [0, 1]; got %s",
                                                         path.c_str(), typeToString(rgb.type()).c_str()));
        cvtColor(rgb, img, COLOR_RGB2BGR);
        return img;
    }
    img = imread(path, IMREAD_COLOR);
    if (img.empty())
        CV_Error(Error::StsError, "Cannot decode image '" + path + "'");
    return img;
}

}}  // namespace cv::tstdepth
