// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth.InvertedResidual, tstdepth.SelectiveFeatureFusion, tstdepth.DepthHead and tstdepth.Conv
// against a plain double-precision reference written here with loops (doc/custom_ops.md §5-8), at the
// shapes TST / TST-S use, odd sizes (the tile, band and border paths) and batch > 1; and their
// errors.
#include "test_layer_helpers.hpp"

#include <cmath>
#include <limits>

namespace opencv_test { namespace {
using namespace tstdepth_helpers;

typedef std::vector<double> Planes;  // C x H x W, one sample

//! Convolution with zero padding k/2, stride s, `groups` groups (1 or C), bias optional.
static Planes conv(const Planes& x, int C, int H, int W, const Mat& w, const Mat* bias, int stride,
                   int groups, int& outH, int& outW)
{
    const int Co = w.size[0], Ci = w.size[1], k = w.size[2], p = k / 2;
    outH = (H + 2 * p - k) / stride + 1;
    outW = (W + 2 * p - k) / stride + 1;
    CV_Assert(Ci * groups == C);
    Planes y((size_t)Co * outH * outW);
    const float* wp = w.ptr<float>();
    for (int o = 0; o < Co; o++)
    {
        const int g = o / (Co / groups);
        for (int oy = 0; oy < outH; oy++)
            for (int ox = 0; ox < outW; ox++)
            {
                double s = bias ? bias->ptr<float>()[o] : 0.0;
                for (int ci = 0; ci < Ci; ci++)
                    for (int ky = 0; ky < k; ky++)
                        for (int kx = 0; kx < k; kx++)
                        {
                            const int iy = oy * stride + ky - p, ix = ox * stride + kx - p;
                            if (iy < 0 || iy >= H || ix < 0 || ix >= W)
                                continue;
                            s += (double)wp[((o * Ci + ci) * k + ky) * k + kx] *
                                 x[((size_t)(g * Ci + ci) * H + iy) * W + ix];
                        }
                y[((size_t)o * outH + oy) * outW + ox] = s;
            }
    }
    return y;
}

//! BatchNorm (gamma, beta, mean, var) in place, then optional ReLU.
static void batchNorm(Planes& y, const std::vector<Mat>& bn, int C, bool relu, double eps = 1e-5)
{
    const size_t plane = y.size() / C;
    for (int c = 0; c < C; c++)
        for (size_t i = 0; i < plane; i++)
        {
            double& v = y[c * plane + i];
            v = (v - bn[2].at<float>(c)) / std::sqrt(bn[3].at<float>(c) + eps) * bn[0].at<float>(c) +
                bn[1].at<float>(c);
            if (relu)
                v = std::max(v, 0.0);
        }
}

static Planes sample(const Mat& t, int b)
{
    const size_t n = t.total() / t.size[0];
    const float* p = t.ptr<float>(b);
    return Planes(p, p + n);
}

static Mat stack(const std::vector<Planes>& samples, const std::vector<int>& shape)
{
    Mat out((int)shape.size(), shape.data(), CV_64F);
    for (size_t b = 0; b < samples.size(); b++)
        std::copy(samples[b].begin(), samples[b].end(), out.ptr<double>((int)b));
    return out;
}

// ---------------------------------------------------------------------------------------------
// InvertedResidual

struct IRWeights
{
    bool expand;
    Mat We;
    std::vector<Mat> bne;
    Mat Wdw;
    std::vector<Mat> bndw;
    Mat Wp;
    std::vector<Mat> bnp;
};

static IRWeights randomIR(RNG& rng, int cin, int hidden, int cout, int k, bool expand)
{
    IRWeights w;
    w.expand = expand;
    if (expand)
    {
        w.We = randomTensor(rng, {hidden, cin, 1, 1}, -1 / std::sqrt(cin), 1 / std::sqrt(cin));
        w.bne = randomBatchNorm(rng, hidden);
    }
    w.Wdw = randomTensor(rng, {hidden, 1, k, k}, -1.0 / k, 1.0 / k);
    w.bndw = randomBatchNorm(rng, hidden);
    w.Wp = randomTensor(rng, {cout, hidden, 1, 1}, -1 / std::sqrt(hidden), 1 / std::sqrt(hidden));
    w.bnp = randomBatchNorm(rng, cout);
    return w;
}

static dnn::LayerParams irParams(const IRWeights& w, int stride, bool residual)
{
    dnn::LayerParams lp;
    lp.set("stride", stride);
    lp.set("residual", residual ? 1 : 0);
    auto add = [&](const Mat& W, const std::vector<Mat>& bn) {
        lp.blobs.push_back(W);
        lp.blobs.insert(lp.blobs.end(), bn.begin(), bn.end());
    };
    if (w.expand)
        add(w.We, w.bne);
    add(w.Wdw, w.bndw);
    add(w.Wp, w.bnp);
    return lp;
}

static Mat referenceIR(const Mat& x, const IRWeights& w, int stride, bool residual)
{
    const int N = x.size[0], C = x.size[1], H = x.size[2], W = x.size[3];
    const int hidden = w.Wdw.size[0], cout = w.Wp.size[0];
    std::vector<Planes> outs;
    int oh = 0, ow = 0;
    for (int b = 0; b < N; b++)
    {
        Planes a = sample(x, b);
        int h = H, ww = W;
        if (w.expand)
        {
            a = conv(a, C, H, W, w.We, nullptr, 1, 1, h, ww);
            batchNorm(a, w.bne, hidden, true);
        }
        Planes d = conv(a, hidden, H, W, w.Wdw, nullptr, stride, hidden, oh, ow);
        batchNorm(d, w.bndw, hidden, true);
        Planes y = conv(d, hidden, oh, ow, w.Wp, nullptr, 1, 1, h, ww);
        batchNorm(y, w.bnp, cout, false);
        if (residual)
        {
            const Planes in = sample(x, b);
            for (size_t i = 0; i < y.size(); i++)
                y[i] += in[i];
        }
        outs.push_back(y);
    }
    return stack(outs, {N, cout, oh, ow});
}

// cin, expand ratio, cout, kernel, stride, N, H, W
typedef testing::TestWithParam<std::tuple<int, int, int, int, int, int, int, int>> InvertedResidual;

TEST_P(InvertedResidual, matches_double_precision_reference)
{
    int cin, t, cout, k, s, N, H, W;
    std::tie(cin, t, cout, k, s, N, H, W) = GetParam();
    RNG rng(cin * 7 + k * 3 + H);
    const bool expand = t != 1, residual = s == 1 && cin == cout;
    const IRWeights w = randomIR(rng, cin, cin * t, cout, k, expand);
    const Mat x = randomTensor(rng, {N, cin, H, W}, -2, 2);
    const Mat out = runLayer(cv::tstdepth::InvertedResidualLayer::kType, irParams(w, s, residual), {x});
    const Mat ref = referenceIR(x, w, s, residual);
    ASSERT_EQ(dnn::shape(out), dnn::shape(ref));
    EXPECT_LE(relativeError(out, ref), 1e-5);
}

// TST encoder rows (some at reduced sizes to keep the double reference fast), both strides, both
// kernels, no expansion (row 0), odd sizes (stride-2 rounding, partial tiles), tiny planes,
// wide rows (tiles of one output row), and batch 2.
INSTANTIATE_TEST_CASE_P(
    Tstdepth, InvertedResidual,
    testing::Values(
        std::make_tuple(16, 1, 16, 3, 1, 1, 24, 32), std::make_tuple(16, 4, 32, 3, 2, 1, 31, 41),
        std::make_tuple(32, 3, 32, 3, 1, 2, 17, 20), std::make_tuple(32, 3, 64, 5, 2, 1, 30, 40),
        std::make_tuple(64, 3, 64, 5, 1, 1, 15, 20), std::make_tuple(160, 6, 160, 5, 1, 1, 8, 10),
        std::make_tuple(128, 6, 160, 5, 2, 1, 15, 20), std::make_tuple(16, 4, 24, 3, 2, 1, 1, 1),
        std::make_tuple(24, 3, 24, 3, 1, 1, 2, 3), std::make_tuple(8, 2, 8, 5, 1, 1, 6, 700),
        std::make_tuple(8, 2, 16, 5, 2, 2, 9, 601),
        // bands of tiles that keep the previous tile's expanded rows (a tall, wide map; a stride-2
        // 1/16 row), bands that read the expanded map made once (few rows, many bands' halos: TST's
        // layers.6 at 480x640), and on maps of <= 300 outputs (the 1/32 rows) the hidden channels
        // split between the threads (15x20, 8x10 outputs; 203 hidden channels: a partial 8-channel group)
        std::make_tuple(16, 4, 16, 3, 1, 1, 100, 400), std::make_tuple(128, 3, 128, 3, 1, 1, 30, 40),
        std::make_tuple(32, 3, 48, 5, 2, 1, 60, 80), std::make_tuple(160, 6, 160, 5, 1, 1, 15, 20),
        std::make_tuple(160, 6, 160, 3, 1, 2, 15, 20), std::make_tuple(29, 7, 40, 5, 1, 1, 10, 30)));

// On a small map the hidden channels are cut into one part per thread, each projected on its own
// and the parts' projections added: every thread count gives the reference (1 thread: one part).
TEST(InvertedResidual, split_by_hidden_channels_matches_the_reference_at_every_thread_count)
{
    RNG rng(31);
    const IRWeights w = randomIR(rng, 160, 960, 160, 5, true);
    const Mat x = randomTensor(rng, {1, 160, 8, 10}, -2, 2);
    const Mat ref = referenceIR(x, w, 1, true);
    const int threads = getNumThreads();
    for (int t : {1, 2, 3, 5})
    {
        setNumThreads(t);
        const Mat out = runLayer(cv::tstdepth::InvertedResidualLayer::kType, irParams(w, 1, true), {x});
        EXPECT_LE(relativeError(out, ref), 1e-5) << t << " threads";
    }
    setNumThreads(threads);
}

TEST(InvertedResidual, errors_are_exceptions)
{
    RNG rng(5);
    const IRWeights w = randomIR(rng, 8, 16, 8, 3, true);
    const Mat x = randomTensor(rng, {1, 8, 6, 6});
    const char* type = cv::tstdepth::InvertedResidualLayer::kType;
    EXPECT_THROW(runLayer(type, irParams(w, 1, true), {x, x}), cv::Exception);  // 2 inputs
    EXPECT_THROW(runLayer(type, irParams(w, 1, true), {randomTensor(rng, {1, 6, 6, 6})}),
                 cv::Exception);  // channels
    EXPECT_THROW(runLayer(type, irParams(w, 1, true), {randomTensor(rng, {8, 6, 6})}), cv::Exception);  // 3-D
    dnn::LayerParams lp = irParams(w, 1, true);
    lp.blobs.pop_back();
    EXPECT_THROW(cv::tstdepth::InvertedResidualLayer::create(lp), cv::Exception);  // blob count
    lp = irParams(w, 3, false);
    EXPECT_THROW(cv::tstdepth::InvertedResidualLayer::create(lp), cv::Exception);  // stride 3
    lp = irParams(w, 1, true);
    lp.erase("stride");
    EXPECT_THROW(cv::tstdepth::InvertedResidualLayer::create(lp), cv::Exception);  // stride missing
    lp = irParams(w, 2, true);
    EXPECT_THROW(cv::tstdepth::InvertedResidualLayer::create(lp), cv::Exception);  // residual with stride 2
    lp = irParams(w, 1, false);
    lp.blobs[5] = randomTensor(rng, {16, 1, 4, 4});
    EXPECT_THROW(cv::tstdepth::InvertedResidualLayer::create(lp), cv::Exception);  // even kernel
    lp = irParams(w, 1, false);
    lp.blobs[10] = randomTensor(rng, {8, 12, 1, 1});
    EXPECT_THROW(cv::tstdepth::InvertedResidualLayer::create(lp), cv::Exception);  // project vs hidden
    lp = irParams(w, 1, false);
    lp.blobs[9] = randomTensor(rng, {16}, -2, -1);
    EXPECT_THROW(cv::tstdepth::InvertedResidualLayer::create(lp), cv::Exception);  // negative variance
}

// ---------------------------------------------------------------------------------------------
// SelectiveFeatureFusion

struct SFFWeights
{
    Mat W1, b1;
    std::vector<Mat> bn1;
    Mat W2, b2;
    std::vector<Mat> bn2;
    Mat W3, b3;
};

static SFFWeights randomSFF(RNG& rng, int C)
{
    SFFWeights w;
    const double s1 = 1 / std::sqrt(18.0 * C), s2 = 1 / std::sqrt(9.0 * C), s3 = 1 / std::sqrt(4.5 * C);
    w.W1 = randomTensor(rng, {C, 2 * C, 3, 3}, -s1, s1);
    w.b1 = randomTensor(rng, {C}, -0.2, 0.2);
    w.bn1 = randomBatchNorm(rng, C);
    w.W2 = randomTensor(rng, {C / 2, C, 3, 3}, -s2, s2);
    w.b2 = randomTensor(rng, {C / 2}, -0.2, 0.2);
    w.bn2 = randomBatchNorm(rng, C / 2);
    w.W3 = randomTensor(rng, {2, C / 2, 3, 3}, -s3, s3);
    w.b3 = randomTensor(rng, {2}, -0.5, 0.5);
    return w;
}

static dnn::LayerParams sffParams(const SFFWeights& w)
{
    dnn::LayerParams lp;
    for (const Mat& m : {w.W1, w.b1})
        lp.blobs.push_back(m);
    lp.blobs.insert(lp.blobs.end(), w.bn1.begin(), w.bn1.end());
    for (const Mat& m : {w.W2, w.b2})
        lp.blobs.push_back(m);
    lp.blobs.insert(lp.blobs.end(), w.bn2.begin(), w.bn2.end());
    for (const Mat& m : {w.W3, w.b3})
        lp.blobs.push_back(m);
    return lp;
}

static Mat referenceSFF(const Mat& l, const Mat& g, const SFFWeights& w)
{
    const int N = l.size[0], C = l.size[1], H = l.size[2], W = l.size[3];
    const size_t plane = (size_t)H * W;
    std::vector<Planes> outs;
    for (int b = 0; b < N; b++)
    {
        const Planes lp = sample(l, b), gp = sample(g, b);
        Planes x(lp);
        x.insert(x.end(), gp.begin(), gp.end());
        int h, ww;
        Planes x1 = conv(x, 2 * C, H, W, w.W1, &w.b1, 1, 1, h, ww);
        batchNorm(x1, w.bn1, C, true);
        Planes x2 = conv(x1, C, H, W, w.W2, &w.b2, 1, 1, h, ww);
        batchNorm(x2, w.bn2, C / 2, true);
        Planes a = conv(x2, C / 2, H, W, w.W3, &w.b3, 1, 1, h, ww);
        for (double& v : a)
            v = 1 / (1 + std::exp(-v));
        Planes y((size_t)C * plane);
        for (int c = 0; c < C; c++)
            for (size_t i = 0; i < plane; i++)
                y[c * plane + i] = lp[c * plane + i] * a[i] + gp[c * plane + i] * a[plane + i];
        outs.push_back(y);
    }
    return stack(outs, {N, C, H, W});
}

typedef testing::TestWithParam<std::tuple<int, int, int, int>> SelectiveFeatureFusion;  // N, C, H, W

TEST_P(SelectiveFeatureFusion, matches_double_precision_reference)
{
    int N, C, H, W;
    std::tie(N, C, H, W) = GetParam();
    RNG rng(C * 11 + H);
    const SFFWeights w = randomSFF(rng, C);
    const Mat l = randomTensor(rng, {N, C, H, W}, -2, 2), g = randomTensor(rng, {N, C, H, W}, -2, 2);
    const Mat out = runLayer(cv::tstdepth::SelectiveFeatureFusionLayer::kType, sffParams(w), {l, g});
    const Mat ref = referenceSFF(l, g, w);
    ASSERT_EQ(dnn::shape(out), dnn::shape(ref));
    EXPECT_LE(relativeError(out, ref), 1e-5);
}

// The decoder width 64 at the 1/32 and (reduced) 1/8 grids, 8x10 (240x320's 1/32), 1-pixel and
// 1-row planes, batch 2.
INSTANTIATE_TEST_CASE_P(Tstdepth, SelectiveFeatureFusion,
                        testing::Values(std::make_tuple(1, 64, 15, 20), std::make_tuple(1, 64, 30, 41),
                                        std::make_tuple(2, 64, 8, 10), std::make_tuple(1, 16, 1, 1),
                                        std::make_tuple(1, 8, 1, 9)));

TEST(SelectiveFeatureFusion, errors_are_exceptions)
{
    RNG rng(6);
    const SFFWeights w = randomSFF(rng, 8);
    const Mat x = randomTensor(rng, {1, 8, 5, 5});
    const char* type = cv::tstdepth::SelectiveFeatureFusionLayer::kType;
    EXPECT_THROW(runLayer(type, sffParams(w), {x}), cv::Exception);  // 1 input
    EXPECT_THROW(runLayer(type, sffParams(w), {x, randomTensor(rng, {1, 8, 5, 6})}),
                 cv::Exception);  // shapes differ
    EXPECT_THROW(runLayer(type, sffParams(w),
                          {randomTensor(rng, {1, 6, 5, 5}), randomTensor(rng, {1, 6, 5, 5})}),
                 cv::Exception);  // channels
    const dnn::MatShape huge = dnn::shape(1, 8, 65536, 65536);  // H x W overflows int
    expectShapesRefusedAsTooLarge(cv::tstdepth::SelectiveFeatureFusionLayer::create(sffParams(w)),
                                  {huge, huge});
    dnn::LayerParams lp = sffParams(w);
    lp.blobs.pop_back();
    EXPECT_THROW(cv::tstdepth::SelectiveFeatureFusionLayer::create(lp), cv::Exception);  // blob count
    lp = sffParams(w);
    lp.blobs[0] = randomTensor(rng, {8, 12, 3, 3});
    EXPECT_THROW(cv::tstdepth::SelectiveFeatureFusionLayer::create(lp), cv::Exception);  // conv1 not C x 2C
    lp = sffParams(w);
    lp.blobs[12] = randomTensor(rng, {3, 4, 3, 3});
    EXPECT_THROW(cv::tstdepth::SelectiveFeatureFusionLayer::create(lp),
                 cv::Exception);  // conv3 not 2 outputs
    lp = sffParams(w);
    lp.blobs[1] = randomTensor(rng, {7});
    EXPECT_THROW(cv::tstdepth::SelectiveFeatureFusionLayer::create(lp), cv::Exception);  // bias length
}

// ---------------------------------------------------------------------------------------------
// DepthHead

static Mat referenceHead(const Mat& x, const std::vector<Mat>& w, double maxDepth)
{
    const int N = x.size[0], C = x.size[1], H = x.size[2], W = x.size[3];
    std::vector<Planes> outs;
    for (int b = 0; b < N; b++)
    {
        int h, ww;
        Planes y = conv(sample(x, b), C, H, W, w[0], &w[1], 1, 1, h, ww);
        for (double& v : y)
            v = std::max(v, 0.0);
        Planes d = conv(y, w[0].size[0], H, W, w[2], &w[3], 1, 1, h, ww);
        for (double& v : d)
            v = maxDepth / (1 + std::exp(-v));
        outs.push_back(d);
    }
    return stack(outs, {N, 1, H, W});
}

static dnn::LayerParams headParams(const std::vector<Mat>& w, double maxDepth)
{
    dnn::LayerParams lp;
    lp.blobs = w;
    lp.set("max_depth", maxDepth);
    return lp;
}

typedef testing::TestWithParam<std::tuple<int, int, int, int>> DepthHead;  // N, C, H, W

TEST_P(DepthHead, matches_double_precision_reference)
{
    int N, C, H, W;
    std::tie(N, C, H, W) = GetParam();
    RNG rng(C * 13 + W);
    const double s = 1 / std::sqrt(9.0 * C);
    const std::vector<Mat> w = {randomTensor(rng, {C, C, 3, 3}, -s, s), randomTensor(rng, {C}, -0.2, 0.2),
                                randomTensor(rng, {1, C, 3, 3}, -3 * s, 3 * s),
                                randomTensor(rng, {1}, -0.5, 0.5)};
    const Mat x = randomTensor(rng, {N, C, H, W}, -2, 2);
    const Mat out = runLayer(cv::tstdepth::DepthHeadLayer::kType, headParams(w, 80.0), {x});
    const Mat ref = referenceHead(x, w, 80.0);
    ASSERT_EQ(dnn::shape(out), dnn::shape(ref));
    EXPECT_LE(relativeError(out, ref), 1e-5);
}

// The pixel-scale calibration: the output is the uncalibrated head times (W / reference_width) ^
// width_exponent, W read off each input (hand-computed factors: (40 / 20) ^ 0.5 = sqrt(2),
// (10 / 20) ^ 0.5 = sqrt(0.5)).
TEST(DepthHead, width_exponent_scales_by_the_input_width_over_the_reference)
{
    RNG rng(11);
    const int C = 8;
    const std::vector<Mat> w = {randomTensor(rng, {C, C, 3, 3}, -0.1, 0.1), randomTensor(rng, {C}, -0.2, 0.2),
                                randomTensor(rng, {1, C, 3, 3}, -0.3, 0.3),
                                randomTensor(rng, {1}, -0.5, 0.5)};
    dnn::LayerParams lp = headParams(w, 10.0);
    lp.set("width_exponent", 0.5);
    lp.set("reference_width", 20.0);
    for (const int W : {40, 10, 20})
    {
        const Mat x = randomTensor(rng, {1, C, 6, W}, -2, 2);
        const Mat out = runLayer(cv::tstdepth::DepthHeadLayer::kType, lp, {x});
        const Mat ref = referenceHead(x, w, 10.0 * std::sqrt(W / 20.0));
        EXPECT_LE(relativeError(out, ref), 1e-5) << "W = " << W;
    }
}

INSTANTIATE_TEST_CASE_P(Tstdepth, DepthHead,
                        testing::Values(std::make_tuple(1, 64, 30, 40), std::make_tuple(2, 64, 9, 13),
                                        std::make_tuple(1, 16, 1, 1), std::make_tuple(1, 8, 3, 333)));

TEST(DepthHead, errors_are_exceptions)
{
    RNG rng(7);
    const std::vector<Mat> w = {randomTensor(rng, {8, 8, 3, 3}), randomTensor(rng, {8}),
                                randomTensor(rng, {1, 8, 3, 3}), randomTensor(rng, {1})};
    const Mat x = randomTensor(rng, {1, 8, 5, 5});
    const char* type = cv::tstdepth::DepthHeadLayer::kType;
    EXPECT_THROW(runLayer(type, headParams(w, 10), {x, x}), cv::Exception);  // 2 inputs
    EXPECT_THROW(runLayer(type, headParams(w, 10), {randomTensor(rng, {1, 4, 5, 5})}),
                 cv::Exception);  // channels
    expectShapesRefusedAsTooLarge(cv::tstdepth::DepthHeadLayer::create(headParams(w, 10)),
                                  {dnn::shape(1, 8, 65536, 65536)});  // H x W overflows int
    dnn::LayerParams lp = headParams(w, 10);
    lp.erase("max_depth");
    EXPECT_THROW(cv::tstdepth::DepthHeadLayer::create(lp), cv::Exception);  // max_depth missing
    EXPECT_THROW(cv::tstdepth::DepthHeadLayer::create(headParams(w, -1)), cv::Exception);  // max_depth <= 0
    lp = headParams(w, 10);
    lp.blobs.pop_back();
    EXPECT_THROW(cv::tstdepth::DepthHeadLayer::create(lp), cv::Exception);  // blob count
    lp = headParams(w, 10);
    lp.blobs[2] = randomTensor(rng, {2, 8, 3, 3});
    EXPECT_THROW(cv::tstdepth::DepthHeadLayer::create(lp), cv::Exception);  // conv2 not 1 output
    lp = headParams(w, 10);
    lp.set("width_exponent", 0.3);
    EXPECT_THROW(cv::tstdepth::DepthHeadLayer::create(lp), cv::Exception);  // no reference_width
    lp.set("reference_width", 0.0);
    EXPECT_THROW(cv::tstdepth::DepthHeadLayer::create(lp), cv::Exception);  // reference_width <= 0
    lp.set("reference_width", 80.0);
    lp.set("width_exponent", std::numeric_limits<double>::quiet_NaN());
    EXPECT_THROW(cv::tstdepth::DepthHeadLayer::create(lp), cv::Exception);  // exponent not finite
}

// ---------------------------------------------------------------------------------------------
// Conv

static Mat referenceConv(const Mat& x, const std::vector<Mat>& w, int stride, const std::string& act)
{
    const int N = x.size[0], C = x.size[1], H = x.size[2], W = x.size[3], Co = w[0].size[0];
    const bool bn = w.size() == 5;
    std::vector<Planes> outs;
    int oh = 0, ow = 0;
    for (int b = 0; b < N; b++)
    {
        Planes y = conv(sample(x, b), C, H, W, w[0], bn ? nullptr : &w[1], stride, 1, oh, ow);
        if (bn)
            batchNorm(y, std::vector<Mat>(w.begin() + 1, w.end()), Co, false);
        for (double& v : y)
            v = act == "relu" ? std::max(v, 0.0) : act == "relu6" ? std::min(std::max(v, 0.0), 6.0) : v;
        outs.push_back(y);
    }
    return stack(outs, {N, Co, oh, ow});
}

static dnn::LayerParams convParams(const std::vector<Mat>& w, int stride, const std::string& act)
{
    dnn::LayerParams lp;
    lp.blobs = w;
    lp.set("stride", stride);
    lp.set("activation", act);
    return lp;
}

static std::vector<Mat> randomConv(RNG& rng, int cin, int cout, int k, bool batchNorm)
{
    const double s = 2 / std::sqrt((double)cin * k * k);
    std::vector<Mat> w = {randomTensor(rng, {cout, cin, k, k}, -s, s)};
    if (batchNorm)
    {
        const std::vector<Mat> bn = randomBatchNorm(rng, cout);
        w.insert(w.end(), bn.begin(), bn.end());
    }
    else
        w.push_back(randomTensor(rng, {cout}, -0.5, 0.5));
    return w;
}

// cin, cout, kernel, stride, BatchNorm (else bias), activation, N, H, W
typedef testing::TestWithParam<std::tuple<int, int, int, int, bool, std::string, int, int, int>> Conv;

TEST_P(Conv, matches_double_precision_reference)
{
    int cin, cout, k, s, N, H, W;
    bool bn;
    std::string act;
    std::tie(cin, cout, k, s, bn, act, N, H, W) = GetParam();
    RNG rng(cin * 5 + cout + k * 11 + H);
    const std::vector<Mat> w = randomConv(rng, cin, cout, k, bn);
    const Mat x = randomTensor(rng, {N, cin, H, W}, -2, 2);
    const Mat out = runLayer(cv::tstdepth::ConvLayer::kType, convParams(w, s, act), {x});
    const Mat ref = referenceConv(x, w, s, act);
    ASSERT_EQ(dnn::shape(out), dnn::shape(ref));
    EXPECT_LE(relativeError(out, ref), 1e-5);
}

// TST's stem (3 -> 16, 3x3 s2, BN, ReLU; odd sizes round the stride) and decoder 1x1s (bias, no
// activation), batch 2, ReLU6, and the kernel / stride combinations the op accepts beyond those.
INSTANTIATE_TEST_CASE_P(Tstdepth, Conv,
                        testing::Values(std::make_tuple(3, 16, 3, 2, true, std::string("relu"), 1, 48, 64),
                                        std::make_tuple(3, 16, 3, 2, true, std::string("relu"), 2, 25, 33),
                                        std::make_tuple(160, 64, 1, 1, false, std::string("none"), 1, 8, 10),
                                        std::make_tuple(64, 64, 1, 1, false, std::string("none"), 2, 30, 41),
                                        std::make_tuple(24, 40, 3, 1, false, std::string("relu6"), 1, 7, 9),
                                        std::make_tuple(8, 12, 5, 2, true, std::string("none"), 1, 11, 14),
                                        std::make_tuple(16, 8, 1, 2, true, std::string("relu6"), 1, 9, 12),
                                        std::make_tuple(3, 4, 3, 1, false, std::string("relu"), 1, 1, 1)));

// Which convolutions PRECISION_INT8 takes to int8: 1x1s from 16 input channels on (TST's early
// expansions), kxk im2col ones from 32 inner terms on; the stem (3 x 3 x 3 = 27 terms) and
// narrower 1x1s stay float32 bit for bit.
TEST(Conv, int8_takes_1x1s_from_16_inputs_and_keeps_the_stem_float32)
{
    if (!cv::tstdepth::isPrecisionSupported(cv::tstdepth::PRECISION_INT8))
        GTEST_SKIP() << "this CPU has no AVX512-VNNI";
    struct Case
    {
        int cin, k;
        bool int8;
    };
    for (const Case& c :
         {Case{16, 1, true}, Case{24, 1, true}, Case{8, 1, false}, Case{3, 3, false}, Case{4, 3, true}})
    {
        RNG rng(c.cin * 3 + c.k);
        dnn::LayerParams lp = convParams(randomConv(rng, c.cin, 32, c.k, true), 1, "relu");
        dnn::Net net;
        net.addLayerToPrev("conv", cv::tstdepth::ConvLayer::kType, lp);
        net.setInput(randomTensor(rng, {1, c.cin, 12, 12}));
        const Mat fp32 = net.forward().clone();
        cv::tstdepth::setPrecision(net, cv::tstdepth::PRECISION_INT8);
        const Mat int8 = net.forward().clone();
        const double diff = cv::norm(fp32, int8, NORM_INF);
        if (c.int8)
        {
            EXPECT_GT(diff, 1e-5) << c.cin << "x" << c.k << ": float32 results, int8 did not run";
            EXPECT_LE(relativeError(int8, fp32), 0.03) << c.cin << "x" << c.k;
        }
        else
            EXPECT_EQ(diff, 0.0) << c.cin << "x" << c.k << " must stay float32";
    }
}

TEST(Conv, errors_are_exceptions)
{
    RNG rng(9);
    const std::vector<Mat> w = randomConv(rng, 4, 6, 3, true);
    const Mat x = randomTensor(rng, {1, 4, 5, 5});
    const char* type = cv::tstdepth::ConvLayer::kType;
    EXPECT_THROW(runLayer(type, convParams(w, 1, "none"), {x, x}), cv::Exception);  // 2 inputs
    EXPECT_THROW(runLayer(type, convParams(w, 1, "none"), {randomTensor(rng, {1, 3, 5, 5})}),
                 cv::Exception);  // channels
    EXPECT_THROW(cv::tstdepth::ConvLayer::create(convParams(w, 3, "none")), cv::Exception);  // stride 3
    EXPECT_THROW(cv::tstdepth::ConvLayer::create(convParams(w, 1, "gelu")), cv::Exception);  // activation
    dnn::LayerParams lp = convParams(w, 1, "none");
    lp.erase("stride");
    EXPECT_THROW(cv::tstdepth::ConvLayer::create(lp), cv::Exception);  // stride missing
    lp = convParams(w, 1, "none");
    lp.blobs.pop_back();
    EXPECT_THROW(cv::tstdepth::ConvLayer::create(lp), cv::Exception);  // 4 blobs
    lp = convParams(w, 1, "none");
    lp.blobs[0] = randomTensor(rng, {6, 4, 2, 2});
    EXPECT_THROW(cv::tstdepth::ConvLayer::create(lp), cv::Exception);  // even kernel
    lp = convParams(w, 1, "none");
    lp.blobs[0] = randomTensor(rng, {6, 4, 1, 3});
    EXPECT_THROW(cv::tstdepth::ConvLayer::create(lp), cv::Exception);  // not square
    lp = convParams(w, 1, "none");
    lp.blobs[2] = randomTensor(rng, {5});
    EXPECT_THROW(cv::tstdepth::ConvLayer::create(lp), cv::Exception);  // BN beta length
    lp = convParams(w, 1, "none");
    lp.blobs[4] = -lp.blobs[4];
    EXPECT_THROW(cv::tstdepth::ConvLayer::create(lp), cv::Exception);  // negative variance
}

}}  // namespace
