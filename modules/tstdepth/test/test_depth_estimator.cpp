// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// DepthEstimator's pre- and postprocessing, with a stand-in network whose "depth" is a known
// function of the pixels: a 1x1 convolution that passes the normalised red channel through.
// With mean 0 and std 1 the expected depth of a pixel is exactly R / 255.
#include "test_precomp.hpp"

#include <opencv2/imgproc.hpp>
#include <cstdio>
#include <fstream>
#include <thread>

namespace opencv_test { namespace {

// A network whose output is input channel `channel` (0 = red: the input is RGB).
static dnn::Net channelNet(int channel)
{
    dnn::LayerParams conv;
    conv.set("kernel_size", 1);
    conv.set("num_output", 1);
    conv.set("bias_term", false);
    Mat W(std::vector<int>{1, 3, 1, 1}, CV_32F, Scalar(0));
    W.ptr<float>()[channel] = 1.f;
    conv.blobs.push_back(W);
    dnn::Net net;
    net.addLayerToPrev("pick", "Convolution", conv);
    return net;
}

static dnn::Net redChannelNet()
{
    return channelNet(0);
}

static tstdepth::DepthEstimator::Params identityParams(Size netSize = Size(64, 48))
{
    tstdepth::DepthEstimator::Params p;
    p.inputSize = netSize;
    p.mean = Scalar::all(0);
    p.std = Scalar::all(1);
    return p;
}

// A BGR image whose red channel is a horizontal ramp 0..255 and the others noise.
static Mat redRamp(Size size)
{
    Mat bgr(size, CV_8UC3);
    RNG rng(1);
    for (int y = 0; y < size.height; y++)
        for (int x = 0; x < size.width; x++)
            bgr.at<Vec3b>(y, x) = Vec3b((uchar)rng.uniform(0, 256), (uchar)rng.uniform(0, 256),
                                        saturate_cast<uchar>(255.0 * x / (size.width - 1)));
    return bgr;
}

TEST(DepthEstimator, output_is_float_depth_at_the_image_size)
{
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(redChannelNet(), identityParams());
    for (const Size& s : {Size(517, 333), Size(2, 2), Size(64, 48), Size(1000, 17)})
    {
        Mat depth;
        est->estimate(redRamp(s), depth);
        EXPECT_EQ(depth.type(), CV_32FC1);
        EXPECT_EQ(depth.size(), s);
    }
}

TEST(DepthEstimator, resizing_does_not_shift_the_depth)
{
    // A linear ramp survives linear resampling in both directions; a shift of even one network
    // pixel (64 across 517 image pixels) would move the values by ~8 / 255.
    const Size imageSize(517, 333);
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(redChannelNet(), identityParams());
    Mat depth;
    est->estimate(redRamp(imageSize), depth);
    double worst = 0;
    for (int y = 0; y < imageSize.height; y++)
        for (int x = 20; x < imageSize.width - 20; x++)  // borders clamp: not a linear region
            worst = std::max(worst, std::abs(depth.at<float>(y, x) - (double)x / (imageSize.width - 1)));
    EXPECT_LT(worst, 1.5 / 255);
}

TEST(DepthEstimator, gray_bgra_16bit_and_float_inputs_are_converted)
{
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(redChannelNet(), identityParams());
    const Mat bgr = redRamp(Size(80, 60));
    Mat reference;
    est->estimate(bgr, reference);

    Mat bgra, bgr16, bgrFloat, gray, depth;
    cvtColor(bgr, bgra, COLOR_BGR2BGRA);
    est->estimate(bgra, depth);
    EXPECT_LE(cv::norm(depth, reference, NORM_INF), 1e-6);

    bgr.convertTo(bgr16, CV_16U, 257.0);  // 255 * 257 = 65535
    est->estimate(bgr16, depth);
    EXPECT_LE(cv::norm(depth, reference, NORM_INF), 1e-5);

    bgr.convertTo(bgrFloat, CV_32F, 1.0 / 255);
    est->estimate(bgrFloat, depth);
    EXPECT_LE(cv::norm(depth, reference, NORM_INF), 1e-5);

    extractChannel(bgr, gray, 2);  // gray = the red ramp: every channel of the RGB input is it
    est->estimate(gray, depth);
    EXPECT_LE(cv::norm(depth, reference, NORM_INF), 1e-6);
}

TEST(DepthEstimator, normalisation_uses_mean_and_std)
{
    tstdepth::DepthEstimator::Params p = identityParams(Size(8, 8));
    p.mean = Scalar(0.25, 0, 0);
    p.std = Scalar(0.5, 1, 1);
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(redChannelNet(), p);
    Mat depth;
    est->estimate(Mat(8, 8, CV_8UC3, Scalar(0, 0, 255)), depth);  // red = 1.0
    EXPECT_NEAR(depth.at<float>(3, 3), (1.0 - 0.25) / 0.5, 1e-6);
}

// Each of the three planes the network sees: the BGR pixel's channel in RGB order, with that
// channel's mean and std (hand-computed: (v / 255 - mean) / std); 8-bit at the network's size
// and 16-bit through a resize (the two paths of the preprocessing).
TEST(DepthEstimator, each_input_plane_is_its_rgb_channel_normalised_by_its_own_mean_and_std)
{
    const double bgr[3] = {51, 102, 204}, mean[3] = {0.1, 0.2, 0.3}, stdev[3] = {0.5, 0.25, 0.125};
    for (int c = 0; c < 3; c++)  // c: R, G, B
    {
        tstdepth::DepthEstimator::Params p = identityParams(Size(8, 8));
        p.mean = Scalar(mean[0], mean[1], mean[2]);
        p.std = Scalar(stdev[0], stdev[1], stdev[2]);
        Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(channelNet(c), p);
        const double expected = (bgr[2 - c] / 255 - mean[c]) / stdev[c];
        Mat depth;
        est->estimate(Mat(8, 8, CV_8UC3, Scalar(bgr[0], bgr[1], bgr[2])), depth);
        EXPECT_NEAR(depth.at<float>(3, 3), expected, 1e-5) << "plane " << c << ", 8-bit";
        est->estimate(Mat(16, 12, CV_16UC3, Scalar(bgr[0] * 257, bgr[1] * 257, bgr[2] * 257)), depth);
        EXPECT_NEAR(depth.at<float>(5, 5), expected, 1e-5) << "plane " << c << ", 16-bit, resized";
    }
}

TEST(DepthEstimator, clamps_to_the_requested_range)
{
    tstdepth::DepthEstimator::Params p = identityParams(Size(32, 8));
    p.minDepth = 0.2;
    p.maxDepth = 0.7;
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(redChannelNet(), p);
    Mat depth;
    est->estimate(redRamp(Size(32, 8)), depth);
    double lo, hi;
    minMaxLoc(depth, &lo, &hi);
    EXPECT_NEAR(lo, 0.2, 1e-6);
    EXPECT_NEAR(hi, 0.7, 1e-6);
}

TEST(DepthEstimator, batch_equals_a_loop_of_single_images)
{
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(redChannelNet(), identityParams());
    std::vector<Mat> images = {redRamp(Size(100, 50)), redRamp(Size(33, 71)),
                               Mat(20, 20, CV_8UC3, Scalar(9, 9, 200))};
    std::vector<Mat> batch;
    est->estimateBatch(images, batch);
    ASSERT_EQ(batch.size(), images.size());
    for (size_t i = 0; i < images.size(); i++)
    {
        Mat single;
        est->estimate(images[i], single);
        ASSERT_EQ(batch[i].size(), images[i].size());
        EXPECT_LE(cv::norm(batch[i], single, NORM_INF), 1e-6) << i;
    }
}

TEST(DepthEstimator, two_estimators_on_two_threads_agree_with_one_thread)
{
    const Mat a = redRamp(Size(320, 240)), b = redRamp(Size(200, 90));
    Ptr<tstdepth::DepthEstimator> e1 = tstdepth::DepthEstimator::create(redChannelNet(), identityParams());
    Ptr<tstdepth::DepthEstimator> e2 = tstdepth::DepthEstimator::create(redChannelNet(), identityParams());
    Mat refA, refB;
    e1->estimate(a, refA);
    e1->estimate(b, refB);
    std::vector<double> errA(20), errB(20);
    std::thread t1([&] {
        for (int i = 0; i < 20; i++)
        {
            Mat d;
            e1->estimate(a, d);
            errA[i] = cv::norm(d, refA, NORM_INF);
        }
    });
    std::thread t2([&] {
        for (int i = 0; i < 20; i++)
        {
            Mat d;
            e2->estimate(b, d);
            errB[i] = cv::norm(d, refB, NORM_INF);
        }
    });
    t1.join();
    t2.join();
    for (int i = 0; i < 20; i++)
    {
        EXPECT_EQ(errA[i], 0.0);
        EXPECT_EQ(errB[i], 0.0);
    }
}

TEST(DepthEstimator, bad_images_are_exceptions)
{
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(redChannelNet(), identityParams());
    Mat depth;
    EXPECT_THROW(est->estimate(Mat(), depth), cv::Exception);
    EXPECT_THROW(est->estimate(Mat(1, 1, CV_8UC3, Scalar::all(1)), depth), cv::Exception);
    EXPECT_THROW(est->estimate(Mat(1, 40, CV_8UC3, Scalar::all(1)), depth), cv::Exception);
    EXPECT_THROW(est->estimate(Mat(10, 10, CV_8UC2, Scalar::all(1)), depth), cv::Exception);
    EXPECT_THROW(est->estimate(Mat(10, 10, CV_64FC3, Scalar::all(0.5)), depth), cv::Exception);
    EXPECT_THROW(est->estimate(Mat(10, 10, CV_8SC3, Scalar::all(1)), depth), cv::Exception);
    Mat withNan(10, 10, CV_32FC3, Scalar::all(0.5));
    withNan.at<Vec3f>(4, 4)[1] = std::numeric_limits<float>::quiet_NaN();
    EXPECT_THROW(est->estimate(withNan, depth), cv::Exception);
    Mat withInf(10, 10, CV_32FC1, Scalar::all(0.5));
    withInf.at<float>(0, 9) = std::numeric_limits<float>::infinity();
    EXPECT_THROW(est->estimate(withInf, depth), cv::Exception);
    std::vector<Mat> none, out;
    EXPECT_THROW(est->estimateBatch(none, out), cv::Exception);
}

TEST(DepthEstimator, bad_params_are_exceptions)
{
    tstdepth::DepthEstimator::Params p = identityParams();
    p.inputSize = Size(0, 480);
    EXPECT_THROW(tstdepth::DepthEstimator::create(redChannelNet(), p), cv::Exception);
    p = identityParams();
    p.std = Scalar(0.2, 0, 0.2);
    EXPECT_THROW(tstdepth::DepthEstimator::create(redChannelNet(), p), cv::Exception);
    p = identityParams();
    p.interpolation = INTER_CUBIC;
    EXPECT_THROW(tstdepth::DepthEstimator::create(redChannelNet(), p), cv::Exception);
    EXPECT_THROW(tstdepth::DepthEstimator::create(dnn::Net(), identityParams()), cv::Exception);
}

// With Params::fx the image is scaled to the model's focal length (tstdepth.focal_x_per_width x
// inputSize.width; NYU's 518.8579 / 640 for models without the metadata, as the stand-in network);
// an axis shorter than inputSize then is padded up to it, a longer one runs as it is: hand-computed
// sizes.
TEST(DepthEstimator, intrinsics_choose_the_network_size_that_matches_the_model_focal_length)
{
    tstdepth::DepthEstimator::Params p = identityParams(Size(320, 240));  // model focal 259.43 px
    Ptr<tstdepth::DepthEstimator> plain = tstdepth::DepthEstimator::create(redChannelNet(), p);
    EXPECT_EQ(plain->getNetworkInputSize(Size(1280, 720)), Size(320, 240));  // no fx: inputSize
    p.fx = 518.8579;  // NYU's Kinect at 640x480
    p.fy = 519.4696;
    Ptr<tstdepth::DepthEstimator> nyu = tstdepth::DepthEstimator::create(redChannelNet(), p);
    EXPECT_EQ(nyu->getNetworkInputSize(Size(640, 480)), Size(320, 240));
    EXPECT_EQ(nyu->getNetworkInputSize(Size(1280, 960)), Size(640, 480));  // the same lens, more pixels
    EXPECT_EQ(nyu->getNetworkInputSize(Size(1280, 240)), Size(640, 240));  // 640x120, the height padded
    p.fx = 2 * 518.8579;  // twice the focal length (half the field of view): 160x120, padded
    p.fy = 2 * 519.4696;
    Ptr<tstdepth::DepthEstimator> tele = tstdepth::DepthEstimator::create(redChannelNet(), p);
    EXPECT_EQ(tele->getNetworkInputSize(Size(640, 480)), Size(320, 240));
    EXPECT_EQ(tele->getNetworkInputSize(Size(2560, 720)), Size(640, 240));  // 640x180, the height padded
    p.fx = 518.8579 / 2;  // half the focal length (a wider view than the model's): all of it, larger
    p.fy = 519.4696 / 2;
    Ptr<tstdepth::DepthEstimator> wide = tstdepth::DepthEstimator::create(redChannelNet(), p);
    EXPECT_EQ(wide->getNetworkInputSize(Size(640, 480)), Size(640, 480));
    p.fx = 518.8579;
    p.fy = 519.4696 / 2;  // non-square pixels: each axis on its own
    Ptr<tstdepth::DepthEstimator> aniso = tstdepth::DepthEstimator::create(redChannelNet(), p);
    EXPECT_EQ(aniso->getNetworkInputSize(Size(640, 480)), Size(320, 480));
    // The depth still comes back at the image's size, unshifted (the ramp of resizing_does_not_shift).
    Mat depth;
    const Size imageSize(517, 333);
    tele->estimate(redRamp(imageSize), depth);
    ASSERT_EQ(depth.size(), imageSize);
    double worst = 0;
    for (int y = 0; y < imageSize.height; y++)
        for (int x = 20; x < imageSize.width - 20; x++)
            worst = std::max(worst, std::abs(depth.at<float>(y, x) - (double)x / (imageSize.width - 1)));
    EXPECT_LT(worst, 3.0 / 255);  // 129 network columns (in 320, padded) across 517 pixels
}

// The padding of a narrow field of view repeats the image (a reflection), so that the network sees
// no frame of constant colour around it: a 9x9 box filter of the red channel over a constant image
// gives that constant right up to the image's edges (zero padding would halve it there).
// A network that is not mirror-symmetric: depth(x) = red(x - 1), a 1x3 filter [1 0 0] (zero padded).
static dnn::Net shiftRightNet()
{
    dnn::LayerParams conv;
    conv.set("kernel_h", 1);
    conv.set("kernel_w", 3);
    conv.set("pad_h", 0);
    conv.set("pad_w", 1);
    conv.set("num_output", 1);
    conv.set("bias_term", false);
    Mat W(std::vector<int>{1, 3, 1, 3}, CV_32F, Scalar(0));
    W.ptr<float>()[0] = 1.f;  // red, tap x - 1
    conv.blobs.push_back(W);
    dnn::Net net;
    net.addLayerToPrev("shift", "Convolution", conv);
    return net;
}

TEST(DepthEstimator, flip_average_is_the_mean_with_the_mirrored_prediction)
{
    // On the red ramp at the network size (no resize), r(x) its red value / 255: plain, r(x - 1);
    // averaged with the mirror, (r(x - 1) + r(x + 1)) / 2, and 0 where the filter reads the padding.
    const Mat image = redRamp(Size(64, 48));
    auto r = [&](int x) { return image.at<Vec3b>(0, x)[2] / 255.0; };
    tstdepth::DepthEstimator::Params p = identityParams();
    Ptr<tstdepth::DepthEstimator> plain = tstdepth::DepthEstimator::create(shiftRightNet(), p);
    p.flipAverage = true;
    Ptr<tstdepth::DepthEstimator> averaged = tstdepth::DepthEstimator::create(shiftRightNet(), p);
    Mat d0, d1;
    plain->estimate(image, d0);
    averaged->estimate(image, d1);
    for (int y = 0; y < 48; y += 7)
        for (int x = 1; x < 63; x++)
        {
            ASSERT_NEAR(d0.at<float>(y, x), r(x - 1), 1e-6) << x;
            ASSERT_NEAR(d1.at<float>(y, x), 0.5 * (r(x - 1) + r(x + 1)), 1e-6) << x;
        }
    // the borders: the padding enters the plain filter at x = 0 and the mirrored one at x = 63
    EXPECT_NEAR(d1.at<float>(0, 0), 0.5 * (0.0 + r(1)), 1e-6);
    EXPECT_NEAR(d1.at<float>(0, 63), 0.5 * (r(62) + 0.0), 1e-6);
}

TEST(DepthEstimator, flip_average_batch_equals_single_images_and_an_explicit_mirror)
{
    // The independent reference: estimate(image) and estimate(mirrored image) mirrored back,
    // averaged by hand; images of other sizes than the network's are resized both ways.
    tstdepth::DepthEstimator::Params p = identityParams();
    Ptr<tstdepth::DepthEstimator> plain = tstdepth::DepthEstimator::create(shiftRightNet(), p);
    p.flipAverage = true;
    Ptr<tstdepth::DepthEstimator> averaged = tstdepth::DepthEstimator::create(shiftRightNet(), p);
    std::vector<Mat> images = {redRamp(Size(64, 48)), redRamp(Size(128, 96)), redRamp(Size(100, 70))};
    std::vector<Mat> batch;
    averaged->estimateBatch(images, batch);
    ASSERT_EQ(batch.size(), images.size());
    for (size_t i = 0; i < images.size(); i++)
    {
        Mat single, a, b, mirrored;
        averaged->estimate(images[i], single);
        plain->estimate(images[i], a);
        flip(images[i], mirrored, 1);
        plain->estimate(mirrored, b);
        flip(b, b, 1);
        const Mat reference = 0.5 * (a + b);
        EXPECT_LE(cv::norm(single, batch[i], NORM_INF), 1e-6) << i;
        // resizing commutes with the mirror up to rounding (half-pixel centres are symmetric)
        EXPECT_LE(cv::norm(single, reference, NORM_INF), 1e-4) << i;
        EXPECT_GT(cv::norm(single, a, NORM_INF), 1e-3) << i;  // and it is not the plain result
    }
}

TEST(DepthEstimator, a_narrow_field_of_view_is_padded_with_the_image)
{
    dnn::LayerParams box;
    box.set("kernel_size", 9);
    box.set("pad", 4);
    box.set("num_output", 1);
    box.set("bias_term", false);
    Mat W(std::vector<int>{1, 3, 9, 9}, CV_32F, Scalar(0));
    const cv::Range redPlane[4] = {cv::Range(0, 1), cv::Range(0, 1), cv::Range::all(), cv::Range::all()};
    W(redPlane).setTo(1.f / 81);
    box.blobs.push_back(W);
    dnn::Net net;
    net.addLayerToPrev("box", "Convolution", box);
    tstdepth::DepthEstimator::Params p = identityParams(Size(320, 240));
    p.fx = 2 * 518.8579;  // a 640x480 image maps to 160x120 inside the 320x240 input
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(net, p);
    Mat depth;
    est->estimate(Mat(480, 640, CV_8UC3, Scalar(0, 0, 102)), depth);  // red 0.4
    double lo, hi;
    minMaxLoc(depth, &lo, &hi);
    EXPECT_NEAR(lo, 0.4, 1e-4);
    EXPECT_NEAR(hi, 0.4, 1e-4);
}

TEST(DepthEstimator, bad_intrinsics_are_exceptions)
{
    tstdepth::DepthEstimator::Params p = identityParams(Size(320, 240));
    for (double fx :
         {-1.0, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()})
    {
        p.fx = fx;
        EXPECT_THROW(tstdepth::DepthEstimator::create(redChannelNet(), p), cv::Exception) << fx;
    }
    p.fx = 0;
    p.fy = 500;  // fy without fx
    EXPECT_THROW(tstdepth::DepthEstimator::create(redChannelNet(), p), cv::Exception);
    p.fy = 0;
    p.fx = 1e6;  // a 640x480 image would shrink below 16 pixels
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(redChannelNet(), p);
    Mat depth;
    EXPECT_THROW(est->estimate(redRamp(Size(640, 480)), depth), cv::Exception);
    p.fx = 518.8579;
    est = tstdepth::DepthEstimator::create(redChannelNet(), p);
    std::vector<Mat> two = {redRamp(Size(640, 480)), redRamp(Size(320, 240))}, out;
    EXPECT_THROW(est->estimateBatch(two, out), cv::Exception);  // one camera: one image size
}

TEST(DepthEstimator, a_network_that_is_not_a_depth_model_is_rejected)
{
    dnn::LayerParams conv;
    conv.set("kernel_size", 1);
    conv.set("num_output", 2);  // two output channels: not a depth map
    conv.set("bias_term", false);
    conv.blobs.push_back(Mat(std::vector<int>{2, 3, 1, 1}, CV_32F, Scalar(1)));
    dnn::Net net;
    net.addLayerToPrev("two", "Convolution", conv);
    EXPECT_THROW(tstdepth::DepthEstimator::create(net, identityParams()), cv::Exception);
}

// ---- model files ---------------------------------------------------------------------------------

static std::string tempPath(const std::string& name)
{
    return cv::tempfile(name.c_str());
}

static void writeBytes(const std::string& path, const std::string& bytes)
{
    std::ofstream(path, std::ios::binary) << bytes;
}

static std::string readBytes(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

static void expectCreateError(const std::string& path, const std::string& fragment)
{
    SCOPED_TRACE(path);
    EXPECT_CV_ERROR(tstdepth::DepthEstimator::create(path), fragment);
}

TEST(DepthEstimatorModelFile, missing_directory_empty_truncated_random_are_clear_errors)
{
    expectCreateError("/nonexistent/tst.onnx", "does not exist");
    expectCreateError("", "no model path");
    expectCreateError(cvtest::findDataDirectory("layers"), "not a regular file");

    const std::string empty = tempPath(".onnx");
    writeBytes(empty, "");
    expectCreateError(empty, "empty");

    const std::string valid = readBytes(cvtest::findDataFile("layers/ffn.onnx"));
    ASSERT_GT(valid.size(), 100u);
    const std::string truncated = tempPath(".onnx");
    writeBytes(truncated, valid.substr(0, valid.size() / 2));
    expectCreateError(truncated, "not a valid ONNX model");

    RNG rng(99);
    std::string noise(4096, '\0');
    for (char& c : noise)
        c = (char)rng.uniform(0, 256);
    const std::string random = tempPath(".onnx");
    writeBytes(random, noise);
    expectCreateError(random, "ONNX");
    for (const std::string& p : {empty, truncated, random})
        std::remove(p.c_str());
}

TEST(DepthEstimatorModelFile, unregistered_custom_ops_are_an_import_error_and_create_registers_them)
{
    const std::string model = cvtest::findDataFile("layers/ffn.onnx");
    dnn::LayerFactory::unregisterLayer(tstdepth::TokenFFNLayer::kType);
    ASSERT_FALSE(dnn::LayerFactory::isLayerRegistered(tstdepth::TokenFFNLayer::kType));
    EXPECT_THROW(dnn::readNetFromONNX(model), cv::Exception);  // plain cv::dnn: a clear error
    tstdepth::registerLayers();
    EXPECT_NO_THROW(dnn::readNetFromONNX(model));
}

TEST(DepthEstimatorModelFile, an_onnx_model_of_another_network_is_rejected)
{
    // A valid ONNX file with the module's ops, but its input is a token, not an N x 3 x H x W image.
    expectCreateError(cvtest::findDataFile("layers/ffn.onnx"), "TST depth model");
}

}}  // namespace
