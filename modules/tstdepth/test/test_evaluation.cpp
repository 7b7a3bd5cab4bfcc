// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// evaluateDepth() and the protocols on hand-made cases whose answers follow from the definitions
// (doc/evaluation.md): constant scale / offset, masked and invalid pixels, crops' exact bounds,
// caps and clamping, per-image averaging, and the error paths.
#include "test_precomp.hpp"

#include <cmath>
#include <limits>

namespace opencv_test { namespace {
using namespace cv::tstdepth;

static Mat filled(int rows, int cols, float v)
{
    return Mat(rows, cols, CV_32F, Scalar::all(v));
}

TEST(Eval_Metrics, constant_scale_1_25)
{
    // pred = 1.25 gt: every ratio is exactly 1.25, which is NOT < 1.25 (the thresholds are strict).
    const DepthMetrics m = evaluateDepth(filled(4, 5, 2.5f), filled(4, 5, 2.f));
    EXPECT_EQ(20, m.validPixels);
    EXPECT_DOUBLE_EQ(0.0, m.delta1);
    EXPECT_DOUBLE_EQ(1.0, m.delta2);
    EXPECT_DOUBLE_EQ(1.0, m.delta3);
    EXPECT_NEAR(0.25, m.absRel, 1e-15);  // |2.5 - 2| / 2
    EXPECT_NEAR(0.125, m.sqRel, 1e-15);  // 0.25 / 2
    EXPECT_NEAR(0.5, m.rmse, 1e-15);
    EXPECT_NEAR(std::log(1.25), m.rmseLog, 1e-15);
    EXPECT_NEAR(std::log10(1.25), m.log10, 1e-15);
    EXPECT_NEAR(0.0, m.silog, 1e-5);  // a constant log error has no variance
    EXPECT_DOUBLE_EQ(1.0, m.scale);
}

TEST(Eval_Metrics, median_scaling_removes_a_global_scale)
{
    Mat gt(3, 4, CV_32F), pred;
    for (int i = 0; i < 12; i++)
        gt.at<float>(i / 4, i % 4) = 1.f + 0.5f * i;
    pred = gt * 3.0;
    const DepthMetrics m = evaluateDepth(pred, gt, EVAL_NONE, noArray(), true);
    EXPECT_NEAR(1.0 / 3.0, m.scale, 1e-7);
    EXPECT_DOUBLE_EQ(1.0, m.delta1);
    EXPECT_NEAR(0.0, m.absRel, 1e-7);
    EXPECT_NEAR(0.0, m.rmse, 1e-6);
    // Off by default: the same input is badly wrong without it.
    EXPECT_DOUBLE_EQ(0.0, evaluateDepth(pred, gt).delta1);
}

TEST(Eval_Metrics, median_of_even_count_is_mean_of_middle_pair)
{
    // gt medians: {1, 2, 3, 4} -> 2.5; pred {1, 1, 1, 9} -> 1: scale 2.5 (numpy.median's rule).
    Mat gt = (Mat_<float>(1, 4) << 1, 2, 3, 4), pred = (Mat_<float>(1, 4) << 1, 1, 1, 9);
    EXPECT_DOUBLE_EQ(2.5, evaluateDepth(pred, gt, EVAL_NONE, noArray(), true).scale);
}

TEST(Eval_Metrics, constant_offset)
{
    const Mat gt = (Mat_<float>(2, 2) << 1, 2, 4, 5);
    const Mat pred = gt + 0.5;
    const DepthMetrics m = evaluateDepth(pred, gt);
    // Ratios 1.5, 1.25, 1.125, 1.1.
    EXPECT_DOUBLE_EQ(0.5, m.delta1);
    EXPECT_DOUBLE_EQ(1.0, m.delta2);
    EXPECT_NEAR(0.5 * (1 + 0.5 + 0.25 + 0.2) / 4, m.absRel, 1e-15);
    EXPECT_NEAR(0.25 * (1 + 0.5 + 0.25 + 0.2) / 4, m.sqRel, 1e-15);
    EXPECT_NEAR(0.5, m.rmse, 1e-15);
    const double e[4] = {std::log(1.5), std::log(1.25), std::log(1.125), std::log(1.1)};
    double s1 = 0, s2 = 0, l10 = 0;
    for (double v : e)
    {
        s1 += v;
        s2 += v * v;
        l10 += v / std::log(10.0);
    }
    EXPECT_NEAR(std::sqrt(s2 / 4), m.rmseLog, 1e-14);
    EXPECT_NEAR(l10 / 4, m.log10, 1e-14);
    EXPECT_NEAR(100 * std::sqrt(s2 / 4 - (s1 / 4) * (s1 / 4)), m.silog, 1e-12);
}

TEST(Eval_Metrics, invalid_and_masked_pixels_are_left_out)
{
    // Two good pixels (exact), an invalid gt (0), a NaN gt and a masked-out pixel with wild
    // predictions: the result must be that of the two good pixels alone.
    Mat gt = (Mat_<float>(1, 5) << 2, 3, 0, std::numeric_limits<float>::quiet_NaN(), 4);
    Mat pred = (Mat_<float>(1, 5) << 2, 3, 100, 100, 100);
    Mat mask = (Mat_<uchar>(1, 5) << 1, 1, 1, 1, 0);
    const DepthMetrics m = evaluateDepth(pred, gt, EVAL_NONE, mask);
    EXPECT_EQ(2, m.validPixels);
    EXPECT_DOUBLE_EQ(1.0, m.delta1);
    EXPECT_DOUBLE_EQ(0.0, m.rmse);
    EXPECT_DOUBLE_EQ(0.0, m.absRel);
    // Without the mask the 4 m pixel counts: rmse = sqrt(96^2 / 3).
    EXPECT_NEAR(96.0 / std::sqrt(3.0), evaluateDepth(pred, gt).rmse, 1e-12);
}

TEST(Eval_Metrics, prediction_clamping)
{
    // NaN -> min (1e-3), 0 -> 1e-3, and with a protocol's cap +inf / too far -> the cap.
    Mat gt = filled(480, 640, 0.f), pred = filled(480, 640, 5.f);
    gt.at<float>(100, 100) = 5.f;
    pred.at<float>(100, 100) = std::numeric_limits<float>::infinity();
    gt.at<float>(100, 101) = 5.f;
    pred.at<float>(100, 101) = 50.f;
    DepthMetrics m = evaluateDepth(pred, gt, EVAL_NYU);
    EXPECT_EQ(2, m.validPixels);
    EXPECT_NEAR(5.0, m.rmse, 1e-12);  // both predictions become 10
    Mat g1 = filled(1, 2, 1.f), p1 = (Mat_<float>(1, 2) << 0.f, std::numeric_limits<float>::quiet_NaN());
    m = evaluateDepth(p1, g1);
    EXPECT_NEAR(1.0 - 1e-3, m.rmse, 1e-12);
    EXPECT_NEAR(std::log(1e3), m.rmseLog, 1e-9);
}

TEST(Eval_Metrics, prediction_is_upsampled_to_gt_size)
{
    // A constant prediction stays constant under bilinear resizing.
    const DepthMetrics m = evaluateDepth(filled(3, 4, 2.5f), filled(6, 8, 2.f));
    EXPECT_EQ(48, m.validPixels);
    EXPECT_NEAR(0.5, m.rmse, 1e-12);
}

TEST(Eval_Metrics, errors)
{
    const Mat gt = filled(4, 4, 0.f), pred = filled(4, 4, 1.f);
    EXPECT_THROW(evaluateDepth(pred, gt), cv::Exception);  // all invalid
    EXPECT_THROW(evaluateDepth(pred, filled(4, 4, 1.f), EVAL_NONE, Mat::zeros(4, 4, CV_8U)), cv::Exception);
    EXPECT_THROW(evaluateDepth(pred, filled(4, 4, 1.f), EVAL_NONE, Mat::ones(3, 4, CV_8U)), cv::Exception);
    EXPECT_THROW(evaluateDepth(pred, Mat::ones(4, 4, CV_16U)), cv::Exception);  // raw 16-bit gt
    EXPECT_THROW(evaluateDepth(Mat(), filled(4, 4, 1.f)), cv::Exception);
    EXPECT_THROW(evaluateDepth(pred, filled(4, 4, 1.f), EVAL_NYU), cv::Exception);  // not 480x640
    EXPECT_THROW(evaluateDepth(pred, filled(4, 4, 1.f), (EvalProtocol)7), cv::Exception);
    Mat inf = filled(4, 4, std::numeric_limits<float>::infinity());
    EXPECT_THROW(evaluateDepth(inf, filled(4, 4, 1.f)), cv::Exception);  // EVAL_NONE has no cap
    EXPECT_CV_ERROR(evaluateDepth(pred, gt), "No valid ground-truth pixel");
}

TEST(Eval_Protocol, nyu_eigen_crop_bounds)
{
    EXPECT_EQ(Rect(41, 45, 560, 426), getEvalCrop(EVAL_NYU, Size(640, 480)));
    Mat valid;
    getEvalMask(filled(480, 640, 5.f), EVAL_NYU, valid);
    EXPECT_EQ(560 * 426, countNonZero(valid));
    EXPECT_EQ(255, valid.at<uchar>(45, 41));
    EXPECT_EQ(255, valid.at<uchar>(470, 600));
    EXPECT_EQ(0, valid.at<uchar>(44, 41));
    EXPECT_EQ(0, valid.at<uchar>(45, 40));
    EXPECT_EQ(0, valid.at<uchar>(471, 600));
    EXPECT_EQ(0, valid.at<uchar>(470, 601));
    EXPECT_THROW(getEvalCrop(EVAL_NYU, Size(320, 240)), cv::Exception);
}

TEST(Eval_Protocol, kitti_crop_bounds)
{
    // Bounds printed by tools/eval_reference.py (Python int() of the fractions).
    EXPECT_EQ(Rect(44, 153, 1197 - 44, 371 - 153), getEvalCrop(EVAL_KITTI_GARG, Size(1242, 375)));
    EXPECT_EQ(Rect(44, 124, 1197 - 44, 342 - 124), getEvalCrop(EVAL_KITTI_EIGEN, Size(1242, 375)));
    EXPECT_EQ(Rect(43, 151, 1180 - 43, 366 - 151), getEvalCrop(EVAL_KITTI_GARG, Size(1224, 370)));
    EXPECT_EQ(Rect(43, 122, 1180 - 43, 337 - 122), getEvalCrop(EVAL_KITTI_EIGEN, Size(1224, 370)));
    EXPECT_EQ(Rect(43, 143, 1172 - 43, 349 - 143), getEvalCrop(EVAL_KITTI_GARG, Size(1216, 352)));
    EXPECT_EQ(Rect(43, 117, 1172 - 43, 321 - 117), getEvalCrop(EVAL_KITTI_EIGEN, Size(1216, 352)));
    EXPECT_EQ(Rect(0, 0, 7, 5), getEvalCrop(EVAL_NONE, Size(7, 5)));
}

TEST(Eval_Protocol, kitti_range_and_cap)
{
    Mat gt = filled(375, 1242, 0.f), pred = filled(375, 1242, 20.f);
    gt.at<float>(200, 600) = 80.f;  // at the cap: excluded (gt < 80 strictly)
    gt.at<float>(200, 601) = 79.f;  // inside; prediction 100 -> clamped to 80
    pred.at<float>(200, 601) = 100.f;
    gt.at<float>(152, 600) = 10.f;  // one row above the Garg crop, inside the Eigen crop
    gt.at<float>(300, 600) = 5e-4f;  // below the 1e-3 floor
    DepthMetrics m = evaluateDepth(pred, gt, EVAL_KITTI_GARG);
    EXPECT_EQ(1, m.validPixels);
    EXPECT_NEAR(1.0, m.rmse, 1e-12);
    m = evaluateDepth(pred, gt, EVAL_KITTI_EIGEN);
    EXPECT_EQ(2, m.validPixels);
    double lo = 0, hi = 0;
    getEvalDepthRange(EVAL_KITTI_EIGEN, lo, hi);
    EXPECT_EQ(1e-3, lo);
    EXPECT_EQ(80.0, hi);
    getEvalDepthRange(EVAL_NYU, lo, hi);
    EXPECT_EQ(10.0, hi);
    getEvalDepthRange(EVAL_NONE, lo, hi);
    EXPECT_TRUE(std::isinf(hi));
}

TEST(Eval_Accumulator, averages_per_image_not_per_pixel)
{
    DepthMetricsAccumulator acc(EVAL_NONE);
    // Image 1: 1 pixel off by 1 m; image 2: 100 pixels off by 3 m. Per image: RMSE 1 and 3.
    acc.evaluate(filled(1, 1, 2.f), filled(1, 1, 1.f));
    acc.evaluate(filled(10, 10, 5.f), filled(10, 10, 2.f));
    ASSERT_EQ(2, acc.count());
    const DepthMetrics m = acc.mean();
    EXPECT_NEAR(2.0, m.rmse, 1e-12);  // pooled would be sqrt((1 + 900) / 101)
    EXPECT_NEAR((1.0 + 1.5) / 2, m.absRel, 1e-12);
    EXPECT_EQ(101, m.validPixels);
    EXPECT_EQ(2u, acc.perImage().size());
    acc.reset();
    EXPECT_THROW(acc.mean(), cv::Exception);
    DepthMetrics one;
    one.rmse = 4;
    acc.add(one);
    EXPECT_EQ(4.0, acc.mean().rmse);
}

TEST(Eval_Accumulator, settings_apply_to_every_image)
{
    DepthMetricsAccumulator acc(EVAL_NONE, true);
    EXPECT_TRUE(acc.medianScaling());
    const DepthMetrics m = acc.evaluate(filled(2, 2, 6.f), filled(2, 2, 2.f));
    EXPECT_NEAR(1.0 / 3.0, m.scale, 1e-15);
    EXPECT_NEAR(0.0, m.rmse, 1e-12);
}

}}  // namespace
