// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// libFuzzer target: arbitrary bytes as a model file. readOnnxMetadata() (the module's own
// protobuf walker) and DepthEstimator::create() (which also runs cv::dnn's ONNX importer, the
// custom layers' constructors and the depth-model check) must either succeed or throw
// cv::Exception; a model that loads is run once on a tiny image. Anything else (a crash, a
// sanitizer report, another exception type, a hang, > -rss_limit_mb) is a finding.
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/tstdepth.hpp>
#include "onnx_metadata.hpp"

#include <cstdint>
#include <cstdio>
#include <string>
#include <unistd.h>

static std::string g_path;

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    cv::tstdepth::registerLayers();
    cv::setNumThreads(1);  // the fuzzer runs with -jobs=1 on shared cores
    g_path = "/tmp/tstdepth_fuzz_model_" + std::to_string((long)getpid()) + ".onnx";
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size)
{
    FILE* f = std::fopen(g_path.c_str(), "wb");
    if (!f)
        return 0;
    if (size)
        std::fwrite(data, 1, size, f);
    std::fclose(f);

    try
    {
        cv::tstdepth::readOnnxMetadata(g_path);
    }
    catch (const cv::Exception&)
    {}

    try
    {
        cv::tstdepth::DepthEstimator::Params p;
        p.inputSize = cv::Size(32, 24);  // small: every model that loads is also run
        cv::Ptr<cv::tstdepth::DepthEstimator> est = cv::tstdepth::DepthEstimator::create(g_path, p);
        cv::Mat image(20, 30, CV_8UC3, cv::Scalar(10, 128, 250)), depth;
        est->estimate(image, depth);
        if (depth.size() != image.size() || depth.type() != CV_32FC1)
            __builtin_trap();  // silently wrong output
    }
    catch (const cv::Exception&)
    {}
    return 0;
}
