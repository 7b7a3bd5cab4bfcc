// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The shipped default models (models/, trained on synthetic scenes only; README
// "Accuracy") keep what they were shipped for. test/data/heldout_synth/ holds 10 held-out frames:
// every 20th frame of tstdepth_synth --seed=900002 --size=240x320, a seed never trained or
// validated on. A constant depth equal to each frame's ground-truth median (an oracle no model
// has) gets d1 = 0.47 on them; the trained models must be far above it. This catches untrained or
// swapped weights, broken preprocessing (channel order, mean / std) and a wrong default size,
// none of which the random-weight round-trip tests can see.
#include "test_precomp.hpp"

#include <opencv2/imgcodecs.hpp>
#include <fstream>

namespace opencv_test { namespace {

struct HeldoutFrame
{
    std::string name;
    Mat bgr;
    Mat depth;  // CV_32F metres, 0 = no ground truth
};

static std::vector<HeldoutFrame> loadHeldoutFrames()
{
    const std::string list = cvtest::findDataFile("heldout_synth/list.txt");
    const std::string dir = list.substr(0, list.find_last_of('/') + 1);
    std::ifstream in(list);
    std::vector<HeldoutFrame> frames;
    std::string rgb, depth;
    while (in >> rgb >> depth)
    {
        HeldoutFrame f;
        f.name = rgb;
        f.bgr = imread(dir + rgb, IMREAD_COLOR);
        Mat mm = imread(dir + depth, IMREAD_UNCHANGED);
        CV_Assert(!f.bgr.empty() && mm.type() == CV_16UC1);
        mm.convertTo(f.depth, CV_32F, 1.0 / 1000);
        frames.push_back(f);
    }
    return frames;
}

// Share of valid pixels with max(p/g, g/p) < 1.25, in double (the definition, written out).
static double delta1(const Mat& pred, const Mat& gt)
{
    CV_Assert(pred.size() == gt.size() && pred.type() == CV_32F && gt.type() == CV_32F);
    double hits = 0, n = 0;
    for (int y = 0; y < gt.rows; y++)
        for (int x = 0; x < gt.cols; x++)
        {
            const double g = gt.at<float>(y, x), p = pred.at<float>(y, x);
            if (!(g > 0))
                continue;
            n++;
            hits += std::max(p / g, g / p) < 1.25;
        }
    return n > 0 ? hits / n : 0;
}

static Mat medianConstant(const Mat& gt)
{
    std::vector<float> v;
    for (int i = 0; i < (int)gt.total(); i++)
        if (gt.ptr<float>()[i] > 0)
            v.push_back(gt.ptr<float>()[i]);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return Mat(gt.size(), CV_32F, Scalar(v[v.size() / 2]));
}

static void expectFollowsHeldoutScenes(const std::string& model, const std::string& variant, double minDelta1)
{
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(bundledModelPath(model));
    ASSERT_EQ(est->getMetadata("tstdepth.variant"), variant);
    // The default input size is the training resolution: 480x640 frames of the same scenes score far
    // lower (README), as the network ties depth to the apparent size of things.
    EXPECT_EQ(est->getParams().inputSize, Size(320, 240));
    const std::vector<HeldoutFrame> frames = loadHeldoutFrames();
    ASSERT_EQ(frames.size(), 10u);
    double model1 = 0, oracle1 = 0;
    for (const HeldoutFrame& f : frames)
    {
        Mat pred;
        est->estimate(f.bgr, pred);
        const double d = delta1(pred, f.depth);
        model1 += d / frames.size();
        oracle1 += delta1(medianConstant(f.depth), f.depth) / frames.size();
        std::cout << "    " << f.name << ": d1 " << d << "\n";
    }
    std::cout << model << ": mean d1 " << model1 << " (ground-truth-median constant: " << oracle1 << ")\n";
    EXPECT_GE(model1, minDelta1);
    EXPECT_GE(model1, oracle1 + 0.15);
}

TEST(Tstdepth_BundledModels, tst_follows_heldout_synthetic_scenes)
{
    expectFollowsHeldoutScenes("tst.onnx", "TST", 0.74);  // measured 0.793 when shipped
}

TEST(Tstdepth_BundledModels, tst_s_follows_heldout_synthetic_scenes)
{
    expectFollowsHeldoutScenes("tst-s.onnx", "TST-S", 0.62);  // measured 0.683 when shipped
}

static double heldoutMeanDelta1(const std::string& model, int precision)
{
    tstdepth::DepthEstimator::Params params;
    params.precision = precision;
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(bundledModelPath(model), params);
    const std::vector<HeldoutFrame> frames = loadHeldoutFrames();
    double mean = 0;
    for (const HeldoutFrame& f : frames)
    {
        Mat pred;
        est->estimate(f.bgr, pred);
        mean += delta1(pred, f.depth) / frames.size();
    }
    return mean;
}

// The speed work's bar for a reduced-precision path: a d1 loss <= 0.005 against float32. Here on the 10 bundled
// held-out frames; scripts/evaluate_models.sh measures the 200-frame split (README).
static void expectBf16KeepsDelta1(const std::string& model)
{
    if (!tstdepth::isPrecisionSupported(tstdepth::PRECISION_BF16))
        GTEST_SKIP() << "this CPU has no AVX512-BF16";
    const double fp32 = heldoutMeanDelta1(model, tstdepth::PRECISION_FP32);
    const double bf16 = heldoutMeanDelta1(model, tstdepth::PRECISION_BF16);
    std::cout << model << ": mean d1 FP32 " << fp32 << ", BF16 " << bf16 << "\n";
    // a loss of at most 0.005 (measured: TST -0.0005, TST-S +0.0045 on these 10 frames); a gain
    // that large would be as suspicious as a loss
    EXPECT_LE(fp32 - bf16, 0.005);
    EXPECT_LE(bf16 - fp32, 0.02);
}

TEST(Tstdepth_BundledModels, tst_bf16_keeps_heldout_delta1)
{
    expectBf16KeepsDelta1("tst.onnx");
}
TEST(Tstdepth_BundledModels, tst_s_bf16_keeps_heldout_delta1)
{
    expectBf16KeepsDelta1("tst-s.onnx");
}

// Two focal lengths of one scene: a central crop of a frame is what a camera with the same focal
// length but a narrower field of view sees. Told the crop's focal length (Params::fx), the
// estimator shows the network the crop at the model's focal length, and the depth over the crop
// agrees with the whole frame's; without it the crop is enlarged to the input size, everything
// looks twice as large, and the depth comes out far too near.
TEST(Tstdepth_BundledModels, tst_depth_is_the_same_through_two_focal_lengths)
{
    const std::string model = bundledModelPath("tst.onnx");
    const std::vector<HeldoutFrame> frames = loadHeldoutFrames();
    tstdepth::DepthEstimator::Params withFx;
    withFx.fx = 518.8579 * 320 / 640;  // the 240x320 frames' focal length (NYU's camera)
    Ptr<tstdepth::DepthEstimator> plain = tstdepth::DepthEstimator::create(model);
    Ptr<tstdepth::DepthEstimator> told = tstdepth::DepthEstimator::create(model, withFx);
    double ratioTold = 0, ratioPlain = 0;
    for (const HeldoutFrame& f : frames)
    {
        const Rect crop(f.bgr.cols / 4, f.bgr.rows / 4, f.bgr.cols / 2, f.bgr.rows / 2);
        Mat whole, cropTold, cropPlain;
        plain->estimate(f.bgr, whole);
        told->estimate(f.bgr(crop).clone(), cropTold);
        plain->estimate(f.bgr(crop).clone(), cropPlain);
        ASSERT_EQ(told->getNetworkInputSize(crop.size()), crop.size());
        ratioTold += mean(cropTold)[0] / mean(whole(crop))[0] / frames.size();
        ratioPlain += mean(cropPlain)[0] / mean(whole(crop))[0] / frames.size();
    }
    std::cout << "crop / whole-frame mean depth: with fx " << ratioTold << ", without " << ratioPlain << "\n";
    // The crop also loses the room around it, which the network uses, so the bar is "much closer
    // to 1" (doc/evaluation.md, "Intrinsics" has the measured ratios).
    EXPECT_NEAR(ratioTold, 1.0, 0.25);
    EXPECT_LT(ratioPlain, 0.8);
    EXPECT_LT(std::abs(ratioTold - 1.0), std::abs(ratioPlain - 1.0) - 0.1);
}

}}  // namespace
