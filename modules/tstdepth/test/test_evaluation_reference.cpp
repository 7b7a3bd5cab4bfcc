// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// evaluateDepth() on the real NYU Depth V2 frame of FastDepth's deploy data (test/data/eval/
// nyu_fastdepth: depth.npy = ground truth, pred.npy = FastDepth's own prediction) against numbers
// computed independently in NumPy by tools/eval_reference.py (`/usr/bin/python3
// tools/eval_reference.py`; the comment above each table names the case it printed).
#include "test_precomp.hpp"

namespace opencv_test { namespace {
using namespace cv::tstdepth;

// Order: delta1 delta2 delta3 absRel sqRel rmse rmseLog log10 silog validPixels scale.
struct Expected
{
    double v[9];
    int64 validPixels;
    double scale;
};

static void expectMetrics(const Expected& e, const DepthMetrics& m, double relTol, double deltaTol)
{
    const double got[9] = {m.delta1, m.delta2,  m.delta3, m.absRel, m.sqRel,
                           m.rmse,   m.rmseLog, m.log10,  m.silog};
    const char* names[9] = {"delta1", "delta2",  "delta3", "absRel", "sqRel",
                            "rmse",   "rmseLog", "log10",  "silog"};
    for (int i = 0; i < 9; i++)
        EXPECT_NEAR(e.v[i], got[i], i < 3 ? deltaTol : relTol * std::abs(e.v[i])) << names[i];
    EXPECT_EQ(e.validPixels, m.validPixels);
    EXPECT_NEAR(e.scale, m.scale, 1e-9 * e.scale);
}

static void loadFrame(Mat& gt, Mat& pred)
{
    gt = tstdepth::loadNpyBlob(cvtest::findDataFile("eval/nyu_fastdepth/depth.npy"));
    pred = tstdepth::loadNpyBlob(cvtest::findDataFile("eval/nyu_fastdepth/pred.npy"));
    pred = Mat(224, 224, CV_32F, pred.ptr()).clone();  // saved as 1x1x224x224
    ASSERT_EQ(Size(224, 224), gt.size());
    ASSERT_EQ(Size(224, 224), pred.size());
}

TEST(Eval_Reference, nyu_fastdepth_frame)
{
    Mat gt, pred;
    loadFrame(gt, pred);
    // nyu_fastdepth, EVAL_NONE
    const Expected e = {{0.777264030612, 0.964724170918, 0.999621332908, 0.14049817345, 0.0986683418169,
                         0.618000691679, 0.193073560235, 0.0620486520997, 18.8705808377},
                        50176,
                        1};
    expectMetrics(e, evaluateDepth(pred, gt), 1e-9, 1e-12);
}

TEST(Eval_Reference, nyu_fastdepth_frame_median_scaling)
{
    Mat gt, pred;
    loadFrame(gt, pred);
    // nyu_fastdepth, EVAL_NONE, median scaling
    const Expected e = {{0.752291932398, 0.950554049745, 0.999083227041, 0.155937256176, 0.0963985944682,
                         0.5171571068, 0.200331772326, 0.0621651032894, 18.8705808377},
                        50176,
                        1.11414582191};
    expectMetrics(e, evaluateDepth(pred, gt, EVAL_NONE, noArray(), true), 1e-9, 1e-12);
}

TEST(Eval_Reference, nyu_fastdepth_frame_upsampled_prediction)
{
    Mat gt, pred;
    loadFrame(gt, pred);
    Mat half(112, 112, CV_32F);
    for (int y = 0; y < 112; y++)
        for (int x = 0; x < 112; x++)
            half.at<float>(y, x) = pred.at<float>(2 * y, 2 * x);  // numpy pred[::2, ::2]
    // nyu_fastdepth, EVAL_NONE, pred[::2, ::2] upsampled to 224x224 (NumPy half-pixel bilinear;
    // cv::resize keeps its 32F coefficients in float, hence the looser tolerance).
    const Expected e = {{0.777423469388, 0.964684311224, 0.999940210459, 0.140402822618, 0.0983507489111,
                         0.617286828653, 0.192584934209, 0.0619812512919, 18.8257725204},
                        50176,
                        1};
    expectMetrics(e, evaluateDepth(half, gt), 1e-5, 3.0 / 50176);
}

TEST(Eval_Reference, nyu_protocol_on_480x640_canvas)
{
    Mat depth, p;
    loadFrame(depth, p);
    // The same construction as nyu_canvas() in tools/eval_reference.py.
    Mat gt(480, 640, CV_32F, Scalar::all(0)), pred(480, 640, CV_32F, Scalar::all(1));
    depth.copyTo(gt(Rect(200, 100, 224, 224)));
    p.copyTo(pred(Rect(200, 100, 224, 224)));
    gt.row(44).setTo(3.0);
    pred.row(44).setTo(1.0);
    gt.row(471).setTo(3.0);
    gt.at<float>(200, 40) = 3.f;
    gt.at<float>(200, 601) = 3.f;
    gt.at<float>(45, 41) = 2.f;
    pred.at<float>(45, 41) = 2.5f;
    gt.at<float>(470, 600) = 2.f;
    pred.at<float>(470, 600) = 1.5f;
    gt(Rect(300, 400, 10, 1)).setTo(10.0);
    gt(Rect(300, 401, 10, 1)).setTo(9.5);
    pred(Rect(300, 401, 10, 1)).setTo(20.0);
    // NYU canvas 480x640, EVAL_NYU
    const Expected e = {{0.777277436837, 0.964732605404, 0.999621423448, 0.140485029625, 0.0986549748326,
                         0.617975170661, 0.193058674962, 0.0620426751505, 18.869462409},
                        50188,
                        1};
    expectMetrics(e, evaluateDepth(pred, gt, EVAL_NYU), 1e-9, 1e-12);
}

}}  // namespace
