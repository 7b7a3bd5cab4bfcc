// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// TST and TST-S end to end (DepthEstimator::estimate: preprocessing, network, resize back) and the
// bare network forward, at the four resolutions of the paper. Uses the bundled models in models/
// (their weights do not change the cost).
#include "perf_precomp.hpp"

#include <opencv2/core/utils/logger.hpp>
#include <cstdlib>
#include <map>

namespace opencv_test { namespace {

// TSTDEPTH_PERF_MODELS_DIR=DIR times DIR/tst.onnx and DIR/tst-s.onnx instead (e.g. exports with
// or without --fused-ops: perf/compare_peers.py writes both forms of the same weights).
static std::string modelPath(const std::string& variant)
{
    const char* dir = std::getenv("TSTDEPTH_PERF_MODELS_DIR");
    return std::string(dir && *dir ? dir : TSTDEPTH_MODELS_DIR) +
           (variant == "TST" ? "/tst.onnx" : "/tst-s.onnx");
}

// Height x width as the paper writes them: NYU 240x320 / 480x640, KITTI 192x640 / 384x1280.
static const Size kPaperSizes[] = {Size(320, 240), Size(640, 480), Size(640, 192), Size(1280, 384)};

struct TstModel_Size : perf::TestBaseWithParam<std::tuple<std::string, int>>
{
    void timeEstimate(const std::string& model);
    void timeNetworkForward(int precision);
};

// estimate() of `model` at the size of the test's parameter: 8-bit image in, depth at its size out.
void TstModel_Size::timeEstimate(const std::string& model)
{
    utils::logging::setLogLevel(utils::logging::LOG_LEVEL_ERROR);
    const Size size = kPaperSizes[std::get<1>(GetParam())];
    tstdepth::DepthEstimator::Params params;
    params.inputSize = size;
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(model, params);
    Mat image(size, CV_8UC3), depth;
    declare.in(image, WARMUP_RNG);
    est->estimate(image, depth);  // first forward allocates and fuses: not a steady-state sample
    TEST_CYCLE() est->estimate(image, depth);
}

PERF_TEST_P(TstModel_Size, estimate,
            testing::Combine(testing::Values("TST", "TST-S"), testing::Values(0, 1, 2, 3)))
{
    timeEstimate(modelPath(std::get<0>(GetParam())));
    SANITY_CHECK_NOTHING();
}

// The bare forward at `precision` (PRECISION_FP32, or BF16 / INT8 where the CPU has them).
void TstModel_Size::timeNetworkForward(int precision)
{
    const std::tuple<std::string, int> param = GetParam();
    utils::logging::setLogLevel(utils::logging::LOG_LEVEL_ERROR);
    const Size size = kPaperSizes[std::get<1>(param)];
    dnn::Net net = dnn::readNetFromONNX(modelPath(std::get<0>(param)));
    tstdepth::setPrecision(net, precision);
    Mat blob(std::vector<int>{1, 3, size.height, size.width}, CV_32F);
    declare.in(blob, WARMUP_RNG);
    net.setInput(blob);
    net.forward();
    TEST_CYCLE() net.forward();
    // The per-layer-type breakdown: `--perf_layer_profile` is not an OpenCV flag, so print it
    // from cv::dnn's own profile whenever the test runs.
    std::vector<double> timings;
    const double totalMs = net.getPerfProfile(timings) * 1000.0 / getTickFrequency();
    std::map<std::string, double> byType;
    std::vector<String> names = net.getLayerNames();
    for (size_t i = 0; i < names.size() && i < timings.size(); i++)  // both in layer-id order
        byType[net.getLayer(net.getLayerId(names[i]))->type] += timings[i] * 1000.0 / getTickFrequency();
    std::cout << "[ PROFILE  ] last forward " << totalMs << " ms:";
    for (const auto& kv : byType)
        if (kv.second > 0.05 * totalMs)
            std::cout << " " << kv.first << " " << cv::format("%.1f", kv.second) << " ms";
    std::cout << std::endl;
}

PERF_TEST_P(TstModel_Size, network_forward,
            testing::Combine(testing::Values("TST", "TST-S"), testing::Values(0, 1, 2, 3)))
{
    timeNetworkForward(tstdepth::PRECISION_FP32);
    SANITY_CHECK_NOTHING();
}

// The outdoor models users run on KITTI-like frames (the indoor architecture with other weights and
// a max depth of 80 m), at the two KITTI sizes they are trained for.
PERF_TEST_P(TstModel_Size, estimate_kitti_model,
            testing::Combine(testing::Values("TST", "TST-S"), testing::Values(2, 3)))
{
    const std::string file = std::get<0>(GetParam()) == "TST" ? "/tst_kitti.onnx" : "/tst-s_kitti.onnx";
    timeEstimate(TSTDEPTH_MODELS_DIR + file);
    SANITY_CHECK_NOTHING();
}

// The same at PRECISION_BF16 (the speed work's stretch goal: the convolutions' GEMMs in bfloat16).
PERF_TEST_P(TstModel_Size, network_forward_bf16,
            testing::Combine(testing::Values("TST", "TST-S"), testing::Values(0, 1, 2, 3)))
{
    if (!tstdepth::isPrecisionSupported(tstdepth::PRECISION_BF16))
        GTEST_SKIP() << "no AVX512-BF16 here";
    timeNetworkForward(tstdepth::PRECISION_BF16);
    SANITY_CHECK_NOTHING();
}

// And at PRECISION_INT8 (the 1x1 and im2col GEMMs in int8 on AVX512-VNNI).
PERF_TEST_P(TstModel_Size, network_forward_int8,
            testing::Combine(testing::Values("TST", "TST-S"), testing::Values(0, 1, 2, 3)))
{
    if (!tstdepth::isPrecisionSupported(tstdepth::PRECISION_INT8))
        GTEST_SKIP() << "no AVX512-VNNI here";
    timeNetworkForward(tstdepth::PRECISION_INT8);
    SANITY_CHECK_NOTHING();
}

}}  // namespace
