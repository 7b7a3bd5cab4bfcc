// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Reliability (doc/reliability.md): odd images through the real bundled model, huge
// images in bounded memory, models that parse but are wrong (test/data/bad/, made by
// tools/make_bad_fixtures.py), threads, and memory that must not grow over many calls.
#include "test_precomp.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <atomic>
#include <cstdio>
#include <functional>
#include <cstring>
#include <fstream>
#include <thread>
#include <unistd.h>

namespace opencv_test { namespace {

#ifdef TSTDEPTH_SANITIZED_BUILD
const bool kSanitized = true;  // ASan's shadow memory and quarantine make RSS meaningless
#else
const bool kSanitized = false;
#endif

static std::string bundledModel(const char* name = "tst.onnx")
{
    return bundledModelPath(name);
}

static tstdepth::DepthEstimator::Params smallNet(Size s = Size(128, 96))
{
    tstdepth::DepthEstimator::Params p;
    p.inputSize = s;
    return p;
}

// A picture with some structure (gradients, a bright box) so the network output is not flat.
static Mat scene(Size size, int seed = 3)
{
    Mat bgr(size, CV_8UC3);
    for (int y = 0; y < size.height; y++)
        for (int x = 0; x < size.width; x++)
            bgr.at<Vec3b>(y, x) = Vec3b((uchar)(255 * x / std::max(1, size.width - 1)),
                                        (uchar)(255 * y / std::max(1, size.height - 1)),
                                        (uchar)((x * 7 + y * 13 + seed * 31) % 256));
    rectangle(bgr, Rect(size.width / 4, size.height / 3, size.width / 3, size.height / 4),
              Scalar(250, 250, 250), FILLED);
    return bgr;
}

static void expectPlausibleDepth(const Mat& depth, Size size, double maxDepth, const std::string& what)
{
    ASSERT_EQ(depth.type(), CV_32FC1) << what;
    ASSERT_EQ(depth.size(), size) << what;
    EXPECT_TRUE(checkRange(depth, true)) << what << ": NaN/Inf in the depth";
    double lo, hi;
    minMaxLoc(depth, &lo, &hi);
    EXPECT_GT(lo, 0.0) << what;
    EXPECT_LT(hi, maxDepth) << what;
}

static long rssKiB()  // resident set size now, from /proc/self/statm (pages)
{
    std::ifstream f("/proc/self/statm");
    long total = 0, resident = 0;
    f >> total >> resident;
    return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

static long statusKiB(const char* key)  // a "VmHWM:" style line of /proc/self/status
{
    std::ifstream f("/proc/self/status");
    std::string line;
    while (std::getline(f, line))
        if (line.compare(0, strlen(key), key) == 0)
            return std::atol(line.c_str() + strlen(key));
    return -1;
}

static bool resetPeakRss()  // Linux >= 4.0: "5" resets VmHWM to the current RSS
{
    std::ofstream f("/proc/self/clear_refs");
    f << "5";
    f.flush();
    return (bool)f;
}

// ---- images --------------------------------------------------------------------------------------

TEST(Reliability_Image, odd_images_through_the_bundled_model)
{
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(bundledModel(), smallNet());
    const double maxDepth = est->getModelMaxDepth();
    ASSERT_GT(maxDepth, 0);
    Mat depth;
    for (const Size& s : {Size(2, 2), Size(3, 2), Size(2, 5), Size(1000, 3)})
    {
        est->estimate(scene(s), depth);
        expectPlausibleDepth(depth, s, maxDepth, format("%dx%d", s.width, s.height));
    }

    // 8-bit, 16-bit, float, BGRA and gray versions of one picture: the same depth (the network
    // sees the same float pixels), not just "no crash".
    const Mat bgr = scene(Size(200, 150));
    Mat ref, bgr16, bgrF, bgra, gray, grayAs3;
    est->estimate(bgr, ref);
    expectPlausibleDepth(ref, bgr.size(), maxDepth, "8-bit BGR");
    bgr.convertTo(bgr16, CV_16U, 257.0);
    bgr.convertTo(bgrF, CV_32F, 1.0 / 255);
    cvtColor(bgr, bgra, COLOR_BGR2BGRA);
    for (const auto& c :
         {std::make_pair(std::string("16-bit"), bgr16), std::make_pair(std::string("float"), bgrF),
          std::make_pair(std::string("BGRA"), bgra)})
    {
        est->estimate(c.second, depth);
        expectPlausibleDepth(depth, bgr.size(), maxDepth, c.first);
        EXPECT_LE(cv::norm(depth, ref, NORM_INF), 1e-4) << c.first;
    }
    cvtColor(bgr, gray, COLOR_BGR2GRAY);
    cvtColor(gray, grayAs3, COLOR_GRAY2BGR);
    Mat refGray;
    est->estimate(grayAs3, refGray);
    est->estimate(gray, depth);
    expectPlausibleDepth(depth, gray.size(), maxDepth, "gray");
    EXPECT_LE(cv::norm(depth, refGray, NORM_INF), 1e-4);
}

TEST(Reliability_Image, float_images_outside_0_1_are_rejected)
{
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(bundledModel(), smallNet());
    Mat f255;
    scene(Size(40, 30)).convertTo(f255, CV_32F);  // 0-255 floats: a classic mistake
    Mat depth;
    EXPECT_CV_ERROR(est->estimate(f255, depth), "must be in [0, 1]");
    Mat slightly(30, 40, CV_32FC3, Scalar(1.005, 0.5, -0.005));  // within the tolerance: accepted
    EXPECT_NO_THROW(est->estimate(slightly, depth));
}

// The red-channel stand-in network of test_depth_estimator.cpp: depth = R / 255 exactly.
static Ptr<tstdepth::DepthEstimator> redChannelEstimator(Size netSize)
{
    dnn::LayerParams conv;
    conv.set("kernel_size", 1);
    conv.set("num_output", 1);
    conv.set("bias_term", false);
    Mat W(std::vector<int>{1, 3, 1, 1}, CV_32F, Scalar(0));
    W.ptr<float>()[0] = 1.f;
    conv.blobs.push_back(W);
    dnn::Net net;
    net.addLayerToPrev("red", "Convolution", conv);
    tstdepth::DepthEstimator::Params p;
    p.inputSize = netSize;
    p.mean = Scalar::all(0);
    p.std = Scalar::all(1);
    return tstdepth::DepthEstimator::create(net, p);
}

TEST(Reliability_Image, huge_8000x8000_is_correct_in_bounded_memory)
{
    Ptr<tstdepth::DepthEstimator> est = redChannelEstimator(Size(64, 48));
    const Size huge(8000, 8000);
    Mat image(huge, CV_8UC3);
    for (int y = 0; y < huge.height; y++)  // red = horizontal ramp, blue/green = row pattern
    {
        Vec3b* row = image.ptr<Vec3b>(y);
        for (int x = 0; x < huge.width; x++)
            row[x] = Vec3b((uchar)(y % 251), (uchar)(y % 7), (uchar)(255 * x / (huge.width - 1)));
    }
    Mat depth;
    est->estimate(Mat(16, 16, CV_8UC3, Scalar::all(1)), depth);  // warm the network up
    depth.release();

    const bool measured = !kSanitized && resetPeakRss();
    const long before = rssKiB();
    est->estimate(image, depth);
    const long peak = statusKiB("VmHWM:");

    ASSERT_EQ(depth.size(), huge);
    ASSERT_EQ(depth.type(), CV_32FC1);
    // Correct: the ramp survives area shrinking to 64 columns and linear enlarging back (the
    // borders clamp, so they are left out), and every row is the same.
    double worst = 0;
    for (int y = 0; y < huge.height; y += 397)
        for (int x = 200; x < huge.width - 200; x += 13)
            worst = std::max(worst, std::abs(depth.at<float>(y, x) - (double)x / (huge.width - 1)));
    EXPECT_LT(worst, 1.5 / 255);

    if (measured)
    {
        // Bounded: the result itself (8000 x 8000 float = 250 000 KiB) plus a working set that
        // does not scale with the image (~16 MB strip, 8000 x 64 x 3 float rows, the network).
        // The old pipeline made two full-size float copies of the image (2 x 750 000 KiB) and a
        // second full-size copy of the depth.
        const long outputKiB = (long)huge.area() * 4 / 1024;
        std::cout << "[ RSS      ] 8000x8000 estimate(): RSS before " << before << " KiB, peak " << peak
                  << " KiB (+" << (peak - before) << " KiB; the output is " << outputKiB << " KiB)"
                  << std::endl;
        EXPECT_LT(peak - before, outputKiB + 80 * 1024);
    }
}

TEST(Reliability_Image, more_than_2_pow_27_pixels_is_a_clear_error)
{
    Ptr<tstdepth::DepthEstimator> est = redChannelEstimator(Size(64, 48));
    Mat tooBig(2, (1 << 26) + 1, CV_8UC1, Scalar(0));  // 134 217 730 pixels
    Mat depth;
    EXPECT_CV_ERROR(est->estimate(tooBig, depth), "megapixels");
    EXPECT_TRUE(depth.empty());
}

TEST(Reliability_Params, a_network_size_whose_buffers_cannot_fit_is_a_clear_error)
{
    // 8000x8000 as the *network* size: the attention map of one head alone would be
    // 62 500 x 62 500 floats (cv::dnn's int element count overflows): refused up front.
    tstdepth::DepthEstimator::Params p;
    p.inputSize = Size(8000, 8000);
    EXPECT_CV_ERROR(tstdepth::DepthEstimator::create(bundledModel(), p), "larger than 4096x4096");
    // 4096x4096: allowed by the size rule, but cv::dnn's buffers would need ~18.7 GB.
    const double ramGB = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGESIZE) / 1e9;
    if (ramGB > 18)
        GTEST_SKIP() << "this machine has " << ramGB << " GB of RAM";
    p.inputSize = Size(4096, 4096);
    EXPECT_CV_ERROR(tstdepth::DepthEstimator::create(bundledModel(), p), "more than this machine's");
}

// ---- models that parse but are wrong (test/data/bad/, tools/make_bad_fixtures.py) -----------------

static std::string createError(const std::string& path)
{
    try
    {
        tstdepth::DepthEstimator::create(path, smallNet(Size(64, 64)));
    }
    catch (const cv::Exception& e)
    {
        return e.msg;
    }
    return "";
}

TEST(Reliability_Model, the_good_control_loads_and_runs)
{
    Ptr<tstdepth::DepthEstimator> est =
        tstdepth::DepthEstimator::create(cvtest::findDataFile("bad/tiny_depth.onnx"), smallNet(Size(64, 64)));
    Mat depth;
    est->estimate(scene(Size(50, 40)), depth);
    expectPlausibleDepth(depth, Size(50, 40), 10.0, "tiny_depth");
}

typedef std::pair<std::string, std::string> BadModel;  // file in test/data/bad, message fragment
class Reliability_BadModel : public testing::TestWithParam<BadModel>
{};

TEST_P(Reliability_BadModel, is_a_cv_exception_with_a_clear_message)
{
    const std::string msg = createError(cvtest::findDataFile("bad/" + GetParam().first + ".onnx"));
    ASSERT_FALSE(msg.empty()) << GetParam().first << " loaded";
    EXPECT_NE(msg.find(GetParam().second), std::string::npos) << msg;
}

INSTANTIATE_TEST_CASE_P(
    /**/, Reliability_BadModel,
    testing::Values(
        BadModel("classifier", "TST depth model"), BadModel("segmenter", "not to a 1x1x64x64 depth map"),
        BadModel("two_outputs", "has 2 outputs"), BadModel("gray_input", "does not accept a 1x3x64x64"),
        BadModel("token_input", "TST depth model"),
        BadModel("attn_missing_num_heads", "required attribute 'num_heads' is missing"),
        BadModel("attn_zero_key_dim", "'key_dim' must be >= 1, got 0"),
        BadModel("attn_negative_heads", "'num_heads' must be >= 1, got -3"),
        BadModel("attn_heads_do_not_divide", "num_heads = 3 does not divide"),
        BadModel("attn_dims_disagree", "num_heads * key_dim"),
        BadModel("attn_huge_heads", "SharedTokenAttention"),
        BadModel("attn_string_heads", "could not import"),
        BadModel("attn_k_weight_wrong_channels", "channels"),
        BadModel("attn_bn_wrong_length", "BatchNorm beta"),
        BadModel("attn_negative_variance", "BatchNorm variance"),
        BadModel("attn_19_blobs", "expects 20 weight blobs"), BadModel("attn_3x3_projection", "k*k = 1"),
        BadModel("ffn_5x5_depthwise", "k*k = 9"), BadModel("ffn_fc2_wrong_hidden", "fc2"),
        BadModel("ffn_fc1_wrong_channels", "channels"),
        // Found by test/fuzz/fuzz_model_loading: an initializer whose raw_data is shorter than its dims
        // declare made OpenCV 4.6's importer read past a heap buffer (ASan report); now rejected.
        BadModel("fuzz_tensor_shorter_than_dims", "bytes of raw data"),
        // Found by test/fuzz/fuzz_model_loading: a Conv whose weight and bias inputs name no tensor made
        // OpenCV 4.6's importer dereference a null pointer (SIGSEGV); now rejected.
        BadModel("fuzz_conv_inputs_name_nothing",
                 "which is no graph input, initializer or earlier node's output"),
        // Found by test/fuzz/fuzz_model_loading: a token grid whose H x W overflows int made
        // SharedTokenAttention's size check itself overflow (UBSan report); now refused as too large.
        BadModel("fuzz_attention_grid_overflows_int", "blob size limit"),
        // Found by test/fuzz/fuzz_model_loading: the same overflow behind a batch of 0 (a dynamic axis at
        // import time), which made the size check's product 0 and the int cast after it undefined
        // (UBSan report); a 0 extent now counts as 1 in the check.
        BadModel("fuzz_attention_zero_batch_hides_overflow", "blob size limit")),
    [](const testing::TestParamInfo<BadModel>& info) { return info.param.first; });

TEST(Reliability_Model, readModel_checks_what_readNetFromONNX_does_not)
{
    // The two fuzz findings crash (or read out of bounds in) plain cv::dnn::readNetFromONNX;
    // readModel() rejects them first, and loads good files like readNetFromONNX.
    for (const char* bad :
         {"bad/fuzz_conv_inputs_name_nothing.onnx", "bad/fuzz_tensor_shorter_than_dims.onnx"})
        EXPECT_THROW(tstdepth::readModel(cvtest::findDataFile(bad)), cv::Exception) << bad;
    EXPECT_THROW(tstdepth::readModel("/nonexistent.onnx"), cv::Exception);
    dnn::Net net = tstdepth::readModel(cvtest::findDataFile("bad/tiny_depth.onnx"));
    EXPECT_FALSE(net.empty());
}

// What `load` writes to this process's stderr (fd 2, where OpenCV's log goes) at OpenCV's default
// log level.
static std::string stderrOf(const std::function<void()>& load)
{
    const cv::utils::logging::LogLevel level =
        cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_WARNING);
    const std::string path = cv::tempfile(".stderr");
    std::fflush(stderr);
    const int saved = ::dup(2);
    FILE* capture = std::fopen(path.c_str(), "w");
    ::dup2(::fileno(capture), 2);
    auto restore = [&] {  // stderr and the log level back as they were, also when load() throws
        std::fflush(stderr);
        ::dup2(saved, 2);
        ::close(saved);
        std::fclose(capture);
        cv::utils::logging::setLogLevel(level);
    };
    try
    {
        load();
    }
    catch (...)
    {
        restore();
        throw;
    }
    restore();
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::remove(path.c_str());
    return text;
}

TEST(Reliability_Model, loading_prints_nothing_on_the_host_stderr)
{
    // OpenCV 4.6's importer warns once per node of the module's domain (~33 for TST) when it is
    // given the file as exported; the module's loader hands it the nodes under their layer names.
    const std::string model = cvtest::findDataFile("bad/tiny_depth.onnx");
    const std::string plain = stderrOf([&] { dnn::readNetFromONNX(model); });
    EXPECT_NE(plain.find("missing dispatch map for domain='tstdepth'"), std::string::npos)
        << "the importer's warning this test guards against no longer appears: " << plain;
    EXPECT_EQ("", stderrOf([&] { tstdepth::readModel(model); }));
    Mat depth;
    EXPECT_EQ("", stderrOf([&] {
                  tstdepth::DepthEstimator::create(model, smallNet(Size(64, 64)))
                      ->estimate(Mat(40, 50, CV_8UC3, Scalar::all(90)), depth);
              }));
    EXPECT_EQ(Size(50, 40), depth.size());
}

// Was silently wrong until readConv() required square kernels: W.size[2] * W.size[3] == 9 let a
// 1x9 (or 9x1) depthwise kernel through, to be run as 3x3.
TEST(Reliability_Model, a_1x9_depthwise_kernel_is_rejected)
{
    const std::string msg = createError(cvtest::findDataFile("bad/ffn_1x9_depthwise.onnx"));
    ASSERT_FALSE(msg.empty()) << "ffn_1x9_depthwise.onnx loaded: its 1x9 kernel would run as 3x3";
    EXPECT_NE(msg.find("3x3 depthwise conv"), std::string::npos) << msg;
}

// ---- threads -------------------------------------------------------------------------------------

TEST(Reliability_Threads, own_estimators_and_one_shared_estimator_match_one_thread)
{
    const int kThreads = 4, kRounds = 3;
    const std::string model = bundledModel();
    std::vector<Mat> images, refs(kThreads);
    for (int t = 0; t < kThreads; t++)
        images.push_back(scene(Size(160 + 24 * t, 120 + 8 * t), t));
    {
        Ptr<tstdepth::DepthEstimator> single = tstdepth::DepthEstimator::create(model, smallNet());
        for (int t = 0; t < kThreads; t++)
            single->estimate(images[t], refs[t]);
    }

    // (a) each thread its own estimator
    std::vector<Ptr<tstdepth::DepthEstimator>> own;
    for (int t = 0; t < kThreads; t++)
        own.push_back(tstdepth::DepthEstimator::create(model, smallNet()));
    // (b) one estimator shared by all threads (estimate() serialises on its mutex)
    Ptr<tstdepth::DepthEstimator> shared = tstdepth::DepthEstimator::create(model, smallNet());

    std::vector<double> errOwn(kThreads, -1), errShared(kThreads, -1);
    std::atomic<int> exceptions(0);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; t++)
        threads.emplace_back([&, t] {
            try
            {
                double eo = 0, es = 0;
                for (int r = 0; r < kRounds; r++)
                {
                    Mat d1, d2;
                    own[t]->estimate(images[t], d1);
                    shared->estimate(images[t], d2);
                    eo = std::max(eo, cv::norm(d1, refs[t], NORM_INF));
                    es = std::max(es, cv::norm(d2, refs[t], NORM_INF));
                    double fwd, total;
                    shared->getLastTimings(fwd, total);
                }
                errOwn[t] = eo;
                errShared[t] = es;
            }
            catch (...)
            {
                exceptions++;
            }
        });
    for (std::thread& th : threads)
        th.join();
    EXPECT_EQ(exceptions.load(), 0);
    for (int t = 0; t < kThreads; t++)
    {
        EXPECT_GE(errOwn[t], 0.0) << t;
        EXPECT_LE(errOwn[t], 1e-5) << "own estimator, thread " << t;
        EXPECT_GE(errShared[t], 0.0) << t;
        EXPECT_LE(errShared[t], 1e-5) << "shared estimator, thread " << t;
    }
}

// ---- memory --------------------------------------------------------------------------------------

TEST(Reliability_Memory, repeated_estimate_does_not_grow_memory)
{
    if (kSanitized)
        GTEST_SKIP() << "RSS under ASan includes its quarantine; LeakSanitizer covers leaks there";
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(bundledModel(), smallNet());
    const Mat a = scene(Size(320, 240), 1), b = scene(Size(200, 150), 2);
    Mat depth;
    std::vector<Mat> batch;
    auto once = [&](int i) {  // alternate sizes and both entry points, as a robot loop would
        est->estimate(i % 2 ? a : b, depth);
        if (i % 10 == 0)
            est->estimateBatch(std::vector<Mat>{a, b}, batch);
    };
    for (int i = 0; i < 30; i++)
        once(i);  // warm-up: cv::dnn allocates its blobs, malloc its arenas
    const long warm = rssKiB();
    const int kIterations = 300;
    for (int i = 0; i < kIterations; i++)
        once(i);
    const long after = rssKiB();
    std::cout << "[ RSS      ] after warm-up " << warm << " KiB, after " << kIterations << " more calls "
              << after << " KiB (" << (after - warm) << " KiB)" << std::endl;
    // A leak of one 240x320 depth map per call would be 90 000 KiB here; allow 4 MiB of noise.
    EXPECT_LT(after - warm, 4 * 1024);
}

}}  // namespace
