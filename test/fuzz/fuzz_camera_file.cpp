// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// libFuzzer target: arbitrary bytes as a camera intrinsics file (YAML, JSON or XML by the first
// byte). readCameraIntrinsics() must either return a valid matrix and size or throw cv::Exception;
// anything else (a crash, a sanitizer report, another exception type) is a finding.
#include <opencv2/tstdepth.hpp>
#include "fuzz_file.hpp"

#include <cmath>
#include <cstdlib>

static std::string g_base;

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    initFuzzTarget();
    g_base = fuzzScratchPath("camera", "");
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    static const char* const ext[] = {".yml", ".json", ".xml"};
    const std::string path = g_base + ext[size ? data[0] % 3 : 0];
    if (!writeFuzzFile(path, size ? data + 1 : data, size ? size - 1 : 0))
        return 0;
    try
    {
        cv::Matx33d K;
        cv::Size imageSize;
        cv::tstdepth::readCameraIntrinsics(path, K, imageSize);
        if (!(K(0, 0) > 0) || !(K(1, 1) > 0) || !std::isfinite(K(0, 2)) || K(2, 2) != 1 ||
            imageSize.width < 0)
            std::abort();  // accepted something the contract rejects
        fuzzTrace("fuzz_camera_file", "accepted");
    }
    catch (const cv::Exception& e)
    {
        fuzzTrace("fuzz_camera_file", "rejected: " + e.msg);
    }
    return 0;
}
