// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// libFuzzer target: arbitrary bytes as a KITTI file; the first byte picks which.
//   0: an object-benchmark calibration file (readKittiCalibration), then a fixed scan projected with it;
//   1: a raw-layout calibration folder, the bytes as both calib_cam_to_cam.txt and calib_velo_to_cam.txt;
//   2: a Velodyne .bin scan (readVelodyneScan), projected with KITTI's object-benchmark calibration.
// Each must return well-formed matrices and a depth map of metres >= 0 (0 = no point), or throw
// cv::Exception; anything else (a crash, a sanitizer report, another exception type, a hang) is a finding.
#include <opencv2/tstdepth.hpp>
#include "fuzz_file.hpp"

#include <cstdlib>
#include <sys/stat.h>

namespace tst = cv::tstdepth;

static std::string g_file, g_dir;
static tst::KittiCalibration g_calib;  // the committed frame 000000's P2, R0_rect, Tr_velo_to_cam
static cv::Mat g_points;  // a few points in front of the car, one behind, one far off

static const cv::Size kImage(124, 38);  // KITTI's 1242 x 375 image at a tenth, to keep runs fast

static void checkDepth(const cv::Mat& d)
{
    if (d.size() != kImage)
        std::abort();
    requireMetres(d);
}

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    initFuzzTarget();
    g_file = fuzzScratchPath("kitti", ".txt");
    g_dir = fuzzScratchPath("kitti", "_raw");
    mkdir(g_dir.c_str(), 0700);
    const double P2[12] = {70.70493, 0,           60.40814, 4.575831, 0, 70.70493,
                           18.05066, -0.03454157, 0,        0,        1, 0.004981016};
    const double R0[9] = {0.9999128,    0.01009263,  -0.008511932, -0.01012729, 0.9999406,
                          -0.004037671, 0.008470675, 0.004123522,  0.9999556};
    const double Tr[12] = {0.006927964, -0.9999722,  -0.002757829, -0.02457729, -0.001162982, 0.002749836,
                           -0.9999955,  -0.06127237, 0.9999753,    0.006931141, -0.001143899, -0.3321029};
    g_calib.P = cv::Mat(3, 4, CV_64F, (void*)P2).clone();
    g_calib.R_rect = cv::Mat(3, 3, CV_64F, (void*)R0).clone();
    g_calib.Tr_velo_to_cam = cv::Mat(3, 4, CV_64F, (void*)Tr).clone();
    g_points = (cv::Mat_<float>(4, 4) << 10, 0, 0, 1, 20, 2, -1, 0.5f, -5, 0, 0, 1, 1e30f, 1e30f, 1e30f, 0);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    if (size == 0)
        return 0;
    const int mode = data[0] % 3;
    try
    {
        cv::Mat depth;
        if (mode == 2)
        {
            if (!writeFuzzFile(g_file, data + 1, size - 1))
                return 0;
            const cv::Mat scan = tst::readVelodyneScan(g_file);
            if (scan.cols != 4 || scan.type() != CV_32FC1 || (size_t)scan.rows * 16 != size - 1)
                std::abort();
            tst::projectVelodyne(scan, g_calib, kImage, depth);
        }
        else
        {
            std::string path = g_file;
            if (mode == 1)
            {
                path = g_dir;
                if (!writeFuzzFile(g_dir + "/calib_cam_to_cam.txt", data + 1, size - 1) ||
                    !writeFuzzFile(g_dir + "/calib_velo_to_cam.txt", data + 1, size - 1))
                    return 0;
            }
            else if (!writeFuzzFile(g_file, data + 1, size - 1))
                return 0;
            const tst::KittiCalibration c = tst::readKittiCalibration(path, 2);
            if (c.P.size() != cv::Size(4, 3) || c.R_rect.size() != cv::Size(3, 3) ||
                c.Tr_velo_to_cam.size() != cv::Size(4, 3))
                std::abort();
            tst::projectVelodyne(g_points, c, kImage, depth);
        }
        checkDepth(depth);
        fuzzTrace("fuzz_kitti_files", "accepted");
    }
    catch (const cv::Exception& e)
    {
        fuzzTrace("fuzz_kitti_files", "rejected: " + e.msg);
    }
    return 0;
}
