// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// libFuzzer target: arbitrary bytes as a camera intrinsics file (YAML, JSON or XML by the first
// byte). readCameraIntrinsics() must either return a valid matrix and size or throw cv::Exception;
// anything else (a crash, a sanitizer report, another exception type) is a finding.
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/tstdepth.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <unistd.h>

static std::string g_base;

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    g_base = "/tmp/tstdepth_fuzz_camera_" + std::to_string((long)getpid());
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    static const char* const ext[] = {".yml", ".json", ".xml"};
    const std::string path = g_base + ext[size ? data[0] % 3 : 0];
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f)
        return 0;
    if (size > 1)
        std::fwrite(data + 1, 1, size - 1, f);
    std::fclose(f);
    try
    {
        cv::Matx33d K;
        cv::Size imageSize;
        cv::tstdepth::readCameraIntrinsics(path, K, imageSize);
        if (!(K(0, 0) > 0) || !(K(1, 1) > 0) || !std::isfinite(K(0, 2)) || K(2, 2) != 1 || imageSize.width < 0)
            std::abort();  // accepted something the contract rejects
    }
    catch (const cv::Exception&) {}
    return 0;
}
