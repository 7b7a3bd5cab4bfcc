// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The shipped default models (models/, trained on synthetic scenes only; README
// "Accuracy") keep what they were shipped for, each on frames of the synthetic world it was trained
// in: 10 held-out frames per world, every 20th frame of tstdepth_synth --seed=900002
// --size=240x320 (the street world: --world=street --seed=910002 --size=192x640), a seed never
// trained or validated on. test/data/heldout_synth_v1/ comes from the
// first indoor world (the generator as of commit becb72d; no bundled model is trained there any
// more), test/data/heldout_synth_v2/ from today's (TST, TST-S). A constant depth equal to each
// frame's ground-truth median (an oracle no model has) gets d1 0.47 and 0.45 on them; each model's
// d1 must stay near what it was shipped with, and its median-scaled d1 (the scene's structure,
// which a flat or untrained prediction does not have) well above the oracle's. This catches
// untrained or swapped weights, broken normalisation and a wrong default size, none of which the
// random-weight round-trip tests can see. (Not a swap of the colour
// channels: on the v2 frames the TST scores the same either way; the unit tests of the
// preprocessing pin the channel order.)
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

// world: "synth_v1", "synth_v2" (indoor, depth in millimetres) or "street_v1" (outdoor, KITTI's
// 1/256 m), the folder test/data/heldout_<world>/
static std::vector<HeldoutFrame> loadHeldoutFrames(const std::string& world)
{
    const double metresPerUnit = world.compare(0, 6, "street") == 0 ? 1.0 / 256 : 1.0 / 1000;
    const std::string list = cvtest::findDataFile("heldout_" + world + "/list.txt");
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
        mm.convertTo(f.depth, CV_32F, metresPerUnit);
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

// The median of `values` over the pixels where gt has depth.
static double medianWhereValid(const Mat& values, const Mat& gt)
{
    std::vector<float> v;
    for (int i = 0; i < (int)gt.total(); i++)
        if (gt.ptr<float>()[i] > 0)
            v.push_back(values.ptr<float>()[i]);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

static Mat medianConstant(const Mat& gt)
{
    return Mat(gt.size(), CV_32F, Scalar(medianWhereValid(gt, gt)));
}

// pred scaled so that its median matches the ground truth's (the evaluation's median scaling):
// what is left is the scene's structure, which a flat prediction turns into medianConstant.
static Mat medianScaled(const Mat& pred, const Mat& gt)
{
    return pred * (medianWhereValid(gt, gt) / medianWhereValid(pred, gt));
}

// The bundled models, the world each was trained in, and the floors of its tests.
struct BundledModel
{
    const char* file;
    const char* variant;
    const char* world;
    double minDelta1;  // a little below the mean d1 measured when shipped
    //! how far the median-scaled d1 (structure alone) must pass the ground-truth-median constant
    double minMarginOverOracle;
    Size inputSize;  // the default network input it was shipped with
};
// TST: sim-to-real weights trained on the appearance-3 frames since 2026-12-24 (doc/training.md
// §10), measured 0.584 when shipped, median-scaled 0.724 (the TST bundled from 2026-12-17 scored
// 0.565 / 0.714 here, the v1 TST 0.511, the network at 120x160 0.419, without normalisation 0.240).
const BundledModel kTst = {"tst.onnx", "TST", "synth_v2", 0.55, 0.20, Size(320, 240)};
// TST-S: sim-to-real weights trained on the appearance-3 and -4 frames with the registration
// augmentation since 2026-12-25 (doc/training.md §10), measured 0.486 when shipped, median-scaled
// 0.623 (on the 200 frames of the same seed 0.581; the TST-S bundled from 2026-12-23 scored 0.504 /
// 0.633 here and 0.596 on the 200, the first v2 TST-S 0.464 / 0.651, the v1 TST-S 0.471).
const BundledModel kTstS = {"tst-s.onnx", "TST-S", "synth_v2", 0.47, 0.15, Size(320, 240)};
// The outdoor TST: the street world (doc/training.md §11), default input 384x1280 (these 192x640
// frames enlarged to it); measured 0.667 when shipped (2026-12-20, epoch 3 of its run; the
// ground-truth-median constant 0.179 on these frames; median-scaled 0.666, 2026-12-22).
const BundledModel kTstKitti = {"tst_kitti.onnx", "TST", "street_v1", 0.64, 0.40, Size(1280, 384)};
// The outdoor TST-S: the same world and run length, default input 192x640 (validated best there);
// measured 0.730 when shipped (2026-12-20; these frames are 192x640 already; median-scaled 0.723).
const BundledModel kTstSKitti = {"tst-s_kitti.onnx", "TST-S", "street_v1", 0.69, 0.45, Size(640, 192)};

static void expectFollowsHeldoutScenes(const BundledModel& m)
{
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(bundledModelPath(m.file));
    ASSERT_EQ(est->getMetadata("tstdepth.variant"), m.variant);
    // The indoor models' default input is 240x320: the v1 models tie depth to the apparent size of
    // things and score far lower at 480x640 (README); the v2 TST holds at both, and 240x320 is 4x
    // cheaper.
    EXPECT_EQ(est->getParams().inputSize, m.inputSize);
    const std::vector<HeldoutFrame> frames = loadHeldoutFrames(m.world);
    ASSERT_EQ(frames.size(), 10u);
    double model1 = 0, scaled1 = 0, oracle1 = 0;
    for (const HeldoutFrame& f : frames)
    {
        Mat pred;
        est->estimate(f.bgr, pred);
        const double d = delta1(pred, f.depth), ds = delta1(medianScaled(pred, f.depth), f.depth);
        model1 += d / frames.size();
        scaled1 += ds / frames.size();
        oracle1 += delta1(medianConstant(f.depth), f.depth) / frames.size();
        std::cout << "    " << f.name << ": d1 " << d << ", median-scaled " << ds << "\n";
    }
    std::cout << m.file << " on the " << m.world << " frames: mean d1 " << model1 << ", median-scaled "
              << scaled1 << " (ground-truth-median constant: " << oracle1 << ")\n";
    EXPECT_GE(model1, m.minDelta1);
    EXPECT_GE(scaled1, oracle1 + m.minMarginOverOracle);
}

TEST(Tstdepth_BundledModels, tst_follows_heldout_synthetic_scenes)
{
    expectFollowsHeldoutScenes(kTst);
}

TEST(Tstdepth_BundledModels, tst_s_follows_heldout_synthetic_scenes)
{
    expectFollowsHeldoutScenes(kTstS);
}

TEST(Tstdepth_BundledModels, tst_kitti_follows_heldout_street_scenes)
{
    expectFollowsHeldoutScenes(kTstKitti);
}

TEST(Tstdepth_BundledModels, tst_s_kitti_follows_heldout_street_scenes)
{
    expectFollowsHeldoutScenes(kTstSKitti);
}

static double heldoutMeanDelta1(const BundledModel& m, int precision)
{
    tstdepth::DepthEstimator::Params params;
    params.precision = precision;
    Ptr<tstdepth::DepthEstimator> est = tstdepth::DepthEstimator::create(bundledModelPath(m.file), params);
    const std::vector<HeldoutFrame> frames = loadHeldoutFrames(m.world);
    double mean = 0;
    for (const HeldoutFrame& f : frames)
    {
        Mat pred;
        est->estimate(f.bgr, pred);
        mean += delta1(pred, f.depth) / frames.size();
    }
    return mean;
}

// The speed work's bar for BF16: a d1 loss <= 0.005 against float32 on the 200-frame held-out split
// (scripts/evaluate_models.sh, README). On these 10 frames one frame moves the mean ten times as
// much, so the bar here is INT8's 0.01: a broken path loses far more.
static void expectBf16KeepsDelta1(const BundledModel& model)
{
    if (!tstdepth::isPrecisionSupported(tstdepth::PRECISION_BF16))
        GTEST_SKIP() << "this CPU has no AVX512-BF16";
    const double fp32 = heldoutMeanDelta1(model, tstdepth::PRECISION_FP32);
    const double bf16 = heldoutMeanDelta1(model, tstdepth::PRECISION_BF16);
    std::cout << model.file << ": mean d1 FP32 " << fp32 << ", BF16 " << bf16 << "\n";
    // measured on these 10 frames: TST +0.0002, TST-S -0.0067 (on the 200 at 240x320 -0.0025,
    // at 480x640 +0.0003); a gain of 0.02 would be as suspicious as a loss
    EXPECT_LE(fp32 - bf16, 0.01);
    EXPECT_LE(bf16 - fp32, 0.02);
}

// PRECISION_INT8's bar (the speed issue's): a d1 loss <= 0.01 against float32, here on the 10
// bundled held-out frames (scripts/evaluate_models.sh: the 200-frame split).
static void expectInt8KeepsDelta1(const BundledModel& model)
{
    if (!tstdepth::isPrecisionSupported(tstdepth::PRECISION_INT8))
        GTEST_SKIP() << "this CPU has no AVX512-VNNI";
    const double fp32 = heldoutMeanDelta1(model, tstdepth::PRECISION_FP32);
    const double int8 = heldoutMeanDelta1(model, tstdepth::PRECISION_INT8);
    std::cout << model.file << ": mean d1 FP32 " << fp32 << ", INT8 " << int8 << "\n";
    EXPECT_LE(fp32 - int8, 0.01);
    EXPECT_LE(int8 - fp32, 0.02);
    EXPECT_NE(int8, fp32) << "INT8 gave float32's d1 to the last digit: did it run?";
}

TEST(Tstdepth_BundledModels, tst_int8_keeps_heldout_delta1)
{
    expectInt8KeepsDelta1(kTst);
}
TEST(Tstdepth_BundledModels, tst_s_int8_keeps_heldout_delta1)
{
    expectInt8KeepsDelta1(kTstS);
}
TEST(Tstdepth_BundledModels, tst_kitti_int8_keeps_heldout_delta1)
{
    expectInt8KeepsDelta1(kTstKitti);
}
TEST(Tstdepth_BundledModels, tst_s_kitti_int8_keeps_heldout_delta1)
{
    expectInt8KeepsDelta1(kTstSKitti);
}

TEST(Tstdepth_BundledModels, tst_bf16_keeps_heldout_delta1)
{
    expectBf16KeepsDelta1(kTst);
}
TEST(Tstdepth_BundledModels, tst_s_bf16_keeps_heldout_delta1)
{
    expectBf16KeepsDelta1(kTstS);
}

// Two focal lengths of one scene: a central crop of a frame is what a camera with the same focal
// length but a narrower field of view sees. Told the crop's focal length (Params::fx), the
// estimator shows the network the crop at the model's focal length, padded to the model's field of
// view, and the depth over the crop agrees with the whole frame's; without it the crop is enlarged
// to the input size, everything looks twice as large, and the depth comes out far too near.
TEST(Tstdepth_BundledModels, tst_depth_is_the_same_through_two_focal_lengths)
{
    const std::string model = bundledModelPath(kTst.file);
    const std::vector<HeldoutFrame> frames = loadHeldoutFrames(kTst.world);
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
        ASSERT_EQ(told->getNetworkInputSize(crop.size()), f.bgr.size());  // the crop, padded to 320x240
        ratioTold += mean(cropTold)[0] / mean(whole(crop))[0] / frames.size();
        ratioPlain += mean(cropPlain)[0] / mean(whole(crop))[0] / frames.size();
    }
    std::cout << "crop / whole-frame mean depth: with fx " << ratioTold << ", without " << ratioPlain << "\n";
    // The crop also loses the room around it, which the network uses, so the bar is not 1 exactly
    // (doc/evaluation.md, "Intrinsics" has the measured ratios: told 1.06 with the padding, 0.78
    // when the network ran unpadded at the crop's 160x120).
    EXPECT_NEAR(ratioTold, 1.0, 0.15);
    EXPECT_LT(ratioPlain, 0.8);
    EXPECT_LT(std::abs(ratioTold - 1.0), std::abs(ratioPlain - 1.0) - 0.1);
}

}}  // namespace
