// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// libFuzzer target: arbitrary bytes as a NumPy .npy file, read the four ways the library reads
// one: loadNpy() (image shapes), loadNpyBlob() (any shape), readDepth() (ground truth in metres)
// and readColorImage() (an RGB image). Each must return a well-formed Mat or throw cv::Exception; anything else (a crash, a
// sanitizer report, another exception type, a hang, > -rss_limit_mb) is a finding.
#include <opencv2/tstdepth.hpp>
#include "fuzz_file.hpp"

#include <cstdlib>

static std::string g_path;

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    initFuzzTarget();
    g_path = fuzzScratchPath("npy", ".npy");
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    if (!writeFuzzFile(g_path, data, size))
        return 0;
    try
    {
        const cv::Mat m = cv::tstdepth::loadNpy(g_path);
        if (m.dims != 2 || (!m.empty() && !m.data))
            std::abort();
        fuzzTrace("fuzz_npy_file", "accepted");
    }
    catch (const cv::Exception& e)
    {
        fuzzTrace("fuzz_npy_file", "rejected: " + e.msg);
    }
    try
    {
        const cv::Mat blob = cv::tstdepth::loadNpyBlob(g_path);
        if (blob.dims < 2 || blob.channels() != 1 || (!blob.empty() && !blob.data))
            std::abort();
    }
    catch (const cv::Exception&)
    {}
    try
    {
        requireMetres(cv::tstdepth::readDepth(g_path));
    }
    catch (const cv::Exception&)
    {}
    try
    {
        const cv::Mat img = cv::tstdepth::readColorImage(g_path);
        if (img.type() != CV_8UC3)
            std::abort();
    }
    catch (const cv::Exception&)
    {}
    return 0;
}
