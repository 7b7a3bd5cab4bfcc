// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// libFuzzer target: arbitrary bytes as one of NYU Depth V2's raw Kinect frames (a 16-bit PGM with
// little-endian samples), which readDepth(DEPTH_NYU_RAW_DISPARITY) parses itself rather than
// through OpenCV's codecs. It must return metres >= 0 (0 = no measurement) or throw
// cv::Exception; anything else (a crash, a sanitizer report, a hang, > -rss_limit_mb) is a finding.
#include <opencv2/tstdepth.hpp>
#include "fuzz_file.hpp"

#include <cstdlib>

static std::string g_path;

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    initFuzzTarget();
    g_path = fuzzScratchPath("pgm", ".pgm");
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    if (!writeFuzzFile(g_path, data, size))
        return 0;
    try
    {
        requireMetres(cv::tstdepth::readDepth(g_path, cv::tstdepth::DEPTH_NYU_RAW_DISPARITY));
        fuzzTrace("fuzz_nyu_raw_pgm", "accepted");
    }
    catch (const cv::Exception& e)
    {
        fuzzTrace("fuzz_nyu_raw_pgm", "rejected: " + e.msg);
    }
    return 0;
}
