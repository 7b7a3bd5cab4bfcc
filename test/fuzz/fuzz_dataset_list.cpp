// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// libFuzzer target: arbitrary bytes as a dataset list file (DepthDataset::createFromList), the
// first byte picking the depth encoding. The list sits in a scratch folder that holds a small
// colour image, 16-bit and float depth maps, and a KITTI Velodyne scan with its calibration, so
// that lines naming them load for real. The reader must give samples of the documented types
// (8-bit BGR, metres >= 0) or throw cv::Exception; anything else is a finding.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/tstdepth.hpp>
#include "fuzz_file.hpp"

#include <cstdlib>
#include <fstream>
#include <sys/stat.h>

namespace tst = cv::tstdepth;

static std::string g_dir, g_list;

static void checkSample(const tst::DepthSample& s)
{
    if (s.image.type() != CV_8UC3 || s.image.empty())
        std::abort();
    requireMetres(s.depth);
}

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    initFuzzTarget();
    g_dir = fuzzScratchPath("list", "");
    g_list = g_dir + "/list.txt";
    for (const std::string& d : {g_dir, g_dir + "/velodyne", g_dir + "/calib"})
        mkdir(d.c_str(), 0700);
    cv::Mat rgb(6, 8, CV_8UC3, cv::Scalar(20, 120, 220)), mm(6, 8, CV_16U, cv::Scalar(2500));
    mm.at<ushort>(0, 0) = 0;
    cv::imwrite(g_dir + "/rgb.png", rgb);
    cv::imwrite(g_dir + "/depth.png", mm);
    tst::saveNpy(g_dir + "/depth.npy", cv::Mat(6, 8, CV_32F, cv::Scalar(1.5f)));
    const float points[8] = {10, 0, 0, 1, 20, 1, -1, 0.5f};
    std::ofstream(g_dir + "/velodyne/000000.bin", std::ios::binary)
        .write((const char*)points, sizeof(points));
    std::ofstream(g_dir + "/calib/000000.txt") << "P2: 7 0 4 0 0 7 3 0 0 0 1 0\nR0_rect: 1 0 0 0 1 0 0 0 "
                                                  "1\nTr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n";
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    if (size == 0 || !writeFuzzFile(g_list, data + 1, size - 1))
        return 0;
    const int encoding = data[0] % 9;  // DEPTH_AUTO .. DEPTH_KITTI_VELODYNE
    try
    {
        cv::Ptr<tst::DepthDataset> ds = tst::DepthDataset::createFromList(g_list, encoding);
        if (ds->size() < 1 || ds->skipped() < 0)
            std::abort();
        std::string outcome = "accepted";
        for (int i = 0; i < ds->size() && i < 3; i++)
        {
            try
            {
                checkSample(ds->load(i));
            }
            catch (const cv::Exception& e)
            {
                outcome = "rejected: line " + std::to_string(i + 1) + ": " + e.msg;
            }
        }
        fuzzTrace("fuzz_dataset_list", outcome);
    }
    catch (const cv::Exception& e)
    {
        fuzzTrace("fuzz_dataset_list", "rejected: " + e.msg);
    }
    return 0;
}
